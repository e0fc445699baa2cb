// Calibrating the take-off model (TakeoffModel) against measured jumps.
//
//   JumpMeasurement m = measure_jump(scale, series);     // from a run's ground truth
//   CalibrationFit fit = fit_calibration(robot, config, {m0, m1, ...});
//
// A measurement is one jump at a fixed extraction torque scale: the body's vertical speed over
// the last 5 ms before the wheels leave the floor (the moving mass at take-off) and the wheels'
// highest point in the flight. The fit takes the extension's two constants (torque efficiency,
// torque offset) from the take-off speeds by least squares over a grid, then the tuck's two
// (share, time) from what each apex holds beyond the ballistic rise of its measured speed.
#pragma once

#include <string>
#include <vector>

#include "ascento/jump/jump_config.hpp"
#include "ascento/jump/takeoff_model.hpp"
#include "ascento/model/robot_params.hpp"

namespace ascento::jump {

struct JumpMeasurement {
  double scale = 0;
  double takeoff_time_s = 0;     // the wheels left the floor
  double takeoff_speed_m_s = 0;  // body's vertical speed just before
  double flight_time_s = 0;      // to the first touchdown
  double apex_m = 0;             // wheels' lowest point, its highest in the flight
};

// Sampled series of one run (time in s): wheels on the ground (0..2), the body's height z and
// the robot's lowest point, as `ascento scenario run --signals` writes them.
struct JumpSeries {
  std::vector<double> t, wheels_on_ground, z, lowest_z;
};

// The first flight that starts at or after `after_s` and lasts at least 20 ms. Throws
// std::runtime_error saying what is missing (no flight, too few samples before it).
JumpMeasurement measure_jump(double scale, const JumpSeries& s, double after_s = 0.5);

struct CalibrationFit {
  TakeoffCalibration calibration;
  double speed_rms_m_s = 0;  // take-off speeds: model minus measured
  double apex_rms_m = 0;     // apexes: calibrated model at each scale minus measured
  double apex_max_m = 0;
};

// Throws std::invalid_argument for fewer than 3 measurements or a scale outside (0, 1].
CalibrationFit fit_calibration(const model::RobotParams& robot, const JumpConfig& config,
                               const std::vector<JumpMeasurement>& runs);

// The model of `config` with `calibration` (the controller's heights and integration step).
TakeoffModel make_takeoff_model(const model::RobotParams& robot, const JumpConfig& config,
                                const TakeoffCalibration& calibration);

}  // namespace ascento::jump
