// The recorded run as named time series, and the pass criteria evaluated over them.
//
//   RunData run = read_recording("out/recording.mcap");   // ground truth, states, commands, modes
//   std::vector<Result> r = evaluate(scenario, run);
//
// Time is the sample stamp in seconds of sim time. Signals (signal_names()):
//   ground truth: theta_deg, theta_dot (rad/s), v (m/s), omega (rad/s), h (m), x, y (axle
//     midpoint, m), z (body reference point, m), roll_deg, lowest_z, highest_z (m, whole robot),
//     body_contact (0/1), wheels_on_ground (0..2), distance (m of path of the axle midpoint)
//   wheel_state: wheel_torque_left/right (Nm, measured); hip_state: hip_angle_left/right (rad),
//   hip_torque_left/right (Nm, measured); actuator_command: command_wheel_torque_left/right;
//   state_estimate: estimate_theta_deg, estimate_v, and its errors against the ground truth of
//     the same stamp: estimate_error_theta_deg, estimate_error_v; robot_mode: mode (MODE_*);
//   command_safe (0/1: the command drives nothing, wheels at zero torque, damped or disabled,
//     hips damped or disabled); drives_safe (0/1 per step: what the drives executed was safe,
//     a step without a command holding the last one, add_drives_safe).
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "ascento/scenario/scenario.hpp"

namespace ascento::scenario {

struct Series {
  std::vector<double> t;  // s, non-decreasing
  std::vector<double> x;
};

struct ModeSample {
  double t_s = 0;
  int mode = 0;
  std::string detail;
};

// The planner's map as its last tiles on `map` left it (-1 unknown, 0 free, 100 occupied;
// cell (i, j) at cells[j * width + i]), and its last path.
struct MapSnapshot {
  double resolution_m = 0, origin_x_m = 0, origin_y_m = 0;
  int width = 0, height = 0;
  std::vector<std::int8_t> cells;
};

struct RunData {
  std::map<std::string, Series> signals;
  MapSnapshot map;
  std::vector<std::array<double, 2>> path;
  std::vector<ModeSample> modes;                        // robot_mode samples in time order
  std::map<std::string, std::string> recorder_summary;  // ascento.recorder_summary metadata
  double start_s = 0, end_s = 0;                        // first and last ground-truth stamps
};

// Reads a recording written by the recorder. Throws std::runtime_error naming the file if it
// cannot be read or holds no ground truth; damage the reader reports is returned in `problems`.
RunData read_recording(const std::string& mcap_file, std::vector<std::string>* problems = nullptr);

// Adds the signal drives_safe: per ground-truth step, whether what the simulated drives executed
// was safe (command_safe of that step's command; a step without one holds the last, disabled
// before the first). From `watchdog_safe_at_s` on (the simulator's drivers_watchdog_safe_at_s,
// NaN if it never tripped) the drivers' watchdog command, which is safe.
void add_drives_safe(RunData& run, double watchdog_safe_at_s);

struct Result {
  std::string name, why, location;
  bool pass = false;
  bool precision = false;   // the criterion's `precision` flag
  double value = 0;         // the measured value (NaN for a mode criterion)
  double margin = NAN;      // how far inside its bound (+) or beyond it (-), in the value's unit
  std::string margin_text;  // "0.012 m inside (30 % of the bound)", empty for a mode criterion
  std::string measured;     // the measured value as text, with its unit
  std::string expected;     // the bound as text ("< 15 deg")
};

// One criterion. A signal with no sample in the window fails with "no samples".
Result evaluate(const Criterion& c, const RunData& run);
std::vector<Result> evaluate(const Scenario& s, const RunData& run);

}  // namespace ascento::scenario
