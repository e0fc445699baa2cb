// The recovery node over DDS in its own process: exactly one ctrl/recovery proposal per
// state_estimate, with its stamp; inactive while the mode is not STANDING_UP; a stand-up from
// sideways refused (status REFUSED); a stand-up from sitting started (RETRACT, wheels damped,
// active, both).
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

TEST(RecoveryNode, OneProposalPerEstimateActiveOnlyInItsMode) {
  // BALANCING, STANDING_UP while sideways (refused), RESTING, STANDING_UP sitting (started).
  constexpr int kSteps = 200;
  ManeuverNodeRun r;
  run_maneuver_node(
      "ascento_recovery", "config/recovery.yaml", topics::kCtrlRecovery, kSteps,
      refused_then_started_modes(data::Mode::kBalancing, data::Mode::kStandingUp,
                                 data::Mode::kResting),
      [](int k, data::StateEstimate& e) {
        e.h_m = 0.45;
        e.hip_position_rad = {0.3, 0.3};
        e.ground_contact = true;
        e.contact_probability = 1.0;
        e.theta_rad = k < 40 ? 0.0 : -1.0;
        e.resting_position = k < 40   ? data::Resting::kNone
                             : k < 80 ? data::Resting::kSideways
                                      : data::Resting::kSitting;
      },
      kRefusedThenStartedMark, r);
  if (HasFatalFailure()) return;
  // From sitting the legs come in first, the wheels damped (paper Fig. 6).
  expect_refused_then_started(r, kSteps,
                              {.controller = data::Controller::kRecovery,
                               .refused_phase = data::RecoveryPhase::kAborted,
                               .started_phase = data::RecoveryPhase::kRetract,
                               .ownership = data::Own::kBoth,
                               .refusal = "not recoverable"},
                              [](int k, const data::ControlProposal& p) {
                                EXPECT_EQ(p.targets.wheel_mode, data::WheelMode::kDamping) << k;
                                EXPECT_GT(p.targets.wheel_damping_nm_s_rad, 0.0) << k;
                                EXPECT_EQ(p.targets.wheel_torque_nm[0], 0.0) << k;
                              });
  if (HasFatalFailure()) return;
  EXPECT_EQ(r.status[0].maneuver, data::Maneuver::kStandUp);
}

TEST(RecoveryNode, BadParameterStopsTheNodeWithFileAndLine) {
  expect_bad_parameter_stops("ascento_recovery", "config/recovery.yaml",
                             "recovery.crouch_height_m=0.1");
}

}  // namespace
