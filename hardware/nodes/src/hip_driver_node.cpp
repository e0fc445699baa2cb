// hip_driver: the two series-elastic hip actuators on the hip CAN bus behind `hip_state` and
// `actuator_command` (the same topics the simulator serves).
//
// The bus runs on the node's own thread (run_bus_loop), one cycle per millisecond: the core
// identifies both actuators, enables them and zeroes them (end stop or stored offsets) before any
// command is applied; the sample goes out as soon as the feedback frames of both actuators
// answering that cycle's setpoints are in. The command callback only offers the targets to the
// core (under the mutex); everything sent on the bus leaves from the thread.
#include <array>
#include <atomic>
#include <cinttypes>
#include <cstdio>
#include <mutex>
#include <stdexcept>
#include <string>
#include <system_error>
#include <thread>

#include "ascento/framework/registry.hpp"
#include "ascento/hardware/can/socketcan_bus.hpp"
#include "ascento/hardware/hips/hip_driver.hpp"
#include "ascento/hardware/hips/hip_protocol.hpp"
#include "ascento/hardware/nodes/bringup_retry.hpp"
#include "ascento/hardware/nodes/bus_loop.hpp"
#include "node_util.hpp"

namespace ascento::hardware::nodes {
namespace {

namespace can = hardware::can;
namespace hips = hardware::hips;

// The hip bus cycle (the actuators answer every setpoint with a feedback frame).
constexpr std::int64_t kCycleNs = 1'000'000;

// Without a complete feedback sample (start-up, a silent actuator) the state still goes out this
// often, so the supervisor sees drive_state.
constexpr std::int64_t kStatusPeriodNs = 100'000'000;

class HipDriverNode final : public fw::Node {
 public:
  struct Params {
    hips::HipConfig hips;
  };

  // Section `hips` of hardware/config/hardware.yaml (README.md lists the keys); the interface is
  // `hips.interface` (override: -p hips.interface=can1).
  static Params load_params(const params::Tree& tree, const std::string& name) {
    Params p;
    p.hips = hips::load_hip_config(tree.section(section_of(name, "hip_driver", "hips")));
    return p;
  }

  HipDriverNode(fw::Context& ctx, std::string name, const Params& p)
      : Node(ctx, std::move(name)),
        driver_(p.hips, protocol_),
        supply_(p.hips.supply),
        bus_(open_bus(this->name(), p.hips)),
        cycle_(driver_, kCycleNs, sample_ids(p.hips)),
        state_pub_(create_publisher(topics::kHipState)) {
    // The heartbeat's loop statistics are the bus cycle's (period, jitter, overruns).
    loop_stats().set_expected_period_ns(kCycleNs);
    subscribe(topics::kActuatorCommand,
              [this](const data::ActuatorCommand& c, const fw::SampleMeta&) { on_command(c); });
  }

  ~HipDriverNode() override { stop_thread(); }

 protected:
  void on_activate() override {
    thread_ = std::thread([this] { run(); });
  }
  // Stops the loop; its last act is the core's shutdown(): a damping setpoint, then disable.
  void on_shutdown() override { stop_thread(); }

 private:
  static std::unique_ptr<can::SocketCanBus> open_bus(const std::string& node,
                                                     const hips::HipConfig& c) {
    // Only the two actuators' frames (ids carry the actuator id in their low five bits).
    std::vector<can::Filter> filters;
    for (const auto id : c.actuator_id) filters.push_back({id, 0x1F});
    try {
      return std::make_unique<can::SocketCanBus>(c.interface, filters);
    } catch (const std::exception& e) {
      throw std::runtime_error(node + ": cannot open the hip CAN bus '" + c.interface +
                               "' (hips.interface): " + e.what() + "; no actuator was contacted");
    }
  }

  static SampleIds sample_ids(const hips::HipConfig& c) {
    SampleIds ids;
    for (const auto id : c.actuator_id)
      ids.id[ids.count++] = hips::SeaCanProtocol::kFeedbackBase + id;
    return ids;
  }

  void on_command(const data::ActuatorCommand& c) {
    const std::int64_t now = monotonic_now_ns();
    bool ok;
    {
      std::lock_guard<std::mutex> l(mutex_);
      ok = driver_.set_command(c.targets, now);
    }
    if (!ok) {
      count_rejected_input();
      rejected_log_.event(now, name(),
                          "actuator_command seq %u rejected (hip modes %u/%u, malformed or "
                          "non-finite): nothing sent, the last valid command holds until the "
                          "watchdog",
                          c.header.seq, unsigned{data::to_underlying(c.targets.hip_mode[0])},
                          unsigned{data::to_underlying(c.targets.hip_mode[1])});
    }
  }

