#include "test_support.hpp"

#include <Eigen/Dense>

#include "ascento/model/linearize.hpp"
#include "ascento/model/pendulum.hpp"

#include <algorithm>
#include <cmath>

namespace ascento::sim::test {

SimSetup setup(const std::string& initial_state, const std::vector<std::string>& overrides,
               const std::string& world) {
  SimFiles f;
  f.world_yaml = default_sim_dir() + "/worlds/" + world + ".yaml";
  return load_sim_setup(f, initial_state, overrides);
}

std::unique_ptr<SimCore> make_core(const SimSetup& s, std::uint64_t seed) {
  return std::make_unique<SimCore>(s.robot, s.sim, s.world, s.initial, seed);
}

data::ActuatorTargets hold_hips(double q, double wheel_nm) {
  data::ActuatorTargets c;
  c.wheel_mode = data::WheelMode::kTorque;
  c.wheel_torque_nm = {wheel_nm, wheel_nm};
  c.hip_mode = {data::HipMode::kPosition, data::HipMode::kPosition};
  c.hip_position_rad = {q, q};
  return c;
}

StandInBalancer::StandInBalancer(const SimCore& core, double hip_angle)
    : q_(hip_angle), dt_(core.config().control_dt()), r_(core.robot().wheel_radius_m) {
  const auto& a = core.imu().linear_acceleration_m_s2;
  theta_ = std::atan2(-a[0], a[2]);  // leaning forward tips body x down: f_x = -g sin(theta)
  const double h = core.kinematics().height(hip_angle);
  const model::LinearModel lin =
      model::linearize(model::make_pendulum(core.robot(), core.kinematics(), h));
  theta_eq_ = lin.theta_eq_rad;
  const model::DiscreteModel d = model::discretize_zoh(lin.A, lin.B, dt_);
  const Eigen::Vector4d q(200.0, 1.0, 20.0, 1.0);
  const Eigen::Matrix4d Q = q.asDiagonal();
  const Eigen::Matrix2d R = Eigen::Matrix2d::Identity() * 2.0;
  Eigen::Matrix4d P = Q;
  for (int i = 0; i < 20000; ++i) {
    const Eigen::Matrix2d S = R + d.G.transpose() * P * d.G;
    const Eigen::Matrix<double, 2, 4> K = S.ldlt().solve(d.G.transpose() * P * d.F);
    P = Q + d.F.transpose() * P * (d.F - d.G * K);
  }
  K_ = (R + d.G.transpose() * P * d.G).ldlt().solve(d.G.transpose() * P * d.F);
}

data::ActuatorTargets StandInBalancer::update(const SimCore& core) {
  const data::Imu& imu = core.imu();
  const data::WheelState& w = core.wheel_state();
  const double rate = imu.angular_velocity_rad_s[1];
  const double acc_tilt =
      std::atan2(-imu.linear_acceleration_m_s2[0], imu.linear_acceleration_m_s2[2]);
  const double k = dt_ / 2.0;
  theta_ = (1 - k) * (theta_ + rate * dt_) + k * acc_tilt;
  // Forward velocity of the axle: wheel rotation relative to the body plus the body's pitch.
  const double v = r_ * (0.5 * (w.velocity_rad_s[0] + w.velocity_rad_s[1]) + rate);
  const Eigen::Vector4d x(theta_ - theta_eq_, rate, v, imu.angular_velocity_rad_s[2]);
  const Eigen::Vector2d u = -K_ * x;
  data::ActuatorTargets c = hold_hips(q_);
  c.wheel_torque_nm = {u[0], u[1]};
  return c;
}

}  // namespace ascento::sim::test
