// Shared by the jump tests: the robot's and the jump's parameters from the config files.
#pragma once

#include <string>
#include <vector>

#include "ascento/jump/jump_config.hpp"
#include "ascento/model/robot_params.hpp"
#include "ascento/testing/core_test_util.hpp"

namespace ascento::jump::testing {

// config/robot.yaml and config/jump.yaml with `overrides` ("jump.key=value").
inline auto load_configs(const std::vector<std::string>& overrides = {}) {
  return ascento::testing::load_robot_and_config("jump.yaml", "jump", model::load_robot_params,
                                                 load_jump_config, overrides);
}
using Configs = decltype(load_configs());

}  // namespace ascento::jump::testing
