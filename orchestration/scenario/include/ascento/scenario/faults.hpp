// The fault-injection suite: every process of a deployment killed (SIGKILL) and stopped
// (SIGSTOP) in each phase of the robot's motion, in lockstep so that every outcome repeats, each
// judged against the reaction the hazard table promises, written as an outcome table (Markdown
// and JSON). Read from YAML (test/faults/suite.yaml):
//
//   faults:
//     description: what the suite shows
//     stop_for_s: 3                    # a SIGSTOP lasts this long (wall time)
//     phases:                          # a scenario each: the phase's healthy run
//       - {name: balancing, scenario: test/faults/balancing.yaml, at_s: 1.5}
//     signals: [kill, stop]
//     processes:
//       - name: estimator
//         safe_within_steps: 10        # the bound for reaction `safe`
//         expect:                      # per phase: safe | unchanged, or with its own bound:
//           balancing: safe
//           jump flight: {reaction: safe, within_steps: 500, why: the landing comes first}
//         why: the reason for the expectation
//
// Reactions: `safe` (from the fault's step + safe_within_steps on, every step's drives execute
// a safe command, drives_safe, to the end; the axle travels at most max_travel_m from then
// on; |theta| stays within max_tilt_deg: a fall onto the body, not a roll-over; at rest at
// the end) or `unchanged` (the run's state hash is the healthy run's: the
// loop never depended on the process). No DDS and no processes here: `ascento scenario faults`
// runs the cases.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "ascento/scenario/report.hpp"
#include "ascento/scenario/scenario.hpp"

namespace ascento::scenario {

enum class Reaction { kSafe, kUnchanged };

struct FaultPhase {
  std::string name, scenario_file;
  double at_s = 0;  // sim time of the fault: before the step at this time
};

// What a phase expects of a process's fault: a reaction, and for `safe` its bound (the
// process's unless the phase says otherwise, with its own reason).
struct FaultExpectation {
  Reaction reaction = Reaction::kSafe;
  int safe_within_steps = 10;
  std::string why;  // the phase's reason, if it has one of its own
};

struct FaultProcess {
  std::string name, why;
  int safe_within_steps = 10;
  std::map<std::string, FaultExpectation> expect;  // by phase name
};

struct FaultSuite {
  std::string file, description;
  double stop_for_s = 3;
  double max_travel_m = 0.5;  // axle path after the fault, for `safe`
  double rest_speed_m_s = 0.05;
  double max_tilt_deg = 120;  // |theta| after the fault, for `safe`: a fall, not a roll-over
  std::vector<FaultPhase> phases;
  std::vector<std::string> signals;  // kill, stop
  std::vector<FaultProcess> processes;
};

// Throws params::ConfigError ("file:line: key: reason") for a malformed suite: an unknown key,
// signal or reaction, a phase the processes' `expect` does not name (or names twice), a phase
// scenario that does not load.
FaultSuite load_fault_suite(const std::string& file, const std::string& source_root);

struct FaultCase {
  std::string phase, process, signal;  // signal: kill | stop
  double at_s = 0;
  Reaction expect = Reaction::kSafe;
  int safe_within_steps = 10;
  std::string why;
  std::string id() const;  // "balancing/estimator/kill"
};

// Every (phase, process, signal) of the suite, in file order (phases outermost).
std::vector<FaultCase> expand(const FaultSuite& suite);

// The phase's scenario with the fault's event added and the file's criteria dropped (the
// suite's checks replace them): the run of one case.
Scenario case_scenario(const Scenario& phase, const FaultCase& c, const FaultSuite& suite);

// What one case's run showed.
struct FaultOutcome {
  FaultCase c;
  bool ran = false;  // the simulator ran the whole duration
  double safe_after_steps =
      -1;                       // steps from the fault until drives_safe holds to the end; -1 never
  double travel_after_m = -1;   // axle path from the first safe step to the end; -1 unknown
  double final_speed_m_s = -1;  // max |v| over the last 0.3 s; -1 unknown
  double max_tilt_deg = -1;     // max |theta| after the fault; -1 unknown
  bool body_contact = false;    // the body touched the ground after the fault
  std::string final_mode;       // the last robot_mode, "" if none
  double last_mode_s = -1;      // its stamp (a dead supervisor's last report)
  std::string state_hash, healthy_hash;
  bool respawned = false;  // the launcher started the process again
  bool pass = false;
  std::string verdict;    // why it passed or failed, one line
  std::string reproduce;  // the command that repeats the case alone
  double wall_s = 0;
};

// Judges a case's run against its expectation. `healthy_hash` is the phase's own run's.
FaultOutcome judge(const FaultCase& c, const FaultSuite& suite, const Outcome& run,
                   const std::string& healthy_hash, const std::string& launch_log);

// The outcome table: Markdown (the hazard table's reactions, then one row per case) and JSON.
std::string faults_markdown(const FaultSuite& suite, const std::vector<FaultOutcome>& outcomes,
                            const std::map<std::string, std::string>& healthy_hashes);
std::string faults_json(const FaultSuite& suite, const std::vector<FaultOutcome>& outcomes,
                        const std::map<std::string, std::string>& healthy_hashes);

}  // namespace ascento::scenario
