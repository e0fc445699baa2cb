// The jump core's phase machine with synthetic estimates: every transition, every abort path,
// the refusal of a jump while not balancing, the status events and their stamps.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <string>
#include <vector>

#include "ascento/jump/jump_controller.hpp"
#include "jump_test_util.hpp"

namespace ascento::jump {
namespace {

class JumpCore : public ascento::testing::ManeuverCoreTest<JumpInput, JumpOutput> {
 protected:
  JumpCore()
      : c_(testing::load_configs()),
        legs_(model::make_leg_kinematics(c_.robot)),
        core_(c_.robot, c_.config) {
    in_.estimate.hip_position_rad = {legs_.hip_angle_for_height(0.45),
                                     legs_.hip_angle_for_height(0.45)};
    in_.estimate.ground_contact = true;
  }

  // One 1 ms step in `mode`; collects status events.
  JumpOutput step(data::Mode mode) { return step_core(core_, in_, mode); }
  // Steps until the phase is `want` (the hips following position targets), at most n steps.
  JumpOutput run_until(std::uint8_t want, int n, bool follow = true) {
    JumpOutput o;
    for (int k = 0; k < n; ++k) {
      o = step(data::Mode::kJumping);
      if (follow && o.proposal.targets.hip_mode[0] == data::HipMode::kImpedance) {
        in_.estimate.hip_position_rad = o.proposal.targets.hip_position_rad;
      }
      if (o.proposal.phase == want) return o;
    }
    ADD_FAILURE() << "phase " << static_cast<int>(want) << " not reached in " << n << " steps";
    return o;
  }
  void start() {
    step(data::Mode::kBalancing);
    const JumpOutput o = step(data::Mode::kJumping);
    ASSERT_EQ(o.proposal.phase, data::JumpPhase::kRetract);
  }
  // A while-driving jump at `v_m_s`, waiting in TRIGGER.
  void to_while_driving_trigger(double v_m_s) {
    data::JumpParams r;
    r.preset = data::JumpPreset::kWhileDriving;
    r.forward_velocity_m_s = v_m_s;
    ASSERT_TRUE(core_.set_request(r));
    start();
    if (::testing::Test::HasFatalFailure()) return;
    run_until(data::JumpPhase::kTrigger, 2000);
  }
  // An onto-step jump at 0.8 m/s with a 0.3 m trigger distance, started (RETRACT).
  void start_onto_step() {
    data::JumpParams r;
    r.preset = data::JumpPreset::kOntoStep;
    r.forward_velocity_m_s = 0.8;
    r.trigger_distance_m = 0.3;
    ASSERT_TRUE(core_.set_request(r));
    in_.estimate.v_m_s = 0.8;
    start();
  }
  // The same, waiting in TRIGGER.
  void to_onto_step_trigger() {
    start_onto_step();
    if (::testing::Test::HasFatalFailure()) return;
    run_until(data::JumpPhase::kTrigger, 2000);
  }
  // The sensor's ray in the world, from the pose in in_ (3-D, pitch as a rotation about +y):
  // origin relative to the axle's floor contact point, and direction.
  struct Ray {
    Eigen::Vector3d origin, direction;
  };
  Ray tof_ray() const {
    const Eigen::Matrix3d R =
        Eigen::AngleAxisd(in_.estimate.theta_rad, Eigen::Vector3d::UnitY()).matrix();
    const auto& t = c_.config;
    const Eigen::Vector2d w = 0.5 * (legs_.pose(in_.estimate.hip_position_rad[0]).wheel_w +
                                     legs_.pose(in_.estimate.hip_position_rad[1]).wheel_w);
    const Eigen::Vector3d contact =
        R * Eigen::Vector3d(w.x(), 0, w.y()) - Eigen::Vector3d(0, 0, c_.robot.wheel_radius_m);
    const Eigen::Vector3d p(t.tof_position_body_m[0], t.tof_position_body_m[1],
                            t.tof_position_body_m[2]);
    const Eigen::Vector3d d(t.tof_direction_body[0], t.tof_direction_body[1],
                            t.tof_direction_body[2]);
    return {R * p - contact, R * d};
  }
  // The range the sensor reads off the flat floor.
  double floor_reading() const {
    const Ray r = tof_ray();
    return r.origin.z() / -r.direction.z();
  }
  // The range it reads off a vertical face `ahead` m in front of the wheels' front, and the
  // height above the floor where the ray meets the face.
  double face_reading(double ahead, double* hit_height = nullptr) const {
    const Ray r = tof_ray();
    const double range = (c_.robot.wheel_radius_m + ahead - r.origin.x()) / r.direction.x();
    if (hit_height) *hit_height = r.origin.z() + range * r.direction.z();
    return range;
  }
  void to_flight() {
    start();
    run_until(data::JumpPhase::kExtract, 2000);
    const double q = legs_.hip_angle_for_height(c_.config.takeoff_height_m + 0.005);
    in_.estimate.hip_position_rad = {q, q};
    ASSERT_EQ(step(data::Mode::kJumping).proposal.phase, data::JumpPhase::kFlight);
  }

