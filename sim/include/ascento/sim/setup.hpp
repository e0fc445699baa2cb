// Loading a whole simulator set-up from files: config/robot.yaml (`robot`), config/sim.yaml
// (`sim`), a world file (`world`) and sim/initial_states.yaml (`initial_states`).
#pragma once

#include <string>
#include <vector>

#include "ascento/model/robot_params.hpp"
#include "ascento/sim/config.hpp"

namespace ascento::sim {

struct SimSetup {
  model::RobotParams robot;
  SimConfig sim;
  WorldConfig world;
  InitialState initial;
};

struct SimFiles {
  std::string robot_yaml;           // default: <config dir>/robot.yaml
  std::string sim_yaml;             // default: <config dir>/sim.yaml
  std::string world_yaml;           // default: <sim dir>/worlds/flat.yaml
  std::string initial_states_yaml;  // default: <sim dir>/initial_states.yaml
};

// The config directory: $ASCENTO_CONFIG_DIR if set, else the source tree's config/.
std::string default_config_dir();
// The sim directory of the source tree (worlds, initial states).
std::string default_sim_dir();
// Fills empty fields of `files` with the defaults above.
SimFiles default_sim_files(SimFiles files = {});

// Throws ascento::params::ConfigError ("file:line: key: reason").
// `overrides` are "section.key=value" (e.g. "sim.physics_rate_hz=8000").
SimSetup load_sim_setup(const SimFiles& files, const std::string& initial_state,
                        const std::vector<std::string>& overrides = {});

}  // namespace ascento::sim
