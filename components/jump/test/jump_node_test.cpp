// The jump node over DDS in its own process: exactly one ctrl/jump proposal per state_estimate,
// with its stamp; inactive while the mode is not JUMPING; a jump refused (status REFUSED) when
// the mode jumps to JUMPING from RESTING; started (RETRACT, active, hips) from BALANCING.
#include <gtest/gtest.h>

#include "ascento/testing/maneuver_node_checks.hpp"

namespace ascento {
namespace {

TEST(JumpNode, OneProposalPerEstimateActiveOnlyInItsMode) {
  // RESTING, then JUMPING (refused: not from balancing), BALANCING, JUMPING (started).
  const auto r = testing::run_refused_then_started(
      "ascento_jump", "config/jump.yaml", topics::kCtrlJump,
      {data::Mode::kResting, data::Mode::kJumping, data::Mode::kBalancing, data::Controller::kJump,
       data::JumpPhase::kAborted, data::JumpPhase::kRetract, data::Own::kHips, "not balancing"},
      testing::fill_standing);
  if (HasFatalFailure()) return;
  EXPECT_GE(r.status[1].value, 0.1);  // the predicted apex
}

TEST(JumpNode, BadParameterStopsTheNodeWithFileAndLine) {
  testing::expect_bad_parameter_stops("ascento_jump", "config/jump.yaml",
                                      "jump.retract.height_m=0.1");
}

}  // namespace
}  // namespace ascento
