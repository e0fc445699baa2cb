// A scenario run's outcome as a text report, a JSON object and JUnit XML; its plots as PNG.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "ascento/scenario/evaluate.hpp"
#include "ascento/scenario/scenario.hpp"

namespace ascento::scenario {

struct Outcome {
  Scenario scenario;
  std::vector<Result> results;  // the file's criteria, then the runner's own checks
  bool pass = false;
  double wall_s = 0;            // whole run, launch to report
  double sim_s = 0;             // simulated seconds recorded
  double real_time_factor = 0;  // the simulator's own figure (sim s per wall s of stepping)
  // Where the wall time went: the deployment from launch to its end, of which the simulator's
  // stepping (its own figure); reading the recording and the criteria; the plots.
  double launch_s = 0, stepping_s = 0, evaluate_s = 0, plots_s = 0;
  std::string out_dir;
  std::string recording;                // kept on failure (and with --keep)
  std::string reproduce;                // one-line command that repeats the run
  std::vector<std::string> plots;       // PNG files written
  std::vector<std::string> errors;      // what went wrong outside the criteria
  std::string state_hash;               // the simulator's trajectory hash ("" if it printed none)
  bool completed = false;               // the simulator ran the whole duration, the launcher ended
  std::shared_ptr<const RunData> data;  // the recorded signals (RunOptions::keep_data)
};

// Human-readable: one line per criterion with PASS/FAIL, the measured value and the bound, the
// why of each; on failure the seed, the kept files and the reproduce command.
std::string text_report(const Outcome& o);
// One JSON object (scenario, pass, figures, criteria).
std::string json_report(const Outcome& o);
// A JUnit <testsuites> document: one <testsuite> per outcome, one <testcase> per criterion.
std::string junit_xml(const std::vector<Outcome>& outcomes);

// The plot kinds a scenario may ask for (besides `overview`, always drawn).
//   overview: tilt, velocity, height and mode; stick_hit: theta_dot and the wheel torques (the
//   paper's Fig. 7); jump: hip torques and the lowest and highest points of the robot (Fig. 8);
//   stand_up: hip angles and wheel torques (Fig. 9).
// Writes DIR/NAME.dat, DIR/NAME.gp and runs gnuplot (pngcairo) into DIR/NAME.png. Returns the
// PNG files written; a plot that could not be drawn is described in `errors`.
std::vector<std::string> write_plots(const Scenario& s, const RunData& run, const std::string& dir,
                                     std::vector<std::string>& errors);

// True if `file` starts with the PNG signature and has an IHDR of at least min_w x min_h.
bool is_png(const std::string& file, int min_w = 1, int min_h = 1);

}  // namespace ascento::scenario