  testing::Configs c_;
  model::LegKinematics legs_;
  JumpController core_;
  JumpInput in_;
};

TEST_F(JumpCore, InactiveWhileBalancing) {
  for (int k = 0; k < 50; ++k) {
    const auto o = step(data::Mode::kBalancing);
    EXPECT_FALSE(o.proposal.active);
    EXPECT_EQ(o.proposal.phase, data::JumpPhase::kIdle);
    EXPECT_EQ(o.proposal.ownership, data::Own::kNone);
  }
  EXPECT_TRUE(events_.empty());
}

TEST_F(JumpCore, FullJumpThroughEveryPhase) {
  start();
  auto o = run_until(data::JumpPhase::kTrigger, 2000);
  // The retraction reached the crouch while the hips followed the trajectory.
  EXPECT_NEAR(in_.estimate.hip_position_rad[0],
              legs_.hip_angle_for_height(c_.config.retract_height_m),
              c_.config.retract_tolerance_rad);
  EXPECT_EQ(o.proposal.ownership, data::Own::kHips);
  o = step(data::Mode::kJumping);  // on the spot: triggers at once
  ASSERT_EQ(o.proposal.phase, data::JumpPhase::kExtract);
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(o.proposal.targets.hip_mode[i], data::HipMode::kTorque);
    EXPECT_GT(o.proposal.targets.hip_torque_ff_nm[i], 0.0);
    EXPECT_LE(o.proposal.targets.hip_torque_ff_nm[i], c_.robot.hip_motor.peak_torque_nm);
  }
  // Still below the take-off height: extracting.
  EXPECT_EQ(step(data::Mode::kJumping).proposal.phase, data::JumpPhase::kExtract);
  const double q = legs_.hip_angle_for_height(c_.config.takeoff_height_m + 0.005);
  in_.estimate.hip_position_rad = {q, q};
  o = step(data::Mode::kJumping);
  ASSERT_EQ(o.proposal.phase, data::JumpPhase::kFlight);
  ASSERT_TRUE(o.has_status);
  EXPECT_GE(o.status.value, 0.1);                     // predicted apex of the on-spot preset
  EXPECT_EQ(o.proposal.ownership, data::Own::kHips);  // wheels: the supervisor's zero torque
  EXPECT_EQ(o.proposal.targets.hip_mode[0], data::HipMode::kImpedance);
  EXPECT_NEAR(o.proposal.targets.hip_position_rad[0],
              legs_.hip_angle_for_height(c_.config.flight_height_m), 1e-9);
  in_.estimate.hip_torque_nm = {-5, -5};  // tucking in flight
  for (int k = 0; k < 100; ++k)
    EXPECT_EQ(step(data::Mode::kJumping).proposal.phase, data::JumpPhase::kFlight);
  in_.estimate.hip_torque_nm = {c_.config.contact_torque_nm + 2,
                                c_.config.contact_torque_nm + 2};  // touchdown
  o = step(data::Mode::kJumping);
  ASSERT_EQ(o.proposal.phase, data::JumpPhase::kLand);
  EXPECT_FALSE(o.proposal.request_balance);
  o = run_until(data::JumpPhase::kDone, 1000, false);
  EXPECT_TRUE(o.proposal.active);
  EXPECT_TRUE(o.proposal.request_balance);
  EXPECT_EQ(events_.back().result, data::ManeuverResult::kSucceeded);
  // The supervisor hands back to balancing: idle and inactive, no second jump.
  o = step(data::Mode::kBalancing);
  EXPECT_FALSE(o.proposal.active);
  EXPECT_EQ(o.proposal.phase, data::JumpPhase::kIdle);
  const std::vector<std::uint8_t> want{data::JumpPhase::kRetract, data::JumpPhase::kTrigger,
                                       data::JumpPhase::kExtract, data::JumpPhase::kFlight,
                                       data::JumpPhase::kLand,    data::JumpPhase::kDone};
  ASSERT_EQ(events_.size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i) {
    EXPECT_EQ(events_[i].phase, want[i]) << i;
    if (i > 0) {
      EXPECT_EQ(events_[i].previous_phase, want[i - 1]);
      EXPECT_GT(events_[i].header.stamp_ns, events_[i - 1].header.stamp_ns);
    }
  }
}

TEST_F(JumpCore, RefusedWhenNotBalancing) {
  step(data::Mode::kResting);
  expect_refused_for_good(core_, in_, data::Mode::kJumping, data::JumpPhase::kAborted,
                          "not balancing", 100);
}

TEST_F(JumpCore, RefusedWhenTiltedOrAirborne) {
  in_.estimate.theta_rad = 0.3;
  step(data::Mode::kBalancing);
  auto o = step(data::Mode::kJumping);
  ASSERT_TRUE(o.has_status);
  EXPECT_EQ(o.status.result, data::ManeuverResult::kRefused);
  EXPECT_NE(std::string(o.status.detail.view()).find("tilt"), std::string::npos);
  in_.estimate.theta_rad = 0;
  in_.estimate.ground_contact = false;
  step(data::Mode::kBalancing);
  o = step(data::Mode::kJumping);
  ASSERT_TRUE(o.has_status);
  EXPECT_EQ(o.status.result, data::ManeuverResult::kRefused);
  EXPECT_FALSE(o.proposal.active);
}

TEST_F(JumpCore, LandingNotDetectedEndsInactiveAborted) {
  to_flight();
  const std::int64_t takeoff = stamp_;
  JumpOutput o;
  in_.estimate.hip_torque_nm = {0, 0};
  for (int k = 0; k < 2000 && !o.has_status; ++k) o = step(data::Mode::kJumping);
  ASSERT_TRUE(o.has_status);
  EXPECT_EQ(o.status.result, data::ManeuverResult::kAborted);
  EXPECT_NE(std::string(o.status.detail.view()).find("landing"), std::string::npos);
  EXPECT_NEAR(1e-9 * static_cast<double>(o.status.header.stamp_ns - takeoff),
              c_.config.flight_timeout_s, 0.0015);
  EXPECT_FALSE(o.proposal.active);
  EXPECT_EQ(o.proposal.phase, data::JumpPhase::kAborted);
  EXPECT_EQ(o.proposal.ownership, data::Own::kNone);
  // It stays so until the mode leaves JUMPING, then idles.
  EXPECT_FALSE(step(data::Mode::kJumping).proposal.active);
  EXPECT_EQ(step(data::Mode::kSafeStop).proposal.phase, data::JumpPhase::kIdle);
}

TEST_F(JumpCore, TakeOffTorqueIsNotTakenForTouchdown) {
  to_flight();
  in_.estimate.hip_torque_nm = {30, 30};
  const int early = static_cast<int>(c_.config.contact_min_flight_s / 1e-3) - 2;
  for (int k = 0; k < early; ++k)
    EXPECT_EQ(step(data::Mode::kJumping).proposal.phase, data::JumpPhase::kFlight) << k;
}

TEST_F(JumpCore, WhileDrivingWaitsForTheVelocity) {
  to_while_driving_trigger(1.0);
  if (HasFatalFailure()) return;
  in_.estimate.v_m_s = 0.5;
  for (int k = 0; k < 200; ++k)
    EXPECT_EQ(step(data::Mode::kJumping).proposal.phase, data::JumpPhase::kTrigger);
  in_.estimate.v_m_s = 0.95;
  EXPECT_EQ(step(data::Mode::kJumping).proposal.phase, data::JumpPhase::kExtract);
}

TEST_F(JumpCore, TriggerTimesOutWithoutVelocity) {
  to_while_driving_trigger(1.5);
  if (HasFatalFailure()) return;
  const auto o = run_until(data::JumpPhase::kAborted,
                           static_cast<int>(c_.config.trigger_timeout_s * 1000) + 10);
  EXPECT_FALSE(o.proposal.active);
  EXPECT_EQ(events_.back().result, data::ManeuverResult::kAborted);
  EXPECT_NE(std::string(events_.back().detail.view()).find("velocity"), std::string::npos);
}

TEST_F(JumpCore, TofTellsTheFloorFromAStepAtAnyLean) {
  in_.estimate.hip_position_rad = {legs_.hip_angle_for_height(c_.config.retract_height_m),
                                   legs_.hip_angle_for_height(c_.config.retract_height_m)};
  in_.tof_valid = true;
  // Leaning 0.15 rad forward the floor reads 0.50 m crouched, upright 0.70 m: no fixed range
  // threshold separates the floor from a 0.05 m step's face (0.56 to 0.70 m upright).
  for (double theta : {-0.1, 0.0, 0.1, 0.15}) {
    in_.estimate.theta_rad = theta;
    const double floor = floor_reading();
    for (double noise : {-0.03, 0.0, 0.03}) {
      in_.tof_distance_m = floor + noise;
      EXPECT_FALSE(core_.tof_hit(in_).obstacle) << "theta " << theta << " noise " << noise;
    }
    // A 0.05 m step's face where the ray meets it 0.035 m up (its farthest view of the face).
    const Ray r = tof_ray();
    const double ahead = r.origin.x() +
                         (r.origin.z() - 0.035) / -r.direction.z() * r.direction.x() -
                         c_.robot.wheel_radius_m;
    double z = 0;
    in_.tof_distance_m = face_reading(ahead, &z);
    ASSERT_NEAR(z, 0.035, 1e-9);
    const auto hit = core_.tof_hit(in_);
    EXPECT_TRUE(hit.obstacle) << "theta " << theta;
    EXPECT_NEAR(hit.ahead_m, ahead, 1e-9) << "theta " << theta;
  }
  in_.tof_valid = false;
  EXPECT_FALSE(core_.tof_hit(in_).obstacle);
}

TEST_F(JumpCore, OntoStepTriggersOnTheTofDistance) {
  to_onto_step_trigger();
  if (HasFatalFailure()) return;
  in_.tof_valid = true;
  in_.tof_distance_m = face_reading(0.6);
  for (int k = 0; k < 50; ++k)
    EXPECT_EQ(step(data::Mode::kJumping).proposal.phase, data::JumpPhase::kTrigger);
  in_.tof_valid = false;  // stale or invalid: ignored
  in_.tof_distance_m = face_reading(0.2);
  for (int k = 0; k < 50; ++k)
    EXPECT_EQ(step(data::Mode::kJumping).proposal.phase, data::JumpPhase::kTrigger);
  in_.tof_valid = true;
  EXPECT_EQ(step(data::Mode::kJumping).proposal.phase, data::JumpPhase::kExtract);
}

TEST_F(JumpCore, OntoStepCarriesTheDistanceOnOnceTheStepIsOutOfView) {
  to_onto_step_trigger();
  if (HasFatalFailure()) return;
  // The floor, not a step.
  in_.tof_valid = true;
  in_.tof_distance_m = floor_reading();
  for (int k = 0; k < 100; ++k)
    ASSERT_EQ(step(data::Mode::kJumping).proposal.phase, data::JumpPhase::kTrigger);
  // One reading of the face 0.1 m beyond the trigger distance, then readings off the step's top
  // (beyond the face, nearer than the floor) and none: 0.1 m at 0.8 m/s later is 125 steps.
  in_.tof_distance_m = face_reading(0.4);
  ASSERT_EQ(step(data::Mode::kJumping).proposal.phase, data::JumpPhase::kTrigger);
  in_.tof_distance_m = face_reading(0.5);
  for (int k = 0; k < 20; ++k)
    ASSERT_EQ(step(data::Mode::kJumping).proposal.phase, data::JumpPhase::kTrigger);
  in_.tof_valid = false;
  int n = 21;
  while (step(data::Mode::kJumping).proposal.phase == data::JumpPhase::kTrigger && n < 1000) ++n;
  EXPECT_NEAR(n, 125, 2);
  EXPECT_EQ(core_.phase(), data::JumpPhase::kExtract);
}

TEST_F(JumpCore, OntoStepWatchesTheStepWhileTheLegsRetract) {
  // A short run-up: the face is seen 0.5 m ahead right at the start; the 1 s retraction at
  // 0.8 m/s then drives past the trigger distance (0.3 m), so the extension starts as soon as
  // the crouch is reached.
  start_onto_step();
  if (HasFatalFailure()) return;
  in_.tof_valid = true;
  in_.tof_distance_m = face_reading(0.5);
  step(data::Mode::kJumping);
  in_.tof_valid = false;
  run_until(data::JumpPhase::kTrigger, 2000);
  EXPECT_EQ(run_until(data::JumpPhase::kExtract, 2).proposal.phase, data::JumpPhase::kExtract);
}

TEST_F(JumpCore, NonFiniteEstimateAborts) {
  start();
  step(data::Mode::kJumping);
  in_.estimate.hip_velocity_rad_s[1] = std::nan("");
  const auto o = step(data::Mode::kJumping);
  EXPECT_EQ(o.proposal.phase, data::JumpPhase::kAborted);
  EXPECT_FALSE(o.proposal.active);
  ASSERT_TRUE(o.has_status);
  EXPECT_EQ(o.status.result, data::ManeuverResult::kAborted);
}

TEST_F(JumpCore, TiltOnTheGroundAborts) {
  start();
  in_.estimate.theta_rad = c_.config.abort_tilt_rad + 0.05;
  const auto o = step(data::Mode::kJumping);
  EXPECT_EQ(o.proposal.phase, data::JumpPhase::kAborted);
  EXPECT_FALSE(o.proposal.active);
}

TEST_F(JumpCore, ModeLeavingJumpingAborts) {
  start();
  run_until(data::JumpPhase::kExtract, 2000);
  auto o = step(data::Mode::kSafeStop);
  EXPECT_EQ(o.proposal.phase, data::JumpPhase::kAborted);
  EXPECT_FALSE(o.proposal.active);
  ASSERT_TRUE(o.has_status);
  EXPECT_EQ(o.status.previous_phase, data::JumpPhase::kExtract);
  EXPECT_EQ(step(data::Mode::kSafeStop).proposal.phase, data::JumpPhase::kIdle);
}

TEST_F(JumpCore, ExtractionTimesOut) {
  start();
  run_until(data::JumpPhase::kExtract, 2000);
  const auto o = run_until(data::JumpPhase::kAborted,
                           static_cast<int>(c_.config.extract_timeout_s * 1000) + 5, false);
  EXPECT_NE(std::string(events_.back().detail.view()).find("extract"), std::string::npos);
  EXPECT_FALSE(o.proposal.active);
}

TEST_F(JumpCore, SynchronisingPidPullsTheLegsTogether) {
  start();
  run_until(data::JumpPhase::kExtract, 2000);
  in_.estimate.hip_position_rad[0] += 0.05;  // left ahead
  in_.estimate.hip_velocity_rad_s = {3.0, 3.0};
  const auto o = step(data::Mode::kJumping);
  ASSERT_EQ(o.proposal.phase, data::JumpPhase::kExtract);
  EXPECT_LT(o.proposal.targets.hip_torque_ff_nm[0], o.proposal.targets.hip_torque_ff_nm[1]);
}

// ---- The stages of update(), each on its own ----

TEST_F(JumpCore, RetractCheckHoldsTheCrouchUntilItsTimeThenTriggers) {
  const double q = legs_.hip_angle_for_height(c_.config.retract_height_m);
  data::StateEstimate e = in_.estimate;
  e.hip_position_rad = {q, q};
  const double t = c_.config.retract_duration_s;
  EXPECT_FALSE(core_.check_retract(e, 0.5 * t));  // there, but the trajectory still runs
  EXPECT_FALSE(core_.check_retract(e, t - 1e-6));
  const auto next = core_.check_retract(e, t);
  ASSERT_TRUE(next);
  EXPECT_EQ(next->next, data::JumpPhase::kTrigger);
  EXPECT_EQ(next->result, data::ManeuverResult::kInProgress);
  // One hip short of the crouch: waits, and aborts only past the time-out.
  e.hip_position_rad[1] = q + 2 * c_.config.retract_tolerance_rad;
  EXPECT_FALSE(core_.check_retract(e, t + c_.config.retract_timeout_s));
  const auto late = core_.check_retract(e, t + c_.config.retract_timeout_s + 1e-3);
  ASSERT_TRUE(late);
  EXPECT_EQ(late->next, data::JumpPhase::kAborted);
  EXPECT_EQ(late->result, data::ManeuverResult::kAborted);
  EXPECT_NE(std::string(late->detail).find("retract"), std::string::npos);
}

TEST_F(JumpCore, TriggerCheckWaitsForTheTakeOffVelocity) {
  // A fresh core: the on-spot preset, 0 m/s.
  data::StateEstimate e = in_.estimate;
  e.v_m_s = c_.config.velocity_tolerance_m_s + 0.05;
  EXPECT_FALSE(core_.check_trigger(e, 0.1));
  e.v_m_s = c_.config.velocity_tolerance_m_s - 0.01;
  const auto next = core_.check_trigger(e, 0.1);
  ASSERT_TRUE(next);
  EXPECT_EQ(next->next, data::JumpPhase::kExtract);
  EXPECT_EQ(next->value, core_.extraction_scale());  // the status reports the scale
  e.v_m_s = 1.0;
  const auto late = core_.check_trigger(e, c_.config.trigger_timeout_s + 1e-3);
  ASSERT_TRUE(late);
  EXPECT_EQ(late->next, data::JumpPhase::kAborted);
  EXPECT_NE(std::string(late->detail).find("velocity"), std::string::npos);
}

TEST_F(JumpCore, ExtractCheckEndsTheThrustAtTheTakeOffHeight) {
  const double q_takeoff = legs_.hip_angle_for_height(c_.config.takeoff_height_m);
  data::StateEstimate e = in_.estimate;
  e.hip_position_rad = {q_takeoff - 0.02, q_takeoff - 0.02};
  EXPECT_FALSE(core_.check_extract(e, 0.1));
  // The mean counts: one hip past the height, the other short of it by less.
  e.hip_position_rad = {q_takeoff + 0.01, q_takeoff - 0.005};
  const auto next = core_.check_extract(e, 0.1);
  ASSERT_TRUE(next);
  EXPECT_EQ(next->next, data::JumpPhase::kFlight);
  EXPECT_EQ(next->value, core_.predicted_apex_m());
  e.hip_position_rad = {q_takeoff - 0.02, q_takeoff - 0.02};
  const auto late = core_.check_extract(e, c_.config.extract_timeout_s + 1e-3);
  ASSERT_TRUE(late);
  EXPECT_EQ(late->next, data::JumpPhase::kAborted);
  EXPECT_NE(std::string(late->detail).find("extract"), std::string::npos);
}

TEST_F(JumpCore, FlightCheckLandsOnContactTorqueAfterTheMinimumFlight) {
  data::StateEstimate e = in_.estimate;
  const double touch = c_.config.contact_torque_nm + 1;
  e.hip_torque_nm = {touch, touch};
  EXPECT_FALSE(core_.check_flight(e, 0.5 * c_.config.contact_min_flight_s));  // take-off push
  const auto next = core_.check_flight(e, c_.config.contact_min_flight_s);
  ASSERT_TRUE(next);
  EXPECT_EQ(next->next, data::JumpPhase::kLand);
  e.hip_torque_nm = {touch + 4, c_.config.contact_torque_nm - 2};  // the mean is over it
  EXPECT_TRUE(core_.check_flight(e, c_.config.contact_min_flight_s));
  e.hip_torque_nm = {-5, -5};  // tucking
  EXPECT_FALSE(core_.check_flight(e, c_.config.flight_timeout_s));
  const auto late = core_.check_flight(e, c_.config.flight_timeout_s + 1e-3);
  ASSERT_TRUE(late);
  EXPECT_EQ(late->next, data::JumpPhase::kAborted);
  EXPECT_NE(std::string(late->detail).find("landing"), std::string::npos);
}

TEST_F(JumpCore, LandCheckSucceedsAfterTheLandingTime) {
  EXPECT_FALSE(core_.check_land(c_.config.land_duration_s - 1e-6));
  const auto next = core_.check_land(c_.config.land_duration_s);
  ASSERT_TRUE(next);
  EXPECT_EQ(next->next, data::JumpPhase::kDone);
  EXPECT_EQ(next->result, data::ManeuverResult::kSucceeded);
}

TEST_F(JumpCore, RetractTargetsRunFromTheStartToTheCrouchAndHoldThere) {
  start();  // from 0.45 m
  const double q0 = legs_.hip_angle_for_height(0.45);
  const double q1 = legs_.hip_angle_for_height(c_.config.retract_height_m);
  const double t = c_.config.retract_duration_s;
  auto at = core_.retract_targets(0);
  EXPECT_NEAR(at.hip_position_rad[0], q0, 1e-12);
  EXPECT_NEAR(at.hip_velocity_rad_s[0], 0, 1e-12);  // no kick at the start
  at = core_.retract_targets(0.5 * t);
  EXPECT_NEAR(at.hip_position_rad[1], 0.5 * (q0 + q1), 1e-9);  // symmetric quintic
  EXPECT_GT(at.hip_velocity_rad_s[1] * (q1 - q0), 0.0);        // toward the crouch
  for (double since : {t, 2 * t}) {
    at = core_.retract_targets(since);
    EXPECT_NEAR(at.hip_position_rad[0], q1, 1e-12);
    EXPECT_EQ(at.hip_velocity_rad_s[0], 0.0);
  }
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(at.hip_mode[i], data::HipMode::kImpedance);
    EXPECT_EQ(at.hip_kp_nm_rad[i], c_.config.hold_kp_nm_rad);
    EXPECT_EQ(at.hip_kd_nm_s_rad[i], c_.config.hold_kd_nm_s_rad);
    EXPECT_EQ(at.hip_torque_ff_nm[i], 0.0);
  }
  const auto hold = core_.trigger_targets();
  EXPECT_NEAR(hold.hip_position_rad[0], q1, 1e-12);
  EXPECT_EQ(hold.hip_velocity_rad_s[0], 0.0);
}

