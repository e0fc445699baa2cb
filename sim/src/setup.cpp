#include "ascento/sim/setup.hpp"

#include <cstdlib>

namespace ascento::sim {

std::string default_config_dir() {
  if (const char* env = std::getenv("ASCENTO_CONFIG_DIR"); env && *env) return env;
  return std::string(ASCENTO_SIM_DIR) + "/../config";
}

std::string default_sim_dir() { return ASCENTO_SIM_DIR; }

SimFiles default_sim_files(SimFiles f) {
  if (f.robot_yaml.empty()) f.robot_yaml = default_config_dir() + "/robot.yaml";
  if (f.sim_yaml.empty()) f.sim_yaml = default_config_dir() + "/sim.yaml";
  if (f.world_yaml.empty()) f.world_yaml = default_sim_dir() + "/worlds/flat.yaml";
  if (f.initial_states_yaml.empty()) {
    f.initial_states_yaml = default_sim_dir() + "/initial_states.yaml";
  }
  return f;
}

SimSetup load_sim_setup(const SimFiles& files_in, const std::string& initial_state,
                        const std::vector<std::string>& overrides) {
  const SimFiles f = default_sim_files(files_in);
  const params::Tree tree = params::Tree::load(
      {f.robot_yaml, f.sim_yaml, f.world_yaml, f.initial_states_yaml}, overrides);
  SimSetup s;
  s.robot = model::load_robot_params(tree.section("robot"));
  s.sim = load_sim_config(tree.section("sim"));
  s.world = load_world_config(tree.section("world"));
  s.initial = load_initial_state(tree.section("initial_states"), initial_state);
  return s;
}

}  // namespace ascento::sim
