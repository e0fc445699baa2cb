// Parameter files (config/*.yaml, hardware/config/hardware.yaml) through the loaders every
// process runs at start-up: YAML text, then each section present through its loader (robot,
// estimator, lqr, supervisor, jump, recovery, planner, the four drivers).
// Invariant: a bad file is refused with params::ConfigError ("file:line: key: reason") and
// nothing else: no other exception, no crash, no hang. A config the loaders accept passes
// the drivers' own validation (their loaders run it).
#include <cstdint>
#include <exception>
#include <string>
#include <typeinfo>

#include "ascento/estimator/estimator_params.hpp"
#include "ascento/framework/params.hpp"
#include "ascento/hardware/hips/hip_config.hpp"
#include "ascento/hardware/serial/serial_config.hpp"
#include "ascento/hardware/wheels/epos4_config.hpp"
#include "ascento/jump/jump_config.hpp"
#include "ascento/lqr/lqr_config.hpp"
#include "ascento/model/robot_params.hpp"
#include "ascento/planner/planner_config.hpp"
#include "ascento/recovery/recovery_config.hpp"
#include "ascento/supervisor/supervisor_params.hpp"
#include "fuzz_input.hpp"

namespace {

namespace params = ascento::params;
namespace model = ascento::model;

// The robot the controllers' sections are read against when the input has none of its own.
const model::RobotParams& nominal_robot() {
  static const model::RobotParams r = model::load_robot_params(
      params::Tree::load({std::string(ASCENTO_CONFIG_DIR) + "/robot.yaml"}).section("robot"));
  return r;
}

// Runs one loader: a ConfigError is the expected refusal; anything else escaping is a finding.
template <class F>
void refused_or_loaded(const char* what, F&& load) {
  try {
    load();
  } catch (const params::ConfigError&) {
  } catch (const std::exception& e) {
    ASCENTO_FUZZ_CHECK(false, "%s: %s escaped instead of a ConfigError: %s", what, typeid(e).name(),
                       e.what());
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  (void)nominal_robot();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  params::Tree tree;
  try {
    tree = params::Tree::from_string(text, "fuzz.yaml");
  } catch (const params::ConfigError&) {
    return 0;
  } catch (const std::exception& e) {
    ASCENTO_FUZZ_CHECK(false, "reading the YAML: %s escaped instead of a ConfigError: %s",
                       typeid(e).name(), e.what());
  }
  model::RobotParams robot = nominal_robot();
  if (tree.has_section("robot"))
    refused_or_loaded("robot", [&] { robot = model::load_robot_params(tree.section("robot")); });
  auto each = [&](const char* section, auto&& load) {
    if (tree.has_section(section))
      refused_or_loaded(section, [&] { (void)load(tree.section(section)); });
  };
  each("estimator",
       [](const params::Node& n) { return ascento::estimator::load_estimator_params(n); });
  each("lqr", [&](const params::Node& n) { return ascento::lqr::load_lqr_config(n, robot); });
  each("jump", [&](const params::Node& n) { return ascento::jump::load_jump_config(n, robot); });
  each("recovery",
       [&](const params::Node& n) { return ascento::recovery::load_recovery_config(n, robot); });
  each("planner",
       [&](const params::Node& n) { return ascento::planner::load_planner_config(n, robot); });
  each("wheels",
       [](const params::Node& n) { return ascento::hardware::wheels::load_epos4_config(n); });
  each("hips", [](const params::Node& n) { return ascento::hardware::hips::load_hip_config(n); });
  each("imu", [](const params::Node& n) { return ascento::hardware::serial::load_imu_config(n); });
  each("tof", [](const params::Node& n) { return ascento::hardware::serial::load_tof_config(n); });
  if (tree.has_section("supervisor") && tree.has_section("robot"))
    refused_or_loaded("supervisor",
                      [&] { (void)ascento::supervisor::load_supervisor_params(tree); });
  return 0;
}