TEST_F(JumpCore, ExtractTargetsPushBothHipsWithinTheEnvelope) {
  data::StateEstimate e = in_.estimate;
  e.hip_velocity_rad_s = {4.0, 4.0};
  const double avail = c_.robot.hip_motor.available_torque(4.0);
  const auto t = core_.extract_targets(e, 1e-3);
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(t.hip_mode[i], data::HipMode::kTorque);
    // Together: no synchronising torque, the scaled envelope on both.
    EXPECT_NEAR(t.hip_torque_ff_nm[i], core_.extraction_scale() * avail, 1e-9);
    EXPECT_LE(std::abs(t.hip_torque_ff_nm[i]), avail);
    EXPECT_EQ(t.hip_kp_nm_rad[i], 0.0);
    EXPECT_EQ(t.hip_kd_nm_s_rad[i], 0.0);
  }
  // Far apart the PID saturates, still within the envelope on each side.
  e.hip_position_rad[0] += 0.5;
  const auto apart = core_.extract_targets(e, 1e-3);
  EXPECT_LT(apart.hip_torque_ff_nm[0], apart.hip_torque_ff_nm[1]);
  for (int i = 0; i < 2; ++i) EXPECT_LE(std::abs(apart.hip_torque_ff_nm[i]), avail + 1e-12);
}

