// The simulated robot against hand calculations and against the robot model (components/model).
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <vector>

#include "../src/sim_core_test_access.hpp"
#include "ascento/model/linearize.hpp"
#include "ascento/model/pendulum.hpp"
#include "ascento/sim/actuators.hpp"
#include "ascento/sim/sim_core.hpp"
#include "test_support.hpp"

namespace ascento::sim {
namespace {

using test::hold_hips;
using test::make_core;
using test::setup;

// A test rig: the body fixed in the air, the legs hanging free.
SimSetup rig() { return setup("airborne", {"sim.fixed_base=true"}); }

// Hand calculation from the model: generalised gravity torque on the hip angle of one leg with
// the body fixed upright, -dV/dq, with the bars' masses at their middles and the wheel at W.
double leg_gravity_torque(const model::RobotParams& r, const model::LegKinematics& kin, double q) {
  auto potential = [&](double qq) {
    const model::LegPose p = kin.pose(qq);
    const double z_thigh = 0.5 * p.knee_b.y();
    const double z_shank = 0.5 * (p.coupler_c.y() + p.wheel_w.y());
    const double z_coupler = 0.5 * (p.pivot_d.y() + p.coupler_c.y());
    return r.gravity_m_s2 * (r.thigh_mass_kg * z_thigh + r.shank_mass_kg * z_shank +
                             r.coupler_mass_kg * z_coupler + r.wheel_mass_kg * p.wheel_w.y());
  };
  const double dq = 1e-6;
  return -(potential(q + dq) - potential(q - dq)) / (2 * dq);
}

TEST(FreeFall, CentreOfMassFollowsGravity) {
  const SimSetup s = setup("airborne");
  auto core = make_core(s);
  const double q = core->leg(0).hip_angle_rad;
  const Eigen::Vector3d c0 = core->center_of_mass();
  const int n = 300;  // 0.3 s: still above the floor (dropped from 1 m)
  for (int i = 0; i < n; ++i) core->step(hold_hips(q));
  const double t = n * s.sim.control_dt();
  const double g = s.robot.gravity_m_s2;
  const Eigen::Vector3d c = core->center_of_mass();
  // Semi-implicit Euler falls ahead of the exact parabola by g * dt * t / 2.
  const double tol = 0.5 * g * s.sim.physics_dt() * t + 1e-4;
  EXPECT_NEAR(c.z(), c0.z() - 0.5 * g * t * t, tol);
  EXPECT_NEAR(c.x(), c0.x(), 1e-6);
  EXPECT_NEAR(c.y(), c0.y(), 1e-6);
  EXPECT_FALSE(core->ground_truth().wheel_contact[0]);
  EXPECT_NEAR(core->total_mass(), s.robot.total_mass_kg, 0.01 * s.robot.total_mass_kg);
}

TEST(WheelDrive, TorqueAcceleratesWheelAsItsInertiaSays) {
  const SimSetup s = rig();
  auto core = make_core(s);
  const double q = core->leg(0).hip_angle_rad;
  data::ActuatorTargets c = hold_hips(q);
  for (int i = 0; i < 300; ++i) core->step(c);  // let the legs settle on the hip drives
  c.wheel_torque_nm = {2.0, -1.0};
  const int n = 20;
  for (int i = 0; i < n; ++i) core->step(c);
  // The drive's first-order torque lag delivers tau (t - T) of impulse once t >> T.
  const double t = n * s.sim.control_dt() - s.sim.wheel_drive.torque_time_constant_s;
  const double inertia = s.robot.wheel_spin_inertia_kg_m2;
  // The shank barely turns (the loop and the hip drive hold it), so w = tau t / I_spin.
  EXPECT_NEAR(core->leg(0).wheel_velocity_rad_s, 2.0 * t / inertia, 0.01 * 2.0 * t / inertia);
  EXPECT_NEAR(core->leg(1).wheel_velocity_rad_s, -1.0 * t / inertia, 0.01 * 1.0 * t / inertia);
  // The encoder's velocity (position difference over its window) lags by half the window.
  const double lag = 0.5 * s.sim.wheel_encoder.velocity_window_steps * s.sim.control_dt();
  EXPECT_NEAR(core->wheel_state().velocity_rad_s[0], 2.0 * (t - lag) / inertia, 0.15);
}

TEST(WheelDrive, TorqueAndSpeedLimitsHold) {
  const SimSetup s = rig();
  auto core = make_core(s);
  const double q = core->leg(0).hip_angle_rad;
  data::ActuatorTargets c = hold_hips(q);
  c.wheel_torque_nm = {10.0, 10.0};           // far beyond the 3.5 Nm motor
  for (int i = 0; i < 5; ++i) core->step(c);  // past the drive's torque lag
  EXPECT_NEAR(core->leg(0).wheel_torque_nm, s.robot.wheel_motor.peak_torque_nm, 1e-3);
  EXPECT_NEAR(core->wheel_state().torque_nm[0], 3.5, 0.1);
  double max_speed = 0;
  bool checked_curve = false;
  for (int i = 0; i < 1500; ++i) {
    core->step(c);
    const LegDebug l = core->leg(0);
    max_speed = std::max(max_speed, l.wheel_velocity_rad_s);
    if (!checked_curve && l.wheel_velocity_rad_s > 50.0) {
      // On the falling part of the envelope the drive gives what the curve allows, no more.
      EXPECT_NEAR(l.wheel_torque_nm,
                  s.robot.wheel_motor.available_torque(l.wheel_drive_speed_rad_s), 1e-9);
      EXPECT_LT(l.wheel_torque_nm, 3.0);
      checked_curve = true;
    }
  }
  EXPECT_TRUE(checked_curve);
  EXPECT_LE(max_speed, s.robot.wheel_motor.max_speed_rad_s * 1.001);
  EXPECT_GT(max_speed, 0.95 * s.robot.wheel_motor.max_speed_rad_s);
}

TEST(HipDrive, PositionModeReachesTarget) {
  // The body fixed in the air: the loads are the knee spring and the leg's weight, so the PD's
  // static error is known.
  const SimSetup s = rig();
  auto core = make_core(s);
  const double start = core->leg(0).hip_angle_rad;
  for (double target : {start - 0.4, start + 0.2}) {
    data::ActuatorTargets c = hold_hips(target);
    for (int i = 0; i < 600; ++i) core->step(c);
    // tau_pd + spring + gravity = 0 at rest: q = target + (spring(q) + gravity(q)) / kp.
    const auto& kin = core->kinematics();
    for (int side = 0; side < 2; ++side) {
      const double q = core->leg(side).hip_angle_rad;
      const double load = kin.spring_hip_torque(q) + leg_gravity_torque(s.robot, kin, q);
      const double expected = target + load / s.sim.hip_drive.position_kp_nm_rad;
      EXPECT_NEAR(q, expected, 0.001) << "target " << target;
      EXPECT_NEAR(core->hip_state().position_rad[side], q, 0.001);
      EXPECT_NEAR(core->leg(side).hip_velocity_rad_s, 0.0, 0.01);
    }
  }
}

TEST(HipDrive, TorqueAndSpeedLimitsHold) {
  SimSetup s = rig();
  s.initial.has_hip_angle = true;
  s.initial.hip_angle_rad = s.robot.hip_angle_max_rad - 0.02;
  auto core = make_core(s);
  data::ActuatorTargets c{};
  c.hip_mode = {data::HipMode::kTorque, data::HipMode::kTorque};
  c.hip_torque_ff_nm = {-100.0, -100.0};  // retract, against the knee spring
  for (int i = 0; i < 25; ++i) {  // past the drive's torque lag, still below the corner speed
    core->step(c);
    EXPECT_LE(std::abs(core->leg(0).hip_torque_nm), s.robot.hip_motor.peak_torque_nm);
  }
  EXPECT_NEAR(core->leg(0).hip_torque_nm, -s.robot.hip_motor.peak_torque_nm, 0.01);
  double max_speed = 0, min_q = 10;
  for (int i = 0; i < 300; ++i) {
    core->step(c);
    const LegDebug l = core->leg(0);
    max_speed = std::max(max_speed, std::abs(l.hip_velocity_rad_s));
    min_q = std::min(min_q, l.hip_angle_rad);
    EXPECT_LE(std::abs(l.hip_torque_nm), s.robot.hip_motor.peak_torque_nm);
    // The drive's contract: motoring torque within the envelope below the speed limit, only
    // braking above it.
    const double w = l.hip_drive_speed_rad_s;
    if (std::abs(w) > s.robot.hip_motor.max_speed_rad_s) {
      EXPECT_LE(l.hip_torque_nm * w, 0.0);
    } else if (l.hip_torque_nm * w > 0) {
      EXPECT_LE(std::abs(l.hip_torque_nm), s.robot.hip_motor.available_torque(w) + 1e-9);
    }
  }
  // The linkage's configuration-dependent inertia may carry the leg a little past the no-load
  // speed, where the drive brakes at 10 Nm per rad/s: a few percent.
  EXPECT_LE(max_speed, s.robot.hip_motor.max_speed_rad_s * 1.06);
  EXPECT_GT(max_speed, 0.8 * s.robot.hip_motor.max_speed_rad_s);  // the limit is what binds
  // The mechanical stop holds the leg at the end of its range.
  EXPECT_GT(min_q, s.robot.hip_angle_min_rad - 0.01);
  EXPECT_NEAR(core->leg(0).hip_angle_rad, s.robot.hip_angle_min_rad, 0.01);
}

TEST(Leg, WheelPositionMatchesModelKinematicsOverTheRange) {
  const SimSetup s = rig();
  auto core = make_core(s);
  const auto& kin = core->kinematics();
  double worst = 0;
  for (int k = 0; k <= 12; ++k) {
    const double q = s.robot.hip_angle_min_rad + 0.01 +
                     (s.robot.hip_angle_max_rad - s.robot.hip_angle_min_rad - 0.02) * k / 12.0;
    for (int i = 0; i < 300; ++i) core->step(hold_hips(q));
    for (int side = 0; side < 2; ++side) {
      const LegDebug l = core->leg(side);
      const model::LegPose p = kin.pose(l.hip_angle_rad);
      ASSERT_TRUE(p.valid);
      const double err = (l.wheel_center_xz_m - p.wheel_w).norm();
      worst = std::max(worst, err);
      EXPECT_LT(err, 1e-3) << "q = " << l.hip_angle_rad << " side " << side;
      EXPECT_LT(l.closure_error_m, 1e-4);
    }
  }
  RecordProperty("worst_wheel_position_error_m", std::to_string(worst));
  std::printf("worst wheel position error vs the model: %.3g m\n", worst);
}

TEST(Leg, HipTorqueToWheelForceMatchesModelJacobian) {
  // The body fixed: at rest the hip drive balances the wheel force through the linkage, the knee
  // spring and the leg's weight: tau_hip = F dh/dq - spring_hip_torque(q) - gravity(q).
  const SimSetup s = rig();
  auto core = make_core(s);
  const auto& kin = core->kinematics();
  for (double q : {-0.15, 0.1, 0.35, 0.6, 0.8}) {
    const double force = 120.0;  // upward on the wheel, as a ground reaction
    SimCoreTestAccess::set_wheel_test_force(*core, 0, Eigen::Vector3d(0, 0, force));
    for (int i = 0; i < 400; ++i) core->step(hold_hips(q));
    double tau = 0;
    for (int i = 0; i < 100; ++i) {
      core->step(hold_hips(q));
      tau += core->leg(0).hip_torque_nm / 100;
    }
    const double q_sim = core->leg(0).hip_angle_rad;
    // The hip torque the wheel force takes.
    const double transmitted =
        tau + kin.spring_hip_torque(q_sim) + leg_gravity_torque(s.robot, kin, q_sim);
    const double model = force * kin.jacobian(q_sim).dh_dq;
    EXPECT_NEAR(transmitted, model, 0.05 * model) << "q = " << q_sim;
    std::printf("q = %+.3f rad: hip torque from a %.0f N wheel force %.3f Nm, model %.3f Nm\n",
                q_sim, force, transmitted, model);
    EXPECT_LT(core->leg(0).closure_error_m, 1e-4);
  }
  SimCoreTestAccess::set_wheel_test_force(*core, 0, Eigen::Vector3d::Zero());
}

TEST(Leg, ClosureHoldsThroughAHardLanding) {
  // Dropped from 0.5 m onto the wheels, hips holding in position mode.
  SimSetup s = setup("airborne");
  s.initial.drop_height_m = 0.5;
  auto core = make_core(s);
  const double q = core->leg(0).hip_angle_rad;
  data::ActuatorTargets c = hold_hips(q);
  c.wheel_mode = data::WheelMode::kDisabled;
  double worst = 0, peak_hip = 0;
  bool landed = false;
  for (int i = 0; i < 700; ++i) {
    core->step(c);
    const data::GroundTruth& g = core->ground_truth();
    worst = std::max(worst, g.linkage_closure_error_m);
    peak_hip = std::max(peak_hip, std::abs(core->leg(0).hip_torque_nm));
    landed = landed || g.wheel_contact[0];
    for (int side = 0; side < 2; ++side) {
      ASSERT_GE(g.hip_position_rad[side], s.robot.hip_angle_min_rad - 0.02);
      ASSERT_LE(g.hip_position_rad[side], s.robot.hip_angle_max_rad + 0.02);
    }
  }
  EXPECT_TRUE(landed);
  EXPECT_LT(worst, 1e-3);
  std::printf("hard landing from 0.5 m: worst closure error %.3g m, peak hip torque %.1f Nm\n",
              worst, peak_hip);
}

// Largest real part among A's eigenvalues: the upright pendulum's unstable pole.
double unstable_pole(const model::LinearModel& lin) {
  Eigen::EigenSolver<Eigen::Matrix4d> es(lin.A);
  double p = -1e9;
  for (int i = 0; i < 4; ++i) p = std::max(p, es.eigenvalues()[i].real());
  return p;
}

TEST(OpenLoop, DivergenceRateMatchesModelPoleAtThreeHeights) {
  for (double h : {0.33, 0.45, 0.62}) {
    // The linear model has no rolling resistance: switch it off to compare like with like.
    SimSetup s = setup("standing", {"robot.wheel.rolling_resistance_m=0"});
    s.initial.height_m = h;
    auto probe = make_core(s);
    const auto& kin = probe->kinematics();
    const model::PendulumParams pend = model::make_pendulum(s.robot, kin, h);
    const model::LinearModel lin = model::linearize(pend);
    const double pole = unstable_pole(lin);
    s.initial.pitch_rad = lin.theta_eq_rad + 0.002;
    auto core = make_core(s);
    const double q = core->leg(0).hip_angle_rad;
    // Fit log|theta - theta_eq| against time once the stable mode has died out.
    std::vector<double> ts, ls;
    for (int i = 0; i < 3000; ++i) {
      core->step(hold_hips(q, 0.0));
      const double d = std::abs(core->ground_truth().theta_rad - lin.theta_eq_rad);
      if (d > 0.15) break;
      if (d > 0.03) {
        ts.push_back(i * 1e-3);
        ls.push_back(std::log(d));
      }
    }
    ASSERT_GT(ts.size(), 20u) << "h = " << h;
    double mt = 0, ml = 0;
    for (std::size_t i = 0; i < ts.size(); ++i) {
      mt += ts[i];
      ml += ls[i];
    }
    mt /= ts.size();
    ml /= ts.size();
    double num = 0, den = 0;
    for (std::size_t i = 0; i < ts.size(); ++i) {
      num += (ts[i] - mt) * (ls[i] - ml);
      den += (ts[i] - mt) * (ts[i] - mt);
    }
    const double rate = num / den;
    EXPECT_NEAR(rate, pole, 0.10 * pole) << "h = " << h;
    std::printf("h = %.2f m: simulated divergence %.3f 1/s, model pole %.3f 1/s\n", h, rate, pole);
  }
}

}  // namespace
}  // namespace ascento::sim
