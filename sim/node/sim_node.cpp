// The simulator node: publishes exactly the topics the hardware drivers publish (imu,
// wheel_state, hip_state, tof), plus ground_truth and clock, and obeys actuator_command.
//
// Lockstep (tests, CI): for step k it publishes clock and the sensor samples stamped t_k, waits
// for the actuator_command whose stamp is t_k, applies it for one control period, and goes on.
// Nothing above it can tell: the samples carry sim time and the consumers match by stamp.
// Step 0 starts once every expected reader has matched (readers are enabled only when their node
// is active, so matched means listening). A missing answer is reported after a generous wall
// wait and ends the run (status 3); it is never silently replaced.
// Real time (people): steps on the wall clock at rate_factor, applying the latest command.
// The stepping runs on the node's own thread; the command subscription only hands over samples.
#include <time.h>
#include <csignal>

#include <algorithm>
#include <array>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <map>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "ascento/framework/latency_histogram.hpp"
#include "ascento/framework/registry.hpp"
#include "ascento/model/robot_params.hpp"
#include "ascento/sim/config.hpp"
#include "ascento/sim/disturbances.hpp"
#include "ascento/sim/sim_core.hpp"
#include "ascento/topics.hpp"

namespace ascento::sim {
namespace {

// kFreerun: as fast as possible with the latest command (benchmarks of the node itself).
enum class Mode { kLockstep, kRealtime, kFreerun };

// Publisher::publish() writes seq and source_id into the sample it is given; the core's samples
// are const, so each is published from a copy (on the stack: no allocation).
template <class T>
void publish_copy(fw::Publisher<T>& pub, const T& sample) {
  T s = sample;
  pub.publish(s);
}

class SimNode final : public fw::Node {
 public:
  struct Params {
    model::RobotParams robot;
    SimConfig sim;
    WorldConfig world;
    InitialState initial;
    Mode mode = Mode::kLockstep;
    std::uint64_t seed = 1;
    double duration_s = 0;
    std::map<std::string, int> expect_readers;
    int expect_command_writers = 1;
    double ready_timeout_s = 60;
    double answer_timeout_s = 10;
    // Lockstep: a step without an answer after answer_timeout_s ends the run (false), or from
    // then on the drives act as the drivers' command watchdog makes them (true): the last
    // command held until it is watchdog_timeout_ns old, then zero wheel torque (the drives stay
    // enabled) and damped hips, the simulator stepping on without waiting for a command again.
    bool drivers_watchdog = false;
    std::int64_t watchdog_timeout_ns = 20'000'000;
    double watchdog_hip_damping_nm_s_rad = 3.0;
    double end_linger_s = 0;       // lockstep: wall time the writers stay up after the last step
    double match_settle_s = 0.25;  // lockstep: wall time between the last match and step 0
    double max_rate_factor = 0;    // lockstep: at most this fast (sim s per wall s); 0: no bound
    // Lockstep: before the first step at or after each of these sim times the process stops
    // itself (SIGSTOP), so a harness acts between two steps (a process killed exactly there)
    // and continues it (SIGCONT). Ascending.
    std::vector<std::int64_t> pause_at_ns;
    double rate_factor = 1.0;
    std::vector<data::Disturbance> scripted;  // applied from the start: deterministic timelines
  };

