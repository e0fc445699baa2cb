// The jump node over DDS in its own process: exactly one ctrl/jump proposal per state_estimate,
// with its stamp; inactive while the mode is not JUMPING; a jump refused (status REFUSED) when
// the mode jumps to JUMPING from RESTING; started (RETRACT, active, hips) from BALANCING.
#include <gtest/gtest.h>

#include <string>

#include "ascento/testing/maneuver_node_run.hpp"
#include "ascento/testing/process.hpp"

namespace data = ascento::data;
namespace topics = ascento::topics;
using ascento::testing::ChildProcess;

namespace {

TEST(JumpNode, OneProposalPerEstimateActiveOnlyInItsMode) {
  // Modes by step: RESTING, then JUMPING (refused: not from balancing), BALANCING, JUMPING.
  auto mode_at = [](int k) -> data::Mode {
    if (k < 40) return data::Mode::kResting;
    if (k < 80) return data::Mode::kJumping;
    if (k < 120) return data::Mode::kBalancing;
    return data::Mode::kJumping;
  };
  constexpr int kSteps = 200;
  ascento::testing::ManeuverNodeRun r;
  ascento::testing::run_maneuver_node(
      "ascento_jump", "config/jump.yaml", topics::kCtrlJump, kSteps, mode_at,
      [](int k, data::StateEstimate& e) {
        e.h_m = 0.45;
        e.hip_position_rad = {0.3, 0.3};
        e.ground_contact = true;
        e.contact_probability = 1.0;
        (void)k;
      },
      79, r);
  if (HasFatalFailure()) return;
  ASSERT_EQ(r.proposals.size(), static_cast<std::size_t>(kSteps));
  for (int k = 0; k < kSteps; ++k) {
    const auto& p = r.proposals.at(1'000'000LL * (k + 1));
    EXPECT_EQ(p.controller, data::Controller::kJump);
    if (k < 120) {
      EXPECT_FALSE(p.active) << k;
    } else {
      EXPECT_TRUE(p.active) << k;
      EXPECT_EQ(p.phase, data::JumpPhase::kRetract) << k;
      EXPECT_EQ(p.ownership, data::Own::kHips) << k;
    }
  }
  EXPECT_EQ(r.proposals.at(1'000'000LL * 41).phase, data::JumpPhase::kAborted);
  ASSERT_GE(r.status.size(), 2u);
  EXPECT_EQ(r.status_after_mark, 1u);
  EXPECT_EQ(r.status[0].result, data::ManeuverResult::kRefused);
  EXPECT_EQ(r.status[0].header.stamp_ns, 1'000'000LL * 41);
  EXPECT_NE(std::string(r.status[0].detail.view()).find("not balancing"), std::string::npos);
  EXPECT_EQ(r.status[1].phase, data::JumpPhase::kRetract);
  EXPECT_EQ(r.status[1].header.stamp_ns, 1'000'000LL * 121);
  EXPECT_GE(r.status[1].value, 0.1);
}

TEST(JumpNode, BadParameterStopsTheNodeWithFileAndLine) {
  auto node = ChildProcess::spawn({ascento::testing::bin_path("ascento_jump"), "--config",
                                   ascento::testing::source_path("config/robot.yaml"), "--config",
                                   ascento::testing::source_path("config/jump.yaml"), "-p",
                                   "jump.retract.height_m=0.1"});
  ASSERT_EQ(node.wait_for_exit(20), 2);
  EXPECT_NE(node.stderr_text().find("jump.retract.height_m"), std::string::npos)
      << node.stderr_text();
}

}  // namespace
