#include "ascento/estimator/estimator.hpp"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>

namespace ascento::estimator {

namespace {

using Vector3 = Eigen::Vector3d;
using Matrix3 = Eigen::Matrix3d;

Matrix3 skew(const Vector3& v) noexcept {
  Matrix3 m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

// Chi-square gate for the 3-D accelerometer innovation (p = 0.001).
constexpr double kGravityGateChi2 = 16.3;

double clamp01(double x) noexcept { return std::clamp(x, 0.0, 1.0); }

template <std::size_t N>
bool all_finite(const std::array<double, N>& a) noexcept {
  for (double x : a) {
    if (!std::isfinite(x)) return false;
  }
  return true;
}

template <std::size_t N>
double max_abs(const std::array<double, N>& a) noexcept {
  double m = 0;
  for (double x : a) m = std::max(m, std::abs(x));
  return m;
}

}  // namespace

Estimator::Estimator(const model::RobotParams& robot, const EstimatorParams& params)
    : robot_(robot),
      p_(params),
      legs_(model::make_leg_kinematics(robot)),
      resting_(params.resting) {
  // What the legs carry standing: everything but the wheels, whose weight goes straight down.
  standing_load_n_ = (robot.total_mass_kg - 2 * robot.wheel_mass_kg) * robot.gravity_m_s2;
  reset();
}

void Estimator::reset() noexcept {
  const auto rejected = rejected_;
  started_ = false;
  had_gap_ = gap_candidate_ = false;
  u_ = Vector3::UnitZ();
  bias_.setZero();
  P_.setIdentity();
  last_gyro_.setZero();
  since_clip_s_ = std::numeric_limits<double>::infinity();
  recovering_ = false;
  known_accel_s_ = 0;
  w_ = 0;
  Pw_ = 1;
  slip_time_ = 0;
  kin_prev_ok_ = false;
  lp_started_ = false;
  x_ = y_ = gamma_ = s_ = 0;
  P_odo_.setZero();
  h_ = legs_.height_min();
  beta_ = 0;
  var_h_ = 1;
  hip_q_mean_ = legs_.hip_angle_min();
  hip_qd_mean_ = 0;
  hip_seen_ = wheel_seen_ = false;
  contact_p_ = 1;
  contact_evidence_ = 1;
  contact_ = true;
  load_ratio_ = 1;
  resting_.reset();
  rejected_pending_ = false;
  rejected_ = rejected;
  out_ = Estimate{};
}

void Estimator::initialize(const data::Imu& imu) noexcept {
  const Vector3 f(imu.linear_acceleration_m_s2[0], imu.linear_acceleration_m_s2[1],
                  imu.linear_acceleration_m_s2[2]);
  const double g = robot_.gravity_m_s2;
  // The first specific force is the best tilt there is; if it is far from g (moving, falling),
  // start upright with a large uncertainty and let the filter find the tilt.
  double sigma_u = 0.1;
  if (f.norm() > 0.5 * g && f.norm() < 1.5 * g) {
    u_ = f.normalized();
  } else {
    u_ = Vector3::UnitZ();
    sigma_u = 1.0;
  }
  P_.setZero();
  P_.topLeftCorner<3, 3>() = Matrix3::Identity() * sigma_u * sigma_u;
  const double sb = p_.noise.gyro_bias_initial_rad_s;
  P_.bottomRightCorner<3, 3>() = Matrix3::Identity() * sb * sb;
  w_ = 0;
  Pw_ = 1;
  kin_prev_ok_ = false;
  init_stamp_ = imu.header.stamp_ns;
  last_stamp_ = imu.header.stamp_ns;
  started_ = true;
}

void Estimator::predict_attitude(const Vector3& gyro, double dt,
                                 const GyroSaturation* sat) noexcept {
  // A world-fixed vector seen from the body turns against the body's rate: du/dt = u x (w - b).
  const Vector3 rate = gyro - bias_;
  const double angle = rate.norm() * dt;
  Matrix3 rot = Matrix3::Identity();
  if (angle > 1e-12) rot = Eigen::AngleAxisd(-angle, rate / rate.norm()).toRotationMatrix();
  const Vector3 u_prev = u_;
  u_ = rot * u_;
  Eigen::Matrix<double, 6, 6> F = Eigen::Matrix<double, 6, 6>::Identity();
  F.topLeftCorner<3, 3>() = rot;
  F.topRightCorner<3, 3>() = -dt * skew(u_prev);
  // Gyro white noise of density N (rad/s/sqrt(Hz)) moves u perpendicular to itself; the tiny
  // isotropic term keeps P positive definite along u.
  const double n2 = p_.noise.gyro_rad_s * p_.noise.gyro_rad_s * p_.period_s;
  const Matrix3 su = skew(u_prev);
  Eigen::Matrix<double, 6, 6> Q = Eigen::Matrix<double, 6, 6>::Zero();
  Q.topLeftCorner<3, 3>() = su * su.transpose() * n2 * dt + Matrix3::Identity() * 1e-12 * dt;
  const double bw = p_.noise.gyro_bias_walk_rad_s2;
  Q.bottomRightCorner<3, 3>() = Matrix3::Identity() * bw * bw * dt;
  if (sat != nullptr) {
    // A substituted rate does not contain that axis' gyro bias; a held one is off by an unknown
    // amount. Either way the tilt about the clipped axis walks (rad/sqrt(s)).
    Vector3 walk2 = Vector3::Zero();
    for (int i = 0; i < 3; ++i) {
      if (sat->substituted[static_cast<std::size_t>(i)]) F.block<3, 1>(0, 3 + i).setZero();
      walk2(i) = sat->walk_rad_sqrt_s[static_cast<std::size_t>(i)] *
                 sat->walk_rad_sqrt_s[static_cast<std::size_t>(i)];
    }
    Q.topLeftCorner<3, 3>() += su * walk2.asDiagonal() * su.transpose() * dt;
  }
  P_ = F * P_ * F.transpose() + Q;
}

void Estimator::update_gravity(const Vector3& z, double sigma) noexcept {
  const double g = robot_.gravity_m_s2;
  // Measurement z = g u + noise; H = [g I, 0].
  const Matrix3 S = g * g * P_.topLeftCorner<3, 3>() + Matrix3::Identity() * sigma * sigma;
  const Vector3 innovation = z - g * u_;
  // An acceleration the compensation missed (a push, an impact, the lag of its low-pass) looks
  // like a tilt error of a = g * angle: beyond the gate it is left out rather than believed.
  const Matrix3 S_inv = S.inverse();
  if (innovation.dot(S_inv * innovation) > kGravityGateChi2) return;
  const Eigen::Matrix<double, 6, 3> K = g * P_.leftCols<3>() * S_inv;
  const Eigen::Matrix<double, 6, 1> dx = K * innovation;
  u_ += dx.head<3>();
  // A correction fixes the estimate, it is not motion: the filtered history moves with it, or
  // the delayed measurement would keep asking for the same correction and overshoot.
  u_lp_ += dx.head<3>();
  bias_ += dx.tail<3>();
  Eigen::Matrix<double, 6, 6> IKH = Eigen::Matrix<double, 6, 6>::Identity();
  IKH.leftCols<3>() -= g * K;
  P_ = IKH * P_;
  P_ = 0.5 * (P_ + P_.transpose()).eval();
  u_.normalize();
}

void Estimator::update_yaw_rate(const Vector3& gyro, double omega_wheels) noexcept {
  // The world yaw rate seen by the gyro is u . (w - b); the wheels measure it directly. This is
  // what makes the bias about the vertical observable (gravity says nothing about it).
  const Vector3 rate = gyro - bias_;
  Eigen::Matrix<double, 1, 6> H;
  H << rate.transpose(), -u_.transpose();
  const double r = p_.noise.yaw_rate_rad_s * p_.noise.yaw_rate_rad_s;
  const double S = (H * P_ * H.transpose())(0, 0) + r;
  const Eigen::Matrix<double, 6, 1> K = P_ * H.transpose() / S;
  const double innovation = omega_wheels - u_.dot(rate);
  const Eigen::Matrix<double, 6, 1> dx = K * innovation;
  u_ += dx.head<3>();
  u_lp_ += dx.head<3>();
  bias_ += dx.tail<3>();
  P_ = (Eigen::Matrix<double, 6, 6>::Identity() - K * H) * P_;
  P_ = 0.5 * (P_ + P_.transpose()).eval();
  u_.normalize();
}

void Estimator::update_contact(bool hip_ok, double accel_norm, double dt) noexcept {
  const auto& c = p_.contact;
  const double p_acc = clamp01((accel_norm / robot_.gravity_m_s2 - c.freefall_low) /
                               (c.freefall_high - c.freefall_low));
  double p_raw = p_acc;
  if (hip_ok) {
    const double p_load = clamp01((load_ratio_ - c.load_low) / (c.load_high - c.load_low));
    p_raw = 0.5 * (p_load + p_acc);
  }
  contact_evidence_ = p_raw;
  const double alpha = dt / (c.tau_s + dt);
  contact_p_ += alpha * (p_raw - contact_p_);
  if (contact_ && contact_p_ < c.leave) contact_ = false;
  if (!contact_ && contact_p_ > c.enter) contact_ = true;
}

std::array<bool, 3> Estimator::clipped_axes(const Vector3& value, bool flagged, double range,
                                            double margin) noexcept {
  // The status bit says that some axis clipped, the value says which: an axis at full scale
  // (within the margin; the clip includes the sensor's bias and noise). A reading at full scale
  // counts as clipped even without the bit (a driver that clips without flagging). Should the bit
  // come with no axis near full scale (a range configured too high), the largest reading is the
  // clipped one.
  std::array<bool, 3> clipped{};
  bool any = false;
  int largest = 0;
  for (int i = 0; i < 3; ++i) {
    const double a = std::abs(value(i));
    if (a > std::abs(value(largest))) largest = i;
    clipped[static_cast<std::size_t>(i)] = a >= range || (flagged && a >= range - margin);
    any = any || clipped[static_cast<std::size_t>(i)];
  }
  if (flagged && !any) clipped[static_cast<std::size_t>(largest)] = true;
  return clipped;
}

double Estimator::substitute_pitch_rate(Vector3& gyro, const Vector3& f, const data::WheelState& wh,
                                        const Vector3& d, const Vector3& d_dot,
                                        double dt) const noexcept {
  // Rolling without slip ties the pitch rate to the IMU's horizontal velocity w:
  //   w = r (mean wheel rate relative to the body + rate_y) + lever(rate),
  // the lever arm velocity of the IMU about the axle being linear in the body rate. w itself is
  // predicted from the accelerometer (the velocity filter without its wheel update), so
  //   rate_y = (w - r wheel - lever(rate with rate_y = 0)) / (r + dlever/drate_y).
  // The denominator is about the IMU's height above the floor: an error in w of 1 cm/s is a rate
  // error of under 2 cm/s per 0.6 m, where the clip drops everything beyond full scale.
  const Vector3 n = Vector3::UnitY().cross(u_);
  if (n.norm() <= 0.2) return 0;  // lying on the side: no heading, no forward velocity
  const Vector3 e_f = n / n.norm();
  const auto lever = [&](const Vector3& rate) {
    const Vector3 n_dot = Vector3::UnitY().cross(u_.cross(rate));
    const Vector3 e_f_dot = (n_dot - e_f * e_f.dot(n_dot)) / n.norm();
    return d_dot.dot(e_f) + d.dot(e_f_dot);
  };
  Vector3 rate = gyro - bias_;
  rate.y() = 0;
  const double l0 = lever(rate);
  const double dl = lever(rate + Vector3::UnitY()) - l0;
  const double r = robot_.wheel_radius_m;
  const double denom = r + dl;
  if (std::abs(denom) < 0.5 * r) return 0;  // ill-conditioned (the IMU near the axle's height)
  const double w_pred = w_ + f.dot(e_f) * dt;
  const double wheel = 0.5 * (wh.velocity_rad_s[0] + wh.velocity_rad_s[1]);
  double rate_y = (w_pred - r * wheel - l0) / denom;
  // The clip is information too: the true reading is beyond full scale, in its direction.
  const double at_clip = gyro.y() - bias_.y();
  rate_y = gyro.y() > 0 ? std::max(rate_y, at_clip) : std::min(rate_y, at_clip);
  gyro.y() = rate_y + bias_.y();
  const double var_w = Pw_ + p_.noise.accel_process_m_s2 * p_.noise.accel_process_m_s2 * dt +
                       0.5 * std::pow(r * p_.noise.wheel_rad_s, 2);
  return var_w / (denom * denom);
}

const Estimate& Estimator::update(const FusedInput& in) noexcept {
  Estimate& e = out_;
  e.valid = false;
  bool rejected_now = rejected_pending_;
  rejected_pending_ = false;
  if (in.rejected > 0) {
    rejected_ += in.rejected;
    rejected_now = true;
  }
  const data::Imu& imu = in.imu;
  const auto& lim = p_.limits;

  const bool imu_ok = !in.imu_missing && all_finite(imu.angular_velocity_rad_s) &&
                      all_finite(imu.linear_acceleration_m_s2) &&
                      max_abs(imu.angular_velocity_rad_s) <= lim.gyro_max_rad_s &&
                      max_abs(imu.linear_acceleration_m_s2) <= lim.accel_max_m_s2;

  // ---- time ----
  bool first = false;
  if (!started_) {
    if (in.imu_missing) return e;  // nothing to predict from yet
    if (!imu_ok) {
      ++rejected_;
      rejected_pending_ = true;
      e.rejected_inputs = rejected_;
      return e;
    }
    initialize(imu);
    first = true;
  }
  const auto max_gap_ns = static_cast<std::int64_t>(lim.max_gap_s * 1e9);
  std::int64_t dt_ns = imu.header.stamp_ns - last_stamp_;
  if (first) {
    dt_ns = static_cast<std::int64_t>(p_.period_s * 1e9);  // nothing before it: one period
  } else if (dt_ns <= 0) {
    // Time going backwards or a repeated stamp: a stream error, never an estimate.
    ++rejected_;
    rejected_pending_ = true;
    e.rejected_inputs = rejected_;
    return e;
  } else if (dt_ns > max_gap_ns) {
    // One sample far ahead is a corrupt stamp; a second one continuing from it means the stream
    // really resumed after a long silence: restart from there (keeping odometry and bias).
    const bool resumes = gap_candidate_ && imu.header.stamp_ns > gap_candidate_stamp_ &&
                         imu.header.stamp_ns - gap_candidate_stamp_ <= max_gap_ns && imu_ok;
    if (!resumes) {
      gap_candidate_ = true;
      gap_candidate_stamp_ = imu.header.stamp_ns;
      ++rejected_;
      rejected_pending_ = true;
      e.rejected_inputs = rejected_;
      return e;
    }
    const Vector3 bias = bias_;
    const Eigen::Matrix3d Pb = P_.bottomRightCorner<3, 3>();
    initialize(imu);
    bias_ = bias;
    P_.bottomRightCorner<3, 3>() = Pb;
    had_gap_ = true;
    last_gap_stamp_ = imu.header.stamp_ns;
    dt_ns = static_cast<std::int64_t>(p_.period_s * 1e9);
  }
  gap_candidate_ = false;
  const double dt = static_cast<double>(dt_ns) * 1e-9;
  last_stamp_ = imu.header.stamp_ns;
  e.header.stamp_ns = imu.header.stamp_ns;

  if (dt > 1.5 * p_.period_s || (imu.status & data::ImuStatus::kSampleMissed) || in.imu_missing) {
    had_gap_ = true;
    last_gap_stamp_ = imu.header.stamp_ns;
  }
  if (!imu_ok && !in.imu_missing) {
    ++rejected_;
    rejected_now = true;
  }
  // A malformed or missing sample is replaced by the last good rates; the accelerometer is not
  // used then.
  const Vector3 gyro_in =
      imu_ok ? Vector3(imu.angular_velocity_rad_s[0], imu.angular_velocity_rad_s[1],
                       imu.angular_velocity_rad_s[2])
             : last_gyro_;
  const Vector3 f = imu_ok
                        ? Vector3(imu.linear_acceleration_m_s2[0], imu.linear_acceleration_m_s2[1],
                                  imu.linear_acceleration_m_s2[2])
                        : Vector3(u_ * robot_.gravity_m_s2);

  // ---- legs ----
  const data::HipState& hip = in.hip;
  bool hip_ok = false;
  if (in.has_hip && drives_online(hip.drive_state)) {
    hip_ok =
        all_finite(hip.position_rad) && all_finite(hip.velocity_rad_s) && all_finite(hip.torque_nm);
    for (double q : hip.position_rad) {
      if (q < legs_.hip_angle_min() - lim.hip_margin_rad ||
          q > legs_.hip_angle_max() + lim.hip_margin_rad) {
        hip_ok = false;
      }
    }
    if (!hip_ok && in.hip_new) {
      ++rejected_;
      rejected_now = true;
    }
  }
  if (hip_ok) {
    const double hl = legs_.height(hip.position_rad[0]);
    const double hr = legs_.height(hip.position_rad[1]);
    if (std::isfinite(hl) && std::isfinite(hr)) {
      h_ = 0.5 * (hl + hr);
      beta_ = std::atan2(hl - hr, robot_.track_width_m);
      hip_q_mean_ = 0.5 * (hip.position_rad[0] + hip.position_rad[1]);
      hip_qd_mean_ = 0.5 * (hip.velocity_rad_s[0] + hip.velocity_rad_s[1]);
      const double dhdq = legs_.jacobian(hip_q_mean_).dh_dq;
      var_h_ = 0.5 * std::pow(dhdq * p_.noise.hip_rad, 2);
      double load = 0;
      for (int i = 0; i < 2; ++i) {
        const double q = hip.position_rad[static_cast<std::size_t>(i)];
        double tau = hip.torque_nm[static_cast<std::size_t>(i)];
        if (p_.contact.add_knee_spring) tau += legs_.spring_hip_torque(q);
        const double force = legs_.vertical_force_from_hip_torque(q, tau);
        if (std::isfinite(force)) load += force;
      }
      load_ratio_ = load / standing_load_n_;
      e.hip_position_rad = hip.position_rad;
      e.hip_velocity_rad_s = hip.velocity_rad_s;
      e.hip_torque_nm = hip.torque_nm;
      last_hip_stamp_ = imu.header.stamp_ns;
      hip_seen_ = true;
    } else {
      hip_ok = false;
    }
  }
  if (!hip_ok) {
    // Legs unknown: keep the last height, let its uncertainty grow (0.1 m/s of unseen motion),
    // and assume the legs hold still for the lever arm.
    var_h_ = std::min(var_h_ + 0.01 * dt, 1.0);
    hip_qd_mean_ = 0;
  }

  // ---- wheels ----
  const data::WheelState& wh = in.wheel;
  bool wheel_ok = false;
  if (in.has_wheel && drives_online(wh.drive_state)) {
    wheel_ok = all_finite(wh.velocity_rad_s) && all_finite(wh.position_rad) &&
               max_abs(wh.velocity_rad_s) <= lim.wheel_speed_max_rad_s;
    if (!wheel_ok && in.wheel_new) {
      ++rejected_;
      rejected_now = true;
    }
  }
  if (wheel_ok) {
    e.wheel_velocity_rad_s = wh.velocity_rad_s;
    last_wheel_stamp_ = imu.header.stamp_ns;
    wheel_seen_ = true;
  }

  // ---- contact ----
  update_contact(hip_ok, imu_ok ? f.norm() : robot_.gravity_m_s2, dt);

  // ---- kinematics of the IMU relative to the axle ----
  // d: axle -> IMU in the body frame; its heading-horizontal and vertical components move with
  // the tilt and the legs. Known from the gyro and the hip encoders, they let the accelerometer
  // be corrected for the pitching and driving motion and the wheel speed be moved to the IMU.
  const auto pose = legs_.pose(hip_q_mean_);
  const auto jac = legs_.jacobian(hip_q_mean_);
  const Vector3 wheel_b(pose.valid ? pose.wheel_w.x() : 0.0, 0.0,
                        pose.valid ? pose.wheel_w.y() : robot_.wheel_radius_m - h_);
  const Vector3 d =
      Vector3(p_.imu_position_m[0], p_.imu_position_m[1], p_.imu_position_m[2]) - wheel_b;
  const Vector3 d_dot =
      jac.valid ? Vector3(-jac.dwheel_dq.x() * hip_qd_mean_, 0.0, -jac.dwheel_dq.y() * hip_qd_mean_)
                : Vector3::Zero();

  // ---- gyro saturation ----
  const auto& sp = p_.saturation;
  GyroSaturation sat;
  std::array<bool, 3> accel_clipped{};
  bool accel_clip = false;
  if (imu_ok) {
    sat.clipped = clipped_axes(gyro_in, (imu.status & data::ImuStatus::kGyroSaturated) != 0,
                               sp.gyro_range_rad_s, sp.range_margin_rad_s);
    sat.any = sat.clipped[0] || sat.clipped[1] || sat.clipped[2];
    accel_clipped = clipped_axes(f, (imu.status & data::ImuStatus::kAccelSaturated) != 0,
                                 sp.accel_range_m_s2, sp.accel_range_margin_m_s2);
    accel_clip = accel_clipped[0] || accel_clipped[1] || accel_clipped[2];
  }
  Vector3 gyro = gyro_in;
  double var_pitch_rate = 0;  // variance of a substituted pitch rate
  if (sat.any) {
    // The substitute needs the accelerometer's velocity: not from a clipped sample.
    if (sat.clipped[1] && !accel_clip && wheel_ok && in.wheel_new && contact_ &&
        contact_evidence_ >= p_.contact.leave && slip_time_ == 0) {
      var_pitch_rate = substitute_pitch_rate(gyro, f, wh, d, d_dot, dt);
      if (var_pitch_rate > 0) sat.substituted[1] = true;
    }
    for (int i = 0; i < 3; ++i) {
      const auto k = static_cast<std::size_t>(i);
      if (!sat.clipped[k]) continue;
      sat.walk_rad_sqrt_s[k] =
          sat.substituted[k] ? sp.wheel_tilt_walk_rad_sqrt_s : sp.held_tilt_walk_rad_sqrt_s;
    }
  }
  if (imu_ok) last_gyro_ = gyro;
  if (sat.any || accel_clip) {
    since_clip_s_ = 0;
    recovering_ = true;
  } else if (since_clip_s_ < sp.tilt_resume_s) {
    since_clip_s_ += dt;
  }

  predict_attitude(gyro, dt, sat.any ? &sat : nullptr);

  const Vector3 rate = gyro - bias_;
  const Vector3 u_dot = u_.cross(rate);
  const Vector3 n = Vector3::UnitY().cross(u_);
  const bool heading_defined = n.norm() > 0.2;  // not lying on the side
  const Vector3 e_f = heading_defined ? Vector3(n / n.norm()) : Vector3::UnitX();
  Vector3 e_f_dot = Vector3::Zero();
  if (heading_defined) {
    const Vector3 n_dot = Vector3::UnitY().cross(u_dot);
    e_f_dot = (n_dot - e_f * e_f.dot(n_dot)) / n.norm();
  }
  const double lever_h = d_dot.dot(e_f) + d.dot(e_f_dot);  // IMU minus axle, horizontal (m/s)
  const double lever_v = d_dot.dot(u_) + d.dot(u_dot);     // vertical (m/s)

  // Wheel ground speed: each wheel turns relative to the body, which itself turns about the axle
  // direction (body y) at rate_y: absolute spin = wheel rate + rate_y, and rolling without slip
  // gives v_i = r (wheel_i + rate_y); v is the mean, omega = (v_right - v_left) / track.
  const double r = robot_.wheel_radius_m;
  double v_wheels = 0, omega_wheels = 0;
  if (wheel_ok) {
    v_wheels = 0.5 * r * (wh.velocity_rad_s[0] + wh.velocity_rad_s[1]) + r * rate.y();
    omega_wheels = r / robot_.track_width_m * (wh.velocity_rad_s[1] - wh.velocity_rad_s[0]);
  }
  // The smoothed contact flag lags by a few ms; the wheels of a robot whose sensors say "flight"
  // right now are kept out at once (they spin up freely as soon as the load is gone).
  const bool wheels_usable = wheel_ok && in.wheel_new && contact_ &&
                             contact_evidence_ >= p_.contact.leave && heading_defined;

  // Known IMU acceleration in the body frame: the derivative of the kinematic IMU velocity
  // (wheels + lever arm) and the centripetal acceleration of turning (w * omega towards the
  // inside). Without usable wheels it is unknown and taken as zero.
  const double kin_h = v_wheels + lever_h;
  const double kin_v = lever_v;
  Vector3 a_known = Vector3::Zero();
  if (wheels_usable && kin_prev_ok_) {
    const Vector3 e_l = u_.cross(e_f);
    a_known = (kin_h - kin_h_prev_) / dt * e_f + (kin_v - kin_v_prev_) / dt * u_ +
              w_ * u_.dot(rate) * e_l;
  }
  if (recovering_) known_accel_s_ = wheels_usable && kin_prev_ok_ ? known_accel_s_ + dt : 0.0;
  kin_prev_ok_ = wheels_usable;
  kin_h_prev_ = kin_h;
  kin_v_prev_ = kin_v;

  // ---- tilt from the accelerometer ----
  // f = g u + a holds sample by sample, but a differentiated velocity is noisy. The same
  // first-order low-pass on f, on the known a and on u keeps the relation exact between the
  // filtered signals (linear, all in the body frame) while the noise averages out; the innovation
  // of the filtered relation then corrects the current state.
  // Not gated on the contact estimate: free fall fails the length tests by itself, and a robot
  // lying unloaded on the floor (no contact evidence from the legs) still needs its tilt.
  const double g = robot_.gravity_m_s2;
  // A clipped accelerometer axis lost an acceleration of unknown size. The low-pass below would
  // remember the loss for several time constants as a tilt error, the velocity prediction for
  // good: the clipped components are replaced by their prediction g u + a_known (which holds the
  // wheels' view of the acceleration), so the sample adds nothing there.
  Vector3 f_used = f;
  if (accel_clip) {
    const Vector3 predicted = g * u_ + a_known;
    for (int i = 0; i < 3; ++i) {
      if (accel_clipped[static_cast<std::size_t>(i)]) f_used(i) = predicted(i);
    }
  }
  if (imu_ok) {
    const double alpha = dt / (p_.noise.accel_comp_tau_s + dt);
    if (!lp_started_) {
      f_lp_ = f_used;
      a_lp_ = a_known;
      u_lp_ = u_;
      lp_started_ = true;
    }
    f_lp_ += alpha * (f_used - f_lp_);
    a_lp_ += alpha * (a_known - a_lp_);
    u_lp_ += alpha * (u_ - u_lp_);
  }
  if (imu_ok && !accel_clip) {  // f_used is f
    const Vector3 z = f_lp_ - a_lp_;
    const double dev = std::abs(z.norm() - g * u_lp_.norm());
    // Saturation: with a clipped gyro axis the compensation's pitching terms come from a
    // substitute or a held rate, and a substitute from the wheels already used the
    // accelerometer: no tilt from it until the gyro is back in range. The low-pass remembers
    // clipped samples (held or replaced values) for a few time constants: the tilt waits until
    // they are forgotten. While the covariance is still grown from a clip the gain is high, and
    // an uncompensated acceleration (no wheels: a_known = 0 while the LQR brakes hard) would be
    // taken for tilt at once: the window must hold the wheels' acceleration throughout; until
    // then the tilt stays on the (in range) gyro.
    const bool resumed =
        since_clip_s_ >= sp.tilt_resume_s && (!recovering_ || known_accel_s_ >= sp.tilt_resume_s);
    if (!sat.any && resumed && dev < p_.noise.accel_gate_m_s2 && std::abs(f.norm() - g) < 0.5 * g) {
      // What the compensation leaves over shows as |z| != g: trust it less the more there is.
      update_gravity(z + g * (u_ - u_lp_),
                     std::sqrt(p_.noise.accel_m_s2 * p_.noise.accel_m_s2 + 4.0 * dev * dev));
    }
  }

  // ---- velocity ----
  const Vector3 rate_post = gyro - bias_;
  const double a_h = imu_ok && heading_defined ? f_used.dot(e_f) : 0.0;
  w_ += a_h * dt;
  Pw_ += p_.noise.accel_process_m_s2 * p_.noise.accel_process_m_s2 * dt;
  if (accel_clip) {
    // What the clip hid may be more than the wheels' view of it (a hit on the body, not yet
    // in the wheel speed): the wheels re-anchor w rather than be taken for slipping.
    Pw_ += sp.accel_clip_velocity_sigma_m_s * sp.accel_clip_velocity_sigma_m_s;
  }
  bool slip = false;
  if (sat.clipped[1]) {
    // The wheels' ground speed needs the pitch rate: substituted, it was derived from this
    // velocity (no information left); held at the clip, it is wrong. Predict only.
  } else if (wheels_usable) {
    const double w_meas = v_wheels + lever_h;
    const double R =
        0.5 * std::pow(r * p_.noise.wheel_rad_s, 2) + std::pow(r * p_.noise.gyro_rad_s, 2);
    const double innovation = w_meas - w_;
    const double S = Pw_ + R;
    const double omega_gyro = u_.dot(rate_post);
    slip = (std::abs(innovation) > p_.slip.gate_sigma * std::sqrt(S) &&
            std::abs(innovation) > p_.slip.gate_min_m_s) ||
           std::abs(omega_wheels - omega_gyro) > p_.slip.yaw_gate_rad_s;
    if (!slip) {
      const double K = Pw_ / S;
      w_ += K * innovation;
      Pw_ = (1 - K) * Pw_;
      slip_time_ = 0;
      if (!sat.any) update_yaw_rate(gyro, omega_wheels);
    } else {
      slip_time_ += dt;
      if (slip_time_ > p_.slip.max_duration_s) {
        // A disagreement this long is more likely an inertial drift than slip: trust the wheels.
        w_ = w_meas;
        Pw_ = R;
        slip_time_ = 0;
      }
    }
  } else {
    slip_time_ = 0;
  }

  // ---- outputs ----
  const Vector3 rate_out = gyro - bias_;
  const Vector3 ud = u_.cross(rate_out);
  const double sag = u_.x() * u_.x() + u_.z() * u_.z();
  e.theta_rad = std::atan2(-u_.x(), u_.z());
  if (e.theta_rad == -M_PI) e.theta_rad = M_PI;
  e.roll_rad = std::asin(std::clamp(u_.y(), -1.0, 1.0));
  e.theta_dot_rad_s = sag > 0.04 ? (-ud.x() * u_.z() + u_.x() * ud.z()) / sag : rate_out.y();
  e.omega_rad_s = u_.dot(rate_out);
  const double lever_h_out = d_dot.dot(e_f) + d.dot(e_f_dot);
  e.v_m_s = w_ - lever_h_out;
  e.h_m = h_;
  e.beta_rad = beta_;

  const double var_gyro = p_.noise.gyro_rad_s * p_.noise.gyro_rad_s;
  const double var_omega = var_gyro + u_.dot(P_.bottomRightCorner<3, 3>() * u_);
  const double var_v = Pw_ + var_gyro * d.squaredNorm();
  // Odometry: midpoint heading, covariance of (x, y, gamma) driven by the v and omega variances.
  const double gm = gamma_ + 0.5 * e.omega_rad_s * dt;
  const double cg = std::cos(gm), sg = std::sin(gm);
  Eigen::Matrix3d Fo = Eigen::Matrix3d::Identity();
  Fo(0, 2) = -e.v_m_s * sg * dt;
  Fo(1, 2) = e.v_m_s * cg * dt;
  Eigen::Matrix<double, 3, 2> Go;
  Go << cg * dt, 0, sg * dt, 0, 0, dt;
  P_odo_ = Fo * P_odo_ * Fo.transpose() +
           Go * Eigen::Vector2d(var_v, var_omega).asDiagonal() * Go.transpose();
  x_ += e.v_m_s * cg * dt;
  y_ += e.v_m_s * sg * dt;
  gamma_ = std::remainder(gamma_ + e.omega_rad_s * dt, 2 * M_PI);
  s_ += e.v_m_s * dt;
  e.x_m = x_;
  e.y_m = y_;
  e.gamma_rad = gamma_;
  e.s_m = s_;

  Eigen::RowVector3d Jt(sag > 1e-9 ? -u_.z() / sag : 0.0, 0.0, sag > 1e-9 ? u_.x() / sag : 0.0);
  e.covariance_diag[data::EstimateCov::kTheta] =
      (Jt * P_.topLeftCorner<3, 3>() * Jt.transpose())(0, 0);
  // Recovered from a clip once the tilt is as certain as DEGRADED asks.
  if (recovering_ && !(sat.any || accel_clip) &&
      e.covariance_diag[data::EstimateCov::kTheta] <
          p_.degraded_theta_sigma_rad * p_.degraded_theta_sigma_rad) {
    recovering_ = false;
  }
  e.covariance_diag[data::EstimateCov::kThetaDot] = var_gyro + P_(4, 4);
  if (sat.substituted[1]) {
    e.covariance_diag[data::EstimateCov::kThetaDot] = var_pitch_rate;
  } else if (sat.clipped[1]) {
    // Held at the clip: the true rate is beyond it by an unknown amount, taken as of the order
    // of the full scale itself.
    e.covariance_diag[data::EstimateCov::kThetaDot] =
        p_.saturation.gyro_range_rad_s * p_.saturation.gyro_range_rad_s;
  }
  e.covariance_diag[data::EstimateCov::kV] = var_v;
  e.covariance_diag[data::EstimateCov::kOmega] = var_omega;
  e.covariance_diag[data::EstimateCov::kH] = var_h_;
  e.covariance_diag[data::EstimateCov::kX] = P_odo_(0, 0);
  e.covariance_diag[data::EstimateCov::kY] = P_odo_(1, 1);
  e.covariance_diag[data::EstimateCov::kGamma] = P_odo_(2, 2);
  e.contact_probability = contact_p_;
  e.ground_contact = contact_;
  e.gyro_bias_rad_s = {bias_.x(), bias_.y(), bias_.z()};

  e.resting_position = resting_.update(e.theta_rad, e.roll_rad, h_, rate_out.norm(), dt);

  // ---- status ----
  std::uint16_t st = 0;
  const auto ns = [](double s) { return static_cast<std::int64_t>(s * 1e9); };
  if (imu.header.stamp_ns - init_stamp_ < ns(p_.initializing_s))
    st |= data::EstimateStatus::kInitializing;
  const bool imu_gap = had_gap_ && imu.header.stamp_ns - last_gap_stamp_ < ns(p_.dropout_hold_s);
  if (imu_gap || !imu_ok) st |= data::EstimateStatus::kImuDropout;
  if (!wheel_ok) st |= data::EstimateStatus::kWheelDropout;
  if (!hip_ok) st |= data::EstimateStatus::kHipDropout;
  if (slip) st |= data::EstimateStatus::kWheelSlip;
  if (!contact_) st |= data::EstimateStatus::kNoContact;
  if (rejected_now) st |= data::EstimateStatus::kInputRejected;
  const bool wheel_stale =
      !wheel_seen_ || imu.header.stamp_ns - last_wheel_stamp_ > ns(p_.input_timeout_s);
  const bool hip_stale =
      !hip_seen_ || imu.header.stamp_ns - last_hip_stamp_ > ns(p_.input_timeout_s);
  if (imu_gap || !imu_ok || wheel_stale || hip_stale ||
      e.covariance_diag[data::EstimateCov::kTheta] >
          p_.degraded_theta_sigma_rad * p_.degraded_theta_sigma_rad) {
    st |= data::EstimateStatus::kDegraded;
  }

  // Nothing non-finite leaves: should the filter ever break, start it again from this sample.
  bool finite = std::isfinite(e.theta_rad) && std::isfinite(e.theta_dot_rad_s) &&
                std::isfinite(e.v_m_s) && std::isfinite(e.omega_rad_s) && std::isfinite(e.h_m) &&
                std::isfinite(e.x_m) && std::isfinite(e.y_m) && std::isfinite(e.gamma_rad) &&
                std::isfinite(e.s_m) && std::isfinite(e.roll_rad) && all_finite(e.covariance_diag);
  if (!finite) {
    const auto rejected = rejected_;
    reset();
    rejected_ = rejected;
    data::Imu safe = imu;
    safe.linear_acceleration_m_s2 = {0, 0, robot_.gravity_m_s2};
    initialize(safe);
    out_.header.stamp_ns = imu.header.stamp_ns;
    out_.theta_rad = 0;
    st = data::EstimateStatus::kInitializing | data::EstimateStatus::kDegraded;
  }
  e.status = st;
  e.rejected_inputs = rejected_;
  e.valid = true;
  return e;
}

}  // namespace ascento::estimator
