// Locating and loading config/robot.yaml in the model's tests, optionally with one value changed.
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "ascento/framework/params.hpp"
#include "ascento/model/robot_params.hpp"

namespace ascento::model::testing {

inline std::string config_dir() {
  const char* d = std::getenv("ASCENTO_CONFIG_DIR");
  return d ? d : ASCENTO_TEST_CONFIG_DIR;
}

inline std::string robot_yaml() { return config_dir() + "/robot.yaml"; }

inline RobotParams load_robot() {
  const auto tree = ascento::params::Tree::load({robot_yaml()});
  return load_robot_params(tree.section("robot"));
}

namespace detail {
// Recursion (not `node = node[key]`, which in yaml-cpp overwrites the node's content).
inline void set_path(YAML::Node node, const std::vector<std::string>& parts, std::size_t i,
                     const std::string& value) {
  if (i + 1 == parts.size()) {
    node[parts[i]] = YAML::Load(value);
  } else {
    set_path(node[parts[i]], parts, i + 1, value);
  }
}
}  // namespace detail

// config/robot.yaml with `dotted.path=value` applied (e.g. "robot.body.mass_kg=-1"), loaded
// from text under the name "robot.yaml" so errors still name the file.
inline RobotParams load_robot_with(const std::string& assignment) {
  YAML::Node root = YAML::LoadFile(robot_yaml());
  const auto eq = assignment.find('=');
  std::vector<std::string> parts;
  std::stringstream path(assignment.substr(0, eq));
  for (std::string p; std::getline(path, p, '.');) parts.push_back(p);
  detail::set_path(root, parts, 0, assignment.substr(eq + 1));
  YAML::Emitter out;
  out << root;
  const auto tree = ascento::params::Tree::from_string(out.c_str(), "robot.yaml");
  return load_robot_params(tree.section("robot"));
}

}  // namespace ascento::model::testing
