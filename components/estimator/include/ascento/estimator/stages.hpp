// The estimator's stages (paper II-C, IV-A), each with its slice of the state: Estimator::update
// calls them in the order of the data they need (time gate; legs and contact; attitude with its
// gyro saturation handling; velocity; odometry; resting position in resting.hpp). Each stage is
// pure, noexcept and allocation-free, and can be driven on its own.
//
// Frames and conventions as in types.hpp: body frame x forward, y left, z up; u is the world's
// up direction in the body frame (unit vector); rates in rad/s, times in s, stamps in ns.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstdint>

#include "ascento/data/sensors.hpp"
#include "ascento/estimator/estimator_params.hpp"
#include "ascento/model/leg_kinematics.hpp"
#include "ascento/model/robot_params.hpp"

namespace ascento::estimator {

using Vector3 = Eigen::Vector3d;
using Matrix3 = Eigen::Matrix3d;
using Matrix6 = Eigen::Matrix<double, 6, 6>;

// ---- input checks: finite and within LimitParams (values only, not stamps) ----
bool imu_values_ok(const data::Imu& imu, const LimitParams& lim) noexcept;
bool wheel_values_ok(const data::WheelState& wheel, const LimitParams& lim) noexcept;

// ---- time gate ----
// Decides from the IMU stamp alone whether a sample is taken and with which time step, and
// remembers the gaps that the status reports.
class TimeGate {
 public:
  enum class Verdict {
    kIgnore,   // not started and no IMU sample: nothing to start from, nothing counted
    kReject,   // a stream error (see admit): counted as rejected, no estimate
    kStart,    // the first sample (after construction or reset): start the filters from it
    kRestart,  // the stream resumed after a silence beyond max_gap_s: restart the filters
    kNext,     // the next sample
  };
  struct Step {
    Verdict verdict = Verdict::kIgnore;
    double dt_s = 0;  // time since the previous sample; one period for kStart and kRestart
  };

  // period_s: nominal IMU period; limits.max_gap_s: the largest step taken as one; status
  // windows initializing_s and dropout_hold_s (EstimatorParams).
  explicit TimeGate(const EstimatorParams& p) noexcept;

  // Rejects: a sample before the start with malformed values (imu_ok false), a stamp not after
  // the previous one, a stamp more than max_gap_s ahead unless the previous rejected sample was
  // such a stamp too and this one continues from it (the stream resumed: kRestart). A step
  // longer than 1.5 periods, sample_missed (IMU_STATUS_SAMPLE_MISSED) or imu_missing starts a
  // dropout window (imu_gap), as does a restart.
  Step admit(std::int64_t stamp_ns, bool imu_ok, bool imu_missing, bool sample_missed) noexcept;
  // Starts the clock at stamp_ns (INITIALIZING from there), as admit does for kStart.
  void start(std::int64_t stamp_ns) noexcept;
  void reset() noexcept;

  bool started() const noexcept { return started_; }
  // Within initializing_s of the (re)start.
  bool initializing(std::int64_t stamp_ns) const noexcept;
  // Within dropout_hold_s of the last gap.
  bool imu_gap(std::int64_t stamp_ns) const noexcept;

 private:
  double period_s_, max_gap_s_, initializing_s_, dropout_hold_s_;
  bool started_ = false;
  std::int64_t last_stamp_ = 0;
  std::int64_t init_stamp_ = 0;
  std::int64_t last_gap_stamp_ = 0;
  bool had_gap_ = false;
  bool gap_candidate_ = false;
  std::int64_t gap_candidate_stamp_ = 0;
};

// ---- legs and contact ----
// The IMU relative to the axle midpoint, in the body frame: d (m) and its rate from the legs'
// motion d_dot (m/s).
struct LeverArm {
  Vector3 d = Vector3::Zero();
  Vector3 d_dot = Vector3::Zero();
};

// h (mean of both legs' height), beta = atan2(h_l - h_r, track) and the legs' vertical load
// from the hip encoders and torques.
class Legs {
 public:
  Legs(const model::RobotParams& robot, const EstimatorParams& p);

