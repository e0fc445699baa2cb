// The attitude stage: EKF on [u, b], the tilt from the accelerometer and the gyro saturation
// handling (the reasons are in the README, "Saturation").
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>

#include "ascento/estimator/stages.hpp"

namespace ascento::estimator {

namespace {

Matrix3 skew(const Vector3& v) noexcept {
  Matrix3 m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

// Chi-square gate for the 3-D accelerometer innovation (p = 0.001).
constexpr double kGravityGateChi2 = 16.3;

}  // namespace

std::array<bool, 3> clipped_axes(const Vector3& value, bool flagged, double range,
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

ImuClip detect_clipping(const Vector3& gyro, const Vector3& f, std::uint16_t status,
                        const SaturationParams& sp) noexcept {
  ImuClip clip;
  clip.gyro = clipped_axes(gyro, (status & data::ImuStatus::kGyroSaturated) != 0,
                           sp.gyro_range_rad_s, sp.range_margin_rad_s);
  clip.gyro_any = clip.gyro[0] || clip.gyro[1] || clip.gyro[2];
  clip.accel = clipped_axes(f, (status & data::ImuStatus::kAccelSaturated) != 0,
                            sp.accel_range_m_s2, sp.accel_range_margin_m_s2);
  clip.accel_any = clip.accel[0] || clip.accel[1] || clip.accel[2];
  return clip;
}

Heading heading(const Vector3& u, const Vector3& rate, const LeverArm& arm) noexcept {
  Heading hd;
  hd.u_dot = u.cross(rate);
  const Vector3 n = Vector3::UnitY().cross(u);
  hd.defined = n.norm() > 0.2;  // not lying on the side
  hd.e_f = hd.defined ? Vector3(n / n.norm()) : Vector3::UnitX();
  if (hd.defined) {
    const Vector3 n_dot = Vector3::UnitY().cross(hd.u_dot);
    hd.e_f_dot = (n_dot - hd.e_f * hd.e_f.dot(n_dot)) / n.norm();
  }
  hd.lever_h = arm.d_dot.dot(hd.e_f) + arm.d.dot(hd.e_f_dot);
  hd.lever_v = arm.d_dot.dot(u) + arm.d.dot(hd.u_dot);
  return hd;
}

AttitudeFilter::AttitudeFilter(const EstimatorParams& p, double gravity_m_s2,
                               double wheel_radius_m) noexcept
    : noise_(p.noise),
      sat_(p.saturation),
      period_s_(p.period_s),
      g_(gravity_m_s2),
      wheel_radius_m_(wheel_radius_m) {
  reset();
}

void AttitudeFilter::reset() noexcept {
  u_ = Vector3::UnitZ();
  bias_.setZero();
  P_.setIdentity();
  since_clip_s_ = std::numeric_limits<double>::infinity();
  recovering_ = false;
  known_accel_s_ = 0;
  lp_started_ = false;
}

void AttitudeFilter::initialize(const Vector3& f) noexcept {
  const double g = g_;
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
  const double sb = noise_.gyro_bias_initial_rad_s;
  P_.bottomRightCorner<3, 3>() = Matrix3::Identity() * sb * sb;
}

void AttitudeFilter::restart(const Vector3& f) noexcept {
  const Vector3 bias = bias_;
  const Eigen::Matrix3d Pb = P_.bottomRightCorner<3, 3>();
  initialize(f);
  bias_ = bias;
  P_.bottomRightCorner<3, 3>() = Pb;
}

void AttitudeFilter::predict(const Vector3& gyro, double dt, const ImuClip* sat) noexcept {
  // A world-fixed vector seen from the body turns against the body's rate: du/dt = u x (w - b).
  const Vector3 rate = gyro - bias_;
  const double angle = rate.norm() * dt;
  Matrix3 rot = Matrix3::Identity();
  if (angle > 1e-12) rot = Eigen::AngleAxisd(-angle, rate / rate.norm()).toRotationMatrix();
  const Vector3 u_prev = u_;
  u_ = rot * u_;
  Matrix6 F = Matrix6::Identity();
  F.topLeftCorner<3, 3>() = rot;
  F.topRightCorner<3, 3>() = -dt * skew(u_prev);
  // Gyro white noise of density N (rad/s/sqrt(Hz)) moves u perpendicular to itself; the tiny
  // isotropic term keeps P positive definite along u.
  const double n2 = noise_.gyro_rad_s * noise_.gyro_rad_s * period_s_;
  const Matrix3 su = skew(u_prev);
  Matrix6 Q = Matrix6::Zero();
  Q.topLeftCorner<3, 3>() = su * su.transpose() * n2 * dt + Matrix3::Identity() * 1e-12 * dt;
  const double bw = noise_.gyro_bias_walk_rad_s2;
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

double AttitudeFilter::substitute_pitch_rate(Vector3& gyro, const Vector3& f,
                                             const data::WheelState& wh,
                                             const std::array<double, 2>& shank_rate,
                                             const LeverArm& arm, double w, double var_w_filter,
                                             double dt) const noexcept {
  // Rolling without slip ties the pitch rate to the IMU's horizontal velocity w:
  //   w = r (mean wheel rate relative to the body + rate_y) + lever(rate),
  // the wheel rate relative to the body being the encoders' (relative to the shanks) plus the
  // shanks' own rate (wheel_speeds),
  // the lever arm velocity of the IMU about the axle being linear in the body rate. w itself is
  // predicted from the accelerometer (the velocity filter without its wheel update), so
  //   rate_y = (w - r wheel - lever(rate with rate_y = 0)) / (r + dlever/drate_y).
  // The denominator is about the IMU's height above the floor: an error in w of 1 cm/s is a rate
  // error of under 2 cm/s per 0.6 m, where the clip drops everything beyond full scale.
  const Vector3 n = Vector3::UnitY().cross(u_);
  if (n.norm() <= 0.2) return 0;  // lying on the side: no heading, no forward velocity
  const Vector3 e_f = n / n.norm();
  const Vector3& d = arm.d;
  const Vector3& d_dot = arm.d_dot;
  const auto lever = [&](const Vector3& rate) {
    const Vector3 n_dot = Vector3::UnitY().cross(u_.cross(rate));
    const Vector3 e_f_dot = (n_dot - e_f * e_f.dot(n_dot)) / n.norm();
    return d_dot.dot(e_f) + d.dot(e_f_dot);
  };
  Vector3 rate = gyro - bias_;
  rate.y() = 0;
  const double l0 = lever(rate);
  const double dl = lever(rate + Vector3::UnitY()) - l0;
  const double r = wheel_radius_m_;
  const double denom = r + dl;
  if (std::abs(denom) < 0.5 * r) return 0;  // ill-conditioned (the IMU near the axle's height)
  const double w_pred = w + f.dot(e_f) * dt;
  const double wheel =
      0.5 * (wh.velocity_rad_s[0] + wh.velocity_rad_s[1] + shank_rate[0] + shank_rate[1]);
  double rate_y = (w_pred - r * wheel - l0) / denom;
  // The clip is information too: the true reading is beyond full scale, in its direction.
  const double at_clip = gyro.y() - bias_.y();
  rate_y = gyro.y() > 0 ? std::max(rate_y, at_clip) : std::min(rate_y, at_clip);
  gyro.y() = rate_y + bias_.y();
  const double var_w = var_w_filter + noise_.accel_process_m_s2 * noise_.accel_process_m_s2 * dt +
                       0.5 * std::pow(r * noise_.wheel_rad_s, 2);
  return var_w / (denom * denom);
}

void AttitudeFilter::note_clip(ImuClip& clip, double dt) noexcept {
  if (clip.gyro_any) {
    for (int i = 0; i < 3; ++i) {
      const auto k = static_cast<std::size_t>(i);
      if (!clip.gyro[k]) continue;
      clip.walk_rad_sqrt_s[k] =
          clip.substituted[k] ? sat_.wheel_tilt_walk_rad_sqrt_s : sat_.held_tilt_walk_rad_sqrt_s;
    }
  }
  if (clip.gyro_any || clip.accel_any) {
    since_clip_s_ = 0;
    recovering_ = true;
  } else if (since_clip_s_ < sat_.tilt_resume_s) {
    since_clip_s_ += dt;
  }
}

void AttitudeFilter::note_known_acceleration(bool known, double dt) noexcept {
  if (recovering_) known_accel_s_ = known ? known_accel_s_ + dt : 0.0;
}

Vector3 AttitudeFilter::measure_tilt(const Vector3& f, const Vector3& a_known, const ImuClip& clip,
                                     bool imu_ok, double dt, bool legs_fast) noexcept {
  // f = g u + a holds sample by sample, but a differentiated velocity is noisy. The same
  // first-order low-pass on f, on the known a and on u keeps the relation exact between the
  // filtered signals (linear, all in the body frame) while the noise averages out; the innovation
  // of the filtered relation then corrects the current state.
  // Not gated on the contact estimate: free fall fails the length tests by itself, and a robot
  // lying unloaded on the floor (no contact evidence from the legs) still needs its tilt.
  const double g = g_;
  // A clipped accelerometer axis lost an acceleration of unknown size. The low-pass below would
  // remember the loss for several time constants as a tilt error, the velocity prediction for
  // good: the clipped components are replaced by their prediction g u + a_known (which holds the
  // wheels' view of the acceleration), so the sample adds nothing there.
  Vector3 f_used = f;
  if (clip.accel_any) {
    const Vector3 predicted = g * u_ + a_known;
    for (int i = 0; i < 3; ++i) {
      if (clip.accel[static_cast<std::size_t>(i)]) f_used(i) = predicted(i);
    }
  }
  if (imu_ok) {
    const double alpha = dt / (noise_.accel_comp_tau_s + dt);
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
  if (imu_ok && !clip.accel_any) {  // f_used is f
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
    const bool resumed = since_clip_s_ >= sat_.tilt_resume_s &&
                         (!recovering_ || known_accel_s_ >= sat_.tilt_resume_s);
    // Fast legs: the compensation's lever-arm acceleration is a derivative of the hip rates
    // through the rigid linkage, while the tyres compress and the links flex; in a jump's
    // extension its error has the length test's size (about 0.3 m/s^2, 2 deg of tilt over 0.3 s
    // when used) but not its look. The gyro carries the tilt through (a few tenths of a second).
    if (!clip.gyro_any && resumed && !legs_fast && dev < noise_.accel_gate_m_s2 &&
        std::abs(f.norm() - g) < 0.5 * g) {
      // What the compensation leaves over shows as |z| != g: trust it less the more there is.
      update_gravity(z + g * (u_ - u_lp_),
                     std::sqrt(noise_.accel_m_s2 * noise_.accel_m_s2 + 4.0 * dev * dev));
    }
  }
  return f_used;
}

void AttitudeFilter::update_gravity(const Vector3& z, double sigma) noexcept {
  const double g = g_;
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
  Matrix6 IKH = Matrix6::Identity();
  IKH.leftCols<3>() -= g * K;
  P_ = IKH * P_;
  P_ = 0.5 * (P_ + P_.transpose()).eval();
  u_.normalize();
}

void AttitudeFilter::update_yaw_rate(const Vector3& gyro, double omega_wheels) noexcept {
  // The world yaw rate seen by the gyro is u . (w - b); the wheels measure it directly. This is
  // what makes the bias about the vertical observable (gravity says nothing about it).
  const Vector3 rate = gyro - bias_;
  Eigen::Matrix<double, 1, 6> H;
  H << rate.transpose(), -u_.transpose();
  const double r = noise_.yaw_rate_rad_s * noise_.yaw_rate_rad_s;
  const double S = (H * P_ * H.transpose())(0, 0) + r;
  const Eigen::Matrix<double, 6, 1> K = P_ * H.transpose() / S;
  const double innovation = omega_wheels - u_.dot(rate);
  const Eigen::Matrix<double, 6, 1> dx = K * innovation;
  u_ += dx.head<3>();
  u_lp_ += dx.head<3>();
  bias_ += dx.tail<3>();
  P_ = (Matrix6::Identity() - K * H) * P_;
  P_ = 0.5 * (P_ + P_.transpose()).eval();
  u_.normalize();
}

AttitudeFilter::Angles AttitudeFilter::angles(const Vector3& gyro) const noexcept {
  Angles a;
  a.rate = gyro - bias_;
  const Vector3 ud = u_.cross(a.rate);
  const double sag = u_.x() * u_.x() + u_.z() * u_.z();
  a.theta_rad = std::atan2(-u_.x(), u_.z());
  if (a.theta_rad == -M_PI) a.theta_rad = M_PI;
  a.roll_rad = std::asin(std::clamp(u_.y(), -1.0, 1.0));
  a.theta_dot_rad_s = sag > 0.04 ? (-ud.x() * u_.z() + u_.x() * ud.z()) / sag : a.rate.y();
  a.omega_rad_s = u_.dot(a.rate);
  return a;
}

double AttitudeFilter::theta_variance() const noexcept {
  const double sag = u_.x() * u_.x() + u_.z() * u_.z();
  Eigen::RowVector3d Jt(sag > 1e-9 ? -u_.z() / sag : 0.0, 0.0, sag > 1e-9 ? u_.x() / sag : 0.0);
  return (Jt * P_.topLeftCorner<3, 3>() * Jt.transpose())(0, 0);
}

void AttitudeFilter::end_recovery(bool clipped_now, double var_theta, double bound) noexcept {
  // Recovered from a clip once the tilt is as certain as DEGRADED asks.
  if (recovering_ && !clipped_now && var_theta < bound) recovering_ = false;
}

}  // namespace ascento::estimator
