// Input and output types of the estimator core, built from the generated message structs
// (ascento/data, no Fast DDS). Conventions as in idl/sensors.idl and idl/estimate.idl:
//   body frame B: x forward, y left, z up, origin at the hip axis centre;
//   arrays of two: [0] = left, [1] = right;
//   theta: forward tilt, + leaning forward (rotation about body +y); wheel rotation + drives
//   forward; hip angle in the leg-model convention (increasing extends the leg).
// Times are sample stamps in ns (sim time or CLOCK_MONOTONIC), never read from a clock here.
// Status bits, resting positions and covariance indices are the IDL's: data::EstimateStatus,
// data::ImuStatus, data::Resting, data::EstimateCov.
#pragma once

#include <array>
#include <cstdint>

#include "ascento/data/estimate.hpp"
#include "ascento/data/sensors.hpp"

namespace ascento::estimator {

// A wheel or hip sample's values are trusted unless a drive reported DRIVE_STATE_OFFLINE.
inline bool drives_online(const std::array<data::DriveState, 2>& drive_state) noexcept {
  return drive_state[0] != data::DriveState::kOffline &&
         drive_state[1] != data::DriveState::kOffline;
}

// One IMU sample with the wheel and hip samples that belong to it (Synchronizer).
struct FusedInput {
  data::Imu imu;
  // No IMU sample came for this step (lockstep: the step's wheel and hip samples did, the IMU's
  // did not): only imu.header.stamp_ns is set; the filter predicts from the last rates, flags
  // IMU_DROPOUT, counts nothing as rejected.
  bool imu_missing = false;
  bool has_wheel = false;  // a wheel sample of this step (exact) or young enough (latest)
  bool wheel_new = false;  // ... not given to the filter before
  data::WheelState wheel;
  bool has_hip = false;
  bool hip_new = false;
  data::HipState hip;
  std::uint32_t rejected = 0;  // samples the synchronizer rejected since the previous input
};

// The estimator's output: the StateEstimate message (header.stamp_ns = the IMU sample's stamp;
// seq and source_id stay 0, they are the publisher's) and what the core adds to it.
struct Estimate : data::StateEstimate {
  Estimate() noexcept { status = data::EstimateStatus::kInitializing; }

  // false: nothing to publish for this step: its IMU sample was rejected for its stamp, or more
  // than limits.imu_predict_steps steps in a row had no usable IMU sample (dead reckoning)
  bool valid = false;
  // Diagnostics (not in the message).
  std::array<double, 3> gyro_bias_rad_s{};
};

}  // namespace ascento::estimator
