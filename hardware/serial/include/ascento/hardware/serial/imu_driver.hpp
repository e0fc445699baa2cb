// The IMU driver core: bytes from the bridge in, calibrated samples out. Until the standstill
// calibration has completed (or a stored one is set), samples go out uncalibrated with
// IMU_STATUS_NOT_CALIBRATED and feed the calibrator.
#pragma once

#include "ascento/hardware/serial/imu_bridge.hpp"
#include "ascento/hardware/serial/imu_calibration.hpp"

namespace ascento::hardware::serial {

class ImuDriver {
 public:
  explicit ImuDriver(const ImuCalibrationConfig& c = {}) : calibrator_(c) {}

  void feed(const std::uint8_t* data, std::size_t n, std::int64_t now_ns) noexcept {
    parser_.feed(data, n, now_ns);
  }
  // The next sample, if a complete frame is buffered (calibrated once the calibration exists).
  bool next(data::Imu& out) noexcept {
    if (!parser_.next(out)) return false;
    last_sample_ns_ = out.header.stamp_ns;
    if (!cal_.valid && calibrator_.add(out)) cal_ = calibrator_.calibration();
    apply_calibration(cal_, out);
    return true;
  }
  // Starts a new standstill calibration (samples are uncalibrated until it completes).
  void recalibrate() noexcept {
    cal_ = ImuCalibration{};
    calibrator_.reset();
  }
  void set_calibration(const ImuCalibration& c) noexcept { cal_ = c; }
  bool calibrated() const noexcept { return cal_.valid; }
  const ImuCalibration& calibration() const noexcept { return cal_; }
  const ImuCalibrator& calibrator() const noexcept { return calibrator_; }
  const ImuParserCounters& counters() const noexcept { return parser_.counters(); }
  // Stamp of the last valid sample (0 before the first): the node's staleness check.
  std::int64_t last_sample_ns() const noexcept { return last_sample_ns_; }

 private:
  ImuParser parser_;
  ImuCalibrator calibrator_;
  ImuCalibration cal_;
  std::int64_t last_sample_ns_ = 0;
};

}  // namespace ascento::hardware::serial
