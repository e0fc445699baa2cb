// tof_driver: the TeraRanger Multiflex serial stream behind the `tof` topic ([0] left, [1] right
// of the configured board channels; consumers take the latest sample up to a maximum age).
//
// The port is read on the node's own thread: poll, read what is there, stamp it, parse, publish
// every complete frame. Frames with a bad CRC are never published; they are counted in the
// heartbeat's rejected inputs and logged at most once a second. A port that hangs up or fails (USB
// serial unplugged) ends the process with status 1, so the launcher restarts it and it reopens the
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
#include "ascento/hardware/serial/multiflex.hpp"
#include "ascento/hardware/serial/serial_config.hpp"
#include "ascento/hardware/serial/serial_port.hpp"
#include "node_util.hpp"

namespace ascento::hardware::nodes {
namespace {

namespace serial = hardware::serial;

// The Multiflex streams at tens of Hz: this much silence is a stalled sensor, logged once.
constexpr std::int64_t kSilenceNs = 500'000'000;

class TofDriverNode final : public fw::Node {
 public:
  struct Params {
    serial::TofDriverConfig tof;
  };

  // Section `tof` of hardware/config/hardware.yaml; the port is `tof.device`
  // (override: -p tof.device=/dev/ttyACM0).
  static Params load_params(const params::Tree& tree, const std::string& name) {
    return Params{serial::load_tof_config(tree.section(section_of(name, "tof_driver", "tof")))};
  }

  TofDriverNode(fw::Context& ctx, std::string name, const Params& p)
      : Node(ctx, std::move(name)),
        port_(open_port(this->name(), p.tof)),
        parser_(p.tof.tof),
        pub_(create_publisher(topics::kTof)) {}

  ~TofDriverNode() override { stop_thread(); }

 protected:
  void on_activate() override {
    thread_ = std::thread([this] { run(); });
  }
  void on_shutdown() override { stop_thread(); }

 private:
  static std::unique_ptr<serial::SerialPort> open_port(const std::string& node,
                                                       const serial::TofDriverConfig& c) {
    try {
      return std::make_unique<serial::SerialPort>(c.device, c.baud);
    } catch (const std::exception& e) {
      throw std::runtime_error(node + ": cannot open the ToF port (tof.device): " + e.what());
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
      parser_.feed(buf, static_cast<std::size_t>(n), now);
      while (parser_.next(sample_)) {
        pub_.publish(sample_);
        loop_stats().record(now, monotonic_now_ns());  // heartbeat: sample period and jitter
      }
      const auto& k = parser_.counters();
      for (; corrupt_seen < k.corrupt_frames; ++corrupt_seen) count_rejected_input();
      if (k.corrupt_frames != corrupt_reported_) {
        damage_log_.event(now, name(),
                          "line damage: %llu corrupt frames, %llu garbage bytes, %llu valid "
                          "frames in total",
                          static_cast<unsigned long long>(k.corrupt_frames),
                          static_cast<unsigned long long>(k.garbage_bytes),
                          static_cast<unsigned long long>(k.frames));
        corrupt_reported_ = k.corrupt_frames;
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
  serial::MultiflexParser parser_;
  fw::Publisher<data::Tof>& pub_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
  data::Tof sample_;
  std::uint64_t corrupt_reported_ = 0;
  RateLimitedLog damage_log_;
};

}  // namespace

ASCENTO_REGISTER_NODE(TofDriverNode, "tof_driver",
                      "TeraRanger Multiflex on a serial line: tof, [0] left and [1] right sensor");

}  // namespace ascento::hardware::nodes
