// The node both CAN drivers are (wheel_driver, hip_driver): a driver core on a SocketCAN bus
// behind a state topic and `actuator_command`.
//
// The bus runs on the node's own thread (run_bus_loop): one cycle per `Spec::cycle_ns`, the state
// sample published as soon as the frames completing it (`Spec::sample_ids`) are in, stamped by
// the core with their receive time, so the estimator sees it about a bus round trip after the
// cycle's frames, not a cycle later. Without a complete sample for kStatusPeriodNs (bring-up, a
// silent device) the core's state still goes out, stamped now, so the supervisor sees
// drive_state. The command callback only offers the targets to the core (under the mutex);
// everything sent on the bus leaves from the thread, whose last act is the core's shutdown().
//
// `Spec` says what is the device's own (wheel_driver_node.cpp, hip_driver_node.cpp):
//   Config, Core (owns `driver`; constructed from Config), Phase, kReadyPhase, kFailedPhase,
//   kStateTopic, kType / kSection (hardware.yaml), kBus / kDevices / kIdMask (bus opening),
//   kWatchdogOn / kWatchdogOff (log lines), load(section), cycle_ns(c), device_ids(c),
//   sample_ids(c), describe_modes(targets, buf, n), ready_detail(driver, buf, n).
#pragma once

#include <cstdio>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "ascento/framework/node.hpp"
#include "ascento/hardware/can/socketcan_bus.hpp"
#include "ascento/hardware/nodes/bringup_retry.hpp"
#include "ascento/hardware/nodes/bus_loop.hpp"
#include "ascento/hardware/supply_monitor.hpp"
#include "node_util.hpp"

namespace ascento::hardware::nodes {

template <class Spec>
class CanDriverNode final : public fw::Node {
 public:
  using Config = typename Spec::Config;
  using Driver = decltype(Spec::Core::driver);
  using Phase = typename Spec::Phase;
  using State = std::remove_cvref_t<decltype(std::declval<Driver&>().state())>;

  struct Params {
    Config config;
  };

  // Section `Spec::kSection` of hardware/config/hardware.yaml (README.md lists the keys), or the
  // section named like the node; the interface is `<section>.interface`.
  static Params load_params(const params::Tree& tree, const std::string& name) {
    return Params{Spec::load(tree.section(section_of(name, Spec::kType, Spec::kSection)))};
  }

  CanDriverNode(fw::Context& ctx, std::string name, const Params& p)
      : Node(ctx, std::move(name)),
        core_(p.config),
        supply_(p.config.supply),
        bus_(open_bus(this->name(), p.config)),
        cycle_(core_.driver, Spec::cycle_ns(p.config), Spec::sample_ids(p.config)),
        state_pub_(create_publisher(Spec::kStateTopic)) {
    // The heartbeat's loop statistics are the bus cycle's (period, jitter, overruns).
    loop_stats().set_expected_period_ns(Spec::cycle_ns(p.config));
    // One supervisor only: the first writer heard, until it leaves (a second writer, before DDS
    // Security or without it, cannot move a motor).
    subscribe(
        topics::kActuatorCommand,
        [this](const data::ActuatorCommand& c, const fw::SampleMeta&) { on_command(c); },
        fw::SubscribeOptions::one_writer());
  }

 protected:
  void on_activate() override {
    bus_worker_ = &start_worker("bus", [this](fw::Worker& w) { run(w); });
  }
  // The bus loop's stop frames are the drivers' last word: sent before on_shutdown returns.
  void on_shutdown() override {
    if (bus_worker_) bus_worker_->stop();
  }

 private:
  // Without a complete sample the state still goes out this often.
  static constexpr std::int64_t kStatusPeriodNs = 100'000'000;

  static std::unique_ptr<can::SocketCanBus> open_bus(const std::string& node, const Config& c) {
    // Only the two devices' frames (any function code).
    std::vector<can::Filter> filters;
    for (const auto id : Spec::device_ids(c)) filters.push_back({id, Spec::kIdMask});
    try {
      return std::make_unique<can::SocketCanBus>(c.interface, filters);
    } catch (const std::exception& e) {
      throw std::runtime_error(node + ": cannot open the " + Spec::kBus + " CAN bus '" +
                               c.interface + "' (" + Spec::kSection + ".interface): " + e.what() +
                               "; no " + Spec::kDevices + " was contacted");
    }
  }

