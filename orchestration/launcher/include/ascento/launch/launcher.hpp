// The process supervisor behind `ascento launch`: starts a deployment's processes in order,
// waits for readiness (heartbeats over DDS), prefixes and logs their output, applies real-time
// settings, respawns per policy, watches heartbeats, cleans up /dev/shm after dead processes and
// shuts everything down on SIGINT/SIGTERM (SIGINT, then SIGTERM, then SIGKILL) with no orphans.
#pragma once

#include <string>

#include "ascento/launch/deployment.hpp"

namespace ascento::launch {

struct LaunchOptions {
  std::string bin_dir;   // where executables named without a path are
  std::string log_dir;   // one <process>.log per process
  int domain = -1;       // overrides the file's domain; -1: file, then environment, then 0
  std::string host;      // start only processes of this host (and those with no host)
  std::string qos_file;  // generated for the discovery mode, or given
  bool quiet = false;    // do not echo the processes' output on stdout
};

// Runs the deployment until it ends; returns the launcher's exit status: 0 when it was shut down
// by a signal or ended by an ends_deployment process with status 0; that process's status when
// non-zero; 1 for a fatal failure; 2 for a configuration problem found at start.
int run_deployment(const Deployment& deployment, const LaunchOptions& options);

// The Fast DDS XML profile file for the deployment's discovery mode (the embedded profiles with
// a participant profile "ascento.deployment" added), or "" for multicast. Written to `path`.
std::string write_discovery_profiles(const Deployment& d, const std::string& path);

}  // namespace ascento::launch
