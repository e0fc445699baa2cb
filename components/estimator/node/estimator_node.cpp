// The estimator node: imu, wheel_state, hip_state in; one state_estimate per IMU sample out,
// stamped with that sample's stamp. The synchronizer decides which samples belong together
// (exact stamps in lockstep, latest within an age on hardware); the core does the rest.
#include <atomic>
#include <chrono>
#include <cstdio>
#include <mutex>
#include <thread>

#include "ascento/estimator/estimator.hpp"
#include "ascento/estimator/synchronizer.hpp"
#include "ascento/framework/registry.hpp"
#include "ascento/model/robot_params.hpp"
#include "ascento/msg/estimate.h"
#include "ascento/msg/sensors.h"
#include "estimator_msg.hpp"

namespace ascento::estimator {
namespace {

// The core's constants are copies of the IDL's: keep them equal.
static_assert(kStatusInitializing == msg::ESTIMATE_STATUS_INITIALIZING);
static_assert(kStatusImuDropout == msg::ESTIMATE_STATUS_IMU_DROPOUT);
static_assert(kStatusWheelDropout == msg::ESTIMATE_STATUS_WHEEL_DROPOUT);
static_assert(kStatusHipDropout == msg::ESTIMATE_STATUS_HIP_DROPOUT);
static_assert(kStatusWheelSlip == msg::ESTIMATE_STATUS_WHEEL_SLIP);
static_assert(kStatusNoContact == msg::ESTIMATE_STATUS_NO_CONTACT);
static_assert(kStatusInputRejected == msg::ESTIMATE_STATUS_INPUT_REJECTED);
static_assert(kStatusDegraded == msg::ESTIMATE_STATUS_DEGRADED);
static_assert(kImuGyroSaturated == msg::IMU_STATUS_GYRO_SATURATED);
static_assert(kImuAccelSaturated == msg::IMU_STATUS_ACCEL_SATURATED);
static_assert(kImuSampleMissed == msg::IMU_STATUS_SAMPLE_MISSED);
static_assert(static_cast<int>(RestingPosition::kLaying) == msg::RESTING_LAYING);
static_assert(static_cast<int>(RestingPosition::kSitting) == msg::RESTING_SITTING);
static_assert(static_cast<int>(RestingPosition::kPlanking) == msg::RESTING_PLANKING);
static_assert(static_cast<int>(RestingPosition::kSideways) == msg::RESTING_SIDEWAYS);
static_assert(kCovTheta == msg::ESTIMATE_COV_THETA && kCovThetaDot == msg::ESTIMATE_COV_THETA_DOT &&
              kCovV == msg::ESTIMATE_COV_V && kCovOmega == msg::ESTIMATE_COV_OMEGA &&
              kCovH == msg::ESTIMATE_COV_H && kCovX == msg::ESTIMATE_COV_X &&
              kCovY == msg::ESTIMATE_COV_Y && kCovGamma == msg::ESTIMATE_COV_GAMMA);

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
        pub_(create_publisher<msg::StateEstimate>("state_estimate")) {
    subscribe<msg::WheelState>("wheel_state",
                               [this](const msg::WheelState& m, const fw::SampleMeta&) {
                                 handle(sync_.push_wheel(sample_of(m)));
                               });
    subscribe<msg::HipState>("hip_state", [this](const msg::HipState& m, const fw::SampleMeta&) {
      handle(sync_.push_hip(sample_of(m)));
    });
    subscribe<msg::Imu>(
        "imu", [this](const msg::Imu& m, const fw::SampleMeta&) { handle(sync_.push_imu(sample_of(m))); },
        fw::SubscribeOptions::loop_driver());
  }
  ~EstimatorNode() override { stop_timer(); }

 protected:
  void on_activate() override {
    if (exact_) timer_ = std::thread([this] { run_timer(); });
  }
  void on_shutdown() override { stop_timer(); }

 private:
  // Exact mode: an IMU sample that has waited exact_wait_s of wall time for its wheel or hip
  // sample is handed out without it (a dropout in lockstep: nothing else comes while it waits).
  void run_timer() {
    std::int64_t seen_stamp = 0;
    auto seen_at = std::chrono::steady_clock::now();
    while (!stop_.load()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
      // try_lock: shutdown joins this thread while it may hold the callback mutex.
      std::unique_lock<std::recursive_mutex> lock(callback_mutex(), std::try_to_lock);
      if (!lock.owns_lock()) continue;
      // Waiting: an IMU sample for its wheel or hip sample, or (IMU dropout) a step's wheel or
      // hip sample for its IMU sample.
      const bool imu_waits = sync_.pending();
      const std::int64_t waiting = imu_waits ? sync_.pending_stamp() : sync_.orphan_stamp();
      if (waiting == 0) continue;
      const auto now = std::chrono::steady_clock::now();
      if (waiting != seen_stamp) {
        seen_stamp = waiting;
        seen_at = now;
      } else if (std::chrono::duration<double>(now - seen_at).count() >= exact_wait_s_) {
        handle(imu_waits ? sync_.resolve_pending() : sync_.resolve_missing_imu());
      }
    }
  }
  void stop_timer() {
    stop_.store(true);
    if (timer_.joinable()) timer_.join();
  }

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
      const bool degraded = (e.status & kStatusDegraded) != 0;
      if (degraded != was_degraded_) {
        std::fprintf(stderr, "[%s] estimate %s (status 0x%02x at stamp %lld)\n", name().c_str(),
                     degraded ? "degraded" : "recovered", e.status,
                     static_cast<long long>(e.stamp_ns));
        was_degraded_ = degraded;
      }
      publish(e);
    }
  }

  void publish(const Estimate& e) {
    to_msg(e, out_);
    pub_.publish(out_);
  }

  const bool exact_ = true;
  const double exact_wait_s_ = 0.02;
  std::atomic<bool> stop_{false};
  std::thread timer_;
  Synchronizer sync_;
  Estimator core_;
  fw::Publisher<msg::StateEstimate>& pub_;
  msg::StateEstimate out_;
  std::uint32_t reported_rejected_ = 0;
  bool was_degraded_ = false;
};

}  // namespace

ASCENTO_REGISTER_NODE(EstimatorNode, "estimator",
                      "Kalman filter on imu, wheel_state, hip_state -> state_estimate");

}  // namespace ascento::estimator