  void run() {
    run_bus_loop(
        *bus_, cycle_, mutex_, stop_,
        [](can::SocketCanBus& b, std::int64_t t) { b.wait_readable(t); },
        [this](const data::HipState& s, std::int64_t now) {
          msg_ = s;  // stamped by the core: the receive time of the sample's frames
          state_pub_.publish(msg_);
          last_publish_ns_ = now;
        },
        [this](std::int64_t now) {
          after_cycle(now);
          loop_stats().record(now, monotonic_now_ns());
        });
  }

  // Once per cycle: the slow status sample and the events worth a log line (each once).
  void after_cycle(std::int64_t now) {
    hips::HipPhase phase;
    bool watchdog, sit_down;
    data::HipState s;
    std::array<double, 2> offset;
    char error[160];
    char reason[hardware::SupplyMonitor::kReasonSize];
    {
      std::lock_guard<std::mutex> l(mutex_);
      phase = driver_.phase();
      watchdog = driver_.watchdog_active();
      sit_down = driver_.sit_down_requested();
      std::snprintf(reason, sizeof reason, "%s", driver_.sit_down_reason());
      s = driver_.state();
      offset = {driver_.zero_offset_rad(0), driver_.zero_offset_rad(1)};
      std::snprintf(error, sizeof error, "%s", driver_.error());
    }
    if (now - last_publish_ns_ >= kStatusPeriodNs) {
      msg_ = s;
      msg_.header.stamp_ns = now;
      state_pub_.publish(msg_);
      last_publish_ns_ = now;
    }
    if (retry_.update(phase == hips::HipPhase::kFailed, phase == hips::HipPhase::kReady, now)) {
      std::fprintf(stderr,
                   "[%s] bring-up failed (%s): starting it again (attempt %d; the next "
                   "after %.0f s)\n",
                   name().c_str(), error, retry_.attempts(), retry_.next_delay_ns() * 1e-9);
      std::lock_guard<std::mutex> l(mutex_);
      driver_.start(now);
    }
    if (phase != last_phase_) {
      std::fprintf(stderr, "[%s] %s -> %s%s%s\n", name().c_str(), hips::to_string(last_phase_),
                   hips::to_string(phase), error[0] ? ": " : "", error);
      if (phase == hips::HipPhase::kReady) {
        std::fprintf(stderr, "[%s] zeroed: offsets %.4f / %.4f rad\n", name().c_str(), offset[0],
                     offset[1]);
      }
      last_phase_ = phase;
    }
    if (phase == hips::HipPhase::kReady && watchdog != last_watchdog_) {
      std::fprintf(stderr, "[%s] %s\n", name().c_str(),
                   watchdog ? "no valid actuator_command within the timeout: hips damped"
                            : "valid actuator_command: applying hip targets");
    }
    last_watchdog_ = watchdog;
    if (sit_down != sit_down_held_) {
      hold_sit_down(*this, sit_down, reason, supply_);
      sit_down_held_ = sit_down;
    }
  }

  void stop_thread() {
    stop_.store(true);
    if (thread_.joinable()) thread_.join();
  }

  hips::SeaCanProtocol protocol_;
  hips::HipDriver driver_;
  hardware::SupplyLimits supply_;
  std::unique_ptr<can::SocketCanBus> bus_;
  BusCycle<hips::HipDriver> cycle_;
  fw::Publisher<data::HipState>& state_pub_;
  std::mutex mutex_;  // guards driver_ (bus thread vs command callback)
  std::atomic<bool> stop_{false};
  std::thread thread_;
  BringupRetry retry_;
  data::HipState msg_;
  std::int64_t last_publish_ns_ = 0;
  hips::HipPhase last_phase_ = hips::HipPhase::kIdle;
  bool last_watchdog_ = true;
  bool sit_down_held_ = false;
  RateLimitedLog rejected_log_;
};

}  // namespace

ASCENTO_REGISTER_NODE(HipDriverNode, "hip_driver",
                      "series-elastic hip actuators over SocketCAN: zeroing, hip_state at 1 kHz; "
                      "obeys actuator_command hip targets");

}  // namespace ascento::hardware::nodes
