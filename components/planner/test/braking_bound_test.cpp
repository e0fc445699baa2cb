// The stopping model of config/planner.yaml is the one the closed loop is held to: the bound of
// test/scenarios/braking_distance.yaml is stopping_distance(1.0 m/s) from the planner's own
// configuration, so a change of either that the other does not follow fails here, and a model
// the robot outruns fails the scenario.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <string>

#include "ascento/framework/params.hpp"
#include "ascento/model/robot_params.hpp"
#include "ascento/planner/follower.hpp"
#include "ascento/planner/planner_config.hpp"

namespace ascento::planner {
namespace {

TEST(BrakingScenario, BoundIsThePlannersStoppingDistanceAtTheSpeedItStopsFrom) {
  const std::string config_dir = ASCENTO_TEST_CONFIG_DIR;
  const params::Tree tree =
      params::Tree::load({config_dir + "/robot.yaml", config_dir + "/planner.yaml"});
  const PlannerConfig c =
      load_planner_config(tree.section("planner"), model::load_robot_params(tree.section("robot")));
  const YAML::Node scenario =
      YAML::LoadFile(std::string(ASCENTO_TEST_SCENARIO_DIR) + "/braking_distance.yaml")["scenario"];
  // The speed the stop starts from, and the bound on the distance run.
  double from_speed = NAN, bound = NAN;
  for (const YAML::Node& criterion : scenario["criteria"]) {
    const std::string name = criterion["name"].as<std::string>();
    if (name == "at 1 m/s when asked to stop") from_speed = criterion["at_least"].as<double>();
    if (name == "stops within the planner's stopping distance")
      bound = criterion["below"].as<double>();
  }
  ASSERT_TRUE(std::isfinite(from_speed)) << "braking_distance.yaml: the speed criterion is gone";
  ASSERT_TRUE(std::isfinite(bound)) << "braking_distance.yaml: the distance criterion is gone";
  // The operator asks 1.0 m/s (the planner's top speed); the scenario holds it to at least
  // `from_speed` (3 % of regulation), so the model is taken at 1.0 m/s, rounded to the cm.
  EXPECT_DOUBLE_EQ(c.max_speed_m_s, 1.0);
  EXPECT_NEAR(bound, stopping_distance(c, c.max_speed_m_s), 0.005)
      << "the scenario's bound is not the planner's stopping model: brake_delay_s "
      << c.brake_delay_s << ", brake_decel_m_s2 " << c.brake_decel_m_s2;
}

}  // namespace
}  // namespace ascento::planner
