// `ascento graph DEPLOYMENT`: the deployment's processes, their nodes and the topics between them,
// as rqt_graph draws a ROS graph, but from what each node declares (`--describe`: its typed
// publishers and subscriptions, after configuration, before activation) rather than from a live
// system, so it shows a deployment before it runs.
#pragma once

#include <set>
#include <string>
#include <vector>

#include "ascento/launch/deployment.hpp"

namespace ascento::launch {

struct NodeGraph {
  std::string name;
  std::vector<std::string> publishes;  // manifest names ("tm/NAME" for a telemetry copy)
  std::vector<std::string> subscribes;
};

struct ProcessGraph {
  std::string process;
  std::string executable;
  std::vector<NodeGraph> nodes;
};

// The nodes of one `--describe` line. Throws std::runtime_error naming the process if `text`
// holds none.
std::vector<ProcessGraph> parse_describe(const std::string& process, const std::string& text);

// Runs every process of `d` with `--describe` (in a temporary folder, on DDS domain 232, nothing
// activated) and collects what its nodes declare. Throws std::runtime_error naming the process
// (file:line) whose description failed, with its stderr.
std::vector<ProcessGraph> describe_deployment(const Deployment& d, const std::string& bin_dir);

struct GraphOptions {
  std::set<std::string> hide = {"heartbeat"};  // topics left out (every node writes heartbeat)
};

// Graphviz DOT of the processes and topics (topic labels: name, type and rate from the
// manifest).
std::string to_dot(const std::string& name, const std::vector<ProcessGraph>& processes,
                   const GraphOptions& options = {});

}  // namespace ascento::launch
