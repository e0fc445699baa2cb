#include "ascento/estimator/estimator.hpp"

#include <cmath>

namespace ascento::estimator {

namespace {

template <std::size_t N>
bool all_finite(const std::array<double, N>& a) noexcept {
  for (double x : a) {
    if (!std::isfinite(x)) return false;
  }
  return true;
}

}  // namespace

struct Estimator::Step {
  double dt = 0;
  bool imu_ok = false, hip_ok = false, wheel_ok = false;
  bool rejected_now = false;          // INPUT_REJECTED on this estimate
  Vector3 gyro_in = Vector3::Zero();  // the reading, or the last good one
  Vector3 f = Vector3::Zero();        // specific force, or g u without a good sample
  Vector3 gyro = Vector3::Zero();     // gyro_in with a substituted pitch rate
  ImuClip clip;
  LeverArm arm;
  Heading hd;
  WheelSpeeds speeds;  // zero without a good wheel sample
  bool wheels_usable = false;
  Vector3 f_used = Vector3::Zero();  // f with clipped axes replaced by their prediction
  bool slip = false;
};

Estimator::Estimator(const model::RobotParams& robot, const EstimatorParams& params)
    : robot_(robot),
      p_(params),
      time_(params),
      legs_(robot, params),
      contact_(params.contact, robot.gravity_m_s2),
      attitude_(params, robot.gravity_m_s2, robot.wheel_radius_m),
      velocity_(params, robot.wheel_radius_m),
      resting_(params.resting) {
  reset();
}

void Estimator::reset() noexcept {
  const auto rejected = rejected_;
  time_.reset();
  attitude_.reset();
  last_gyro_.setZero();
  last_imu_stamp_ = -1;
  imu_repeats_ = 0;
  steps_without_imu_ = 0;
  velocity_.reset();
  odometry_.reset();
  legs_.reset();
  hip_seen_ = wheel_seen_ = false;
  contact_.reset();
  resting_.reset();
  rejected_pending_ = false;
  rejected_ = rejected;
  out_ = Estimate{};
}

const Estimate& Estimator::update(const FusedInput& in) noexcept {
  out_.valid = false;
  Step s;
  s.rejected_now = rejected_pending_;
  rejected_pending_ = false;
  if (in.rejected > 0) {
    rejected_ += in.rejected;
    s.rejected_now = true;
  }
  s.imu_ok = !in.imu_missing && imu_values_ok(in.imu, p_.limits) && !imu_frozen(in);
  if (!pass_time_gate(in, s)) return out_;
  read_imu(in.imu, s);
  legs_and_contact(in, s);
  attitude(in, s);
  velocity(s);
  write_outputs(s);
  out_.resting_position = resting_.update(out_.theta_rad, out_.roll_rad, legs_.h_m(),
                                          (s.gyro - attitude_.bias()).norm(), s.dt);
  finish(in.imu, status(in, s));
  // Dead reckoning beyond a short gap is not published: no controller balances on it, and the
  // supervisor counts the step as one without an estimate.
  steps_without_imu_ = s.imu_ok ? 0 : steps_without_imu_ + 1;
  if (steps_without_imu_ > p_.limits.imu_predict_steps) out_.valid = false;
  return out_;
}

// A live IMU never repeats all six channels bit for bit (its noise alone is hundreds of counts
// of its resolution): a sample equal to the one before, limits.imu_frozen_repeats times in a row,
// comes from a sensor or a bridge that hangs. Those samples are refused like malformed ones (the
// filter predicts, IMU_DROPOUT is set) until the values move again. A repeated stamp is the same
// sample again, not a repeat.
bool Estimator::imu_frozen(const FusedInput& in) noexcept {
  if (in.imu_missing || in.imu.header.stamp_ns == last_imu_stamp_) return false;
  const auto& g = in.imu.angular_velocity_rad_s;
  const auto& a = in.imu.linear_acceleration_m_s2;
  const std::array<double, 6> v{g[0], g[1], g[2], a[0], a[1], a[2]};
  imu_repeats_ = last_imu_stamp_ >= 0 && v == last_imu_values_ ? imu_repeats_ + 1 : 0;
  last_imu_values_ = v;
  last_imu_stamp_ = in.imu.header.stamp_ns;
  return p_.limits.imu_frozen_repeats > 0 && imu_repeats_ >= p_.limits.imu_frozen_repeats;
}

void Estimator::count_rejected(Step& s) noexcept {
  ++rejected_;
  s.rejected_now = true;
}

void Estimator::start_filters(const data::Imu& imu) noexcept {
  attitude_.initialize(Vector3(imu.linear_acceleration_m_s2[0], imu.linear_acceleration_m_s2[1],
                               imu.linear_acceleration_m_s2[2]));
  velocity_.start();
}

bool Estimator::pass_time_gate(const FusedInput& in, Step& s) noexcept {
  const data::Imu& imu = in.imu;
  const auto step = time_.admit(imu.header.stamp_ns, s.imu_ok, in.imu_missing,
                                (imu.status & data::ImuStatus::kSampleMissed) != 0);
  switch (step.verdict) {
    case TimeGate::Verdict::kIgnore:
      return false;
    case TimeGate::Verdict::kReject:
      ++rejected_;
      rejected_pending_ = true;
      out_.rejected_inputs = rejected_;
      return false;
    case TimeGate::Verdict::kStart:
      start_filters(imu);
      break;
    case TimeGate::Verdict::kRestart:
      // The stream resumed after a long silence: the tilt and velocity start again, the bias
      // (and the odometry) are kept.
      attitude_.restart(Vector3(imu.linear_acceleration_m_s2[0], imu.linear_acceleration_m_s2[1],
                                imu.linear_acceleration_m_s2[2]));
      velocity_.start();
      break;
    case TimeGate::Verdict::kNext:
      break;
  }
  s.dt = step.dt_s;
  out_.header.stamp_ns = imu.header.stamp_ns;
  if (!s.imu_ok && !in.imu_missing) count_rejected(s);
  return true;
}

void Estimator::read_imu(const data::Imu& imu, Step& s) const noexcept {
  // A malformed or missing sample is replaced by the last good rates; the accelerometer is not
  // used then.
  s.gyro_in = s.imu_ok ? Vector3(imu.angular_velocity_rad_s[0], imu.angular_velocity_rad_s[1],
                                 imu.angular_velocity_rad_s[2])
                       : last_gyro_;
  s.f = s.imu_ok ? Vector3(imu.linear_acceleration_m_s2[0], imu.linear_acceleration_m_s2[1],
                           imu.linear_acceleration_m_s2[2])
                 : Vector3(attitude_.u() * robot_.gravity_m_s2);
}

void Estimator::legs_and_contact(const FusedInput& in, Step& s) noexcept {
  const data::HipState& hip = in.hip;
  if (in.has_hip && drives_online(hip.drive_state)) {
    s.hip_ok = legs_.accepts(hip);
    if (!s.hip_ok && in.hip_new) count_rejected(s);
  }
  s.hip_ok = legs_.update(s.hip_ok ? &hip : nullptr, s.dt);
  if (s.hip_ok) {
    out_.hip_position_rad = hip.position_rad;
    out_.hip_velocity_rad_s = hip.velocity_rad_s;
    out_.hip_torque_nm = hip.torque_nm;
    last_hip_stamp_ = in.imu.header.stamp_ns;
    hip_seen_ = true;
  }

  const data::WheelState& wh = in.wheel;
  if (in.has_wheel && drives_online(wh.drive_state)) {
    s.wheel_ok = wheel_values_ok(wh, p_.limits);
    if (!s.wheel_ok && in.wheel_new) count_rejected(s);
  }
  if (s.wheel_ok) {
    out_.wheel_velocity_rad_s = wh.velocity_rad_s;
    last_wheel_stamp_ = in.imu.header.stamp_ns;
    wheel_seen_ = true;
  }

  contact_.update(s.hip_ok, legs_.load_ratio(), s.imu_ok ? s.f.norm() : robot_.gravity_m_s2, s.dt);
  s.arm = legs_.lever_arm(p_.imu_position_m);
}

void Estimator::attitude(const FusedInput& in, Step& s) noexcept {
  if (s.imu_ok) s.clip = detect_clipping(s.gyro_in, s.f, in.imu.status, p_.saturation);
  s.gyro = s.gyro_in;
  // The substitute needs the accelerometer's velocity: not from a clipped sample.
  if (s.clip.gyro_any && s.clip.gyro[1] && !s.clip.accel_any && s.wheel_ok && in.wheel_new &&
      contact_.on_ground() && !velocity_.slipping()) {
    s.clip.var_pitch_rate = attitude_.substitute_pitch_rate(
        s.gyro, s.f, in.wheel, legs_.shank_rates(), s.arm, velocity_.w(), velocity_.var_w(), s.dt);
    if (s.clip.var_pitch_rate > 0) s.clip.substituted[1] = true;
  }
  attitude_.note_clip(s.clip, s.dt);
  if (s.imu_ok) last_gyro_ = s.gyro;

  attitude_.predict(s.gyro, s.dt, s.clip.gyro_any ? &s.clip : nullptr);

  const Vector3 rate = s.gyro - attitude_.bias();
  s.hd = heading(attitude_.u(), rate, s.arm);
  if (s.wheel_ok) {
    s.speeds = wheel_speeds(in.wheel, rate.y(), legs_.shank_rates(), robot_.wheel_radius_m,
                            robot_.track_width_m);
  }
  // The smoothed contact flag lags by a few ms; the wheels of a robot whose sensors say "flight"
  // right now are kept out at once (they spin up freely as soon as the load is gone).
  s.wheels_usable = s.wheel_ok && in.wheel_new && contact_.on_ground() && s.hd.defined;
  // The known IMU acceleration (wheels and lever arm) compensates the accelerometer's tilt.
  const auto known = velocity_.known_acceleration(s.speeds.v_m_s + s.hd.lever_h, s.hd.lever_v,
                                                  s.wheels_usable, attitude_.u(), rate, s.hd, s.dt);
  attitude_.note_known_acceleration(known.known, s.dt);
  const bool legs_fast = s.arm.d_dot.norm() > p_.noise.accel_gate_leg_speed_m_s;
  s.f_used = attitude_.measure_tilt(s.f, known.a, s.clip, s.imu_ok, s.dt, legs_fast);
}

void Estimator::velocity(Step& s) noexcept {
  const double a_h = s.imu_ok && s.hd.defined ? s.f_used.dot(s.hd.e_f) : 0.0;
  velocity_.predict(a_h, s.clip.accel_any, s.dt);
  if (s.clip.gyro[1]) {
    // The wheels' ground speed needs the pitch rate: substituted, it was derived from this
    // velocity (no information left); held at the clip, it is wrong. Predict only.
  } else if (s.wheels_usable) {
    const Vector3 rate_post = s.gyro - attitude_.bias();
    const double omega_gyro = attitude_.u().dot(rate_post);
    s.slip = velocity_.correct(s.speeds.v_m_s + s.hd.lever_h, s.speeds.omega_rad_s, omega_gyro,
                               s.dt) == VelocityFilter::Wheels::kSlip;
    if (!s.slip && !s.clip.gyro_any) attitude_.update_yaw_rate(s.gyro, s.speeds.omega_rad_s);
  } else {
    velocity_.no_wheels();
  }
}

void Estimator::write_outputs(const Step& s) noexcept {
  Estimate& e = out_;
  const auto a = attitude_.angles(s.gyro);
  e.theta_rad = a.theta_rad;
  e.roll_rad = a.roll_rad;
  e.theta_dot_rad_s = a.theta_dot_rad_s;
  e.omega_rad_s = a.omega_rad_s;
  e.v_m_s = velocity_.w() - s.hd.lever_h;  // the IMU's velocity moved to the axle midpoint
  e.h_m = legs_.h_m();
  e.beta_rad = legs_.beta_rad();

  const Vector3& u = attitude_.u();
  const double var_gyro = p_.noise.gyro_rad_s * p_.noise.gyro_rad_s;
  const double var_omega = var_gyro + u.dot(attitude_.P().bottomRightCorner<3, 3>() * u);
  const double var_v = velocity_.var_w() + var_gyro * s.arm.d.squaredNorm();
  odometry_.update(e.v_m_s, e.omega_rad_s, var_v, var_omega, s.dt);
  e.x_m = odometry_.x_m();
  e.y_m = odometry_.y_m();
  e.gamma_rad = odometry_.gamma_rad();
  e.s_m = odometry_.s_m();

  auto& cov = e.covariance_diag;
  cov[data::EstimateCov::kTheta] = attitude_.theta_variance();
  attitude_.end_recovery(s.clip.gyro_any || s.clip.accel_any, cov[data::EstimateCov::kTheta],
                         p_.degraded_theta_sigma_rad * p_.degraded_theta_sigma_rad);
  cov[data::EstimateCov::kThetaDot] = var_gyro + attitude_.P()(4, 4);
  if (s.clip.substituted[1]) {
    cov[data::EstimateCov::kThetaDot] = s.clip.var_pitch_rate;
  } else if (s.clip.gyro[1]) {
    // Held at the clip: the true rate is beyond it by an unknown amount, taken as of the order
    // of the full scale itself.
    cov[data::EstimateCov::kThetaDot] =
        p_.saturation.gyro_range_rad_s * p_.saturation.gyro_range_rad_s;
  }
  cov[data::EstimateCov::kV] = var_v;
  cov[data::EstimateCov::kOmega] = var_omega;
  cov[data::EstimateCov::kH] = legs_.var_h();
  cov[data::EstimateCov::kX] = odometry_.P()(0, 0);
  cov[data::EstimateCov::kY] = odometry_.P()(1, 1);
  cov[data::EstimateCov::kGamma] = odometry_.P()(2, 2);
  e.contact_probability = contact_.probability();
  e.ground_contact = contact_.contact();
  const Vector3& b = attitude_.bias();
  e.gyro_bias_rad_s = {b.x(), b.y(), b.z()};
}

std::uint16_t Estimator::status(const FusedInput& in, const Step& s) const noexcept {
  const std::int64_t stamp = in.imu.header.stamp_ns;
  std::uint16_t st = 0;
  const auto ns = [](double t) { return static_cast<std::int64_t>(t * 1e9); };
  if (time_.initializing(stamp)) st |= data::EstimateStatus::kInitializing;
  const bool imu_gap = time_.imu_gap(stamp);
  if (imu_gap || !s.imu_ok) st |= data::EstimateStatus::kImuDropout;
  if (!s.wheel_ok) st |= data::EstimateStatus::kWheelDropout;
  if (!s.hip_ok) st |= data::EstimateStatus::kHipDropout;
  if (s.slip) st |= data::EstimateStatus::kWheelSlip;
  if (!contact_.contact()) st |= data::EstimateStatus::kNoContact;
  if (s.rejected_now) st |= data::EstimateStatus::kInputRejected;
  const bool wheel_stale = !wheel_seen_ || stamp - last_wheel_stamp_ > ns(p_.input_timeout_s);
  const bool hip_stale = !hip_seen_ || stamp - last_hip_stamp_ > ns(p_.input_timeout_s);
  if (imu_gap || !s.imu_ok || wheel_stale || hip_stale ||
      out_.covariance_diag[data::EstimateCov::kTheta] >
          p_.degraded_theta_sigma_rad * p_.degraded_theta_sigma_rad) {
    st |= data::EstimateStatus::kDegraded;
  }
  return st;
}

void Estimator::finish(const data::Imu& imu, std::uint16_t st) noexcept {
  Estimate& e = out_;
  // Nothing non-finite leaves: should the filter ever break, start it again from this sample.
  const bool finite = std::isfinite(e.theta_rad) && std::isfinite(e.theta_dot_rad_s) &&
                      std::isfinite(e.v_m_s) && std::isfinite(e.omega_rad_s) &&
                      std::isfinite(e.h_m) && std::isfinite(e.x_m) && std::isfinite(e.y_m) &&
                      std::isfinite(e.gamma_rad) && std::isfinite(e.s_m) &&
                      std::isfinite(e.roll_rad) && all_finite(e.covariance_diag);
  if (!finite) {
    const auto rejected = rejected_;
    reset();
    rejected_ = rejected;
    data::Imu safe = imu;
    safe.linear_acceleration_m_s2 = {0, 0, robot_.gravity_m_s2};
    time_.start(imu.header.stamp_ns);
    start_filters(safe);
    out_.header.stamp_ns = imu.header.stamp_ns;
    out_.theta_rad = 0;
    st = data::EstimateStatus::kInitializing | data::EstimateStatus::kDegraded;
  }
  e.status = st;
  e.rejected_inputs = rejected_;
  e.valid = true;
}

}  // namespace ascento::estimator
