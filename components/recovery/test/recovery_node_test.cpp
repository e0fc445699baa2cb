// The recovery node over DDS in its own process: exactly one ctrl/recovery proposal per
// state_estimate, with its stamp; inactive while the mode is not STANDING_UP; a stand-up from
// sideways refused (status REFUSED); a stand-up from sitting started (RETRACT, wheels damped,
// active, both).
#include <gtest/gtest.h>

#include <string>

#include "ascento/testing/maneuver_node_run.hpp"
#include "ascento/testing/process.hpp"

namespace data = ascento::data;
namespace topics = ascento::topics;
using ascento::testing::ChildProcess;

namespace {

TEST(RecoveryNode, OneProposalPerEstimateActiveOnlyInItsMode) {
  // Modes by step: BALANCING, STANDING_UP while sideways (refused), RESTING, STANDING_UP sitting.
  auto mode_at = [](int k) -> data::Mode {
    if (k < 40) return data::Mode::kBalancing;
    if (k < 80) return data::Mode::kStandingUp;
    if (k < 120) return data::Mode::kResting;
    return data::Mode::kStandingUp;
  };
  constexpr int kSteps = 200;
  ascento::testing::ManeuverNodeRun r;
  ascento::testing::run_maneuver_node(
      "ascento_recovery", "config/recovery.yaml", topics::kCtrlRecovery, kSteps, mode_at,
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
      79, r);
  if (HasFatalFailure()) return;
  ASSERT_EQ(r.proposals.size(), static_cast<std::size_t>(kSteps));
  for (int k = 0; k < kSteps; ++k) {
    const auto& p = r.proposals.at(1'000'000LL * (k + 1));
    EXPECT_EQ(p.controller, data::Controller::kRecovery);
    if (k < 120) {
      EXPECT_FALSE(p.active) << k;
    } else {
      EXPECT_TRUE(p.active) << k;
      // From sitting the legs come in first, the wheels damped (paper Fig. 6).
      EXPECT_EQ(p.phase, data::RecoveryPhase::kRetract) << k;
      EXPECT_EQ(p.ownership, data::Own::kBoth) << k;
      EXPECT_EQ(p.targets.wheel_mode, data::WheelMode::kDamping) << k;
      EXPECT_GT(p.targets.wheel_damping_nm_s_rad, 0.0) << k;
      EXPECT_EQ(p.targets.wheel_torque_nm[0], 0.0) << k;
    }
  }
  EXPECT_EQ(r.proposals.at(1'000'000LL * 41).phase, data::RecoveryPhase::kAborted);
  ASSERT_GE(r.status.size(), 2u);
  EXPECT_EQ(r.status_after_mark, 1u);
  EXPECT_EQ(r.status[0].result, data::ManeuverResult::kRefused);
  EXPECT_EQ(r.status[0].header.stamp_ns, 1'000'000LL * 41);
  EXPECT_NE(std::string(r.status[0].detail.view()).find("not recoverable"), std::string::npos);
  EXPECT_EQ(r.status[0].maneuver, data::Maneuver::kStandUp);
  EXPECT_EQ(r.status[1].phase, data::RecoveryPhase::kRetract);
  EXPECT_EQ(r.status[1].header.stamp_ns, 1'000'000LL * 121);
}

TEST(RecoveryNode, BadParameterStopsTheNodeWithFileAndLine) {
  auto node = ChildProcess::spawn({ascento::testing::bin_path("ascento_recovery"), "--config",
                                   ascento::testing::source_path("config/robot.yaml"), "--config",
                                   ascento::testing::source_path("config/recovery.yaml"), "-p",
                                   "recovery.crouch_height_m=0.1"});
  ASSERT_EQ(node.wait_for_exit(20), 2);
  EXPECT_NE(node.stderr_text().find("recovery.crouch_height_m"), std::string::npos)
      << node.stderr_text();
}

}  // namespace