TEST_F(JumpCore, FlightTargetsTuckTheLegsAndLandingTargetsAbsorb) {
  const double q_takeoff = legs_.hip_angle_for_height(c_.config.takeoff_height_m);
  const auto f = core_.flight_targets();
  const auto l = core_.land_targets();
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(f.hip_mode[i], data::HipMode::kImpedance);
    EXPECT_LT(f.hip_position_rad[i], q_takeoff);  // pulled in from the take-off extension
    EXPECT_NEAR(f.hip_position_rad[i], legs_.hip_angle_for_height(c_.config.flight_height_m),
                1e-12);
    EXPECT_EQ(f.hip_kp_nm_rad[i], c_.config.flight_kp_nm_rad);
    EXPECT_NEAR(l.hip_position_rad[i], legs_.hip_angle_for_height(c_.config.land_height_m), 1e-12);
    EXPECT_EQ(l.hip_kp_nm_rad[i], c_.config.land_kp_nm_rad);
    EXPECT_EQ(l.hip_kd_nm_s_rad[i], c_.config.land_kd_nm_s_rad);
  }
}

TEST_F(JumpCore, IdleTargetsDisableTheHipsAtAnInRangePosition) {
  data::StateEstimate e = in_.estimate;
  e.hip_position_rad = {std::nan(""), 100.0};
  const auto t = core_.idle_targets(e);
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(t.hip_mode[i], data::HipMode::kDisabled);
    EXPECT_TRUE(std::isfinite(t.hip_position_rad[i]));
    EXPECT_GE(t.hip_position_rad[i], legs_.hip_angle_min());
    EXPECT_LE(t.hip_position_rad[i], legs_.hip_angle_max());
  }
  EXPECT_EQ(t.hip_position_rad[1], legs_.hip_angle_max());
  const auto p = core_.phase_proposal(e, 1e-3);  // idle: inactive, asking nothing
  EXPECT_FALSE(p.active);
  EXPECT_EQ(p.ownership, data::Own::kNone);
  EXPECT_FALSE(p.request_balance);
}

