// fw::ControllerNode over real Fast DDS in one process (intra-process delivery, as in the
// container): one proposal per state_estimate on the controller's topic, carrying what the core
// returned; maneuver_status only for the steps that report a phase change; the robot mode the
// step sees is the last one received; a proposal-only node declares no maneuver_status.
// fw::RobotAndConfig: the robot's section first, the core's from the section named as the node.
#include <gtest/gtest.h>

#include <chrono>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "ascento/framework/context.hpp"
#include "ascento/framework/controller_node.hpp"
#include "ascento/testing/process.hpp"

namespace fw = ascento::fw;
namespace data = ascento::data;
namespace params = ascento::params;
namespace topics = ascento::topics;
using ascento::testing::wait_until;

namespace {

// A maneuver core's output: the proposal and a status every third step.
struct FakeOutput {
  data::ControlProposal proposal;
  bool has_status = false;
  data::ManeuverStatus status;
};

class FakeManeuverNode final : public fw::ControllerNode {
 public:
  FakeManeuverNode(fw::Context& ctx, std::string name)
      : ControllerNode(ctx, std::move(name), topics::kCtrlJump, kWithManeuverStatus) {
    subscribe_robot_mode();
    drive_by_estimates(&FakeManeuverNode::step);
  }

 private:
  FakeOutput step(const data::StateEstimate& e) {
    FakeOutput o;
    o.proposal.header.stamp_ns = e.header.stamp_ns;
    o.proposal.controller = data::Controller::kJump;
    o.proposal.active = mode() == data::Mode::kJumping;
    o.proposal.targets.hip_position_rad[0] = e.theta_rad;  // what the core made of the input
    o.has_status = ++steps_ % 3 == 0;
    o.status.header.stamp_ns = e.header.stamp_ns;
    o.status.value = steps_;
    return o;
  }
  int steps_ = 0;
};

class FakeProposalNode final : public fw::ControllerNode {
 public:
  FakeProposalNode(fw::Context& ctx, std::string name)
      : ControllerNode(ctx, std::move(name), topics::kCtrlLqr, kProposalOnly) {
    drive_by_estimates(&FakeProposalNode::step);
  }

