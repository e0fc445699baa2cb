// The jump node over DDS in its own process: exactly one ctrl/jump proposal per state_estimate,
// with its stamp; inactive while the mode is not JUMPING; a jump refused (status REFUSED) when
// the mode jumps to JUMPING from RESTING; started (RETRACT, active, hips) from BALANCING.
#include <gtest/gtest.h>

#include "ascento/testing/maneuver_node_checks.hpp"

namespace data = ascento::data;
namespace topics = ascento::topics;
using ascento::testing::expect_bad_parameter_stops;
using ascento::testing::expect_refused_then_started;
using ascento::testing::kRefusedThenStartedMark;
using ascento::testing::ManeuverNodeRun;
using ascento::testing::refused_then_started_modes;
using ascento::testing::run_maneuver_node;

namespace {

TEST(JumpNode, OneProposalPerEstimateActiveOnlyInItsMode) {
  // RESTING, then JUMPING (refused: not from balancing), BALANCING, JUMPING (started).
  constexpr int kSteps = 200;
  ManeuverNodeRun r;
  run_maneuver_node(
      "ascento_jump", "config/jump.yaml", topics::kCtrlJump, kSteps,
      refused_then_started_modes(data::Mode::kResting, data::Mode::kJumping,
                                 data::Mode::kBalancing),
      [](int, data::StateEstimate& e) {
        e.h_m = 0.45;
        e.hip_position_rad = {0.3, 0.3};
        e.ground_contact = true;
        e.contact_probability = 1.0;
      },
      kRefusedThenStartedMark, r);
  if (HasFatalFailure()) return;
  expect_refused_then_started(r, kSteps,
                              {.controller = data::Controller::kJump,
                               .refused_phase = data::JumpPhase::kAborted,
                               .started_phase = data::JumpPhase::kRetract,
                               .ownership = data::Own::kHips,
                               .refusal = "not balancing"});
  if (HasFatalFailure()) return;
  EXPECT_GE(r.status[1].value, 0.1);  // the predicted apex
}

TEST(JumpNode, BadParameterStopsTheNodeWithFileAndLine) {
  expect_bad_parameter_stops("ascento_jump", "config/jump.yaml", "jump.retract.height_m=0.1");
}

}  // namespace
