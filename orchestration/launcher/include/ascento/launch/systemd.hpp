// systemd units for a deployment, so the robot's NUC boots into the stack: one service per
// process (Type=notify: the node reports READY=1 once active and WATCHDOG=1 with its heartbeat),
// Restart= from the respawn policy, the limits the real-time settings need, and a target that
// groups them.
#pragma once

#include <string>
#include <vector>

#include "ascento/launch/deployment.hpp"

namespace ascento::launch {

// The unit file name of a process: "ascento-<deployment>-<process>.service".
std::string unit_name(const Deployment& d, const ProcessSpec& p);

// Writes the units and "ascento-<deployment>.target" into `dir`; returns the paths written.
// Throws std::runtime_error if `dir` cannot be written.
std::vector<std::string> write_systemd_units(const Deployment& d, const std::string& bin_dir,
                                             const std::string& dir);

}  // namespace ascento::launch