  // A hip sample's values are usable: finite, angles within limits.hip_margin_rad of the
  // mechanical range.
  bool accepts(const data::HipState& hip) const noexcept;
  // One step with the sample (nullptr: none usable). Returns whether it was used (its heights
  // finite): h, beta, the mean hip angle and rate, var_h (encoder noise through dh/dq) and the
  // load ratio follow it. Without it h is held, var_h grows by 0.01 m^2/s (at most 1) and the
  // legs are taken as still.
  bool update(const data::HipState* hip, double dt) noexcept;
  // The IMU at imu_position_m (body frame) relative to the axle, from the legs' pose.
  LeverArm lever_arm(const std::array<double, 3>& imu_position_m) const noexcept;
  void reset() noexcept;

  double h_m() const noexcept { return h_; }
  double beta_rad() const noexcept { return beta_; }
  double var_h() const noexcept { return var_h_; }
  double hip_angle_mean() const noexcept { return hip_q_mean_; }
  double hip_rate_mean() const noexcept { return hip_qd_mean_; }
  // Each shank's rotation rate relative to the body (rad/s about body +y): the thigh's hip rate
  // plus the knee's, q_dot (1 + dpsi/dq). The wheel encoders measure against the shanks. Zero
  // while the legs are unknown.
  const std::array<double, 2>& shank_rates() const noexcept { return shank_rate_; }
  // Both legs' vertical load over the standing load (everything but the wheels): 1 standing.
  double load_ratio() const noexcept { return load_ratio_; }
  const model::LegKinematics& kinematics() const noexcept { return legs_; }

 private:
  model::LegKinematics legs_;
  double track_m_, wheel_radius_m_, hip_noise_rad_, hip_margin_rad_;
  bool add_knee_spring_;
  double standing_load_n_;
  double h_ = 0, beta_ = 0, var_h_ = 1;
  double hip_q_mean_ = 0, hip_qd_mean_ = 0;
  std::array<double, 2> shank_rate_{0, 0};
  double load_ratio_ = 1;
};

// Ground contact from the leg load and from free fall (|f| / g), averaged, smoothed over tau_s,
// with hysteresis: left below `leave`, entered above `enter` (ContactParams).
class ContactDetector {
 public:
  ContactDetector(const ContactParams& p, double gravity_m_s2) noexcept : p_(p), g_(gravity_m_s2) {}

  // legs_ok: load_ratio is from this step's hip sample (else the accelerometer decides alone);
  // accel_norm_m_s2: |specific force|.
  void update(bool legs_ok, double load_ratio, double accel_norm_m_s2, double dt) noexcept;
  void reset() noexcept;

  bool contact() const noexcept { return contact_; }
  double probability() const noexcept { return p_contact_; }
  // This step's evidence, unsmoothed (0 flight .. 1 contact).
  double evidence() const noexcept { return evidence_; }
  // In contact and this step's evidence not that of flight: the wheels are on the floor now
  // (the smoothed flag lags by a few ms; wheels spin up freely as soon as the load is gone).
  bool on_ground() const noexcept { return contact_ && evidence_ >= p_.leave; }

 private:
  ContactParams p_;
  double g_;
  double p_contact_ = 1;
  double evidence_ = 1;
  bool contact_ = true;
};

// ---- attitude ----
// Which axes clipped at full scale (SaturationParams), which gyro axes got a substitute rate,
// and the tilt random walk (rad/sqrt(s)) each adds to the prediction.
struct ImuClip {
  bool gyro_any = false;
  std::array<bool, 3> gyro{};
  std::array<bool, 3> substituted{};
  std::array<double, 3> walk_rad_sqrt_s{};
  bool accel_any = false;
  std::array<bool, 3> accel{};
  double var_pitch_rate = 0;  // variance of a substituted pitch rate ((rad/s)^2)
};

// Axes of `value` at the full scale `range` (within `margin` when the status bit `flagged`; the
// bit with no axis near full scale marks the largest one).
std::array<bool, 3> clipped_axes(const Vector3& value, bool flagged, double range,
                                 double margin) noexcept;
// Both sensors' clipped axes (imu.status bits and values; gyro and f as read).
ImuClip detect_clipping(const Vector3& gyro, const Vector3& f, std::uint16_t imu_status,
                        const SaturationParams& sp) noexcept;

// The heading frame of the body: e_f the forward horizontal direction (unit, body frame) and its
// rate, and the IMU's velocity relative to the axle along e_f and along u (m/s).
struct Heading {
  bool defined = false;  // not lying on the side (|y x u| > 0.2); else e_f = x, rates 0
  Vector3 u_dot = Vector3::Zero();
  Vector3 e_f = Vector3::UnitX();
  Vector3 e_f_dot = Vector3::Zero();
  double lever_h = 0;  // IMU minus axle, horizontal (m/s)
  double lever_v = 0;  // vertical (m/s)
};
Heading heading(const Vector3& u, const Vector3& rate, const LeverArm& arm) noexcept;

// Attitude EKF, state [u, b] (b: gyro bias, rad/s): gyro propagation, the accelerometer's g u
// (after the known kinematic acceleration, low-passed), the wheels' yaw rate.
class AttitudeFilter {
 public:
  AttitudeFilter(const EstimatorParams& p, double gravity_m_s2, double wheel_radius_m) noexcept;

