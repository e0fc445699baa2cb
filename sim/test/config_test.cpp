// Loading the simulator's parameter files, and their errors.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>

#include "ascento/framework/params.hpp"
#include "ascento/sim/config.hpp"
#include "ascento/sim/setup.hpp"
#include "ascento/sim/sim_core.hpp"

namespace ascento::sim {
namespace {

TEST(SimConfig, RepositoryFilesLoad) {
  for (const char* state : {"standing", "laying", "sitting", "planking", "sideways", "airborne"}) {
    EXPECT_NO_THROW(load_sim_setup({}, state)) << state;
  }
  for (const char* world : {"flat", "step_10cm", "obstacles", "slippery"}) {
    SimFiles f;
    f.world_yaml = default_sim_dir() + "/worlds/" + world + ".yaml";
    const SimSetup s = load_sim_setup(f, "standing");
    // Every world builds and steps.
    SimCore core(s.robot, s.sim, s.world, s.initial, 1);
    for (int i = 0; i < 20; ++i) core.step(data::ActuatorTargets{});
    EXPECT_TRUE(core.state_finite()) << world;
  }
  const SimSetup s = load_sim_setup({}, "standing");
  EXPECT_EQ(s.sim.substeps(), 4);
  EXPECT_EQ(s.sim.tof.sensors.size(), 8u);  // the Multiflex's eight: the jump's pair, six to map
  EXPECT_EQ(s.sim.geometry.bumpers.size(), 3u);
  EXPECT_NEAR(s.sim.tof.sensors[0].direction_body.norm(), 1.0, 1e-12);
}

// The controllers carry their own copies of the sensors' mounts (on hardware they are set to the
// robot's); against the simulator they must be the simulator's.
TEST(SimConfig, ControllersMountTheSensorsWhereTheSimulatorDoes) {
  const SimSetup s = load_sim_setup({}, "standing");
  const std::string dir = default_config_dir();
  const auto tree = params::Tree::load({dir + "/jump.yaml", dir + "/controllers.yaml"});
  const auto trigger = tree.section("jump").child("trigger");
  const auto p = trigger.require_array<double, 3>("tof_position_body_m");
  const auto d = trigger.require_array<double, 3>("tof_direction_body");
  // The trigger reads the first tof_sensors (the forward pair); the others are the planner's.
  const int n = trigger.require<int>("tof_sensors");
  ASSERT_LE(n, static_cast<int>(s.sim.tof.sensors.size()));
  for (int k = 0; k < n; ++k) {
    const auto& sensor = s.sim.tof.sensors[static_cast<std::size_t>(k)];
    EXPECT_NEAR(sensor.position_body_m.x(), p[0], 1e-9);
    EXPECT_NEAR(sensor.position_body_m.z(), p[2], 1e-9);
    EXPECT_NEAR(sensor.direction_body.x(), d[0], 1e-3);  // the simulator normalises
    EXPECT_NEAR(sensor.direction_body.y(), d[1], 1e-3);
    EXPECT_NEAR(sensor.direction_body.z(), d[2], 1e-3);
  }
  const auto imu = tree.section("estimator").require_array<double, 3>("imu_position_m");
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(s.sim.imu.position_body_m[i], imu[i], 1e-9) << i;
}

std::string error_of(const std::vector<std::string>& overrides,
                     const std::string& state = "standing") {
  try {
    load_sim_setup({}, state, overrides);
  } catch (const params::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(SimConfig, ErrorsNameFileLineAndKey) {
  // A physics rate that is no multiple of the control rate.
  const std::string e1 = error_of({"sim.physics_rate_hz=2500"});
  EXPECT_NE(e1.find("sim.physics_rate_hz: must be an integer multiple"), std::string::npos) << e1;
  // A misspelt key is not silently ignored.
  const std::string e2 = error_of({"sim.solver_iteration=3"});
  EXPECT_NE(e2.find("solver_iteration"), std::string::npos) << e2;
  // A ToF rate that does not divide the control rate.
  EXPECT_NE(error_of({"sim.tof.rate_hz=300"}).find("rate_hz"), std::string::npos);
  // An unknown initial state.
  EXPECT_NE(error_of({}, "handstand").find("handstand"), std::string::npos);
  // A bumper with a zero edge: named by its key.
  const std::string e3 =
      error_of({"sim.geometry.bumpers=[{center_m: [0.2, 0, 0], size_m: [0.1, 0, 0.03]}]"});
  EXPECT_NE(e3.find("size_m: every edge must be > 0"), std::string::npos) << e3;
  // A bad world file: the message points at its file and line.
  const std::string path = ::testing::TempDir() + "bad_world.yaml";
  {
    std::ofstream f(path);
    f << "world:\n  name: bad\n  obstacles:\n    - {type: step, x_m: 1.0, height_m: -0.1}\n";
  }
  SimFiles files;
  files.world_yaml = path;
  try {
    load_sim_setup(files, "standing");
    ADD_FAILURE() << "a negative step height was accepted";
  } catch (const params::ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("bad_world.yaml:4"), std::string::npos) << what;
    EXPECT_NE(what.find("height_m"), std::string::npos) << what;
  }
}

TEST(WorldConfig, ObstacleKindsBecomeBoxes) {
  const params::Tree t = params::Tree::from_string(R"(
world:
  name: test
  obstacles:
    - {type: step, x_m: 1.0, height_m: 0.1, depth_m: 2.0, width_m: 3.0}
    - {type: slope, x_m: 0.0, angle_rad: 0.2, length_m: 1.0}
    - {type: wall, position_m: [2.0, 0.0], length_m: 1.0, height_m: 0.5}
)",
                                                   "inline");
  const WorldConfig w = load_world_config(t.section("world"));
  ASSERT_EQ(w.obstacles.size(), 3u);
  // The step's top is at its height and it starts at x_m.
  EXPECT_NEAR(w.obstacles[0].center_m.z() + 0.5 * w.obstacles[0].size_m.z(), 0.1, 1e-12);
  EXPECT_NEAR(w.obstacles[0].center_m.x() - 0.5 * w.obstacles[0].size_m.x(), 1.0, 1e-12);
  // The slope's top surface passes through (x_m, 0) at its lower end.
  const Obstacle& sl = w.obstacles[1];
  const Eigen::Vector3d normal(-std::sin(0.2), 0, std::cos(0.2));
  const Eigen::Vector3d along(std::cos(0.2), 0, std::sin(0.2));
  const Eigen::Vector3d low_end =
      sl.center_m + 0.5 * sl.size_m.z() * normal - 0.5 * sl.size_m.x() * along;
  EXPECT_NEAR(low_end.x(), 0.0, 1e-12);
  EXPECT_NEAR(low_end.z(), 0.0, 1e-12);
  const params::Tree bad =
      params::Tree::from_string("world:\n  obstacles:\n    - {type: hole}\n", "inline");
  EXPECT_THROW(load_world_config(bad.section("world")), params::ConfigError);
}

}  // namespace
}  // namespace ascento::sim
