// Leg kinematics and robot parameter loading against the geometry they must satisfy.
#include <gtest/gtest.h>

#include <cmath>

#include "ascento/model/leg_kinematics.hpp"
#include "ascento/model/robot_params.hpp"
#include "test_config.hpp"

namespace ascento::model {
namespace {

using testing::load_robot;

class Kinematics : public ::testing::Test {
 protected:
  RobotParams robot = load_robot();
  LegKinematics legs = make_leg_kinematics(robot);
};

TEST_F(Kinematics, ChainStaysClosedWithTheConfiguredBarLengths) {
  const auto& l = robot.linkage;
  for (double q = legs.hip_angle_min(); q <= legs.hip_angle_max(); q += 0.01) {
    const LegPose p = legs.pose(q);
    ASSERT_TRUE(p.valid) << q;
    EXPECT_NEAR(p.knee_b.norm(), l.thigh_length_m, 1e-12);
    EXPECT_NEAR((p.coupler_c - p.knee_b).norm(), l.shank_extension_m, 1e-12);
    EXPECT_NEAR((p.coupler_c - p.pivot_d).norm(), l.coupler_length_m, 1e-12);
    EXPECT_NEAR((p.wheel_w - p.knee_b).norm(), l.shank_length_m, 1e-12);
    // C, B, W collinear with B between them.
    EXPECT_NEAR((p.wheel_w - p.coupler_c).norm(), l.shank_extension_m + l.shank_length_m, 1e-12);
    // The assembly branch never flips inside the range.
    const Eigen::Vector2d dc = p.coupler_c - p.pivot_d, db = p.knee_b - p.pivot_d;
    EXPECT_GT(l.branch * (dc.x() * db.y() - dc.y() * db.x()), 0.0) << q;
  }
}

TEST_F(Kinematics, IncreasingHipAngleExtendsTheLegOverTheHeightRange) {
  EXPECT_LE(legs.reach_min(), 0.31);
  EXPECT_GE(legs.reach_max(), 0.66);
  double prev = -1;
  for (double q = legs.hip_angle_min(); q <= legs.hip_angle_max(); q += 0.005) {
    const double h = legs.height(q);
    EXPECT_GT(h, prev) << q;
    prev = h;
  }
}

TEST_F(Kinematics, WheelTravelsOnAVerticalLineThroughTheCentreOfMass) {
  // Paper II-A: the linkage approximates a straight vertical line. Over the working heights the
  // axle stays within 5 mm of x = 0 (the design reports 4.6 mm max, 1.4 mm rms).
  double sum = 0;
  int n = 0;
  for (double h = 0.31; h <= 0.66; h += 0.005, ++n) {
    const double x = legs.pose(legs.hip_angle_for_height(h)).wheel_w.x();
    EXPECT_LT(std::abs(x), 0.005) << "h = " << h;
    sum += x * x;
  }
  const double rms = std::sqrt(sum / n);
  std::printf("wheel line deviation rms %.2f mm\n", rms * 1e3);
  EXPECT_LT(rms, 0.002);
}

TEST_F(Kinematics, InverseKinematicsRoundTrips) {
  for (double h = 0.31; h <= 0.66; h += 0.01) {
    const double q = legs.hip_angle_for_height(h);
    EXPECT_NEAR(legs.height(q), h, 1e-10) << h;
  }
  // Outside the reach it clamps to the stops; NaN propagates.
  EXPECT_EQ(legs.hip_angle_for_height(0.1), legs.hip_angle_min());
  EXPECT_EQ(legs.hip_angle_for_height(2.0), legs.hip_angle_max());
  EXPECT_TRUE(std::isnan(legs.hip_angle_for_height(std::nan(""))));
}

TEST_F(Kinematics, JacobianMatchesFiniteDifferencesAndVirtualWork) {
  for (double q = legs.hip_angle_min() + 0.01; q < legs.hip_angle_max() - 0.01; q += 0.07) {
    const LegJacobian j = legs.jacobian(q);
    ASSERT_TRUE(j.valid);
    const double e = 1e-4;
    const Eigen::Vector2d fd = (legs.pose(q + e).wheel_w - legs.pose(q - e).wheel_w) / (2 * e);
    EXPECT_NEAR(j.dwheel_dq.x(), fd.x(), 1e-6);
    EXPECT_NEAR(j.dwheel_dq.y(), fd.y(), 1e-6);
    EXPECT_NEAR(j.dh_dq, -fd.y(), 1e-6);
    // Virtual work: hip power tau * qdot equals F * hdot for the force it holds.
    const double tau = 10.0;
    const double f = legs.vertical_force_from_hip_torque(q, tau);
    EXPECT_NEAR(f * j.dh_dq, tau, 1e-9);
    EXPECT_NEAR(legs.hip_torque_for_vertical_force(q, f), tau, 1e-9);
  }
}

TEST_F(Kinematics, SpringHipTorqueIsMinusTheEnergyGradientAndExtends) {
  for (double q = legs.hip_angle_min() + 0.01; q < legs.hip_angle_max() - 0.01; q += 0.1) {
    const double e = 1e-5;
    const double grad = (legs.spring_energy(q + e) - legs.spring_energy(q - e)) / (2 * e);
    EXPECT_NEAR(legs.spring_hip_torque(q), -grad, 1e-5);
    EXPECT_GT(legs.spring_hip_torque(q), 0.0) << "the spring must push the leg out";
  }
  EXPECT_NEAR(legs.spring_energy(legs.hip_angle_max()), 0.0, 1e-12);
  EXPECT_NEAR(legs.spring_knee_torque(legs.hip_angle_max()), robot.knee_spring.preload_nm, 1e-9);
}

TEST(RobotParams, LoadsThePapersFigures) {
  const RobotParams r = load_robot();
  EXPECT_DOUBLE_EQ(r.total_mass_kg, 10.4);
  EXPECT_NEAR(r.sum_of_masses_kg(), 10.4, 0.104);
  EXPECT_DOUBLE_EQ(r.wheel_motor.peak_torque_nm, 3.5);
  EXPECT_DOUBLE_EQ(r.hip_motor.peak_torque_nm, 40.0);
  EXPECT_DOUBLE_EQ(r.height_min_m, 0.31);
  EXPECT_DOUBLE_EQ(r.height_max_m, 0.66);
  EXPECT_DOUBLE_EQ(r.hip_motor.available_torque(0.0), 40.0);
  EXPECT_DOUBLE_EQ(r.hip_motor.available_torque(-r.hip_motor.corner_speed_rad_s), 40.0);
  EXPECT_DOUBLE_EQ(r.hip_motor.available_torque(r.hip_motor.max_speed_rad_s + 1), 0.0);
  const double mid = 0.5 * (r.hip_motor.corner_speed_rad_s + r.hip_motor.max_speed_rad_s);
  EXPECT_NEAR(r.hip_motor.available_torque(mid), 20.0, 1e-12);
}

// A bad value must stop loading with an error naming the key and the reason.
void expect_config_error(const std::string& override_text, const std::string& key,
                         const std::string& reason_part) {
  try {
    testing::load_robot_with(override_text);
    ADD_FAILURE() << override_text << " was accepted";
  } catch (const ascento::params::ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(key), std::string::npos) << what;
    EXPECT_NE(what.find(reason_part), std::string::npos) << what;
    EXPECT_NE(what.find("robot.yaml"), std::string::npos) << what;
  }
}

TEST(RobotParams, BadValuesGiveClearErrors) {
  expect_config_error("robot.body.mass_kg=-1", "robot.body.mass_kg", "> 0");
  expect_config_error("robot.body.mass_kg=9.0", "robot.total_mass_kg", "add up");
  expect_config_error("robot.leg.height_max_m=0.80", "robot.leg.height_max_m", "reach");
  expect_config_error("robot.leg.height_min_m=0.20", "robot.leg.height_max_m", "reach");
  expect_config_error("robot.leg.linkage.coupler_length_m=0.05", "robot.leg.linkage",
                      "does not close");
  expect_config_error("robot.leg.linkage.branch=2", "robot.leg.linkage.branch", "+1 or -1");
  expect_config_error("robot.hip_motor.corner_speed_rad_s=20", "robot.hip_motor.corner_speed_rad_s",
                      "max_speed");
  expect_config_error("robot.wheel.spin_inertia_kg_m2=0.5", "robot.wheel.spin_inertia_kg_m2",
                      "rim");
  expect_config_error("robot.body.inertia_kg_m2=[0.01, 0.01, 0.5]", "robot.body.inertia_kg_m2",
                      "triangle");
}

TEST(RobotParams, UnknownKeyIsRejected) {
  const auto tree =
      ascento::params::Tree::from_string("robot:\n  total_mas_kg: 10.4\n", "typo.yaml");
  EXPECT_THROW(load_robot_params(tree.section("robot")), ascento::params::ConfigError);
}

}  // namespace
}  // namespace ascento::model
