#include "synthetic.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <cstdlib>
#include <string>

#include <Eigen/LU>
#include <algorithm>

#include "ascento/model/linearize.hpp"
#include "ascento/model/pendulum.hpp"

namespace ascento::estimator::testing {

namespace {
std::string config_dir() {
  const char* d = std::getenv("ASCENTO_CONFIG_DIR");
  return d ? d : ASCENTO_TEST_CONFIG_DIR;
}

// A balancing controller for the truth (the estimate is not in the loop): discrete LQR at the
// scenario's height by Riccati iteration, state [theta - theta_eq, theta_dot, v - v_ref,
// omega - omega_ref], Bryson weights.
Eigen::Matrix<double, 2, 4> balance_gain(const model::PendulumParams& p, double dt) {
  const auto lin = model::linearize(p);
  const auto d = model::discretize_zoh(lin.A, lin.B, dt);
  const Eigen::Vector4d q(100, 1, 4, 4);
  const Eigen::Matrix4d Q = q.asDiagonal();
  const Eigen::Matrix2d R = Eigen::Matrix2d::Identity() * 0.33;
  Eigen::Matrix4d S = Q;
  Eigen::Matrix<double, 2, 4> K;
  for (int i = 0; i < 20000; ++i) {
    K = (R + d.G.transpose() * S * d.G).inverse() * d.G.transpose() * S * d.F;
    S = Q + d.F.transpose() * S * (d.F - d.G * K);
  }
  return K;
}

Eigen::Matrix3d body_to_world(double theta, double gamma) {
  return (Eigen::AngleAxisd(gamma, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitY()))
      .toRotationMatrix();
}
}  // namespace

double wrap(double a) {
  a = std::remainder(a, 2 * M_PI);
  return a == -M_PI ? M_PI : a;
}

Config load_config() {
  const auto tree =
      params::Tree::load({config_dir() + "/robot.yaml", config_dir() + "/controllers.yaml"});
  Config c;
  c.robot = model::load_robot_params(tree.section("robot"));
  c.estimator = load_estimator_params(tree.section("estimator"));
  return c;
}

Eigen::Vector3d up_in_body(double theta, double roll) {
  // World up seen from a body turned by Rx(roll) Ry(theta) (pitch first in the body, then roll).
  return Eigen::Vector3d(-std::cos(roll) * std::sin(theta), std::sin(roll),
                         std::cos(roll) * std::cos(theta));
}

std::vector<Step> simulate(const Config& c, const Scenario& sc, const SensorNoise& n) {
  const auto legs = model::make_leg_kinematics(c.robot);
  const model::PendulumParams pp = model::make_pendulum(c.robot, legs, sc.height_m);
  const double dt = c.estimator.period_s;
  const Eigen::Matrix<double, 2, 4> K = balance_gain(pp, dt);
  const double limit = c.robot.wheel_motor.peak_torque_nm;
  const int steps = static_cast<int>(std::lround(sc.duration_s / dt));
  std::mt19937_64 rng(n.seed);
  std::normal_distribution<double> gauss(0.0, 1.0);

  // Truth trajectory, one extra state either side for the second differences.
  std::vector<model::Vector6> X(static_cast<std::size_t>(steps + 2));
  std::vector<double> px(X.size()), py(X.size());
  model::Vector6 x = model::Vector6::Zero();
  x(0) = pp.theta_eq();
  double dist = 0;
  const double a_dist = dt / 0.05;  // disturbance low-pass, 50 ms
  double xw = 0, yw = 0;
  const auto kick_step = sc.kick_at_s < 0 ? std::int64_t{-1} : std::llround(sc.kick_at_s / dt);
  const auto kick_steps = std::max<std::int64_t>(1, std::llround(sc.kick_duration_s / dt));
  for (std::size_t k = 0; k < X.size(); ++k) {
    const auto kk = static_cast<std::int64_t>(k);
    if (kick_step >= 0 && kk >= kick_step && kk < kick_step + kick_steps) {
      x(3) += sc.kick_rad_s / static_cast<double>(kick_steps);
    }
    X[k] = x;
    px[k] = xw;
    py[k] = yw;
    const double t = static_cast<double>(k) * dt;
    const Eigen::Vector4d e(x(0) - pp.theta_eq(), x(3), x(4) - sc.v_ref(t), x(5) - sc.omega_ref(t));
    const Eigen::Vector2d uc = -K * e;
    dist += a_dist * (sc.disturbance_nm * std::sqrt(2 / a_dist) * gauss(rng) - dist);
    const model::Vector2 u(std::clamp(uc(0), -limit, limit) + dist,
                           std::clamp(uc(1), -limit, limit) + dist);
    const model::Vector6 next = model::rk4_step(pp, x, u, dt);
    // Planar position of the axle midpoint: trapezoid on the heading.
    const double vm = 0.5 * (x(4) + next(4)), gm = 0.5 * (x(2) + next(2));
    xw += vm * std::cos(gm) * dt;
    yw += vm * std::sin(gm) * dt;
    x = next;
  }

  const double q_hip = legs.hip_angle_for_height(sc.height_m);
  const auto pose = legs.pose(q_hip);
  const double dhdq = legs.jacobian(q_hip).dh_dq;
  const Eigen::Vector3d d =
      Eigen::Vector3d(c.estimator.imu_position_m[0], c.estimator.imu_position_m[1],
                      c.estimator.imu_position_m[2]) -
      Eigen::Vector3d(pose.wheel_w.x(), 0, pose.wheel_w.y());
  const double r = c.robot.wheel_radius_m, b = c.robot.track_width_m, g = c.robot.gravity_m_s2;
  const double leg_load = 0.5 * (c.robot.total_mass_kg - 2 * c.robot.wheel_mass_kg) * g;
  auto imu_world = [&](std::size_t k) -> Eigen::Vector3d {
    return Eigen::Vector3d(px[k], py[k], r) + body_to_world(X[k](0), X[k](2)) * d;
  };

  std::vector<Step> out(static_cast<std::size_t>(steps));
  std::array<double, 2> wheel_pos{0, 0};
  for (int i = 0; i < steps; ++i) {
    const std::size_t k = static_cast<std::size_t>(i) + 1;
    const model::Vector6& s = X[k];
    Step& st = out[static_cast<std::size_t>(i)];
    st.truth = {s(0), s(3), s(4), s(5), px[k], py[k], s(2), s(1), sc.height_m, true};
    const std::int64_t stamp = sc.start_stamp_ns + static_cast<std::int64_t>(i) * 1'000'000;
    FusedInput& f = st.in;
    f.imu.header.stamp_ns = stamp;
    const double th = s(0), thd = s(3), om = s(5);
    const Eigen::Vector3d w_body(-std::sin(th) * om, thd, std::cos(th) * om);
    const Eigen::Vector3d acc =
        (imu_world(k + 1) - 2 * imu_world(k) + imu_world(k - 1)) / (dt * dt);
    const Eigen::Vector3d f_body =
        body_to_world(th, s(2)).transpose() * (acc + Eigen::Vector3d(0, 0, g));
    for (int a = 0; a < 3; ++a) {
      f.imu.angular_velocity_rad_s[a] =
          w_body(a) + n.gyro_bias_rad_s(a) + n.gyro_rad_s * gauss(rng);
      if (std::abs(f.imu.angular_velocity_rad_s[a]) > n.gyro_range_rad_s) {
        f.imu.angular_velocity_rad_s[a] =
            std::copysign(n.gyro_range_rad_s, f.imu.angular_velocity_rad_s[a]);
        f.imu.status |= data::ImuStatus::kGyroSaturated;
      }
      f.imu.linear_acceleration_m_s2[a] = f_body(a) + n.accel_m_s2 * gauss(rng);
      if (std::abs(f.imu.linear_acceleration_m_s2[a]) > n.accel_range_m_s2) {
        f.imu.linear_acceleration_m_s2[a] =
            std::copysign(n.accel_range_m_s2, f.imu.linear_acceleration_m_s2[a]);
        f.imu.status |= data::ImuStatus::kAccelSaturated;
      }
    }
    f.has_wheel = f.wheel_new = true;
    f.wheel.header.stamp_ns = stamp;
    const double rel[2] = {(s(4) - 0.5 * b * om) / r - thd, (s(4) + 0.5 * b * om) / r - thd};
    for (int w = 0; w < 2; ++w) {
      wheel_pos[w] += rel[w] * dt;
      f.wheel.position_rad[w] = wheel_pos[w];
      f.wheel.velocity_rad_s[w] = rel[w] + n.wheel_rad_s * gauss(rng);
      f.wheel.torque_nm[w] = 0;
    }
    f.has_hip = f.hip_new = true;
    f.hip.header.stamp_ns = stamp;
    for (int l = 0; l < 2; ++l) {
      const double q = q_hip + n.hip_rad * gauss(rng);
      f.hip.position_rad[l] = q;
      f.hip.velocity_rad_s[l] = n.hip_rad * 10 * gauss(rng);
      f.hip.torque_nm[l] =
          leg_load * dhdq - legs.spring_hip_torque(q) + n.hip_torque_nm * gauss(rng);
    }
  }
  return out;
}

FusedInput static_pose(const Config& c, double theta, double roll, std::int64_t stamp,
                       const SensorNoise& n, std::mt19937_64& rng, double hip_angle_rad) {
  std::normal_distribution<double> gauss(0.0, 1.0);
  const auto legs = model::make_leg_kinematics(c.robot);
  const Eigen::Vector3d u = up_in_body(theta, roll);
  FusedInput f;
  f.imu.header.stamp_ns = stamp;
  for (int a = 0; a < 3; ++a) {
    f.imu.angular_velocity_rad_s[a] = n.gyro_bias_rad_s(a) + n.gyro_rad_s * gauss(rng);
    f.imu.linear_acceleration_m_s2[a] = c.robot.gravity_m_s2 * u(a) + n.accel_m_s2 * gauss(rng);
  }
  f.has_wheel = f.wheel_new = true;
  f.wheel.header.stamp_ns = stamp;
  f.has_hip = f.hip_new = true;
  f.hip.header.stamp_ns = stamp;
  const double q = std::isnan(hip_angle_rad) ? legs.hip_angle_min() : hip_angle_rad;
  for (int l = 0; l < 2; ++l) {
    f.wheel.velocity_rad_s[l] = n.wheel_rad_s * gauss(rng);
    f.hip.position_rad[l] = q + n.hip_rad * gauss(rng);
    f.hip.torque_nm[l] = -legs.spring_hip_torque(q) + n.hip_torque_nm * gauss(rng);
  }
  return f;
}

}  // namespace ascento::estimator::testing