 private:
  data::ControlProposal& step(const data::StateEstimate& e) {
    proposal_.header.stamp_ns = e.header.stamp_ns;
    proposal_.controller = data::Controller::kLqr;
    return proposal_;
  }
  data::ControlProposal proposal_;
};

TEST(ControllerNode, PublishesEachStepsProposalAndOnlyTheStatusesOfPhaseChanges) {
  fw::Context ctx(fw::ContextOptions{.process_name = "controller_node_test",
                                     .domain_id = fw::resolve_domain_id()});
  FakeManeuverNode maneuver(ctx, "maneuver");
  FakeProposalNode proposal_only(ctx, "proposal_only");
  fw::Node peer(ctx, "peer");
  std::mutex m;
  std::vector<data::ControlProposal> jump, lqr;
  std::vector<data::ManeuverStatus> status;
  peer.subscribe(topics::kCtrlJump, [&](const data::ControlProposal& p, const fw::SampleMeta&) {
    std::lock_guard<std::mutex> l(m);
    jump.push_back(p);
  });
  peer.subscribe(topics::kCtrlLqr, [&](const data::ControlProposal& p, const fw::SampleMeta&) {
    std::lock_guard<std::mutex> l(m);
    lqr.push_back(p);
  });
  peer.subscribe(topics::kManeuverStatus,
                 [&](const data::ManeuverStatus& s, const fw::SampleMeta&) {
                   std::lock_guard<std::mutex> l(m);
                   status.push_back(s);
                 });
  auto& est = peer.create_publisher(topics::kStateEstimate);
  auto& mode = peer.create_publisher(topics::kRobotMode);
  EXPECT_EQ(maneuver.mode(), data::Mode::kStartup);  // nothing received yet
  maneuver.activate();
  proposal_only.activate();
  peer.activate();
  ASSERT_TRUE(
      wait_until([&] { return est.matched_readers() >= 2 && mode.matched_readers() >= 1; }, 30));

  data::RobotMode rm;
  rm.mode = data::Mode::kJumping;
  mode.publish(rm);
  // The mode reaches the node before the estimates that follow (one writer thread, as the
  // supervisor answers a step before the next one's sensors exist).
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  constexpr int kSteps = 7;
  for (int k = 0; k < kSteps; ++k) {
    data::StateEstimate e;
    e.header.stamp_ns = 1'000'000LL * (k + 1);
    e.theta_rad = 0.01 * k;
    est.publish(e);
    ASSERT_TRUE(wait_until(
        [&] {
          std::lock_guard<std::mutex> l(m);
          return jump.size() == static_cast<std::size_t>(k + 1) &&
                 lqr.size() == static_cast<std::size_t>(k + 1);
        },
        10))
        << "no proposal for step " << k;
  }
  std::lock_guard<std::mutex> l(m);
  for (int k = 0; k < kSteps; ++k) {
    EXPECT_EQ(jump[k].header.stamp_ns, 1'000'000LL * (k + 1));
    EXPECT_EQ(jump[k].targets.hip_position_rad[0], 0.01 * k);
    EXPECT_TRUE(jump[k].active) << "the step saw the mode received before it";
    EXPECT_EQ(lqr[k].header.stamp_ns, 1'000'000LL * (k + 1));
    EXPECT_EQ(lqr[k].controller, data::Controller::kLqr);
  }
  // Steps 3 and 6 reported a phase change, the others none.
  ASSERT_EQ(status.size(), 2u);
  EXPECT_EQ(status[0].header.stamp_ns, 3'000'000);
  EXPECT_EQ(status[1].header.stamp_ns, 6'000'000);
  EXPECT_EQ(status[1].value, 6);

  // The graph: proposal then status; robot_mode then the loop driver. No status, no mode for
  // the proposal-only node.
  const std::vector<std::string> maneuver_pubs{"heartbeat", "ctrl/jump", "maneuver_status"};
  EXPECT_EQ(maneuver.publications(), maneuver_pubs);
  const std::vector<std::string> maneuver_subs{"robot_mode", "state_estimate"};
  EXPECT_EQ(maneuver.subscriptions(), maneuver_subs);
  const std::vector<std::string> proposal_pubs{"heartbeat", "ctrl/lqr"};
  EXPECT_EQ(proposal_only.publications(), proposal_pubs);
  const std::vector<std::string> proposal_subs{"state_estimate"};
  EXPECT_EQ(proposal_only.subscriptions(), proposal_subs);
  peer.shutdown();
  proposal_only.shutdown();
  maneuver.shutdown();
}

struct FakeRobot {
  double mass_kg = 0;
};
struct FakeConfig {
  double gain = 0;
  double mass_seen_kg = 0;  // the robot the loader was given
};

TEST(RobotAndConfig, LoadsTheRobotThenTheSectionNamedAsTheNode) {
  const auto tree = params::Tree::from_string(
      "robot:\n  mass_kg: 7\njump:\n  gain: 1\njump_left:\n  gain: 2\n", "cfg.yaml");
  using Params = fw::RobotAndConfig<FakeRobot, FakeConfig>;
  const auto load_robot = [](const params::Node& n) {
    return FakeRobot{n.require<double>("mass_kg")};
  };
  const auto load_config = [](const params::Node& n, const FakeRobot& robot) {
    return FakeConfig{n.require<double>("gain"), robot.mass_kg};
  };
  const Params p = Params::load(tree, "jump_left", load_robot, load_config);
  EXPECT_EQ(p.robot.mass_kg, 7);
  EXPECT_EQ(p.config.gain, 2);
  EXPECT_EQ(p.config.mass_seen_kg, 7);
  EXPECT_THROW(Params::load(tree, "recovery", load_robot, load_config), params::ConfigError);
}

}  // namespace
