#include "ascento/estimator/estimator.hpp"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>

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
    : robot_(robot), p_(params), legs_(model::make_leg_kinematics(robot)) {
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
  still_time_ = 0;
  resting_ = RestingPosition::kNone;
  rejected_pending_ = false;
  rejected_ = rejected;
  out_ = Estimate{};
}

void Estimator::initialize(const ImuSample& imu) noexcept {
  const Vector3 f(imu.accel_m_s2[0], imu.accel_m_s2[1], imu.accel_m_s2[2]);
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
  init_stamp_ = imu.stamp_ns;
  last_stamp_ = imu.stamp_ns;
  started_ = true;
}

void Estimator::predict_attitude(const Vector3& gyro, double dt) noexcept {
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

bool Estimator::in_region(RestingPosition r, double theta, double roll, double h) const noexcept {
  const auto& q = p_.resting;
  const double m = q.hysteresis_rad;
  const bool upright_roll = std::abs(roll) < q.sideways_roll_rad + m;
  // On the back, laying and sitting differ by what touches the floor: far back with the legs
  // retracted the wheels are in the air (laying); with the legs extended they reach the floor
  // (sitting), at nearly the same tilt in this linkage (sim/README.md, "Resting positions").
  const bool legs_short = h < q.laying_max_height_m + q.hysteresis_m;
  const bool legs_long = h > q.laying_max_height_m - q.hysteresis_m;
  switch (r) {
    case RestingPosition::kSideways:
      return std::abs(roll) > q.sideways_roll_rad - m;
    case RestingPosition::kPlanking:
      return upright_roll && theta > q.planking_theta_rad - m;
    case RestingPosition::kLaying:
      return upright_roll && theta < q.laying_theta_rad + m && legs_short;
    case RestingPosition::kSitting:
      return upright_roll && theta < q.sitting_theta_rad + m &&
             (theta > q.laying_theta_rad - m || legs_long);
    case RestingPosition::kNone:
      return true;
  }
  return false;
}

void Estimator::update_resting(double rate, double dt) noexcept {
  const auto& q = p_.resting;
  const double theta = out_.theta_rad, roll = out_.roll_rad;
  still_time_ = rate < q.still_rate_rad_s ? still_time_ + dt : 0.0;
  if (resting_ != RestingPosition::kNone) {
    if (rate > q.leave_rate_rad_s || !in_region(resting_, theta, roll, h_)) {
      resting_ = RestingPosition::kNone;
    }
    return;
  }
  RestingPosition candidate = RestingPosition::kNone;
  if (std::abs(roll) > q.sideways_roll_rad) {
    candidate = RestingPosition::kSideways;
  } else if (theta > q.planking_theta_rad) {
    candidate = RestingPosition::kPlanking;
  } else if (theta < q.laying_theta_rad && h_ < q.laying_max_height_m) {
    candidate = RestingPosition::kLaying;
  } else if (theta < q.sitting_theta_rad) {
    candidate = RestingPosition::kSitting;
  }
  if (candidate != RestingPosition::kNone && still_time_ >= q.dwell_s) resting_ = candidate;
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
  const ImuSample& imu = in.imu;
  const auto& lim = p_.limits;

  const bool imu_ok = !imu.missing && all_finite(imu.gyro_rad_s) && all_finite(imu.accel_m_s2) &&
                      max_abs(imu.gyro_rad_s) <= lim.gyro_max_rad_s &&
                      max_abs(imu.accel_m_s2) <= lim.accel_max_m_s2;

  // ---- time ----
  bool first = false;
  if (!started_) {
    if (imu.missing) return e;  // nothing to predict from yet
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
  std::int64_t dt_ns = imu.stamp_ns - last_stamp_;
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
    const bool resumes = gap_candidate_ && imu.stamp_ns > gap_candidate_stamp_ &&
                         imu.stamp_ns - gap_candidate_stamp_ <= max_gap_ns && imu_ok;
    if (!resumes) {
      gap_candidate_ = true;
      gap_candidate_stamp_ = imu.stamp_ns;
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
    last_gap_stamp_ = imu.stamp_ns;
    dt_ns = static_cast<std::int64_t>(p_.period_s * 1e9);
  }
  gap_candidate_ = false;
  const double dt = static_cast<double>(dt_ns) * 1e-9;
  last_stamp_ = imu.stamp_ns;
  e.stamp_ns = imu.stamp_ns;

  if (dt > 1.5 * p_.period_s || (imu.status & kImuSampleMissed) || imu.missing) {
    had_gap_ = true;
    last_gap_stamp_ = imu.stamp_ns;
  }
  if (!imu_ok && !imu.missing) {
    ++rejected_;
    rejected_now = true;
  }
  // A malformed or missing sample is replaced by the last good rates; the accelerometer is not
  // used then.
  const Vector3 gyro =
      imu_ok ? Vector3(imu.gyro_rad_s[0], imu.gyro_rad_s[1], imu.gyro_rad_s[2]) : last_gyro_;
  const Vector3 f = imu_ok ? Vector3(imu.accel_m_s2[0], imu.accel_m_s2[1], imu.accel_m_s2[2])
                           : Vector3(u_ * robot_.gravity_m_s2);
  if (imu_ok) last_gyro_ = gyro;

  predict_attitude(gyro, dt);

  // ---- legs ----
  const HipSample& hip = in.hip;
  bool hip_ok = false;
  if (in.has_hip && hip.online) {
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
      last_hip_stamp_ = imu.stamp_ns;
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
  const WheelSample& wh = in.wheel;
  bool wheel_ok = false;
  if (in.has_wheel && wh.online) {
    wheel_ok = all_finite(wh.velocity_rad_s) && all_finite(wh.position_rad) &&
               max_abs(wh.velocity_rad_s) <= lim.wheel_speed_max_rad_s;
    if (!wheel_ok && in.wheel_new) {
      ++rejected_;
      rejected_now = true;
    }
  }
  if (wheel_ok) {
    e.wheel_velocity_rad_s = wh.velocity_rad_s;
    last_wheel_stamp_ = imu.stamp_ns;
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
  if (imu_ok) {
    const double alpha = dt / (p_.noise.accel_comp_tau_s + dt);
    if (!lp_started_) {
      f_lp_ = f;
      a_lp_ = a_known;
      u_lp_ = u_;
      lp_started_ = true;
    }
    f_lp_ += alpha * (f - f_lp_);
    a_lp_ += alpha * (a_known - a_lp_);
    u_lp_ += alpha * (u_ - u_lp_);
    const Vector3 z = f_lp_ - a_lp_;
    const double dev = std::abs(z.norm() - g * u_lp_.norm());
    if (dev < p_.noise.accel_gate_m_s2 && std::abs(f.norm() - g) < 0.5 * g) {
      // What the compensation leaves over shows as |z| != g: trust it less the more there is.
      update_gravity(z + g * (u_ - u_lp_),
                     std::sqrt(p_.noise.accel_m_s2 * p_.noise.accel_m_s2 + 4.0 * dev * dev));
    }
  }

  // ---- velocity ----
  const Vector3 rate_post = gyro - bias_;
  const double a_h = imu_ok && heading_defined ? f.dot(e_f) : 0.0;
  w_ += a_h * dt;
  Pw_ += p_.noise.accel_process_m_s2 * p_.noise.accel_process_m_s2 * dt;
  bool slip = false;
  if (wheels_usable) {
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
      update_yaw_rate(gyro, omega_wheels);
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
  e.covariance_diag[kCovTheta] = (Jt * P_.topLeftCorner<3, 3>() * Jt.transpose())(0, 0);
  e.covariance_diag[kCovThetaDot] = var_gyro + P_(4, 4);
  e.covariance_diag[kCovV] = var_v;
  e.covariance_diag[kCovOmega] = var_omega;
  e.covariance_diag[kCovH] = var_h_;
  e.covariance_diag[kCovX] = P_odo_(0, 0);
  e.covariance_diag[kCovY] = P_odo_(1, 1);
  e.covariance_diag[kCovGamma] = P_odo_(2, 2);
  e.contact_probability = contact_p_;
  e.ground_contact = contact_;
  e.gyro_bias_rad_s = {bias_.x(), bias_.y(), bias_.z()};

  update_resting(rate_out.norm(), dt);
  e.resting_position = resting_;

  // ---- status ----
  std::uint16_t st = 0;
  const auto ns = [](double s) { return static_cast<std::int64_t>(s * 1e9); };
  if (imu.stamp_ns - init_stamp_ < ns(p_.initializing_s)) st |= kStatusInitializing;
  const bool imu_gap = had_gap_ && imu.stamp_ns - last_gap_stamp_ < ns(p_.dropout_hold_s);
  if (imu_gap || !imu_ok) st |= kStatusImuDropout;
  if (!wheel_ok) st |= kStatusWheelDropout;
  if (!hip_ok) st |= kStatusHipDropout;
  if (slip) st |= kStatusWheelSlip;
  if (!contact_) st |= kStatusNoContact;
  if (rejected_now) st |= kStatusInputRejected;
  const bool wheel_stale =
      !wheel_seen_ || imu.stamp_ns - last_wheel_stamp_ > ns(p_.input_timeout_s);
  const bool hip_stale = !hip_seen_ || imu.stamp_ns - last_hip_stamp_ > ns(p_.input_timeout_s);
  if (imu_gap || !imu_ok || wheel_stale || hip_stale ||
      e.covariance_diag[kCovTheta] > p_.degraded_theta_sigma_rad * p_.degraded_theta_sigma_rad) {
    st |= kStatusDegraded;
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
    ImuSample safe = imu;
    safe.accel_m_s2 = {0, 0, robot_.gravity_m_s2};
    initialize(safe);
    out_.stamp_ns = imu.stamp_ns;
    out_.theta_rad = 0;
    st = kStatusInitializing | kStatusDegraded;
  }
  e.status = st;
  e.rejected_inputs = rejected_;
  e.valid = true;
  return e;
}

}  // namespace ascento::estimator
