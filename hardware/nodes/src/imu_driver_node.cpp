// imu_driver: the ADIS16460 bridge's serial line behind the `imu` topic.
//
// The port is read on the node's own thread: poll, read what is there, stamp it, parse, publish
// every complete frame at once (the control chain starts on `imu`, so no batching). Corrupt frames
// are never published; they are counted in the heartbeat's rejected inputs and logged at most
// once a second. Samples lost on the line show as gaps in `sample_counter` and as
// IMU_STATUS_SAMPLE_MISSED on the next sample. A port that hangs up or fails (USB serial
// unplugged) ends the process with status 1, so the launcher restarts it and it reopens the
// device, instead of a node that looks alive and publishes nothing.
#include <poll.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>

#include "ascento/framework/registry.hpp"
#include "ascento/hardware/nodes/bus_loop.hpp"
#include "ascento/hardware/serial/imu_driver.hpp"
#include "ascento/hardware/serial/serial_config.hpp"
#include "ascento/hardware/serial/serial_port.hpp"
#include "node_util.hpp"

namespace ascento::hardware::nodes {
namespace {

namespace serial = hardware::serial;

// The bridge sends at 1 kHz: this much silence is a stalled sensor, logged once.
constexpr std::int64_t kSilenceNs = 100'000'000;

class ImuDriverNode final : public fw::Node {
 public:
  struct Params {
    serial::ImuDriverConfig imu;
  };

  // Section `imu` of hardware/config/hardware.yaml; the port is `imu.device`
  // (override: -p imu.device=/dev/ttyUSB0).
  static Params load_params(const params::Tree& tree, const std::string& name) {
    return Params{serial::load_imu_config(tree.section(section_of(name, "imu_driver", "imu")))};
  }

  ImuDriverNode(fw::Context& ctx, std::string name, const Params& p)
      : Node(ctx, std::move(name)),
        port_(open_port(this->name(), p.imu)),
        driver_(p.imu.calibration),
        pub_(create_publisher(topics::kImu)) {
    loop_stats().set_expected_period_ns(1'000'000);  // the bridge's 1 kHz
  }

  ~ImuDriverNode() override { stop_thread(); }

 protected:
  void on_activate() override {
    thread_ = std::thread([this] { run(); });
  }
  void on_shutdown() override { stop_thread(); }

 private:
  static std::unique_ptr<serial::SerialPort> open_port(const std::string& node,
                                                       const serial::ImuDriverConfig& c) {
    try {
      return std::make_unique<serial::SerialPort>(c.device, c.baud);
    } catch (const std::exception& e) {
      throw std::runtime_error(node + ": cannot open the IMU port (imu.device): " + e.what());
    }
  }

  void run() {
    std::uint8_t buf[1024];
    std::int64_t last_data_ns = monotonic_now_ns();
    bool silent_logged = false;
    std::uint64_t corrupt_seen = 0;
    while (!stop_.load(std::memory_order_relaxed)) {
      pollfd p{port_->fd(), POLLIN, 0};
      const int r = ::poll(&p, 1, 20);
      const std::int64_t now = monotonic_now_ns();
      if (r <= 0) {
        if (r < 0 && errno != EINTR) return fail(std::string("poll: ") + std::strerror(errno));
        if (!silent_logged && now - last_data_ns > kSilenceNs) {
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
      driver_.feed(buf, static_cast<std::size_t>(n), now);
      const bool was_calibrated = driver_.calibrated();
      while (driver_.next(sample_)) {
        pub_.publish(sample_);
        loop_stats().record(now, monotonic_now_ns());  // heartbeat: sample period and jitter
      }
      if (!was_calibrated && driver_.calibrated()) {
        const auto& c = driver_.calibration();
        std::fprintf(stderr,
                     "[%s] standstill calibration: gyro bias %.5f %.5f %.5f rad/s, mounting roll "
                     "%.4f pitch %.4f rad\n",
                     name().c_str(), c.gyro_bias_rad_s[0], c.gyro_bias_rad_s[1],
                     c.gyro_bias_rad_s[2], c.roll_rad, c.pitch_rad);
      }
      const auto& k = driver_.counters();
      for (; corrupt_seen < k.corrupt_frames; ++corrupt_seen) count_rejected_input();
      if (k.corrupt_frames != corrupt_reported_ || k.dropped_samples != dropped_reported_) {
        damage_log_.event(now, name(),
                          "line damage: %llu corrupt frames, %llu garbage bytes, %llu samples "
                          "missed, %llu valid frames in total",
                          static_cast<unsigned long long>(k.corrupt_frames),
                          static_cast<unsigned long long>(k.garbage_bytes),
                          static_cast<unsigned long long>(k.dropped_samples),
                          static_cast<unsigned long long>(k.frames));
        corrupt_reported_ = k.corrupt_frames;
        dropped_reported_ = k.dropped_samples;
      }
    }
  }

  void fail(const std::string& why) {
    std::fprintf(stderr, "[%s] %s: %s: stopping (status 1)\n", name().c_str(),
                 port_->path().c_str(), why.c_str());
    context().request_shutdown(1);
  }

  void stop_thread() {
    stop_.store(true);
    if (thread_.joinable() && thread_.get_id() != std::this_thread::get_id()) thread_.join();
  }

  std::unique_ptr<serial::SerialPort> port_;
  serial::ImuDriver driver_;
  fw::Publisher<data::Imu>& pub_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
  data::Imu sample_;
  std::uint64_t corrupt_reported_ = 0, dropped_reported_ = 0;
  RateLimitedLog damage_log_;
};

}  // namespace

ASCENTO_REGISTER_NODE(ImuDriverNode, "imu_driver",
                      "ADIS16460 through the serial bridge: imu at 1 kHz, standstill calibration");

}  // namespace ascento::hardware::nodes
