// The recovery node over DDS in its own process: exactly one ctrl/recovery proposal per
// state_estimate, with its stamp; inactive while the mode is not STANDING_UP; a stand-up from
// sideways refused (status REFUSED); a stand-up from sitting started (RETRACT, wheels damped,
// active, both).
#include <gtest/gtest.h>

#include "ascento/testing/maneuver_node_checks.hpp"

namespace ascento {
namespace {

TEST(RecoveryNode, OneProposalPerEstimateActiveOnlyInItsMode) {
  // BALANCING, STANDING_UP while sideways (refused), RESTING, STANDING_UP sitting (started). From
  // sitting the legs come in first, the wheels damped (paper Fig. 6).
  const auto r = testing::run_refused_then_started(
      "ascento_recovery", "config/recovery.yaml", topics::kCtrlRecovery,
      {data::Mode::kBalancing, data::Mode::kStandingUp, data::Mode::kResting,
       data::Controller::kRecovery, data::RecoveryPhase::kAborted, data::RecoveryPhase::kRetract,
       data::Own::kBoth, "not recoverable"},
      [](int k, data::StateEstimate& e) {
        testing::fill_standing(k, e);
        e.theta_rad = k < 40 ? 0.0 : -1.0;
        e.resting_position = k < 40   ? data::Resting::kNone
                             : k < 80 ? data::Resting::kSideways
                                      : data::Resting::kSitting;
      },
      [](int k, const data::ControlProposal& p) {
        EXPECT_EQ(p.targets.wheel_mode, data::WheelMode::kDamping) << k;
        EXPECT_GT(p.targets.wheel_damping_nm_s_rad, 0.0) << k;
        EXPECT_EQ(p.targets.wheel_torque_nm[0], 0.0) << k;
      });
  if (HasFatalFailure()) return;
  EXPECT_EQ(r.status[0].maneuver, data::Maneuver::kStandUp);
}

TEST(RecoveryNode, BadParameterStopsTheNodeWithFileAndLine) {
  testing::expect_bad_parameter_stops("ascento_recovery", "config/recovery.yaml",
                                      "recovery.crouch_height_m=0.1");
}

}  // namespace
}  // namespace ascento
