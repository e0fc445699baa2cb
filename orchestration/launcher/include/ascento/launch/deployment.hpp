// A deployment file: which processes run, how they are configured, in which order they start,
// what happens when they fail. Read by `ascento launch` (and by the systemd unit generator).
//
//   deployment:
//     name: sim
//     domain: 0                       # optional; else --domain, else $ASCENTO_DOMAIN_ID, else 0
//     participant_profile: ascento.participant
//     qos_variant: ""                 # e.g. rt
//     security: build/security        # optional: DDS Security for every process, each as the
//                                     # identity named like it (`ascento security init`)
//     discovery: {mode: multicast}    # or {mode: initial_peers, peers: [10.0.0.2]}
//                                     # or {mode: server, server: "10.0.0.1:11811"}
//     environment: {NAME: value}
//     shutdown: {sigint_timeout_s: 5, sigterm_timeout_s: 3}
//     processes:
//       - name: estimator
//         executable: ascento_estimator   # a name in the build's bin/ (or a path)
//         args: []
//         config: [config/robot.yaml]     # --config each, relative to the repository root
//         params: {estimator.rate_hz: 1000}   # -p each
//         nodes: [estimator]              # --node each (containers host several)
//         env: {NAME: value}
//         after: [sim]                    # start once these are ready
//         ready: heartbeat                # heartbeat (of every node) | started | exited
//         ready_timeout_s: 20
//         respawn: {policy: never, max_restarts: 3, backoff_s: 0.5}   # or on_failure
//         fatal: true                     # its final failure brings the deployment down
//         ends_deployment: false          # its exit ends the deployment with its status
//         heartbeat_timeout_s: 2          # silence after readiness: reported, then policy
//         realtime: {priority: 0, cpus: [], mlockall: false}
//         host: ""                        # with `ascento launch --host H`, only H's processes
//                                         # start here; the others are awaited by heartbeat
#pragma once

#include <map>
#include <string>
#include <vector>

#include "ascento/framework/params.hpp"

namespace ascento::launch {

enum class Readiness { kHeartbeat, kStarted, kExited };
enum class RespawnPolicy { kNever, kOnFailure };
enum class DiscoveryMode { kMulticast, kInitialPeers, kServer };

struct RealtimeSettings {
  int priority = 0;       // SCHED_FIFO priority 1..99; 0 = normal scheduling
  std::vector<int> cpus;  // CPU affinity; empty = any
  bool mlockall = false;  // lock all memory (done by the process: ASCENTO_MLOCKALL=1)
};

struct ProcessSpec {
  std::string name;
  std::string executable;
  std::vector<std::string> args;
  std::vector<std::string> config;  // resolved to absolute paths
  std::vector<std::pair<std::string, std::string>> params;
  std::vector<std::string> nodes;  // node types, "TYPE[:NAME]"
  std::map<std::string, std::string> env;
  std::vector<std::string> after;
  Readiness ready = Readiness::kHeartbeat;
  double ready_timeout_s = 20;
  RespawnPolicy respawn = RespawnPolicy::kNever;
  int max_restarts = 3;
  double backoff_s = 0.5;
  bool fatal = true;
  bool ends_deployment = false;
  double heartbeat_timeout_s = 2;
  RealtimeSettings realtime;
  std::string host;      // empty: every host
  std::string location;  // "file:line" of the entry, for messages

  // The node names whose heartbeats make the process ready: the NAME part of each node, or the
  // process name if it lists no nodes.
  std::vector<std::string> heartbeat_names() const;
};

struct Discovery {
  DiscoveryMode mode = DiscoveryMode::kMulticast;
  std::vector<std::string> peers;  // IPv4 addresses (initial_peers)
  std::string server;              // "address:port" (server)
};

struct Deployment {
  std::string name;
  std::string file;
  int domain = -1;  // -1: not set in the file
  std::string participant_profile = "ascento.participant";
  std::string qos_variant;
  // DDS Security: the folder `ascento security init` wrote (absolute); "" = off.
  std::string security_dir;
  Discovery discovery;
  std::map<std::string, std::string> env;
  double sigint_timeout_s = 5;
  double sigterm_timeout_s = 3;
  std::vector<ProcessSpec> processes;  // in a valid start order (dependencies first)
};

// Reads and validates a deployment file. Paths in `config:` are resolved against `root` (the
// repository root). Throws params::ConfigError ("file:line: key: reason") for a malformed entry,
// an unknown key, a duplicate process name, an `after:` naming no process, or a dependency cycle.
Deployment load_deployment(const std::string& file, const std::string& root,
                           const std::vector<std::string>& overrides = {});

// The argv of a process: executable (resolved in `bin_dir` unless it holds a '/'), then --node,
// --config, -p entries, then args.
std::vector<std::string> command_line(const ProcessSpec& p, const std::string& bin_dir);

}  // namespace ascento::launch
