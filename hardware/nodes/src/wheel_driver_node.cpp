// wheel_driver: the two EPOS4 wheel controllers on the wheel CAN bus behind `wheel_state` and
// `actuator_command` (the same topics the simulator serves).
//
// The bus runs on the node's own thread (run_bus_loop): one cycle per `cycle_ms`, the sample
// published as soon as TPDO1 and TPDO2 of both drives of that cycle are in, so the estimator sees
// it about a bus round trip after the SYNC, not a cycle later. The command callback only offers
// the targets to the core (under the mutex); everything sent on the bus leaves from the thread.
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
#include "ascento/hardware/nodes/bringup_retry.hpp"
#include "ascento/hardware/nodes/bus_loop.hpp"
#include "ascento/hardware/wheels/epos4_driver.hpp"
#include "node_util.hpp"

namespace ascento::hardware::nodes {
namespace {

namespace can = hardware::can;
namespace wheels = hardware::wheels;

// Without a complete TPDO sample (bring-up, a silent drive) the state still goes out this often,
// so the supervisor sees drive_state and the bus voltage.
constexpr std::int64_t kStatusPeriodNs = 100'000'000;

class WheelDriverNode final : public fw::Node {
 public:
  struct Params {
    wheels::Epos4Config wheels;
  };

  // Section `wheels` of hardware/config/hardware.yaml (README.md lists the keys); the interface
  // is `wheels.interface` (override: -p wheels.interface=can0).
  static Params load_params(const params::Tree& tree, const std::string& name) {
    Params p;
    p.wheels = wheels::load_epos4_config(tree.section(section_of(name, "wheel_driver", "wheels")));
    return p;
  }

  WheelDriverNode(fw::Context& ctx, std::string name, const Params& p)
      : Node(ctx, std::move(name)),
        driver_(p.wheels),
        bus_(open_bus(this->name(), p.wheels)),
        cycle_(driver_, p.wheels.cycle_ns, sample_ids(p.wheels)),
        state_pub_(create_publisher(topics::kWheelState)) {
    // The heartbeat's loop statistics are the bus cycle's (period, jitter, overruns).
    loop_stats().set_expected_period_ns(p.wheels.cycle_ns);
    subscribe(topics::kActuatorCommand,
              [this](const data::ActuatorCommand& c, const fw::SampleMeta&) { on_command(c); });
  }

  ~WheelDriverNode() override { stop_thread(); }

 protected:
  void on_activate() override {
    thread_ = std::thread([this] { run(); });
  }
  // Stops the loop; its last act is the core's shutdown(): zero torque, controlword 0x06 + SYNC,
  // NMT pre-operational.
  void on_shutdown() override { stop_thread(); }

 private:
  static std::unique_ptr<can::SocketCanBus> open_bus(const std::string& node,
                                                     const wheels::Epos4Config& c) {
    // Only the two drives' frames (any function code: EMCY, TPDOs, SDO replies, heartbeats).
    std::vector<can::Filter> filters;
    for (const auto id : c.node_id) filters.push_back({id, 0x7F});
    try {
      return std::make_unique<can::SocketCanBus>(c.interface, filters);
    } catch (const std::exception& e) {
      throw std::runtime_error(node + ": cannot open the wheel CAN bus '" + c.interface +
                               "' (wheels.interface): " + e.what() + "; no motor was contacted");
    }
  }

  static SampleIds sample_ids(const wheels::Epos4Config& c) {
    SampleIds ids;
    for (const auto id : c.node_id) {
      ids.id[ids.count++] = 0x180u + id;  // TPDO1: position, velocity (the stamp)
      ids.id[ids.count++] = 0x280u + id;  // TPDO2: torque, statusword
    }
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
                          "actuator_command seq %u rejected (wheel mode %u, malformed or "
                          "non-finite): nothing sent, the last valid command holds until the "
                          "watchdog",
                          c.header.seq, unsigned{data::to_underlying(c.targets.wheel_mode)});
    }
  }

  void run() {
    run_bus_loop(
        *bus_, cycle_, mutex_, stop_,
        [](can::SocketCanBus& b, std::int64_t t) { b.wait_readable(t); },
        [this](const data::WheelState& s, std::int64_t now) {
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
    wheels::Phase phase;
    bool watchdog, sit_down;
    data::WheelState s;
    char error[160];
    char reason[hardware::SupplyMonitor::kReasonSize];
    {
      std::lock_guard<std::mutex> l(mutex_);
      phase = driver_.phase();
      watchdog = driver_.watchdog_active();
      sit_down = driver_.sit_down_requested();
      s = driver_.state();
      std::snprintf(error, sizeof error, "%s", driver_.error());
      std::snprintf(reason, sizeof reason, "%s", driver_.sit_down_reason());
    }
    if (now - last_publish_ns_ >= kStatusPeriodNs) {
      // No complete TPDO sample lately: the state as the core knows it, stamped now.
      msg_ = s;
      msg_.header.stamp_ns = now;
      state_pub_.publish(msg_);
      last_publish_ns_ = now;
    }
    if (retry_.update(phase == wheels::Phase::kFailed, phase == wheels::Phase::kOperational, now)) {
      std::fprintf(stderr,
                   "[%s] bring-up failed (%s): starting it again (attempt %d; the next "
                   "after %.0f s)\n",
                   name().c_str(), error, retry_.attempts(), retry_.next_delay_ns() * 1e-9);
      std::lock_guard<std::mutex> l(mutex_);
      driver_.start(now);
    }
    if (phase != last_phase_) {
      std::fprintf(stderr, "[%s] %s -> %s%s%s\n", name().c_str(), wheels::to_string(last_phase_),
                   wheels::to_string(phase), error[0] ? ": " : "", error);
      last_phase_ = phase;
    }
    if (phase == wheels::Phase::kOperational && watchdog != last_watchdog_) {
      std::fprintf(stderr, "[%s] %s\n", name().c_str(),
                   watchdog ? "no valid actuator_command within the timeout: zero torque"
                            : "valid actuator_command: applying wheel torques");
    }
    last_watchdog_ = watchdog;
    if (sit_down != sit_down_held_) {
      hold_sit_down(*this, sit_down, reason, driver_.config().supply);
      sit_down_held_ = sit_down;
    }
  }

  void stop_thread() {
    stop_.store(true);
    if (thread_.joinable()) thread_.join();
  }

  wheels::Epos4Driver driver_;
  std::unique_ptr<can::SocketCanBus> bus_;
  BusCycle<wheels::Epos4Driver> cycle_;
  fw::Publisher<data::WheelState>& state_pub_;
  std::mutex mutex_;  // guards driver_ (bus thread vs command callback)
  std::atomic<bool> stop_{false};
  std::thread thread_;
  BringupRetry retry_;
  data::WheelState msg_;
  std::int64_t last_publish_ns_ = 0;
  wheels::Phase last_phase_ = wheels::Phase::kIdle;
  bool last_watchdog_ = true;
  bool sit_down_held_ = false;
  RateLimitedLog rejected_log_;
};

}  // namespace

ASCENTO_REGISTER_NODE(WheelDriverNode, "wheel_driver",
                      "EPOS4 wheel motors over SocketCAN: wheel_state at 1 kHz; obeys "
                      "actuator_command wheel targets");

}  // namespace ascento::hardware::nodes
