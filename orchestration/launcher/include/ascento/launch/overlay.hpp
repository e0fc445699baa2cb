// The deployment of one lockstep run, made from a committed base deployment
// (config/deployments/*.yaml) and an overlay that names what the run changes. The scenario runner
// (`ascento scenario run`) and the closed-loop tests (test/closed_loop) both make their
// deployments here, so what a run changes in a base is written once. YAML in, YAML out: no DDS.
//
// What apply_overlay does to the base's `deployment:` mapping; every other key of the base stays:
//  - `name`; `qos_variant` if the overlay sets one (else the base's stays); `shutdown` if the
//    base has none and the overlay gives one.
//  - `params`: each "SECTION.key" is set on every process of the base, but a simulator process
//    (executable ascento_sim), that hosts node SECTION (a process with `nodes:` lists it as TYPE or
//    TYPE:NAME; one without is the executable ascento_SECTION), over the base's value of the same
//    key. In order: a later entry wins.
//  - `non_fatal`: each named process of the base gets `fatal: false` (a run that kills it).
//  - added processes: the overlay's `processes`, then the scripted operator (`operator_script`),
//    after the base's; the simulator last. Where the simulator is a node of a container (a
//    process with `nodes:` listing `simulator`), every added process marked `composable` (the
//    operator is) joins that container instead: its node type (its executable without
//    `ascento_`) is added to `nodes`, its `config` files to the container's, its `params` and
//    `args` to the container's. OverlaidDeployment::host_of says where each added process runs.
//    With a scripted operator, every process hosting the supervisor gets
//    supervisor.fusion.wait_for_operator = true unless it sets the key itself (the operator
//    publishes on every lockstep step: each step waits for its command).
//  - the simulator (the base's process with executable ascento_sim, or the container hosting
//    node `simulator`):
//      its `simulator` section is config/simulator.yaml with the run's settings (mode lockstep,
//      seed, initial_state, duration_s, lockstep.end_linger_s, disturbances, expect_readers),
//      written as OUT/simulator.yaml, which takes that file's place in the process's `config:`;
//      the run's world (if it names one) takes the place of the base's sim/worlds/*.yaml;
//      every other config path is made absolute against the root;
//      the base's `params` for simulator.seed, .initial_state, .duration_s and .mode are
//      dropped (the run's win), then the overlay's simulator params are set;
//      `after:` is every other process of the base and every added process marked
//      `simulator_after`; `ends_deployment` is the overlay's.
//  - lockstep.expect_readers (readers step 0 waits for), per topic: the larger of the count in
//    config/simulator.yaml and the number of processes hosting one of the topic's
//    `count_readers` sections (over the base and the added processes), plus `extra_readers`. A
//    count the base sets in the simulator's params (simulator.lockstep.expect_readers.TOPIC)
//    stays there, plus `extra_readers`.
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace ascento::launch {

// Where a request of the overlay comes from, for params::ConfigError (location "file:line" or
// "file", key): a run's error names the file and key that asked for the change, not the base.
struct OverlayOrigin {
  std::string location;
  std::string key;
};

using ParamList = std::vector<std::pair<std::string, std::string>>;  // "section.key", value

// A process the overlay adds to the base.
struct AddedProcess {
  YAML::Node entry;             // a process entry as in a deployment file
  bool simulator_after = true;  // the simulator starts once it is ready
  // A node executable (ascento_NODE) that may run as node NODE in the simulator's container.
  bool composable = false;
};

// A process of the base the overlay names.
struct NamedProcess {
  std::string name;
  OverlayOrigin origin;
};

struct ShutdownTimeouts {
  double sigint_timeout_s = 5;
  double sigterm_timeout_s = 3;
};

// The simulator's settings for the run (config/simulator.yaml documents each).
struct LockstepSimulator {
  std::uint64_t seed = 1;
  std::string initial_state = "standing";  // a name of sim/initial_states.yaml
  double duration_s = 0;                   // s of sim time; 0: until stopped
  double end_linger_s = 0;                 // s of wall time the writers stay up after the end
  YAML::Node disturbances;                 // a sequence replaces the file's; else kept
  std::string world_file;                  // root-relative or absolute sim/worlds/*.yaml, or:
  YAML::Node world;                        // a `world:` mapping, written as OUT/world.yaml
  // Readers of a topic step 0 waits for: the processes hosting these node sections...
  std::map<std::string, std::vector<std::string>> count_readers;
  // ...and readers the deployment's nodes do not show (a recorder, a test's own participant).
  std::map<std::string, int> extra_readers;
  // Sim times before whose steps the simulator stops itself (SIGSTOP) for a harness to act and
  // continue it (simulator.lockstep.pause_at_s); ascending.
  std::vector<double> pause_at_s;
  ParamList params;              // -p on the simulator, set last
  bool ends_deployment = false;  // its exit ends the deployment
};

struct DeploymentOverlay {
  std::string base;  // the base deployment file: root-relative or absolute, named in errors
  // Who chose the base, for errors about it; empty: the base file and key deployment.processes.
  OverlayOrigin base_origin;
  std::string name;
  // Unset: the base's (the lockstep bases between processes say `reliable`: every sample is a
  // step of the loop; the single-process one keeps best effort, see sim-single.yaml).
  std::optional<std::string> qos_variant;
  std::optional<ShutdownTimeouts> shutdown;  // if the base sets none
  ParamList params;                          // to the processes hosting each key's section
  std::vector<NamedProcess> non_fatal;       // processes of the base: fatal: false
  std::vector<AddedProcess> processes;
  YAML::Node operator_script;  // the operator_script section; null: no scripted operator
  LockstepSimulator simulator;
  // The first line of every file written ("# " prepended).
  std::string note = "Written for one lockstep run; not to be edited.";
};

// A file the overlaid deployment's processes read, to be written before it is launched.
struct GeneratedFile {
  std::string path;  // in the output folder
  YAML::Node content;
};

struct OverlaidDeployment {
  YAML::Node file;  // {deployment: ...}
  std::vector<GeneratedFile> configs;
  std::string simulator_process;  // the name of the process that runs the simulator
  // Added process name -> the process that runs it (itself, or the simulator's container).
  std::map<std::string, std::string> host_of;
};

// What write_overlaid_deployment wrote.
struct WrittenDeployment {
  std::string file;  // OUT/deployment.yaml
  std::string simulator_process;
  std::map<std::string, std::string> host_of;
  // The process whose log holds what `process` (a base or added process name) prints.
  std::string log_of(const std::string& process) const {
    const auto it = host_of.find(process);
    return it == host_of.end() ? process : it->second;
  }
};

// The base (a parsed deployment file) with the overlay applied; `root` is the repository root
// (config/simulator.yaml, relative config paths), `out_dir` the folder the generated configs
// are to be written to (their paths in the result). Reads config/simulator.yaml; writes nothing.
// Throws params::ConfigError(origin, key, reason) naming the overlay's origin for a base
// without deployment.processes or without an ascento_sim process, and a non_fatal name that is
// not a process of the base (the reason lists the base's processes).
OverlaidDeployment apply_overlay(const YAML::Node& base, const DeploymentOverlay& overlay,
                                 const std::string& root, const std::string& out_dir);

// Loads the base, applies the overlay and writes the generated configs and
// OUT/deployment.yaml; returns that file's path and where the processes run. Throws as
// apply_overlay, params::ConfigError naming the base's origin for a base that cannot be read,
// std::runtime_error for a file that cannot be written.
WrittenDeployment write_overlaid_deployment(const DeploymentOverlay& overlay,
                                            const std::string& root, const std::string& out_dir);

// Whether a process entry hosts the node whose parameter section is `section` (see above).
bool hosts(const YAML::Node& process, const std::string& section);

}  // namespace ascento::launch