TEST_F(JumpCore, ModeCheckStartsOnlyFromBalancingAndAbortsWhenTheModeLeaves) {
  JumpOutput out;
  in_.mode = data::Mode::kJumping;
  core_.check_mode(in_, data::Mode::kResting, true, out);
  ASSERT_TRUE(out.has_status);
  EXPECT_EQ(out.status.result, data::ManeuverResult::kRefused);
  char why[96] = {0};
  core_.refusal(in_, data::Mode::kBalancing, true, why);
  EXPECT_STREQ(why, "");
  core_.refusal(in_, data::Mode::kBalancing, false, why);
  EXPECT_NE(std::string(why).find("non-finite"), std::string::npos);
  out = JumpOutput{};
  core_.check_mode(in_, data::Mode::kBalancing, true, out);
  ASSERT_TRUE(out.has_status);
  EXPECT_EQ(out.status.phase, data::JumpPhase::kRetract);
  EXPECT_EQ(out.status.value, core_.predicted_apex_m());
  // Mid-jump: the mode leaving JUMPING aborts with the reason; the next check idles.
  out = JumpOutput{};
  in_.mode = data::Mode::kBalancing;
  core_.check_mode(in_, data::Mode::kJumping, true, out);
  ASSERT_TRUE(out.has_status);
  EXPECT_EQ(out.status.phase, data::JumpPhase::kAborted);
  EXPECT_NE(std::string(out.status.detail.view()).find("mode left"), std::string::npos);
  out = JumpOutput{};
  core_.check_mode(in_, data::Mode::kBalancing, true, out);
  EXPECT_FALSE(out.has_status);
  EXPECT_EQ(core_.phase(), data::JumpPhase::kIdle);
}