  static Params load_params(const params::Tree& tree, const std::string& name) {
    Params p;
    p.robot = model::load_robot_params(tree.section("robot"));
    p.sim = load_sim_config(tree.section("sim"));
    p.world = load_world_config(tree.section("world"));
    const auto n = tree.section(name);
    const auto mode = n.get<std::string>("mode", "lockstep");
    if (mode == "lockstep")
      p.mode = Mode::kLockstep;
    else if (mode == "realtime")
      p.mode = Mode::kRealtime;
    else if (mode == "freerun")
      p.mode = Mode::kFreerun;
    else
      n.fail("mode", "must be lockstep, realtime or freerun (got '" + mode + "')");
    p.seed = static_cast<std::uint64_t>(n.get<long long>("seed", 1));
    p.initial = load_initial_state(tree.section("initial_states"),
                                   n.get<std::string>("initial_state", "standing"));
    p.duration_s = n.get<double>("duration_s", 0, params::non_negative());
    const auto ls = n.child("lockstep");
    const auto er = ls.child("expect_readers");
    const auto& manifest = fw::TopicManifest::embedded();
    for (const auto& k : er.keys()) {
      if (!manifest.find(k)) er.fail(k, "not a topic of the manifest");
      p.expect_readers[k] = er.require<int>(k, params::int_in_range(0, 100));
    }
    p.expect_command_writers =
        ls.get<int>("expect_command_writers", 1, params::int_in_range(0, 10));
    p.ready_timeout_s = ls.get<double>("ready_timeout_s", 60, params::positive());
    p.answer_timeout_s = ls.get<double>("answer_timeout_s", 10, params::positive());
    const auto missing = ls.get<std::string>("missing_command", "fail");
    if (missing != "fail" && missing != "drivers_watchdog")
      ls.fail("missing_command", "must be fail or drivers_watchdog (got '" + missing + "')");
    p.drivers_watchdog = missing == "drivers_watchdog";
    const auto wd = ls.child("drivers_watchdog");
    p.watchdog_timeout_ns = static_cast<std::int64_t>(
        wd.get<double>("command_timeout_ms", 20, params::in_range(1, 1000)) * 1e6);
    p.watchdog_hip_damping_nm_s_rad =
        wd.get<double>("safe_damping_nm_s_rad", 3.0, params::in_range(0, 100));
    wd.reject_unknown_keys();
    p.end_linger_s = ls.get<double>("end_linger_s", 0, params::in_range(0, 60));
    p.match_settle_s = ls.get<double>("match_settle_s", 0.25, params::in_range(0, 10));
    p.max_rate_factor = ls.get<double>("max_rate_factor", 0, params::in_range(0, 1000));
    if (ls.has("pause_at_s")) {
      for (const double t : ls.require_vector<double>("pause_at_s", 0, params::non_negative())) {
        const auto ns = static_cast<std::int64_t>(std::llround(t * 1e9));
        if (!p.pause_at_ns.empty() && ns < p.pause_at_ns.back())
          ls.fail("pause_at_s", "must be in ascending order");
        p.pause_at_ns.push_back(ns);
      }
    }
    ls.reject_unknown_keys();
    const auto rt = n.child("realtime");
    p.rate_factor = rt.get<double>("rate_factor", 1.0, params::in_range(0.01, 100));
    rt.reject_unknown_keys();
    p.scripted = load_disturbances(n);  // simulator.disturbances (ascento/sim/disturbances.hpp)
    n.reject_unknown_keys();
    return p;
  }

  SimNode(fw::Context& ctx, std::string name, const Params& p)
      : Node(ctx, std::move(name)),
        p_(p),
        core_(p.robot, p.sim, p.world, p.initial, p.seed),
        imu_pub_(create_publisher(topics::kImu)),
        wheel_pub_(create_publisher(topics::kWheelState)),
        hip_pub_(create_publisher(topics::kHipState)),
        tof_pub_(create_publisher(topics::kTof)),
        truth_pub_(create_publisher(topics::kGroundTruth)),
        clock_pub_(create_publisher(topics::kClock)),
        trace_physics_(fw::trace::label("physics")),
        trace_wait_(fw::trace::label("wait actuator_command")),
        period_ns_(static_cast<std::int64_t>(1e9 / p.sim.control_rate_hz)) {
    command_sub_ = &subscribe(
        topics::kActuatorCommand,
        [this](const data::ActuatorCommand& c, const fw::SampleMeta&) {
          std::lock_guard<std::mutex> l(mutex_);
          // The control path: this step's imu written -> its command here.
          auto& sent = imu_sent_[slot_of(c.header.stamp_ns)];
          if (sent.first == c.header.stamp_ns && sent.second > 0) {
            control_path_.record(fw::monotonic_ns() - sent.second);
            sent.second = 0;
          }
          latest_ = c;
          have_latest_ = true;
          cv_.notify_all();
        },
        // As the drivers: the first writer heard, until it leaves.
        fw::SubscribeOptions::one_writer());
    for (const auto& d : p.scripted) {
      if (!core_.apply_disturbance(d)) {
        throw std::invalid_argument("simulator.disturbances: entry " + std::to_string(d.id) +
                                    " refused by the simulator (malformed)");
      }
    }
    subscribe(topics::kDisturbance, [this](const data::Disturbance& d, const fw::SampleMeta&) {
      std::lock_guard<std::mutex> l(mutex_);
      disturbances_.push_back(d);
    });
  }

