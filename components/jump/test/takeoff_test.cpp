// The extraction the jump core commands, integrated through the model's leg kinematics on a
// vertical mass-spring-leg (body and legs on the two legs, wheels on the floor, torque within
// the envelope; the plant's torque, pick-up and tuck as config/jump.yaml's calibration says),
// gives a take-off speed whose wheel apex is the requested height. Prints the apex for 0.1 m
// and 0.4 m beside the model's jump budget. The fit of the calibration is tested in
// calibration_test.cpp; the calibrated model against the simulator by the jump_on_spot and
// jump_while_driving scenarios (0.10, 0.25, 0.40 m on the spot, 0.30 m at 1 m/s).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>

#include "ascento/jump/calibration.hpp"
#include "ascento/jump/jump_controller.hpp"
#include "ascento/model/budget.hpp"
#include "jump_test_util.hpp"

namespace ascento::jump {
namespace {

struct Simulated {
  double takeoff_speed_m_s = 0;
  double wheel_apex_m = 0;
  double predicted_apex_m = 0;
  double peak_torque_nm = 0;
  double max_sync_error_rad = 0;
  bool took_off = false;
};

// Drives the core from balancing at 0.45 m through a jump on the spot. Retract: the hips follow
// the commanded position. Extract: the commanded torques, times the calibrated efficiency plus
// its offset, act on the vertical plant at 20 us substeps. Flight: the CoM flies ballistically
// at the calibrated share of the take-off speed while the hips tuck toward the commanded target;
// the wheels rise by the calibrated share of the moving mass's share of the tuck, reached in the
// calibrated tuck time (the CoM does not move).
Simulated simulate(const testing::Configs& c, double apex_m) {
  JumpController core(c.robot, c.config);
  const auto legs = model::make_leg_kinematics(c.robot);
  data::JumpParams r;
  r.preset = data::JumpPreset::kOnSpot;
  r.height_m = apex_m;
  EXPECT_TRUE(core.set_request(r));
  const double g = c.robot.gravity_m_s2;
  const double m = c.robot.total_mass_kg - 2 * c.robot.wheel_mass_kg;
  JumpInput in;
  in.estimate.ground_contact = true;
  in.estimate.hip_position_rad = {legs.hip_angle_for_height(0.45), legs.hip_angle_for_height(0.45)};
  in.mode = data::Mode::kBalancing;
  std::int64_t t_ns = 1'000'000;
  in.estimate.header.stamp_ns = t_ns;
  core.update(in);
  in.mode = data::Mode::kJumping;
  Simulated s;
  double h = 0, hd = 0;
  for (int k = 0; k < 5000; ++k) {
    t_ns += 1'000'000;
    in.estimate.header.stamp_ns = t_ns;
    const JumpOutput o = core.update(in);
    const data::ControlProposal& p = o.proposal;
    if (p.phase == data::JumpPhase::kRetract || p.phase == data::JumpPhase::kTrigger) {
      in.estimate.hip_position_rad = p.targets.hip_position_rad;
      h = legs.height(in.estimate.hip_position_rad[0]);
      continue;
    }
    if (p.phase == data::JumpPhase::kFlight) {
      s.took_off = true;
      s.takeoff_speed_m_s = hd;
      s.predicted_apex_m = o.status.value;
      EXPECT_TRUE(o.has_status);
      const double v_lift = c.config.liftoff_ratio * hd;
      const double t_apex = v_lift / g;
      const double q_tuck = p.targets.hip_position_rad[0];
      const double q0 = in.estimate.hip_position_rad[0];
      const double tuck = c.config.tuck_share * (legs.height(q0) - legs.height(q_tuck)) *
                          std::min(1.0, t_apex / c.config.tuck_time_s);
      s.wheel_apex_m = v_lift * v_lift / (2 * g) + tuck * m / c.robot.total_mass_kg;
      return s;
    }
    EXPECT_EQ(p.phase, data::JumpPhase::kExtract) << k;
    if (p.phase != data::JumpPhase::kExtract) return s;
    for (int i = 0; i < 2; ++i) {
      EXPECT_EQ(p.targets.hip_mode[i], data::HipMode::kTorque);
      EXPECT_LE(std::abs(p.targets.hip_torque_ff_nm[i]),
                c.robot.hip_motor.available_torque(in.estimate.hip_velocity_rad_s[i]) + 1e-9);
      s.peak_torque_nm = std::max(s.peak_torque_nm, p.targets.hip_torque_ff_nm[i]);
    }
    // The plant: both legs carry the moving mass; each hip's torque within its envelope now.
    for (int sub = 0; sub < 50; ++sub) {
      const double q = legs.hip_angle_for_height(h);
      const double ratio = legs.jacobian(q).dh_dq;
      const double qd = hd / ratio;
      double force = 0;
      for (int i = 0; i < 2; ++i) {
        const double lim = c.robot.hip_motor.available_torque(qd);
        const double tau =
            c.config.torque_efficiency * std::clamp(p.targets.hip_torque_ff_nm[i], -lim, lim) +
            c.config.torque_offset_nm;
        force +=
            (tau + legs.spring_hip_torque(q) - c.robot.hip_motor.viscous_damping_nm_s_rad * qd) /
            ratio;
      }
      hd = std::max(0.0, hd + (force / m - g) * 2e-5);
      h = std::min(h + hd * 2e-5, legs.reach_max());
    }
    const double q = legs.hip_angle_for_height(h);
    const double qd = hd / legs.jacobian(q).dh_dq;
    in.estimate.hip_position_rad = {q, q};
    in.estimate.hip_velocity_rad_s = {qd, qd};
  }
  return s;
}

TEST(JumpTakeoff, ExtractionReachesTheRequestedApex) {
  const auto c = testing::load_configs();
  const auto legs = model::make_leg_kinematics(c.robot);
  const auto budget = model::jump_budget(c.robot, legs);
  for (const double apex : {0.1, 0.4}) {
    const Simulated s = simulate(c, apex);
    ASSERT_TRUE(s.took_off) << apex;
    std::cout << "requested apex " << apex << " m: simulated take-off speed " << s.takeoff_speed_m_s
              << " m/s, wheel apex " << s.wheel_apex_m << " m, core's prediction "
              << s.predicted_apex_m << " m, peak hip torque " << s.peak_torque_nm
              << " Nm; model budget (full envelope " << budget.start_height_m << "->"
              << budget.takeoff_height_m << " m): take-off " << budget.takeoff_speed_m_s
              << " m/s, wheel clearance " << budget.wheel_clearance_m << " m\n";
    // No margin: the core predicts the apex asked, and this independent integration of what it
    // commands (the sync PID and the table's interpolation included) lands within 1 cm of it.
    EXPECT_NEAR(s.predicted_apex_m, apex, 0.005);
    EXPECT_NEAR(s.wheel_apex_m, apex, 0.01);
    // Never more than the full-envelope budget.
    EXPECT_LE(s.wheel_apex_m, budget.wheel_clearance_m + 1e-6);
  }
}

TEST(JumpTakeoff, HigherRequestsUseMoreTorque) {
  const auto c = testing::load_configs();
  const JumpController core(c.robot, c.config);
  const auto& m = core.takeoff_model();
  EXPECT_LT(m.scale_for_apex(0.1), m.scale_for_apex(0.4));
  EXPECT_GT(m.scale_for_apex(0.4), 0.0);
  EXPECT_LE(m.scale_for_apex(0.4), 1.0);
  EXPECT_GE(m.apex_for_scale(m.scale_for_apex(0.1)), 0.1);
  EXPECT_GE(m.apex_for_scale(m.scale_for_apex(0.4)), 0.4);
  // Full envelope from this crouch to this take-off height, on the rigid model (no calibration):
  // below the budget's 0.31->0.66 m.
  const auto budget = model::jump_budget(c.robot, model::make_leg_kinematics(c.robot));
  const auto full = make_takeoff_model(c.robot, c.config, {}).predict(1.0);
  EXPECT_LE(full.takeoff_speed_m_s, budget.takeoff_speed_m_s);
  EXPECT_GT(full.takeoff_speed_m_s, 0.9 * budget.takeoff_speed_m_s);
  // Beyond what the hips can give, the scale saturates.
  EXPECT_EQ(m.scale_for_apex(m.max_apex_m() + 0.5), 1.0);
}

}  // namespace
}  // namespace ascento::jump
