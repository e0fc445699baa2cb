// A sim scenario: the world, the initial state, the deployment to launch, the seed, a timeline of
// operator commands and disturbances, and pass criteria over the recorded topics. Read from YAML
// (test/scenarios/*.yaml, format in orchestration/scenario/README.md):
//
//   scenario:
//     name: stick_hit
//     description: why this scenario, with the paper's numbers
//     deployment: composed            # composed | container | split | a deployment file
//     world: flat                     # a name of sim/worlds, or an inline `world:` mapping
//     initial_state: standing         # a name of sim/initial_states.yaml
//     seed: 7
//     duration_s: 6
//     operator: {initial_h_m: 0.45, timeline: [{t: 0, enable: true}]}
//     disturbances: [{kind: impulse, start_s: 2, vector: [4, 0, 0], point_body_m: [0, 0, 0.1]}]
//     events: [{t: 2.0, kill: estimator}, {t: 0.5, jump_params: {preset: onto_step}}]
//     plots: [stick_hit]
//     criteria:
//       - {name: tilt, why: ..., signal: theta_deg, reduce: max_abs, from_s: 2, below: 15}
//       - {name: up at the end, mode: balancing, when: final}
//     variables: {impulse: 4}         # ${impulse} anywhere in the file is replaced (envelope);
//                                     # ${source_root} is the repository
//     envelope: {variable: impulse, low: 2, high: 20, passes: low, resolution: 0.5, figure: ...}
//
// This library has no DDS: the runner binds it to the launcher and the recording.
#pragma once

#include <yaml-cpp/yaml.h>

#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "ascento/data/navigation.hpp"
#include "ascento/data/operator.hpp"
#include "ascento/sim/config.hpp"

namespace ascento::scenario {

// How a signal's samples in the window become one measured value.
enum class Reduce {
  kMax,
  kMin,
  kMaxAbs,
  kFinal,
  kMean,
  kDelta,
  kSettleTime,  // s from from_s until |x| stays below `threshold` to the window's end
  kFirstAbove,  // s from from_s to the first sample with x > threshold
  kTimeAbove,   // s spent with x > threshold
};
enum class Compare { kBelow, kAbove, kAtMost, kAtLeast };
enum class ModeWhen { kFinal, kEver, kNever, kThroughout };

struct Criterion {
  std::string name;
  std::string why;       // the reason for the numbers, reported with the result
  std::string location;  // "file:line" of the entry
  // A signal criterion (mode empty) or a mode criterion.
  std::string signal;
  Reduce reduce = Reduce::kMax;
  double threshold = 0;  // kSettleTime, kFirstAbove, kTimeAbove
  Compare compare = Compare::kBelow;
  double bound = 0;
  std::string unit;  // of the measured value, for the report
  std::string mode;  // robot mode name (balancing, safe_stop, ...)
  ModeWhen when = ModeWhen::kFinal;
  double from_s = 0;
  double to_s = std::numeric_limits<double>::infinity();
  // A precision criterion (how exactly the nominal robot does it: an apex within 0.03 m of the
  // request) rather than a safety or task one (no fall, no contact, arrived): robustness draws
  // report its spread and leave it out of their pass rate. A plain run judges it like any other.
  bool precision = false;
};

// Sent by the runner at sim time t (seen on robot_mode, so up to about 0.1 s late): give the
// events room before what depends on them.
struct Event {
  double t_s = 0;
  std::string kill;  // process of the deployment to SIGKILL before the step at sim time t, or
  std::string stop;  // one to SIGSTOP then, continued (SIGCONT) `stop_for_s` of wall time later,
  double stop_for_s = 0;  // or
  std::optional<data::JumpParams>
      jump_params;                 // a jump_params sample to publish then (0: the preset's), or
  std::optional<data::Goal> goal;  // a goal for the planner
  std::string location;
};

struct Envelope {
  std::string variable;
  double low = 0, high = 0;  // the search interval
  bool passes_low = true;    // the scenario passes at `low` and fails at `high` (else reversed)
  double resolution = 0;     // stop when the interval is this narrow
  std::string figure;        // what the found boundary means, with its unit
};

struct Scenario {
  std::string file;  // as given
  std::string name;
  std::string description;
  std::string deployment;       // resolved file path (repository-relative or absolute)
  std::string deployment_kind;  // composed | container | split | file
  std::string world_file;       // repository-relative, or empty when inline
  YAML::Node world_inline;      // the `world:` mapping when inline
  sim::WorldConfig world;       // the world either way (the map criteria compare with it)
  std::string initial_state = "standing";
  std::uint64_t seed = 1;
  double duration_s = 0;
  YAML::Node operator_section;  // operator_script section (null: no operator process)
  YAML::Node disturbances;      // simulator.disturbances (a sequence, maybe null)
  std::map<std::string, std::string> stack_params;  // -p for every component process
  std::map<std::string, std::string> sim_params;    // -p for the simulator process
  std::vector<Event> events;
  // The goals the operator script sends (its timeline's `goal:` entries), for the criteria.
  struct TimedGoal {
    double t_s = 0;
    data::Goal goal;
  };
  std::vector<TimedGoal> goals;
  std::vector<std::string> plots;
  std::vector<Criterion> criteria;
  std::map<std::string, std::string> variables;  // after --set
  std::optional<Envelope> envelope;
};

// Every plot kind the runner draws (plots.cpp).
const std::vector<std::string>& plot_kinds();
// The signals a criterion may name (signals.cpp).
const std::vector<std::string>& signal_names();
// Robot mode names <-> MODE_* numbers of control.idl (data::to_string names; "mode N" for a
// number the IDL does not name).
std::optional<int> mode_number(const std::string& name);
std::string mode_name(int mode);

// Reads a scenario. `sets` ("name=value") override the file's variables. `source_root` resolves
// the deployment and world names. Throws params::ConfigError ("file:line: key: reason") for any
// malformed entry, unknown key, unknown signal, plot or mode, an unsorted timeline, a variable
// used but not defined, or a missing deployment or world file.
Scenario load_scenario(const std::string& file, const std::string& source_root,
                       const std::vector<std::string>& sets = {});

// The file's text with ${name} replaced by the variables' values (after `sets`); throws
// params::ConfigError naming the line of a ${name} that has no value.
std::string substitute_variables(const std::string& text, const std::string& file,
                                 const std::map<std::string, std::string>& values);

}  // namespace ascento::scenario
