// The jump node over DDS in its own process: exactly one ctrl/jump proposal per state_estimate,
// with its stamp; inactive while the mode is not JUMPING; a jump refused (status REFUSED) when
// the mode jumps to JUMPING from RESTING; started (RETRACT, active, hips) from BALANCING.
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

TEST(JumpNode, OneProposalPerEstimateActiveOnlyInItsMode) {
  auto node = ChildProcess::spawn({ascento::testing::bin_path("ascento_jump"), "--config",
                                   ascento::testing::source_path("config/robot.yaml"), "--config",
                                   ascento::testing::source_path("config/jump.yaml")});
  fw::Context ctx(
      fw::ContextOptions{.process_name = "jump_test", .domain_id = fw::resolve_domain_id()});
  Peer peer(ctx, "estimator");
  std::mutex m;
  std::map<std::int64_t, msg::ControlProposal> got;
  std::vector<msg::ManeuverStatus> status;
  int count = 0;
  peer.subscribe<msg::ControlProposal>("ctrl/jump",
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

  // Modes by step: RESTING, then JUMPING (refused: not from balancing), BALANCING, JUMPING.
  auto mode_at = [](int k) -> std::uint8_t {
    if (k < 40) return msg::MODE_RESTING;
    if (k < 80) return msg::MODE_JUMPING;
    if (k < 120) return msg::MODE_BALANCING;
    return msg::MODE_JUMPING;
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
    EXPECT_EQ(p.controller(), msg::CONTROLLER_JUMP);
    if (k < 120) {
      EXPECT_FALSE(p.active()) << k;
    } else {
      EXPECT_TRUE(p.active()) << k;
      EXPECT_EQ(p.phase(), msg::JUMP_PHASE_RETRACT) << k;
      EXPECT_EQ(p.ownership(), msg::OWN_HIPS) << k;
    }
  }
  EXPECT_EQ(got.at(1'000'000LL * 41).phase(), msg::JUMP_PHASE_ABORTED);
  ASSERT_GE(status.size(), 2u);
  EXPECT_EQ(status_before, 1u);
  EXPECT_EQ(status[0].result(), msg::MANEUVER_RESULT_REFUSED);
  EXPECT_EQ(status[0].header().stamp_ns(), 1'000'000LL * 41);
  EXPECT_NE(std::string(status[0].detail().c_str()).find("not balancing"), std::string::npos);
  EXPECT_EQ(status[1].phase(), msg::JUMP_PHASE_RETRACT);
  EXPECT_EQ(status[1].header().stamp_ns(), 1'000'000LL * 121);
  EXPECT_GE(status[1].value(), 0.1);
  node.send_signal(SIGINT);
  EXPECT_EQ(node.wait_for_exit(10), 0);
  peer.shutdown();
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
