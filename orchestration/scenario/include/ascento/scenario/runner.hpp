// Runs a scenario: writes its deployment (the scenario's base deployment plus the recorder, the
// scripted operator and the simulator's scenario settings), launches it in lockstep, plays the
// events, evaluates the criteria on the recording and writes the report, JUnit XML and plots.
#pragma once

#include <string>
#include <vector>

#include "ascento/scenario/report.hpp"
#include "ascento/scenario/scenario.hpp"

namespace ascento::scenario {

struct RunOptions {
  std::string source_root;   // repository root (config/, sim/)
  std::string bin_dir;       // the build's bin/ (ascento-launch, the nodes)
  std::string out_dir;       // emptied, then holds everything the run writes
  int domain = 0;            // DDS domain of the run
  bool keep = false;         // keep the recording and logs of a passing run too
  bool signals = false;      // also write every signal as signals/NAME.csv (t_s,value)
  bool progress = true;      // a progress line on stderr
  bool keep_data = false;    // keep the recorded signals in Outcome::data
  std::string command_line;  // how this run was asked for, for the reproduce line
};

// The deployment file the run launches (written into out_dir with its generated configs): the
// scenario's base deployment with the overlay of a scenario run (launch::apply_overlay): the
// recorder and the scripted operator added, the simulator's settings, stack_params and
// sim_params, killed processes non-fatal. Throws params::ConfigError naming the scenario file
// (key scenario.deployment) for a base without processes or simulator, or naming the event's
// line (scenario.events.kill) for an event naming no process of the base; std::runtime_error if
// a file cannot be written.
std::string write_deployment(const Scenario& s, const RunOptions& o);

// Runs it to the end. Never throws for a failure of the stack: that is a failed outcome.
Outcome run_scenario(const Scenario& s, const RunOptions& o);

}  // namespace ascento::scenario