TEST_F(JumpCore, StepWatchCarriesTheDistanceOnByTheDistanceDriven) {
  to_onto_step_trigger();
  if (HasFatalFailure()) return;
  data::StateEstimate e = in_.estimate;
  // The face 0.4 m ahead: beyond the 0.3 m trigger distance.
  in_.tof_valid = true;
  in_.tof_distance_m = face_reading(0.4);
  core_.watch_step(in_, 1e-3);
  EXPECT_FALSE(core_.check_trigger(e, 0.1));
  // Out of view; 0.8 m/s for 0.1 s brings it to 0.32 m, 0.05 s more to 0.28 m.
  in_.tof_valid = false;
  core_.watch_step(in_, 0.1);
  EXPECT_FALSE(core_.check_trigger(e, 0.1));
  core_.watch_step(in_, 0.05);
  const auto next = core_.check_trigger(e, 0.1);
  ASSERT_TRUE(next);
  EXPECT_EQ(next->next, data::JumpPhase::kExtract);
}

TEST(JumpCoreScale, MinimumScaleFloorsTheExtractionAndThePrediction) {
  // A low jump's scale from the take-off model is below the floor: the floor is used and the
  // predicted apex is the floor's, so the status reports what the robot will really do.
  auto c = testing::load_configs({"jump.extract.min_scale=0.0"});
  JumpController free_core(c.robot, c.config);
  c = testing::load_configs({"jump.extract.min_scale=0.5"});
  JumpController floored(c.robot, c.config);
  const auto legs = model::make_leg_kinematics(c.robot);
  JumpInput in;
  in.estimate.ground_contact = true;
  in.estimate.hip_position_rad = {legs.hip_angle_for_height(0.45), legs.hip_angle_for_height(0.45)};
  for (JumpController* core : {&free_core, &floored}) {
    in.estimate.header.stamp_ns = 1'000'000;
    in.mode = data::Mode::kBalancing;
    core->update(in);
    in.estimate.header.stamp_ns = 2'000'000;
    in.mode = data::Mode::kJumping;
    ASSERT_EQ(core->update(in).proposal.phase, data::JumpPhase::kRetract);
  }
  EXPECT_LT(free_core.extraction_scale(), 0.5);
  EXPECT_DOUBLE_EQ(floored.extraction_scale(), 0.5);
  EXPECT_GT(floored.predicted_apex_m(), free_core.predicted_apex_m());
  EXPECT_NEAR(floored.predicted_apex_m(), floored.takeoff_model().apex_for_scale(0.5), 1e-9);
}

