// The estimator node: imu, wheel_state, hip_state in; one state_estimate per IMU sample out,
// stamped with that sample's stamp. The synchronizer decides which samples belong together
// (exact stamps in lockstep, latest within an age on hardware); the core does the rest.
#include <cstdio>

#include "ascento/estimator/estimator.hpp"
#include "ascento/estimator/synchronizer.hpp"
#include "ascento/framework/registry.hpp"
#include "ascento/model/robot_params.hpp"
#include "ascento/msg/estimate.h"
#include "ascento/msg/sensors.h"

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
        sync_(p.estimator.sync),
        core_(p.robot, p.estimator),
        pub_(create_publisher<msg::StateEstimate>("state_estimate")) {
    subscribe<msg::WheelState>("wheel_state",
                               [this](const msg::WheelState& m, const fw::SampleMeta&) {
                                 WheelSample s;
                                 s.stamp_ns = m.header().stamp_ns();
                                 s.position_rad = m.position_rad();
                                 s.velocity_rad_s = m.velocity_rad_s();
                                 s.torque_nm = m.torque_nm();
                                 s.online = m.drive_state()[0] != msg::DRIVE_STATE_OFFLINE &&
                                            m.drive_state()[1] != msg::DRIVE_STATE_OFFLINE;
                                 handle(sync_.push_wheel(s));
                               });
    subscribe<msg::HipState>("hip_state", [this](const msg::HipState& m, const fw::SampleMeta&) {
      HipSample s;
      s.stamp_ns = m.header().stamp_ns();
      s.position_rad = m.position_rad();
      s.velocity_rad_s = m.velocity_rad_s();
      s.torque_nm = m.torque_nm();
      s.online = m.drive_state()[0] != msg::DRIVE_STATE_OFFLINE &&
                 m.drive_state()[1] != msg::DRIVE_STATE_OFFLINE;
      handle(sync_.push_hip(s));
    });
    subscribe<msg::Imu>(
        "imu",
        [this](const msg::Imu& m, const fw::SampleMeta&) {
          ImuSample s;
          s.stamp_ns = m.header().stamp_ns();
          s.gyro_rad_s = m.angular_velocity_rad_s();
          s.accel_m_s2 = m.linear_acceleration_m_s2();
          s.status = m.status();
          handle(sync_.push_imu(s));
        },
        fw::SubscribeOptions::loop_driver());
  }

 private:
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
    out_.header().stamp_ns(e.stamp_ns);
    out_.theta_rad(e.theta_rad);
    out_.theta_dot_rad_s(e.theta_dot_rad_s);
    out_.v_m_s(e.v_m_s);
    out_.omega_rad_s(e.omega_rad_s);
    out_.h_m(e.h_m);
    out_.beta_rad(e.beta_rad);
    out_.roll_rad(e.roll_rad);
    out_.x_m(e.x_m);
    out_.y_m(e.y_m);
    out_.gamma_rad(e.gamma_rad);
    out_.s_m(e.s_m);
    out_.hip_position_rad(e.hip_position_rad);
    out_.hip_velocity_rad_s(e.hip_velocity_rad_s);
    out_.hip_torque_nm(e.hip_torque_nm);
    out_.wheel_velocity_rad_s(e.wheel_velocity_rad_s);
    out_.contact_probability(e.contact_probability);
    out_.ground_contact(e.ground_contact);
    out_.resting_position(static_cast<std::uint8_t>(e.resting_position));
    out_.covariance_diag(e.covariance_diag);
    out_.status(e.status);
    out_.rejected_inputs(e.rejected_inputs);
    pub_.publish(out_);
  }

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