 protected:
  void on_activate() override {
    start_worker("step", [this](fw::Worker& w) {
      worker_ = &w;
      run();
    });
  }
  // The framework has asked the stepping worker to stop; wake it where it waits for a command.
  void on_shutdown() override {
    { std::lock_guard<std::mutex> l(mutex_); }
    cv_.notify_all();
  }

 private:
  bool stopping() const { return worker_->stop_requested(); }

  void fail(int code, const std::string& why) {
    std::fprintf(stderr, "[%s] %s\n", name().c_str(), why.c_str());
    context().request_shutdown(code);
    worker_->request_stop();
  }

  bool wait_for_peers() {
    const auto deadline = fw::monotonic_ns() + static_cast<std::int64_t>(p_.ready_timeout_s * 1e9);
    const std::array<const fw::PublisherBase*, 6> pubs{&imu_pub_, &wheel_pub_, &hip_pub_,
                                                       &tof_pub_, &truth_pub_, &clock_pub_};
    auto readers = [&](const std::string& t) {
      for (const fw::PublisherBase* pub : pubs) {
        if (pub->topic() == t) return pub->matched_readers();
      }
      return 0;
    };
    while (!stopping()) {
      bool ok = command_sub_->matched_writers() >= p_.expect_command_writers;
      for (const auto& [t, n] : p_.expect_readers) ok = ok && readers(t) >= n;
      if (ok) {
        // A writer sees a match before the reader's side has matched it back; a sample sent
        // in between reaches nobody (a recorder then misses step 0). Give the readers a moment.
        const auto settle_end =
            fw::monotonic_ns() + static_cast<std::int64_t>(p_.match_settle_s * 1e9);
        while (!stopping() && fw::monotonic_ns() < settle_end) {
          worker_->wait_for(std::chrono::milliseconds(10));
        }
        return true;
      }
      if (fw::monotonic_ns() > deadline) {
        std::string what = "actuator_command writers " +
                           std::to_string(command_sub_->matched_writers()) + "/" +
                           std::to_string(p_.expect_command_writers);
        for (const auto& [t, n] : p_.expect_readers) {
          what += ", " + t + " readers " + std::to_string(readers(t)) + "/" + std::to_string(n);
        }
        fail(3,
             "lockstep: peers missing after " + std::to_string(p_.ready_timeout_s) + " s: " + what);
        return false;
      }
      worker_->wait_for(std::chrono::milliseconds(10));
    }
    return false;
  }

  void publish_step() {
    const std::int64_t t = core_.time_ns();
    data::Clock clock;
    clock.header.stamp_ns = t;
    clock.step = core_.step_count();
    clock.mode =
        p_.mode == Mode::kLockstep ? data::ClockMode::kLockstep : data::ClockMode::kRealtime;
    clock.real_time_factor = rtf_;
    // What this step publishes, said before it is published (a dropout is then known at once).
    const bool tof = core_.tof_due() && core_.sensor_available(data::Sensor::kTof);
    const bool wheel = core_.sensor_available(data::Sensor::kWheel);
    const bool hip = core_.sensor_available(data::Sensor::kHip);
    const bool imu = core_.sensor_available(data::Sensor::kImu);
    using CS = data::ClockSensors;
    clock.sensors =
        static_cast<std::uint8_t>(CS::kStated | (imu ? CS::kImu : 0) | (wheel ? CS::kWheel : 0) |
                                  (hip ? CS::kHip : 0) | (tof ? CS::kTof : 0));
    clock_pub_.publish(clock);
    publish_copy(truth_pub_, core_.ground_truth());
    // The sensors last: their arrival starts the control chain.
    if (tof) publish_copy(tof_pub_, core_.tof());
    if (wheel) publish_copy(wheel_pub_, core_.wheel_state());
    if (hip) publish_copy(hip_pub_, core_.hip_state());
    if (imu) {
      {
        std::lock_guard<std::mutex> l(mutex_);
        imu_sent_[slot_of(t)] = {t, fw::monotonic_ns()};
      }
      publish_copy(imu_pub_, core_.imu());
    }
  }

