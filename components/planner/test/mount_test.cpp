// The planner's ToF mount (config/planner.yaml) is the simulator's (config/sim.yaml): the map
// of the simulated robot places each reading where the simulator cast its ray.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <string>

namespace {

TEST(TofMount, PlannerAndSimulatorAgreeSensorBySensor) {
  const std::string dir = ASCENTO_TEST_CONFIG_DIR;
  const YAML::Node sim = YAML::LoadFile(dir + "/sim.yaml")["sim"]["tof"]["sensors"];
  const YAML::Node planner = YAML::LoadFile(dir + "/planner.yaml")["planner"]["mapping"]["sensors"];
  ASSERT_TRUE(sim.IsSequence());
  ASSERT_TRUE(planner.IsSequence());
  ASSERT_EQ(sim.size(), planner.size());
  for (std::size_t i = 0; i < sim.size(); ++i) {
    for (const char* key : {"position_body_m", "direction_body"}) {
      for (std::size_t k = 0; k < 3; ++k) {
        EXPECT_DOUBLE_EQ(sim[i][key][k].as<double>(), planner[i][key][k].as<double>())
            << "sensor " << i << " " << key << "[" << k << "]";
      }
    }
  }
}

}  // namespace