  void on_command(const data::ActuatorCommand& c) {
    const std::int64_t now = monotonic_now_ns();
    bool ok;
    {
      std::lock_guard<std::mutex> l(mutex_);
      ok = core_.driver.set_command(c.targets, now);
    }
    if (!ok) {
      count_rejected_input();
      char modes[48];
      Spec::describe_modes(c.targets, modes, sizeof modes);
      rejected_log_.event(now, name(),
                          "actuator_command seq %u rejected (%s, malformed or non-finite): "
                          "nothing sent, the last valid command holds until the watchdog",
                          c.header.seq, modes);
    }
  }

  void run(fw::Worker& w) {
    run_bus_loop(
        *bus_, cycle_, mutex_, [&w] { return w.stop_requested(); },
        [](can::SocketCanBus& b, std::int64_t t) { b.wait_readable(t); },
        [this](const State& s, std::int64_t now) {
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
    Phase phase;
    bool watchdog, sit_down;
    char error[160];
    char reason[hardware::SupplyMonitor::kReasonSize];
    {
      std::lock_guard<std::mutex> l(mutex_);
      const Driver& d = core_.driver;
      phase = d.phase();
      watchdog = d.watchdog_active();
      sit_down = d.sit_down_requested();
      if (now - last_publish_ns_ >= kStatusPeriodNs) status_ = d.state();
      std::snprintf(error, sizeof error, "%s", d.error());
      std::snprintf(reason, sizeof reason, "%s", d.sit_down_reason());
    }
    if (now - last_publish_ns_ >= kStatusPeriodNs) {
      // No complete sample lately: the state as the core knows it, stamped now.
      msg_ = status_;
      msg_.header.stamp_ns = now;
      state_pub_.publish(msg_);
      last_publish_ns_ = now;
    }
    if (retry_.update(phase == Spec::kFailedPhase, phase == Spec::kReadyPhase, now)) {
      std::fprintf(stderr,
                   "[%s] bring-up failed (%s): starting it again (attempt %d; the next "
                   "after %.0f s)\n",
                   name().c_str(), error, retry_.attempts(), retry_.next_delay_ns() * 1e-9);
      std::lock_guard<std::mutex> l(mutex_);
      core_.driver.start(now);
    }
    if (phase != last_phase_) {
      std::fprintf(stderr, "[%s] %s -> %s%s%s\n", name().c_str(), to_string(last_phase_),
                   to_string(phase), error[0] ? ": " : "", error);
      if (phase == Spec::kReadyPhase) {
        char detail[160] = "";
        {
          std::lock_guard<std::mutex> l(mutex_);
          Spec::ready_detail(core_.driver, detail, sizeof detail);
        }
        if (detail[0]) std::fprintf(stderr, "[%s] %s\n", name().c_str(), detail);
      }
      last_phase_ = phase;
    }
    if (phase == Spec::kReadyPhase && watchdog != last_watchdog_) {
      std::fprintf(stderr, "[%s] %s\n", name().c_str(),
                   watchdog ? Spec::kWatchdogOn : Spec::kWatchdogOff);
    }
    last_watchdog_ = watchdog;
    if (sit_down != sit_down_held_) {
      hold_sit_down(*this, sit_down, reason, supply_);
      sit_down_held_ = sit_down;
    }
  }

  typename Spec::Core core_;
  hardware::SupplyLimits supply_;
  std::unique_ptr<can::SocketCanBus> bus_;
  BusCycle<Driver> cycle_;
  fw::Publisher<State>& state_pub_;
  std::mutex mutex_;  // guards core_ (bus thread vs command callback)
  fw::Worker* bus_worker_ = nullptr;
  BringupRetry retry_;
  State msg_;
  State status_;
  std::int64_t last_publish_ns_ = 0;
  Phase last_phase_ = Phase::kIdle;
  bool last_watchdog_ = true;
  bool sit_down_held_ = false;
  RateLimitedLog rejected_log_;
};

}  // namespace ascento::hardware::nodes
