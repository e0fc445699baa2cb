// The supervisor's parameters: the shipped files load, and bad values stop with file:line: key.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "ascento/supervisor/supervisor_params.hpp"

namespace sv = ascento::supervisor;
namespace params = ascento::params;

namespace {

std::string read(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

const std::string kRobot = read(std::string(ASCENTO_TEST_CONFIG_DIR) + "/robot.yaml");

std::string error_of(const std::string& supervisor_yaml) {
  try {
    sv::load_supervisor_params(
        params::Tree::from_string(kRobot + "\n" + supervisor_yaml, "t.yaml"));
  } catch (const params::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(SupervisorParams, ShippedFilesLoadWithTheRobotsLimits) {
  const std::string dir = ASCENTO_TEST_CONFIG_DIR;
  const auto tree = params::Tree::load({dir + "/robot.yaml", dir + "/controllers.yaml"});
  const auto p = sv::load_supervisor_params(tree);
  EXPECT_DOUBLE_EQ(p.wheel_torque_limit_nm, 3.5);
  EXPECT_DOUBLE_EQ(p.hip_torque_limit_nm, 40.0);
  EXPECT_DOUBLE_EQ(p.hip_speed_limit_rad_s, 12.0);
  EXPECT_DOUBLE_EQ(p.height_min_m, 0.31);
  EXPECT_DOUBLE_EQ(p.height_max_m, 0.66);
  EXPECT_DOUBLE_EQ(p.v_max_m_s, 2.2);
  EXPECT_DOUBLE_EQ(p.omega_max_rad_s, 1.1);
  EXPECT_TRUE(p.wait_for[0]);
  EXPECT_FALSE(p.wait_for[1]);
  EXPECT_LE(p.estimate_stale_steps, 9);
}

TEST(SupervisorParams, BadValuesNameFileLineAndKey) {
  EXPECT_EQ(error_of("supervisor: {}\n"), "");
  const std::string typo = error_of("supervisor:\n  setpoint:\n    v_max: 2.0\n");
  EXPECT_NE(typo.find("t.yaml:"), std::string::npos) << typo;
  EXPECT_NE(typo.find("v_max"), std::string::npos) << typo;
  const std::string range = error_of("supervisor:\n  fusion:\n    estimate_stale_steps: 20\n");
  EXPECT_NE(range.find("estimate_stale_steps"), std::string::npos) << range;
  // A limit looser than the robot's motor is refused.
  const std::string loose = error_of("supervisor:\n  safety:\n    wheel_torque_limit_nm: 5.0\n");
  EXPECT_NE(loose.find("wheel_torque_limit_nm"), std::string::npos) << loose;
  const std::string h = error_of("supervisor:\n  setpoint:\n    height_default_m: 0.9\n");
  EXPECT_NE(h.find("height_default_m"), std::string::npos) << h;
  const std::string up =
      error_of("supervisor:\n  safety:\n    upright_tilt_rad: 0.8\n    tilt_limit_rad: 0.5\n");
  EXPECT_NE(up.find("upright_tilt_rad"), std::string::npos) << up;
  const std::string wheels = error_of("supervisor:\n  safe_state:\n    wheels: brake\n");
  EXPECT_NE(wheels.find("wheels"), std::string::npos) << wheels;
  // Without the robot section there is nothing to check proposals against.
  try {
    sv::load_supervisor_params(params::Tree::from_string("supervisor: {}\n", "s.yaml"));
    FAIL() << "no robot section accepted";
  } catch (const params::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("robot"), std::string::npos) << e.what();
  }
}

}  // namespace