TEST(JumpCoreScale, AnApexBeyondTheHipsIsRefusedNotShortened) {
  auto c = testing::load_configs({"jump.max_height_m=1.0"});
  JumpController core(c.robot, c.config);
  const auto legs = model::make_leg_kinematics(c.robot);
  data::JumpParams r;
  r.preset = data::JumpPreset::kOnSpot;
  r.height_m = core.takeoff_model().max_apex_m() + 0.05;
  ASSERT_TRUE(core.set_request(r));
  JumpInput in;
  in.estimate.ground_contact = true;
  in.estimate.hip_position_rad = {legs.hip_angle_for_height(0.45), legs.hip_angle_for_height(0.45)};
  in.estimate.header.stamp_ns = 1'000'000;
  in.mode = data::Mode::kBalancing;
  core.update(in);
  in.estimate.header.stamp_ns = 2'000'000;
  in.mode = data::Mode::kJumping;
  const JumpOutput o = core.update(in);
  ASSERT_TRUE(o.has_status);
  EXPECT_EQ(o.status.result, data::ManeuverResult::kRefused);
  EXPECT_NE(std::string(o.status.detail.view()).find("the hips give at most"), std::string::npos)
      << o.status.detail.view();
  EXPECT_FALSE(o.proposal.active);
}

