// Loading config/robot.yaml and config/controllers.yaml in the LQR tests.
#pragma once

#include <cstdlib>
#include <string>

#include "ascento/data/control.hpp"
#include "ascento/framework/params.hpp"
#include "ascento/lqr/lqr_config.hpp"
#include "ascento/model/robot_params.hpp"

namespace ascento::lqr::testing {

inline std::string config_dir() {
  const char* d = std::getenv("ASCENTO_CONFIG_DIR");
  return d ? d : ASCENTO_TEST_CONFIG_DIR;
}

struct Configs {
  model::RobotParams robot;
  LqrConfig lqr;
};

inline Configs load_configs() {
  const auto tree = ascento::params::Tree::load(
      {config_dir() + "/robot.yaml", config_dir() + "/controllers.yaml"});
  Configs c;
  c.robot = model::load_robot_params(tree.section("robot"));
  c.lqr = load_lqr_config(tree.section("lqr"), c.robot);
  return c;
}

// A setpoint with the references the LQR follows (the rest zero).
inline data::Setpoint setpoint(double v_m_s, double omega_rad_s, double h_m) {
  data::Setpoint s;
  s.v_m_s = v_m_s;
  s.omega_rad_s = omega_rad_s;
  s.h_m = h_m;
  return s;
}

}  // namespace ascento::lqr::testing
