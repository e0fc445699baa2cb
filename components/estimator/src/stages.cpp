// The estimator's stages but the attitude (attitude.cpp): input checks, time gate, legs and
// contact, velocity, odometry.
#include "ascento/estimator/stages.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace ascento::estimator {

namespace {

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

// ---- input checks ----

bool imu_values_ok(const data::Imu& imu, const LimitParams& lim) noexcept {
  return all_finite(imu.angular_velocity_rad_s) && all_finite(imu.linear_acceleration_m_s2) &&
         max_abs(imu.angular_velocity_rad_s) <= lim.gyro_max_rad_s &&
         max_abs(imu.linear_acceleration_m_s2) <= lim.accel_max_m_s2;
}

bool wheel_values_ok(const data::WheelState& wh, const LimitParams& lim) noexcept {
  return all_finite(wh.velocity_rad_s) && all_finite(wh.position_rad) &&
         max_abs(wh.velocity_rad_s) <= lim.wheel_speed_max_rad_s;
}

// ---- time gate ----

TimeGate::TimeGate(const EstimatorParams& p) noexcept
    : period_s_(p.period_s),
      max_gap_s_(p.limits.max_gap_s),
      initializing_s_(p.initializing_s),
      dropout_hold_s_(p.dropout_hold_s) {}

void TimeGate::reset() noexcept {
  started_ = false;
  had_gap_ = gap_candidate_ = false;
}

void TimeGate::start(std::int64_t stamp_ns) noexcept {
  init_stamp_ = stamp_ns;
  last_stamp_ = stamp_ns;
  started_ = true;
}

TimeGate::Step TimeGate::admit(std::int64_t stamp_ns, bool imu_ok, bool imu_missing,
                               bool sample_missed) noexcept {
  Verdict verdict = Verdict::kNext;
  if (!started_) {
    if (imu_missing) return {Verdict::kIgnore, 0};  // nothing to predict from yet
    if (!imu_ok) return {Verdict::kReject, 0};
    start(stamp_ns);
    verdict = Verdict::kStart;
  }
  const auto max_gap_ns = static_cast<std::int64_t>(max_gap_s_ * 1e9);
  std::int64_t dt_ns = stamp_ns - last_stamp_;
  if (verdict == Verdict::kStart) {
    dt_ns = static_cast<std::int64_t>(period_s_ * 1e9);  // nothing before it: one period
  } else if (dt_ns <= 0) {
    // Time going backwards or a repeated stamp: a stream error, never an estimate.
    return {Verdict::kReject, 0};
  } else if (dt_ns > max_gap_ns) {
    // One sample far ahead is a corrupt stamp; a second one continuing from it means the stream
    // really resumed after a long silence: restart from there (keeping odometry and bias).
    const bool resumes = gap_candidate_ && stamp_ns > gap_candidate_stamp_ &&
                         stamp_ns - gap_candidate_stamp_ <= max_gap_ns && imu_ok;
    if (!resumes) {
      gap_candidate_ = true;
      gap_candidate_stamp_ = stamp_ns;
      return {Verdict::kReject, 0};
    }
    start(stamp_ns);
    had_gap_ = true;
    last_gap_stamp_ = stamp_ns;
    dt_ns = static_cast<std::int64_t>(period_s_ * 1e9);
    verdict = Verdict::kRestart;
  }
  gap_candidate_ = false;
  const double dt = static_cast<double>(dt_ns) * 1e-9;
  last_stamp_ = stamp_ns;
  if (dt > 1.5 * period_s_ || sample_missed || imu_missing) {
    had_gap_ = true;
    last_gap_stamp_ = stamp_ns;
  }
  return {verdict, dt};
}

bool TimeGate::initializing(std::int64_t stamp_ns) const noexcept {
  return stamp_ns - init_stamp_ < static_cast<std::int64_t>(initializing_s_ * 1e9);
}

bool TimeGate::imu_gap(std::int64_t stamp_ns) const noexcept {
  return had_gap_ && stamp_ns - last_gap_stamp_ < static_cast<std::int64_t>(dropout_hold_s_ * 1e9);
}

// ---- legs and contact ----

Legs::Legs(const model::RobotParams& robot, const EstimatorParams& p)
    : legs_(model::make_leg_kinematics(robot)),
      track_m_(robot.track_width_m),
      wheel_radius_m_(robot.wheel_radius_m),
      hip_noise_rad_(p.noise.hip_rad),
      hip_margin_rad_(p.limits.hip_margin_rad),
      add_knee_spring_(p.contact.add_knee_spring),
      // What the legs carry standing: everything but the wheels, whose weight goes straight down.
      standing_load_n_((robot.total_mass_kg - 2 * robot.wheel_mass_kg) * robot.gravity_m_s2) {
  reset();
}

void Legs::reset() noexcept {
  h_ = legs_.height_min();
  beta_ = 0;
  var_h_ = 1;
  hip_q_mean_ = legs_.hip_angle_min();
  hip_qd_mean_ = 0;
  shank_rate_ = {0, 0};
  load_ratio_ = 1;
}

bool Legs::accepts(const data::HipState& hip) const noexcept {
  bool ok =
      all_finite(hip.position_rad) && all_finite(hip.velocity_rad_s) && all_finite(hip.torque_nm);
  for (double q : hip.position_rad) {
    if (q < legs_.hip_angle_min() - hip_margin_rad_ || q > legs_.hip_angle_max() + hip_margin_rad_)
      ok = false;
  }
  return ok;
}

bool Legs::update(const data::HipState* hip, double dt) noexcept {
  if (hip != nullptr) {
    const double hl = legs_.height(hip->position_rad[0]);
    const double hr = legs_.height(hip->position_rad[1]);
    if (std::isfinite(hl) && std::isfinite(hr)) {
      h_ = 0.5 * (hl + hr);
      beta_ = std::atan2(hl - hr, track_m_);
      hip_q_mean_ = 0.5 * (hip->position_rad[0] + hip->position_rad[1]);
      hip_qd_mean_ = 0.5 * (hip->velocity_rad_s[0] + hip->velocity_rad_s[1]);
      const double dhdq = legs_.jacobian(hip_q_mean_).dh_dq;
      var_h_ = 0.5 * std::pow(dhdq * hip_noise_rad_, 2);
      double load = 0;
      for (int i = 0; i < 2; ++i) {
        const double q = hip->position_rad[static_cast<std::size_t>(i)];
        const auto jac_i = legs_.jacobian(q);
        shank_rate_[static_cast<std::size_t>(i)] =
            jac_i.valid ? hip->velocity_rad_s[static_cast<std::size_t>(i)] * (1 + jac_i.dknee_dq)
                        : 0.0;
        double tau = hip->torque_nm[static_cast<std::size_t>(i)];
        if (add_knee_spring_) tau += legs_.spring_hip_torque(q);
        const double force = legs_.vertical_force_from_hip_torque(q, tau);
        if (std::isfinite(force)) load += force;
      }
      load_ratio_ = load / standing_load_n_;
      return true;
    }
  }
  // Legs unknown: keep the last height, let its uncertainty grow (0.1 m/s of unseen motion),
  // and assume the legs hold still for the lever arm.
  var_h_ = std::min(var_h_ + 0.01 * dt, 1.0);
  hip_qd_mean_ = 0;
  shank_rate_ = {0, 0};
  return false;
}

LeverArm Legs::lever_arm(const std::array<double, 3>& imu_position_m) const noexcept {
  // d: axle -> IMU in the body frame; its heading-horizontal and vertical components move with
  // the tilt and the legs. Known from the gyro and the hip encoders, they let the accelerometer
  // be corrected for the pitching and driving motion and the wheel speed be moved to the IMU.
  const auto pose = legs_.pose(hip_q_mean_);
  const auto jac = legs_.jacobian(hip_q_mean_);
  const Vector3 wheel_b(pose.valid ? pose.wheel_w.x() : 0.0, 0.0,
                        pose.valid ? pose.wheel_w.y() : wheel_radius_m_ - h_);
  LeverArm arm;
  arm.d = Vector3(imu_position_m[0], imu_position_m[1], imu_position_m[2]) - wheel_b;
  arm.d_dot =
      jac.valid ? Vector3(-jac.dwheel_dq.x() * hip_qd_mean_, 0.0, -jac.dwheel_dq.y() * hip_qd_mean_)
                : Vector3::Zero();
  return arm;
}

void ContactDetector::reset() noexcept {
  p_contact_ = 1;
  evidence_ = 1;
  contact_ = true;
}

void ContactDetector::update(bool legs_ok, double load_ratio, double accel_norm,
                             double dt) noexcept {
  const auto& c = p_;
  const double p_acc =
      clamp01((accel_norm / g_ - c.freefall_low) / (c.freefall_high - c.freefall_low));
  double p_raw = p_acc;
  if (legs_ok) {
    const double p_load = clamp01((load_ratio - c.load_low) / (c.load_high - c.load_low));
    p_raw = 0.5 * (p_load + p_acc);
  }
  evidence_ = p_raw;
  const double alpha = dt / (c.tau_s + dt);
  p_contact_ += alpha * (p_raw - p_contact_);
  if (contact_ && p_contact_ < c.leave) contact_ = false;
  if (!contact_ && p_contact_ > c.enter) contact_ = true;
}

// ---- velocity and odometry ----

WheelSpeeds wheel_speeds(const data::WheelState& wh, double rate_y,
                         const std::array<double, 2>& shank_rate, double r,
                         double track_m) noexcept {
  // Each wheel turns relative to its shank, the shank relative to the body (the legs moving),
  // the body about the axle direction (body y) at rate_y: absolute spin = wheel rate + shank
  // rate + rate_y, and rolling without slip gives v_i = r (wheel_i + shank_i + rate_y); v is the
  // mean, omega = (v_right - v_left) / track. Leaving the shank out read a jump's extension
  // (the shanks turning at several rad/s) as 0.8 m/s of forward speed that was not there.
  const double v_l = r * (wh.velocity_rad_s[0] + shank_rate[0] + rate_y);
  const double v_r = r * (wh.velocity_rad_s[1] + shank_rate[1] + rate_y);
  WheelSpeeds s;
  s.v_m_s = 0.5 * (v_l + v_r);
  s.omega_rad_s = (v_r - v_l) / track_m;
  return s;
}

VelocityFilter::VelocityFilter(const EstimatorParams& p, double wheel_radius_m) noexcept
    : noise_(p.noise),
      slip_(p.slip),
      accel_clip_sigma_m_s_(p.saturation.accel_clip_velocity_sigma_m_s),
      wheel_radius_m_(wheel_radius_m) {}

void VelocityFilter::reset() noexcept {
  start();
  slip_time_ = 0;
}

void VelocityFilter::start() noexcept {
  w_ = 0;
  Pw_ = 1;
  kin_prev_ok_ = false;
}

VelocityFilter::Known VelocityFilter::known_acceleration(double kin_h, double kin_v,
                                                         bool wheels_usable, const Vector3& u,
                                                         const Vector3& rate, const Heading& hd,
                                                         double dt) noexcept {
  // The derivative of the kinematic IMU velocity (wheels + lever arm) and the centripetal
  // acceleration of turning (w * omega towards the inside). Without usable wheels it is unknown
  // and taken as zero.
  Known k;
  k.known = wheels_usable && kin_prev_ok_;
  if (k.known) {
    const Vector3 e_l = u.cross(hd.e_f);
    k.a = (kin_h - kin_h_prev_) / dt * hd.e_f + (kin_v - kin_v_prev_) / dt * u +
          w_ * u.dot(rate) * e_l;
  }
  kin_prev_ok_ = wheels_usable;
  kin_h_prev_ = kin_h;
  kin_v_prev_ = kin_v;
  return k;
}

void VelocityFilter::predict(double a_h, bool accel_clip, double dt) noexcept {
  w_ += a_h * dt;
  Pw_ += noise_.accel_process_m_s2 * noise_.accel_process_m_s2 * dt;
  if (accel_clip) {
    // What the clip hid may be more than the wheels' view of it (a hit on the body, not yet
    // in the wheel speed): the wheels re-anchor w rather than be taken for slipping.
    Pw_ += accel_clip_sigma_m_s_ * accel_clip_sigma_m_s_;
  }
}

VelocityFilter::Wheels VelocityFilter::correct(double w_meas, double omega_wheels,
                                               double omega_gyro, double dt) noexcept {
  const double r = wheel_radius_m_;
  const double R = 0.5 * std::pow(r * noise_.wheel_rad_s, 2) + std::pow(r * noise_.gyro_rad_s, 2);
  const double innovation = w_meas - w_;
  const double S = Pw_ + R;
  const bool slip = (std::abs(innovation) > slip_.gate_sigma * std::sqrt(S) &&
                     std::abs(innovation) > slip_.gate_min_m_s) ||
                    std::abs(omega_wheels - omega_gyro) > slip_.yaw_gate_rad_s;
  if (!slip) {
    const double K = Pw_ / S;
    w_ += K * innovation;
    Pw_ = (1 - K) * Pw_;
    slip_time_ = 0;
    return Wheels::kUsed;
  }
  slip_time_ += dt;
  if (slip_time_ > slip_.max_duration_s) {
    // A disagreement this long is more likely an inertial drift than slip: trust the wheels.
    w_ = w_meas;
    Pw_ = R;
    slip_time_ = 0;
  }
  return Wheels::kSlip;
}

void Odometry::reset() noexcept {
  x_ = y_ = gamma_ = s_ = 0;
  P_.setZero();
}

void Odometry::update(double v, double omega, double var_v, double var_omega, double dt) noexcept {
  // Midpoint heading, covariance of (x, y, gamma) driven by the v and omega variances.
  const double gm = gamma_ + 0.5 * omega * dt;
  const double cg = std::cos(gm), sg = std::sin(gm);
  Eigen::Matrix3d Fo = Eigen::Matrix3d::Identity();
  Fo(0, 2) = -v * sg * dt;
  Fo(1, 2) = v * cg * dt;
  Eigen::Matrix<double, 3, 2> Go;
  Go << cg * dt, 0, sg * dt, 0, 0, dt;
  P_ = Fo * P_ * Fo.transpose() +
       Go * Eigen::Vector2d(var_v, var_omega).asDiagonal() * Go.transpose();
  x_ += v * cg * dt;
  y_ += v * sg * dt;
  gamma_ = std::remainder(gamma_ + omega * dt, 2 * M_PI);
  s_ += v * dt;
}

}  // namespace ascento::estimator
