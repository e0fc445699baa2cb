// The main() of every node process and container.
//
//   <exe> [--node TYPE[:NAME]]... [--config FILE]... [-p section.key=value]...
//         [--domain N] [--qos FILE] [--participant-profile NAME] [--qos-variant rt]
//         [--manifest FILE] [--sim-time] [--name PROCESS] [--list-nodes] [--help]
//
// Order: parse arguments, read and validate every node's parameters (a bad file exits with
// status 2 and "file:line: key: reason" before any thread starts), block SIGINT/SIGTERM, create
// the participant, construct the nodes, activate them, run until a signal or a node's
// request_shutdown(), then shut the nodes down (stop commands), delete every DDS entity and exit.
#pragma once

#include <string>
#include <vector>

namespace ascento::fw {

// Exit codes of run_main.
inline constexpr int kExitOk = 0;
inline constexpr int kExitRuntimeError = 1;
inline constexpr int kExitConfigError = 2;
inline constexpr int kExitUsage = 64;

int run_main(int argc, char** argv, const std::string& default_node_type);

// The options of run_main that take a value ("--config FILE", "-p K=V", ...): for tools that
// put their own options in front of run_main and pass the rest through.
const std::vector<std::string>& options_with_value();

}  // namespace ascento::fw
