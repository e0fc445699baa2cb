// Plain input and output types of the estimator core. They mirror idl/sensors.idl and
// idl/estimate.idl field by field (the node copies between them) so that the core needs no
// generated (Fast DDS) header. Conventions as in the IDL:
//   body frame B: x forward, y left, z up, origin at the hip axis centre;
//   arrays of two: [0] = left, [1] = right;
//   theta: forward tilt, + leaning forward (rotation about body +y); wheel rotation + drives
//   forward; hip angle in the leg-model convention (increasing extends the leg).
// Times are sample stamps in ns (sim time or CLOCK_MONOTONIC), never read from a clock here.
#pragma once

#include <array>
#include <cstdint>

namespace ascento::estimator {

// Estimate status bits: the values of ESTIMATE_STATUS_* in idl/estimate.idl (the node checks).
inline constexpr std::uint16_t kStatusOk = 0;
inline constexpr std::uint16_t kStatusInitializing = 1;
inline constexpr std::uint16_t kStatusImuDropout = 2;
inline constexpr std::uint16_t kStatusWheelDropout = 4;
inline constexpr std::uint16_t kStatusHipDropout = 8;
inline constexpr std::uint16_t kStatusWheelSlip = 16;
inline constexpr std::uint16_t kStatusNoContact = 32;
inline constexpr std::uint16_t kStatusInputRejected = 64;
inline constexpr std::uint16_t kStatusDegraded = 128;

// Imu.status bits IMU_STATUS_GYRO_SATURATED, IMU_STATUS_ACCEL_SATURATED, IMU_STATUS_SAMPLE_MISSED.
inline constexpr std::uint16_t kImuGyroSaturated = 1;
inline constexpr std::uint16_t kImuAccelSaturated = 2;
inline constexpr std::uint16_t kImuSampleMissed = 4;

// RESTING_* of idl/estimate.idl.
enum class RestingPosition : std::uint8_t {
  kNone = 0,
  kLaying = 1,    // on the legs and the rear of the body (theta far back)
  kSitting = 2,   // on the legs and the wheels, leaning back
  kPlanking = 3,  // on the front of the body and the wheels (theta forward)
  kSideways = 4,  // on one leg and one wheel (|roll| large)
};

// Covariance diagonal order (ESTIMATE_COV_*).
enum CovIndex : int {
  kCovTheta = 0,
  kCovThetaDot = 1,
  kCovV = 2,
  kCovOmega = 3,
  kCovH = 4,
  kCovX = 5,
  kCovY = 6,
  kCovGamma = 7,
};

struct ImuSample {
  std::int64_t stamp_ns = 0;
  std::array<double, 3> gyro_rad_s{};  // body frame
  std::array<double, 3> accel_m_s2{};  // specific force (gravity included), body frame
  std::uint16_t status = 0;            // Imu.status bits
  // No sample came for this step (lockstep: the step's wheel and hip samples did, the IMU's did
  // not): the filter predicts from the last rates, flags IMU_DROPOUT, counts nothing as rejected.
  bool missing = false;
};

struct WheelSample {
  std::int64_t stamp_ns = 0;
  std::array<double, 2> position_rad{};    // encoder angle relative to the body, unwrapped
  std::array<double, 2> velocity_rad_s{};  // motor angle rate relative to the body
  std::array<double, 2> torque_nm{};
  bool online = true;  // false: a drive reported DRIVE_STATE_OFFLINE (values not trusted)
};

struct HipSample {
  std::int64_t stamp_ns = 0;
  std::array<double, 2> position_rad{};  // leg-model convention
  std::array<double, 2> velocity_rad_s{};
  std::array<double, 2> torque_nm{};  // measured joint torque, + extends the leg
  bool online = true;
};

// One IMU sample with the wheel and hip samples that belong to it (Synchronizer).
struct FusedInput {
  ImuSample imu;
  bool has_wheel = false;  // a wheel sample of this step (exact) or young enough (latest)
  bool wheel_new = false;  // ... not given to the filter before
  WheelSample wheel;
  bool has_hip = false;
  bool hip_new = false;
  HipSample hip;
  std::uint32_t rejected = 0;  // samples the synchronizer rejected since the previous input
};

// The estimator's output: StateEstimate of idl/estimate.idl without the header's seq/source.
struct Estimate {
  bool valid = false;         // false: the IMU sample was rejected; nothing to publish for it
  std::int64_t stamp_ns = 0;  // the IMU sample's stamp
  double theta_rad = 0;       // (-pi, pi]
  double theta_dot_rad_s = 0;
  double v_m_s = 0;        // forward velocity of the axle midpoint
  double omega_rad_s = 0;  // yaw rate about world z
  double h_m = 0;          // leg height, mean of both legs
  double beta_rad = 0;     // atan2(h_left - h_right, track): + left leg longer (left side up)
  double roll_rad = 0;     // [-pi/2, pi/2], + left side up; with theta it covers every attitude
  double x_m = 0, y_m = 0, gamma_rad = 0, s_m = 0;
  std::array<double, 2> hip_position_rad{};
  std::array<double, 2> hip_velocity_rad_s{};
  std::array<double, 2> hip_torque_nm{};
  std::array<double, 2> wheel_velocity_rad_s{};
  double contact_probability = 0;
  bool ground_contact = false;
  RestingPosition resting_position = RestingPosition::kNone;
  std::array<double, 8> covariance_diag{};  // CovIndex order, SI units squared
  std::uint16_t status = kStatusInitializing;
  std::uint32_t rejected_inputs = 0;
  // Diagnostics (not in the message).
  std::array<double, 3> gyro_bias_rad_s{};
};

}  // namespace ascento::estimator