  // Upright, zero bias, unit covariance, no tilt history, no clip.
  void reset() noexcept;
  // The tilt from the first specific force f when |f| is within g/2 of g (sigma 0.1), else
  // upright (sigma 1); bias kept, its covariance gyro_bias_initial_rad_s.
  void initialize(const Vector3& f) noexcept;
  // As initialize, keeping the bias and its covariance (the stream resumed after a gap).
  void restart(const Vector3& f) noexcept;

  // du/dt = u x (gyro - b); with a clip, the clipped axes' tilt walks and a substituted axis
  // carries no bias.
  void predict(const Vector3& gyro, double dt, const ImuClip* clip = nullptr) noexcept;
  // Replaces gyro.y by the pitch rate from the wheels and the inertial velocity w (variance
  // var_w_m_s) rolling without slip; returns that rate's variance, 0 when it cannot be formed
  // (gyro unchanged then). The result is at least the clip, in its direction.
  double substitute_pitch_rate(Vector3& gyro, const Vector3& f, const data::WheelState& wheel,
                               const std::array<double, 2>& shank_rate_rad_s, const LeverArm& arm,
                               double w_m_s, double var_w_m_s, double dt) const noexcept;
  // Sets the clipped axes' walks and the time since the last clip (a clip starts a recovery).
  void note_clip(ImuClip& clip, double dt) noexcept;
  // While recovering: how long the wheels' acceleration has been known without a break.
  void note_known_acceleration(bool known, double dt) noexcept;
  // The accelerometer's tilt. A clipped axis of f is replaced by its prediction g u + a_known
  // (returned: f_used, also the velocity's input); then the low-pass on f_used, a_known and u,
  // and, unless a sensor clipped or the tilt is not yet resumed after a clip, the gated update
  // from the filtered relation (|f| within g/2 of g, |z| within accel_gate_m_s2 of g), not
  // while `legs_fast` (the legs move the IMU faster than balancing ever does: a jump's extension
  // or landing, whose acceleration the kinematics know worst).
  Vector3 measure_tilt(const Vector3& f, const Vector3& a_known, const ImuClip& clip, bool imu_ok,
                       double dt, bool legs_fast = false) noexcept;
  // Measurement z = g u + noise (sigma, m/s^2), chi-square gated.
  void update_gravity(const Vector3& z, double sigma) noexcept;
  // The wheels' yaw rate against u . (gyro - b).
  void update_yaw_rate(const Vector3& gyro, double omega_wheels) noexcept;
  // theta = atan2(-u_x, u_z) in (-pi, pi], roll = asin(u_y), their rates and the world yaw
  // rate u . (gyro - b), from the state and this step's gyro reading (or substitute).
  struct Angles {
    Vector3 rate = Vector3::Zero();  // gyro - b
    double theta_rad = 0, roll_rad = 0, theta_dot_rad_s = 0, omega_rad_s = 0;
  };
  Angles angles(const Vector3& gyro) const noexcept;
  // The variance of theta from the covariance of u.
  double theta_variance() const noexcept;
  // Ends a recovery once no sensor clipped and var_theta is below `bound`.
  void end_recovery(bool clipped_now, double var_theta, double bound) noexcept;

  const Vector3& u() const noexcept { return u_; }
  const Vector3& bias() const noexcept { return bias_; }
  const Matrix6& P() const noexcept { return P_; }
  bool recovering() const noexcept { return recovering_; }

