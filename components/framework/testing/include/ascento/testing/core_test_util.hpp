// Shared by the unit tests of the cores: the repository's config files and a component's
// parameters loaded from them by its own loaders, and the stepping of a maneuver core (jump,
// recovery) at 1 ms with its maneuver_status events. Header-only; a test using config_dir()
// defines ASCENTO_TEST_CONFIG_DIR (the build's config folder).
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <string>
#include <utility>
#include <vector>

#include "ascento/data/control.hpp"
#include "ascento/data/operator.hpp"
#include "ascento/framework/params.hpp"

namespace ascento::testing {

// $ASCENTO_CONFIG_DIR, else the build's ASCENTO_TEST_CONFIG_DIR.
inline std::string config_dir() {
  const char* d = std::getenv("ASCENTO_CONFIG_DIR");
  return d ? d : ASCENTO_TEST_CONFIG_DIR;
}

template <class Robot, class Config>
struct RobotAndConfig {
  Robot robot;
  Config config;
};

// config/robot.yaml and config/`file` with `overrides` ("section.key=value"), loaded as the
// component's node loads them: the robot's section, then `section` checked against the robot.
// Throws params::ConfigError as the loaders do.
template <class LoadRobot, class LoadConfig>
auto load_robot_and_config(const std::string& file, const std::string& section,
                           LoadRobot&& load_robot, LoadConfig&& load_config,
                           const std::vector<std::string>& overrides = {}) {
  const auto tree =
      params::Tree::load({config_dir() + "/robot.yaml", config_dir() + "/" + file}, overrides);
  using Robot = decltype(load_robot(tree.section("robot")));
  RobotAndConfig<Robot, decltype(load_config(tree.section(section), std::declval<Robot&>()))> c;
  c.robot = load_robot(tree.section("robot"));
  c.config = load_config(tree.section(section), c.robot);
  return c;
}

// A fixture base for a maneuver core whose update(Input) returns an Output with `proposal`,
// `has_status` and `status`: step_core() advances the stamp by 1 ms, runs one update in `mode`
// and keeps every status in events_, checking that it carries the step's stamp and the phase the
// proposal shows.
template <class Input, class Output>
class ManeuverCoreTest : public ::testing::Test {
 protected:
  template <class Core>
  Output step_core(Core& core, Input& in, data::Mode mode) {
    stamp_ += 1'000'000;
    in.estimate.header.stamp_ns = stamp_;
    in.mode = mode;
    Output o = core.update(in);
    if (o.has_status) {
      EXPECT_EQ(o.status.header.stamp_ns, stamp_);
      EXPECT_EQ(o.status.phase, o.proposal.phase);
      events_.push_back(o.status);
    }
    return o;
  }

  // The first step in `mode` is refused for good: inactive in `aborted_phase`, the status
  // REFUSED with `reason` in its detail and the only one so far; `hold_steps` more steps in
  // `mode` stay inactive without another status.
  template <class Core>
  void expect_refused_for_good(Core& core, Input& in, data::Mode mode, std::uint8_t aborted_phase,
                               const std::string& reason, int hold_steps) {
    const Output o = step_core(core, in, mode);
    EXPECT_FALSE(o.proposal.active);
    EXPECT_EQ(o.proposal.phase, aborted_phase);
    ASSERT_TRUE(o.has_status);
    EXPECT_EQ(o.status.result, data::ManeuverResult::kRefused);
    EXPECT_NE(std::string(o.status.detail.view()).find(reason), std::string::npos);
    for (int k = 0; k < hold_steps; ++k) EXPECT_FALSE(step_core(core, in, mode).proposal.active);
    EXPECT_EQ(events_.size(), 1u);
  }

  std::int64_t stamp_ = 0;
  std::vector<data::ManeuverStatus> events_;
};

}  // namespace ascento::testing
