// The node both serial drivers are (imu_driver, tof_driver): a parser core on a serial port
// behind one sensor topic.
//
// The port is opened in the constructor and read on the node's own thread: poll (20 ms), read
// what is there, stamp it with CLOCK_MONOTONIC, parse, publish every complete frame at once (no
// batching). Corrupt frames are never published; each counts in the heartbeat's rejected inputs.
// Silence longer than `Device::kSilenceNs` is logged once. A port that hangs up or fails (USB
// serial unplugged) ends the process with status 1, so the launcher restarts it and it reopens
// the device, instead of a node that looks alive and publishes nothing.
//
// `Device` says what is the sensor's own (imu_driver_node.cpp, tof_driver_node.cpp): Config
// (with `device`, `baud`), Sample, kTopic, kType / kSection (hardware.yaml), kPortName,
// kSilenceNs, kExpectedPeriodNs (0: none), load(section), a constructor from Config, `parser`
// (feed, next, counters().corrupt_frames), before_samples() and after_samples(node, now) (its
// own log lines: calibration, line damage).
#pragma once

#include <poll.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>

#include "ascento/framework/node.hpp"
#include "ascento/hardware/nodes/bus_loop.hpp"
#include "ascento/hardware/serial/serial_port.hpp"
#include "node_util.hpp"

namespace ascento::hardware::nodes {

template <class Device>
class SerialDriverNode final : public fw::Node {
 public:
  using Config = typename Device::Config;

  struct Params {
    Config config;
  };

  // Section `Device::kSection` of hardware/config/hardware.yaml, or the section named like the
  // node; the port is `<section>.device`.
  static Params load_params(const params::Tree& tree, const std::string& name) {
    return Params{Device::load(tree.section(section_of(name, Device::kType, Device::kSection)))};
  }

  SerialDriverNode(fw::Context& ctx, std::string name, const Params& p)
      : Node(ctx, std::move(name)),
        port_(open_port(this->name(), p.config)),
        device_(p.config),
        pub_(create_publisher(Device::kTopic)) {
    if constexpr (Device::kExpectedPeriodNs > 0)
      loop_stats().set_expected_period_ns(Device::kExpectedPeriodNs);
  }

 protected:
  void on_activate() override {
    port_worker_ = &start_worker("port", [this](fw::Worker& w) { run(w); });
  }
  void on_shutdown() override {
    if (port_worker_) port_worker_->stop();
  }

 private:
  static std::unique_ptr<serial::SerialPort> open_port(const std::string& node, const Config& c) {
    try {
      return std::make_unique<serial::SerialPort>(c.device, c.baud);
    } catch (const std::exception& e) {
      throw std::runtime_error(node + ": cannot open the " + Device::kPortName + " port (" +
                               Device::kSection + ".device): " + e.what());
    }
  }

  void run(fw::Worker& w) {
    std::uint8_t buf[1024];
    std::int64_t last_data_ns = monotonic_now_ns();
    bool silent_logged = false;
    std::uint64_t corrupt_seen = 0;
    while (!w.stop_requested()) {
      pollfd p{port_->fd(), POLLIN, 0};
      const int r = ::poll(&p, 1, 20);
      const std::int64_t now = monotonic_now_ns();
      if (r <= 0) {
        if (r < 0 && errno != EINTR) return fail(std::string("poll: ") + std::strerror(errno));
        if (!silent_logged && now - last_data_ns > Device::kSilenceNs) {
          std::fprintf(stderr, "[%s] no data from %s for %lld ms\n", name().c_str(),
                       port_->path().c_str(),
                       static_cast<long long>((now - last_data_ns) / 1000000));
          silent_logged = true;
        }
        continue;
      }
      const long n = port_->read_some(buf, sizeof buf);
      if (n < 0) return fail(std::string("read: ") + std::strerror(static_cast<int>(-n)));
      if (n == 0) {
        if (p.revents & (POLLHUP | POLLERR)) return fail("the port hung up");
        continue;
      }
      if (silent_logged) {
        std::fprintf(stderr, "[%s] data from %s again\n", name().c_str(), port_->path().c_str());
        silent_logged = false;
      }
      last_data_ns = now;
      device_.parser.feed(buf, static_cast<std::size_t>(n), now);
      device_.before_samples();
      while (device_.parser.next(sample_)) {
        pub_.publish(sample_);
        loop_stats().record(now, monotonic_now_ns());  // heartbeat: sample period and jitter
      }
      const std::uint64_t corrupt = device_.parser.counters().corrupt_frames;
      for (; corrupt_seen < corrupt; ++corrupt_seen) count_rejected_input();
      device_.after_samples(name(), now);
    }
  }

  void fail(const std::string& why) {
    std::fprintf(stderr, "[%s] %s: %s: stopping (status 1)\n", name().c_str(),
                 port_->path().c_str(), why.c_str());
    context().request_shutdown(1);
  }

  std::unique_ptr<serial::SerialPort> port_;
  Device device_;
  fw::Publisher<typename Device::Sample>& pub_;
  fw::Worker* port_worker_ = nullptr;
  typename Device::Sample sample_;
};

}  // namespace ascento::hardware::nodes