 private:
  NoiseParams noise_;
  SaturationParams sat_;
  double period_s_, g_, wheel_radius_m_;
  Vector3 u_ = Vector3::UnitZ();
  Vector3 bias_ = Vector3::Zero();
  Matrix6 P_ = Matrix6::Identity();
  double since_clip_s_ = 0;   // time since the last sample with a clipped gyro or accel axis
  bool recovering_ = false;   // the tilt covariance is still grown from a clip
  double known_accel_s_ = 0;  // ... and the wheels' acceleration has been known this long
  // Low-passed specific force, known kinematic acceleration and up vector (tilt measurement).
  bool lp_started_ = false;
  Vector3 f_lp_ = Vector3::Zero(), a_lp_ = Vector3::Zero(), u_lp_ = Vector3::UnitZ();
};

// ---- velocity ----
// The wheels' ground speed: v = r (mean wheel rate + rate_y + mean shank rate), omega = r /
// track (right - left). Each wheel's encoder turns with the shank that carries its motor; the
// shank turns relative to the body at shank_rate (Legs::shank_rates: the hips moving the
// linkage) and the body about the axle at rate_y.
struct WheelSpeeds {
  double v_m_s = 0;
  double omega_rad_s = 0;
};
WheelSpeeds wheel_speeds(const data::WheelState& wheel, double rate_y,
                         const std::array<double, 2>& shank_rate_rad_s, double wheel_radius_m,
                         double track_m) noexcept;

// Velocity KF, state w: the IMU's forward horizontal velocity, predicted with the accelerometer,
// measured by the wheels with a slip gate.
class VelocityFilter {
 public:
  enum class Wheels { kUsed, kSlip };

  VelocityFilter(const EstimatorParams& p, double wheel_radius_m) noexcept;
  void reset() noexcept;  // as start(), and no slip
  // w 0, variance 1, no kinematic history (a slip in progress is kept).
  void start() noexcept;

  // The IMU's known acceleration in the body frame: the derivative of its kinematic velocity
  // (kin_h along e_f, kin_v along u) and the centripetal w u.rate towards the inside; zero
  // unless the wheels were usable now and on the previous step (`known`).
  struct Known {
    Vector3 a = Vector3::Zero();
    bool known = false;
  };
  Known known_acceleration(double kin_h, double kin_v, bool wheels_usable, const Vector3& u,
                           const Vector3& rate, const Heading& hd, double dt) noexcept;
  // w += a_h dt; a clipped accelerometer adds accel_clip_velocity_sigma_m_s^2 to the variance.
  void predict(double a_h, bool accel_clip, double dt) noexcept;
  // The wheels' w_meas (m/s): slip when the innovation is beyond gate_sigma sigma and
  // gate_min_m_s, or the wheels' and the gyro's yaw rates differ by yaw_gate_rad_s; slip longer
  // than max_duration_s re-anchors w to the wheels.
  Wheels correct(double w_meas, double omega_wheels, double omega_gyro, double dt) noexcept;
  void no_wheels() noexcept { slip_time_ = 0; }

  double w() const noexcept { return w_; }
  double var_w() const noexcept { return Pw_; }
  // The wheels disagreed on their last use (and w was not re-anchored since).
  bool slipping() const noexcept { return slip_time_ != 0; }

 private:
  NoiseParams noise_;
  SlipParams slip_;
  double accel_clip_sigma_m_s_, wheel_radius_m_;
  double w_ = 0, Pw_ = 1;
  double slip_time_ = 0;
  double kin_h_prev_ = 0, kin_v_prev_ = 0;  // kinematic IMU velocity, horizontal and vertical
  bool kin_prev_ok_ = false;
};

// ---- odometry ----
// x, y (m), gamma (rad, in [-pi, pi]) and the path length s (m) integrated from v and omega at
// the midpoint heading; covariance of (x, y, gamma) driven by their variances.
class Odometry {
 public:
  void update(double v_m_s, double omega_rad_s, double var_v, double var_omega, double dt) noexcept;
  void reset() noexcept;

  double x_m() const noexcept { return x_; }
  double y_m() const noexcept { return y_; }
  double gamma_rad() const noexcept { return gamma_; }
  double s_m() const noexcept { return s_; }
  const Matrix3& P() const noexcept { return P_; }

 private:
  double x_ = 0, y_ = 0, gamma_ = 0, s_ = 0;
  Matrix3 P_ = Matrix3::Zero();
};

}  // namespace ascento::estimator