  // Every step: the live disturbances into the core. The buffers swap (a default-constructed
  // deque allocates its map, one a step before).
  void take_disturbances() {
    std::deque<data::Disturbance>& d = taken_disturbances_;
    d.clear();
    {
      std::lock_guard<std::mutex> l(mutex_);
      if (disturbances_.empty()) return;
      d.swap(disturbances_);
    }
    for (const auto& x : d) {
      if (!core_.apply_disturbance(x)) {
        std::fprintf(stderr, "[%s] disturbance %u refused (malformed or queue full)\n",
                     name().c_str(), x.id);
        count_rejected_input();
      }
    }
  }

  void run() {
    if (p_.mode == Mode::kLockstep) {
      if (!wait_for_peers()) return;
      // Between processes a best-effort sample may be lost; within one, delivery is a call.
      const char* v = std::getenv("ASCENTO_QOS_VARIANT");
      const bool reliable = v && std::string(v) == "reliable";
      if (!reliable &&
          command_sub_->matched_writers_in_process() < command_sub_->matched_writers()) {
        std::fprintf(stderr,
                     "[%s] warning: lockstep between processes without the reliable QoS variant: "
                     "a lost sample ends the run\n",
                     name().c_str());
      }
    }
    std::fprintf(stderr, "[%s] %s from '%s', seed %llu\n", name().c_str(),
                 p_.mode == Mode::kLockstep   ? "lockstep"
                 : p_.mode == Mode::kRealtime ? "real time"
                                              : "free run",
                 p_.initial.name.c_str(), static_cast<unsigned long long>(p_.seed));
    const std::int64_t end_ns = static_cast<std::int64_t>(p_.duration_s * 1e9);
    const std::int64_t wall0 = fw::monotonic_ns();
    std::int64_t next_wall = wall0;
    const auto period_ns = static_cast<std::int64_t>(1e9 / p_.sim.control_rate_hz);
    data::ActuatorTargets cmd;  // disabled until the first command
    std::uint64_t steps = 0;
    while (!stopping()) {
      const std::int64_t t = core_.time_ns();
      if (end_ns > 0 && t >= end_ns) {
        const double wall = (fw::monotonic_ns() - wall0) / 1e9;
        // One line of figures for scripts and tests.
        std::printf(
            "{\"sim_time_s\": %.3f, \"wall_s\": %.3f, \"steps\": %llu, \"real_time_factor\": %.3f, "
            "\"steps_per_s\": %.1f, \"state_hash\": \"%016llx\", \"final_theta_rad\": %.5f, "
            "\"max_abs_theta_rad\": %.5f, \"final_x_m\": %.4f, \"body_contact_steps\": %llu, "
            "\"step0_repeats\": %d, \"drivers_watchdog_safe_at_s\": %s, \"control_path\": %s, "
            "\"step_thread_allocations\": %s}\n",
            t / 1e9, wall, static_cast<unsigned long long>(steps), t / 1e9 / wall, steps / wall,
            static_cast<unsigned long long>(core_.state_hash()), core_.ground_truth().theta_rad,
            max_abs_theta_, core_.ground_truth().axle_midpoint_m[0],
            static_cast<unsigned long long>(body_contact_steps_), step0_repeats_,
            watchdog_safe_ns_ < 0 ? "null" : std::to_string(watchdog_safe_ns_ / 1e9).c_str(),
            control_path_json().c_str(), allocations_json(steps).c_str());
        std::fflush(stdout);
        // A reader still taking the last steps (a recorder) reads them from this process's
        // writers: they stay up a while before the process ends.
        const auto linger_end =
            fw::monotonic_ns() + static_cast<std::int64_t>(p_.end_linger_s * 1e9);
        while (!stopping() && fw::monotonic_ns() < linger_end)
          worker_->wait_for(std::chrono::milliseconds(10));
        context().request_shutdown(0);
        return;
      }
      if (p_.mode == Mode::kLockstep && next_pause_ < p_.pause_at_ns.size() &&
          t >= p_.pause_at_ns[next_pause_]) {
        // Between step k-1's command and step k's sensors: whatever the harness does now
        // happens at exactly this step, however long it takes.
        while (next_pause_ < p_.pause_at_ns.size() && t >= p_.pause_at_ns[next_pause_])
          ++next_pause_;
        std::fprintf(stderr, "[%s] pause before step %llu (t = %.3f s): stopped until continued\n",
                     name().c_str(), static_cast<unsigned long long>(core_.step_count()), t / 1e9);
        std::fflush(stderr);
        ::raise(SIGSTOP);
      }
      {
        // As a callback would: in a container the step's chain (estimator, controllers,
        // supervisor, recorder) runs on this thread, under the gate, within the publishes.
        std::scoped_lock gate(callback_mutex());
        take_disturbances();
        publish_step();
      }
      if (p_.mode == Mode::kLockstep && watchdog_) {
        // The supervisor is gone: the drivers hold its last command until it is stale.
        if (t - last_command_ns_ > p_.watchdog_timeout_ns) {
          if (watchdog_safe_ns_ < 0) {
            watchdog_safe_ns_ = t;
            std::fprintf(stderr,
                         "[%s] drivers' watchdog: the last command is %.0f ms old at step %llu "
                         "(t = %.3f s): zero wheel torque, hips damped\n",
                         name().c_str(), (t - last_command_ns_) / 1e6,
                         static_cast<unsigned long long>(core_.step_count()), t / 1e9);
          }
          cmd = watchdog_command();
        }
      } else if (p_.mode == Mode::kLockstep) {
        const fw::trace::Span waiting(trace_label(), trace_wait_, t);
        std::unique_lock<std::mutex> l(mutex_);
        auto answered_now = [&] {
          return stopping() || (have_latest_ && latest_.header.stamp_ns == t);
        };
        bool answered = false;
        if (steps == 0) {
          // Matching completes on the writer's side first: a reader may not yet accept this
          // writer's first best-effort samples. Step 0 is published again each 0.5 s until
          // answered (consumers drop a repeated stamp); no later step is ever repeated.
          const auto until =
              fw::monotonic_ns() + static_cast<std::int64_t>(p_.answer_timeout_s * 1e9);
          while (!(answered = cv_.wait_for(l, std::chrono::milliseconds(500), answered_now)) &&
                 fw::monotonic_ns() < until) {
            l.unlock();
            {
              std::scoped_lock gate(callback_mutex());
              publish_step();
            }
            ++step0_repeats_;
            l.lock();
          }
        } else {
          answered =
              cv_.wait_for(l, std::chrono::duration<double>(p_.answer_timeout_s), answered_now);
        }
        if (stopping()) return;
        if (!answered && p_.drivers_watchdog && steps > 0) {
          // A dead supervisor, not a slow one (answer_timeout_s is far beyond any stall): from
          // here on the drives act as the drivers' watchdog makes them. A later command (a
          // respawned supervisor) is not taken: where it would start depends on the load.
          watchdog_ = true;
          std::fprintf(stderr,
                       "[%s] lockstep: no actuator_command answering step %llu (t = %.3f s) "
                       "after %.1f s wall: the drivers' watchdog from here on\n",
                       name().c_str(), static_cast<unsigned long long>(core_.step_count()), t / 1e9,
                       p_.answer_timeout_s);
          std::fflush(stderr);
        } else if (!answered) {
          l.unlock();
          fail(3, "lockstep: no actuator_command answering step " +
                      std::to_string(core_.step_count()) + " (t = " + std::to_string(t / 1e9) +
                      " s) after " + std::to_string(p_.answer_timeout_s) + " s wall");
          return;
        }
        if (answered) {
          cmd = latest_.targets;
          last_command_ns_ = t;
        }
      } else {
        std::lock_guard<std::mutex> l(mutex_);
        if (have_latest_) cmd = latest_.targets;
      }
      {
        const fw::trace::Span physics(trace_label(), trace_physics_, t);
        core_.step(cmd);
      }
      ++steps;
      if (steps == kWarmupSteps && ascento_thread_allocations)
        allocations_at_warmup_ = ascento_thread_allocations();
      max_abs_theta_ = std::max(max_abs_theta_, std::abs(core_.ground_truth().theta_rad));
      body_contact_steps_ += core_.ground_truth().body_contact ? 1 : 0;
      if (!core_.state_finite()) {
        fail(4, "physics state not finite at t = " + std::to_string(core_.time_ns() / 1e9) +
                    " s: stopping");
        return;
      }
      const double wall = (fw::monotonic_ns() - wall0) / 1e9;
      rtf_ = wall > 0 ? core_.time_ns() / 1e9 / wall : 0;
      double pace = p_.mode == Mode::kRealtime   ? p_.rate_factor
                    : p_.mode == Mode::kLockstep ? p_.max_rate_factor
                                                 : 0.0;
      // Nothing paces a lockstep run without its supervisor: real time at most, so the
      // recorder and the other readers keep up.
      if (watchdog_ && pace == 0) pace = 1.0;
      if (pace > 0) {
        next_wall += static_cast<std::int64_t>(period_ns / pace);
        timespec ts{static_cast<time_t>(next_wall / 1'000'000'000),
                    static_cast<long>(next_wall % 1'000'000'000)};
        clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
      }
    }
  }

  Params p_;
  SimCore core_;
  fw::Publisher<data::Imu>& imu_pub_;
  fw::Publisher<data::WheelState>& wheel_pub_;
  fw::Publisher<data::HipState>& hip_pub_;
  fw::Publisher<data::Tof>& tof_pub_;
  fw::Publisher<data::GroundTruth>& truth_pub_;
  fw::Publisher<data::Clock>& clock_pub_;
  std::size_t slot_of(std::int64_t stamp_ns) const {
    return static_cast<std::size_t>(stamp_ns / period_ns_) % imu_sent_.size();
  }
  // Operator new calls of this thread (stepping, publishing and, composed, every callback of
  // the chain) after the warm-up steps; null where allocations are not counted.
  static constexpr std::uint64_t kWarmupSteps = 1000;
  std::string allocations_json(std::uint64_t steps) const {
    if (!ascento_thread_allocations || steps <= kWarmupSteps) return "null";
    return "{\"steps\": " + std::to_string(steps - kWarmupSteps) + ", \"allocations\": " +
           std::to_string(ascento_thread_allocations() - allocations_at_warmup_) + "}";
  }
  long allocations_at_warmup_ = 0;

  std::string control_path_json() {
    std::lock_guard<std::mutex> l(mutex_);
    return control_path_.json();
  }

  std::uint16_t trace_physics_, trace_wait_;
  // The wall time each recent step's imu was written (by stamp), and the histogram of imu
  // written -> actuator_command of the same stamp received: sample to command through the stack.
  std::int64_t period_ns_;
  std::size_t next_pause_ = 0;  // into p_.pause_at_ns
  std::array<std::pair<std::int64_t, std::int64_t>, 64> imu_sent_{};
  fw::LatencyHistogram control_path_;
  fw::SubscriptionBase* command_sub_ = nullptr;
  std::mutex mutex_;
  std::condition_variable cv_;
  data::ActuatorCommand latest_;
  bool have_latest_ = false;
  std::deque<data::Disturbance> disturbances_, taken_disturbances_;
  fw::Worker* worker_ = nullptr;  // the stepping thread (on_activate)
  // What the drives do once the drivers' watchdog has tripped (hardware/can: EPOS4 torque
  // zero and enabled, hips in damping).
  data::ActuatorTargets watchdog_command() const {
    data::ActuatorTargets c;
    c.wheel_mode = data::WheelMode::kTorque;
    for (int s = 0; s < 2; ++s) {
      c.wheel_torque_nm[s] = 0;
      c.hip_mode[s] = data::HipMode::kDamping;
      c.hip_kd_nm_s_rad[s] = p_.watchdog_hip_damping_nm_s_rad;
    }
    return c;
  }
  bool watchdog_ = false;               // lockstep: no supervisor any more (drivers_watchdog)
  std::int64_t last_command_ns_ = 0;    // stamp of the step the last command answered
  std::int64_t watchdog_safe_ns_ = -1;  // first step with the watchdog's command
  double rtf_ = 0;
  double max_abs_theta_ = 0;
  int step0_repeats_ = 0;
  std::uint64_t body_contact_steps_ = 0;
};

}  // namespace

ASCENTO_REGISTER_NODE(SimNode, "simulator",
                      "Bullet simulator: sensors, ground truth and clock; obeys actuator_command");

}  // namespace ascento::sim
