// The recovery node over DDS in its own process: exactly one ctrl/recovery proposal per
// state_estimate, with its stamp; inactive while the mode is not STANDING_UP; a stand-up from
// sideways refused (status REFUSED); a stand-up from sitting started (APPLY_TORQUE, active, both).
#include <gtest/gtest.h>
#include <signal.h>

#include <map>
#include <mutex>
#include <vector>

#include "ascento/framework/context.hpp"
#include "ascento/framework/node.hpp"
#include "ascento/msg/control.h"
#include "ascento/msg/estimate.h"
#include "ascento/testing/process.hpp"

namespace fw = ascento::fw;
namespace msg = ascento::msg;
using ascento::testing::ChildProcess;

namespace {
class Peer : public fw::Node {
 public:
  using Node::Node;
};

TEST(RecoveryNode, OneProposalPerEstimateActiveOnlyInItsMode) {
  auto node = ChildProcess::spawn({ascento::testing::bin_path("ascento_recovery"), "--config",
                                   ascento::testing::source_path("config/robot.yaml"), "--config",
                                   ascento::testing::source_path("config/recovery.yaml")});
  fw::Context ctx(
      fw::ContextOptions{.process_name = "recovery_test", .domain_id = fw::resolve_domain_id()});
  Peer peer(ctx, "estimator");
  std::mutex m;
  std::map<std::int64_t, msg::ControlProposal> got;
  std::vector<msg::ManeuverStatus> status;
  int count = 0;
  peer.subscribe<msg::ControlProposal>("ctrl/recovery",
                                       [&](const msg::ControlProposal& p, const fw::SampleMeta&) {
                                         std::lock_guard<std::mutex> l(m);
                                         got[p.header().stamp_ns()] = p;
                                         ++count;
                                       });
  peer.subscribe<msg::ManeuverStatus>("maneuver_status",
                                      [&](const msg::ManeuverStatus& s, const fw::SampleMeta&) {
                                        std::lock_guard<std::mutex> l(m);
                                        status.push_back(s);
                                      });
  auto& est = peer.create_publisher<msg::StateEstimate>("state_estimate");
  auto& mode = peer.create_publisher<msg::RobotMode>("robot_mode");
  peer.activate();
  ASSERT_TRUE(ascento::testing::wait_until(
      [&] { return est.matched_readers() >= 1 && mode.matched_readers() >= 1; }, 30))
      << node.stderr_text();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));

  // Modes by step: BALANCING, STANDING_UP while sideways (refused), RESTING, STANDING_UP sitting.
  auto mode_at = [](int k) -> std::uint8_t {
    if (k < 40) return msg::MODE_BALANCING;
    if (k < 80) return msg::MODE_STANDING_UP;
    if (k < 120) return msg::MODE_RESTING;
    return msg::MODE_STANDING_UP;
  };
  constexpr int kSteps = 200;
  std::uint8_t last_mode = 255;
  std::size_t status_before = 0;
  for (int k = 0; k < kSteps; ++k) {
    if (mode_at(k) != last_mode) {
      // Wait for the node to have handled everything so far, then publish the mode first, as
      // the supervisor does after answering a step.
      msg::RobotMode rm;
      rm.header().stamp_ns(1'000'000LL * k);
      rm.mode(mode_at(k));
      mode.publish(rm);
      last_mode = mode_at(k);
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    msg::StateEstimate e;
    e.header().stamp_ns(1'000'000LL * (k + 1));
    e.h_m(0.45);
    e.hip_position_rad({0.3, 0.3});
    e.ground_contact(true);
    e.contact_probability(1.0);
    e.theta_rad(k < 40 ? 0.0 : -1.0);
    e.resting_position(k < 40   ? msg::RESTING_NONE
                       : k < 80 ? msg::RESTING_SIDEWAYS
                                : msg::RESTING_SITTING);
    est.publish(e);
    ASSERT_TRUE(ascento::testing::wait_until(
        [&] {
          std::lock_guard<std::mutex> l(m);
          return count == k + 1;
        },
        10))
        << "no proposal for step " << k << "\n"
        << node.stderr_text();
    if (k == 79) {
      std::lock_guard<std::mutex> l(m);
      status_before = status.size();
    }
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  std::lock_guard<std::mutex> l(m);
  ASSERT_EQ(got.size(), static_cast<std::size_t>(kSteps));
  for (int k = 0; k < kSteps; ++k) {
    const auto& p = got.at(1'000'000LL * (k + 1));
    EXPECT_EQ(p.controller(), msg::CONTROLLER_RECOVERY);
    if (k < 120) {
      EXPECT_FALSE(p.active()) << k;
    } else {
      EXPECT_TRUE(p.active()) << k;
      EXPECT_EQ(p.phase(), msg::RECOVERY_PHASE_APPLY_TORQUE) << k;
      EXPECT_EQ(p.ownership(), msg::OWN_BOTH) << k;
      EXPECT_LT(p.targets().wheel_torque_nm()[0], 0.0) << k;
    }
  }
  EXPECT_EQ(got.at(1'000'000LL * 41).phase(), msg::RECOVERY_PHASE_ABORTED);
  ASSERT_GE(status.size(), 2u);
  EXPECT_EQ(status_before, 1u);
  EXPECT_EQ(status[0].result(), msg::MANEUVER_RESULT_REFUSED);
  EXPECT_EQ(status[0].header().stamp_ns(), 1'000'000LL * 41);
  EXPECT_NE(std::string(status[0].detail().c_str()).find("not recoverable"), std::string::npos);
  EXPECT_EQ(status[0].maneuver(), msg::MANEUVER_STAND_UP);
  EXPECT_EQ(status[1].phase(), msg::RECOVERY_PHASE_APPLY_TORQUE);
  EXPECT_EQ(status[1].header().stamp_ns(), 1'000'000LL * 121);
  node.send_signal(SIGINT);
  EXPECT_EQ(node.wait_for_exit(10), 0);
  peer.shutdown();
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
