// Shared by the jump tests: the configuration files and a balanced, standing estimate.
#pragma once

#include <cstdlib>
#include <string>

#include "ascento/framework/params.hpp"
#include "ascento/jump/jump_config.hpp"
#include "ascento/jump/types.hpp"
#include "ascento/model/robot_params.hpp"

namespace ascento::jump::testing {

inline std::string config_dir() {
  const char* d = std::getenv("ASCENTO_CONFIG_DIR");
  return d ? d : ASCENTO_TEST_CONFIG_DIR;
}

struct Configs {
  model::RobotParams robot;
  JumpConfig jump;
};

inline Configs load_configs(const std::vector<std::string>& overrides = {}) {
  const auto tree =
      params::Tree::load({config_dir() + "/robot.yaml", config_dir() + "/jump.yaml"}, overrides);
  Configs c;
  c.robot = model::load_robot_params(tree.section("robot"));
  c.jump = load_jump_config(tree.section("jump"), c.robot);
  return c;
}

}  // namespace ascento::jump::testing
