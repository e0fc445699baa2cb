// The estimator node: imu, wheel_state, hip_state in; one state_estimate per IMU sample out,
// stamped with that sample's stamp. The synchronizer decides which samples belong together
// (exact stamps in lockstep, latest within an age on hardware); the core does the rest.
#include <chrono>
#include <cstdio>
#include <mutex>

#include "ascento/estimator/estimator.hpp"
#include "ascento/estimator/synchronizer.hpp"
#include "ascento/framework/registry.hpp"
#include "ascento/model/robot_params.hpp"
#include "ascento/topics.hpp"

namespace ascento::estimator {
namespace {

class EstimatorNode final : public fw::Node {
 public:
  struct Params {
    model::RobotParams robot;
    EstimatorParams estimator;
  };

  static Params load_params(const params::Tree& tree, const std::string& name) {
    Params p;
    p.robot = model::load_robot_params(tree.section("robot"));
    p.estimator = load_estimator_params(tree.optional_section(name));
    return p;
  }

  EstimatorNode(fw::Context& ctx, std::string name, const Params& p)
      : Node(ctx, std::move(name)),
        exact_(p.estimator.sync.match == MatchMode::kExact),
        exact_wait_s_(p.estimator.sync.exact_wait_s),
        sync_(p.estimator.sync),
        core_(p.robot, p.estimator),
        pub_(create_publisher(topics::kStateEstimate)) {
    subscribe(topics::kWheelState, [this](const data::WheelState& m, const fw::SampleMeta&) {
      handle(sync_.push_wheel(m));
    });
    subscribe(topics::kHipState, [this](const data::HipState& m, const fw::SampleMeta&) {
      handle(sync_.push_hip(m));
    });
    subscribe(
        topics::kImu,
        [this](const data::Imu& m, const fw::SampleMeta&) { handle(sync_.push_imu(m)); },
        fw::SubscribeOptions::loop_driver());
    if (exact_) {
      // The simulator's clock says, before a step's samples, which of them the step carries:
      // a dropout is then decided in sim steps, whatever the machine's load.
      subscribe(topics::kClock, [this](const data::Clock& m, const fw::SampleMeta&) {
        handle(sync_.expect(m.header.stamp_ns, m.sensors));
      });
    }
  }

 protected:
  void on_activate() override {
    if (exact_) start_wall_timer("dropout", std::chrono::milliseconds(2), [this] { check_wait(); });
  }

 private:
  // Exact mode: an IMU sample that has waited exact_wait_s of wall time for its wheel or hip
  // sample is handed out without it (a dropout in lockstep: nothing else comes while it waits),
  // unless the simulator's clock announced the step: then what is missing was announced and is
  // late (a stall of the machine), and only kAnnouncedWaitS gives up on it, saying so. Every 2 ms
  // under the callback gate (start_wall_timer).
  void check_wait() {
    // Waiting: an IMU sample for its wheel or hip sample, or (IMU dropout) a step's wheel or
    // hip sample for its IMU sample.
    const bool imu_waits = sync_.pending();
    const std::int64_t waiting = imu_waits ? sync_.pending_stamp() : sync_.orphan_stamp();
    if (waiting == 0) return;
    const auto now = std::chrono::steady_clock::now();
    if (waiting != seen_stamp_) {
      seen_stamp_ = waiting;
      seen_at_ = now;
      return;
    }
    const bool announced = sync_.announced(waiting);
    if (std::chrono::duration<double>(now - seen_at_).count() <
        (announced ? kAnnouncedWaitS : exact_wait_s_))
      return;
    if (announced) {
      std::fprintf(stderr,
                   "[%s] step %lld: a sample the clock announced did not come in %.0f s of wall "
                   "time: handed out without it\n",
                   name().c_str(), static_cast<long long>(waiting), kAnnouncedWaitS);
    }
    handle(imu_waits ? sync_.resolve_pending() : sync_.resolve_missing_imu());
  }
  static constexpr double kAnnouncedWaitS = 2.0;

  void handle(const Ready& ready) {
    for (int i = 0; i < ready.count; ++i) {
      const Estimate& e = core_.update(ready.items[static_cast<std::size_t>(i)]);
      for (auto n = reported_rejected_; n < e.rejected_inputs; ++n) count_rejected_input();
      if (e.rejected_inputs > reported_rejected_ && reported_rejected_ == 0) {
        std::fprintf(stderr, "[%s] rejected a malformed input sample (counted from now on)\n",
                     name().c_str());
      }
      reported_rejected_ = e.rejected_inputs;
      if (!e.valid) continue;
      const bool degraded = (e.status & data::EstimateStatus::kDegraded) != 0;
      if (degraded != was_degraded_) {
        std::fprintf(stderr, "[%s] estimate %s (status 0x%02x at stamp %lld)\n", name().c_str(),
                     degraded ? "degraded" : "recovered", e.status,
                     static_cast<long long>(e.header.stamp_ns));
        was_degraded_ = degraded;
      }
      publish(e);
    }
  }

  // The message part of the estimate; the publisher fills seq and source_id.
  void publish(const Estimate& e) {
    out_ = e;
    pub_.publish(out_);
  }

  const bool exact_ = true;
  const double exact_wait_s_ = 0.02;
  std::int64_t seen_stamp_ = 0;  // the stamp check_wait() saw waiting, since seen_at_
  std::chrono::steady_clock::time_point seen_at_;
  Synchronizer sync_;
  Estimator core_;
  fw::Publisher<data::StateEstimate>& pub_;
  data::StateEstimate out_;
  std::uint32_t reported_rejected_ = 0;
  bool was_degraded_ = false;
};

}  // namespace

ASCENTO_REGISTER_NODE(EstimatorNode, "estimator",
                      "Kalman filter on imu, wheel_state, hip_state -> state_estimate");

}  // namespace ascento::estimator