TEST(JumpCoreScale, CalibrationScaleOverridesTheRequest) {
  // The calibration's runs: the same scale whatever the request, its prediction reported.
  auto c = testing::load_configs({"jump.extract.calibration_scale=0.35"});
  JumpController core(c.robot, c.config);
  const auto legs = model::make_leg_kinematics(c.robot);
  JumpInput in;
  in.estimate.ground_contact = true;
  in.estimate.hip_position_rad = {legs.hip_angle_for_height(0.45), legs.hip_angle_for_height(0.45)};
  for (const double asked : {0.1, 0.45}) {
    data::JumpParams r;
    r.preset = data::JumpPreset::kOnSpot;
    r.height_m = asked;
    ASSERT_TRUE(core.set_request(r));
    in.estimate.header.stamp_ns += 1'000'000;
    in.mode = data::Mode::kBalancing;
    core.update(in);
    in.estimate.header.stamp_ns += 1'000'000;
    in.mode = data::Mode::kJumping;
    ASSERT_EQ(core.update(in).proposal.phase, data::JumpPhase::kRetract);
    EXPECT_DOUBLE_EQ(core.extraction_scale(), 0.35);
    EXPECT_NEAR(core.predicted_apex_m(), core.takeoff_model().apex_for_scale(0.35), 1e-12);
  }
}

TEST_F(JumpCore, BadRequestsKeepThePreviousOne) {
  data::JumpParams r;
  r.height_m = std::nan("");
  EXPECT_FALSE(core_.set_request(r));
  r.height_m = c_.config.max_height_m + 0.1;
  EXPECT_FALSE(core_.set_request(r));
  r.height_m = 0.2;
  r.preset = static_cast<data::JumpPreset>(7);
  EXPECT_FALSE(core_.set_request(r));
  r.preset = data::JumpPreset::kOnSpot;
  EXPECT_TRUE(core_.set_request(r));
  // An on-spot preset ignores a velocity; the height comes from the request.
  r.forward_velocity_m_s = 1.0;
  EXPECT_TRUE(core_.set_request(r));
  const auto p = core_.resolve(r);
  EXPECT_EQ(p.height_m, 0.2);
  EXPECT_EQ(p.forward_velocity_m_s, 0.0);
}

TEST(JumpConfig, BadValuesNameFileAndKey) {
  const auto robot = testing::load_configs().robot;
  const auto tree = params::Tree::from_string(
      "jump:\n  flight:\n    contact_torque_nm: -1\n  trigger:\n"
      "    tof_position_body_m: [0.1, 0, 0]\n"
      "    tof_direction_body: [1, 0, 0]\n",
      "bad_jump.yaml");
  try {
    load_jump_config(tree.section("jump"), robot);
    FAIL() << "no error";
  } catch (const params::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("bad_jump.yaml:3"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("jump.flight.contact_torque_nm"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(testing::load_configs({"jump.extract.takeoff_height_m=0.32"}), params::ConfigError);
  EXPECT_THROW(testing::load_configs({"jump.retract.height_m=0.7"}), params::ConfigError);
  EXPECT_THROW(testing::load_configs({"jump.land.typo=1"}), params::ConfigError);
  EXPECT_THROW(testing::load_configs({"jump.extract.min_scale=1.5"}), params::ConfigError);
  EXPECT_THROW(testing::load_configs({"jump.trigger.tof_direction_body=[0.5, 0, -0.5]"}),
               params::ConfigError);  // not a unit vector
  EXPECT_THROW(testing::load_configs({"jump.trigger.tof_direction_body=[0, 0, -1]"}),
               params::ConfigError);  // not looking forward
  EXPECT_NO_THROW(testing::load_configs());
}

}  // namespace
}  // namespace ascento::jump
