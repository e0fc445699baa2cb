// The LQR node over DDS in its own process: one ctrl/lqr proposal per state_estimate, with the
// estimate's stamp, the torques of the core for the same input, hip targets, and an inactive
// zero-torque proposal for a non-finite estimate.
#include <gtest/gtest.h>
#include <signal.h>

#include <map>
#include <mutex>

#include "ascento/framework/context.hpp"
#include "ascento/framework/node.hpp"
#include "ascento/lqr/gain_schedule.hpp"
#include "ascento/lqr/lqr_config.hpp"
#include "ascento/lqr/lqr_controller.hpp"
#include "ascento/model/robot_params.hpp"
#include "ascento/testing/process.hpp"
#include "ascento/topics.hpp"

namespace fw = ascento::fw;
namespace data = ascento::data;
namespace topics = ascento::topics;
using ascento::testing::ChildProcess;

TEST(LqrNode, OneProposalPerEstimateWithTheCoresTorques) {
  const std::string robot_yaml = ascento::testing::source_path("config/robot.yaml");
  const std::string ctrl_yaml = ascento::testing::source_path("config/controllers.yaml");
  const auto tree = ascento::params::Tree::load({robot_yaml, ctrl_yaml});
  const auto robot = ascento::model::load_robot_params(tree.section("robot"));
  const auto cfg = ascento::lqr::load_lqr_config(tree.section("lqr"), robot);
  const ascento::lqr::LqrController core(
      ascento::lqr::GainSchedule::design(robot, ascento::model::make_leg_kinematics(robot), cfg),
      cfg.torque_limit_nm);

  auto node = ChildProcess::spawn(
      {ascento::testing::bin_path("ascento_lqr"), "--config", robot_yaml, "--config", ctrl_yaml});
  fw::Context ctx(
      fw::ContextOptions{.process_name = "lqr_test", .domain_id = fw::resolve_domain_id()});
  fw::Node peer(ctx, "estimator");
  std::mutex m;
  std::map<std::int64_t, data::ControlProposal> got;
  int count = 0;
  peer.subscribe(topics::kCtrlLqr, [&](const data::ControlProposal& p, const fw::SampleMeta&) {
    std::lock_guard<std::mutex> l(m);
    got[p.header.stamp_ns] = p;
    ++count;
  });
  auto& pub = peer.create_publisher(topics::kStateEstimate);
  peer.activate();
  ASSERT_TRUE(ascento::testing::wait_until([&] { return pub.matched_readers() >= 1; }, 30))
      << node.stderr_text();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));

  constexpr int kSteps = 200;
  std::vector<data::StateEstimate> sent;
  for (int k = 0; k < kSteps; ++k) {
    data::StateEstimate e;
    e.header.stamp_ns = 1'000'000LL * (k + 1);
    e.theta_rad = 0.1 * std::sin(0.05 * k);
    e.theta_dot_rad_s = 0.3 * std::cos(0.05 * k);
    e.v_m_s = 0.2;
    e.omega_rad_s = -0.1;
    e.h_m = 0.35 + 0.001 * k;
    if (k == 150) e.theta_rad = std::nan("");
    sent.push_back(e);
    pub.publish(e);
    // One in flight at a time, as in lockstep.
    ASSERT_TRUE(ascento::testing::wait_until(
        [&] {
          std::lock_guard<std::mutex> l(m);
          return count == k + 1;
        },
        10))
        << "no proposal for step " << k;
  }
  std::lock_guard<std::mutex> l(m);
  ASSERT_EQ(got.size(), static_cast<std::size_t>(kSteps));
  for (int k = 0; k < kSteps; ++k) {
    const auto& e = sent[k];
    const auto& p = got.at(e.header.stamp_ns);
    EXPECT_EQ(p.controller, data::Controller::kLqr);
    EXPECT_EQ(p.ownership, data::Own::kBoth);
    ascento::lqr::LqrInput in{e.theta_rad, e.theta_dot_rad_s, e.v_m_s, e.omega_rad_s, e.h_m, 0, 0};
    // No robot_mode was published: the node is not balancing, so the plain gains run.
    in.plain_gains = true;
    const auto u = core.update(in);
    if (k == 150) {
      EXPECT_FALSE(p.active);
      EXPECT_EQ(p.targets.wheel_torque_nm[0], 0.0);
      EXPECT_EQ(p.targets.wheel_mode, data::WheelMode::kDisabled);
      continue;
    }
    EXPECT_TRUE(p.active) << k;
    EXPECT_EQ(p.targets.wheel_torque_nm[0], u.wheel_torque_nm[0]) << k;
    EXPECT_EQ(p.targets.wheel_torque_nm[1], u.wheel_torque_nm[1]) << k;
    EXPECT_EQ(p.targets.hip_mode[0], data::HipMode::kPosition);
    EXPECT_TRUE(std::isfinite(p.targets.hip_position_rad[0]));
    EXPECT_EQ(p.phase, u.status == ascento::lqr::LqrStatus::kSaturated
                           ? data::LqrPhase::kSaturated
                           : data::LqrPhase::kBalancing);
  }
  node.send_signal(SIGINT);
  EXPECT_EQ(node.wait_for_exit(10), 0);
  peer.shutdown();
}

TEST(LqrNode, BadWeightsStopTheNodeWithFileAndLine) {
  auto node = ChildProcess::spawn({ascento::testing::bin_path("ascento_lqr"), "--config",
                                   ascento::testing::source_path("config/robot.yaml"), "--config",
                                   ascento::testing::source_path("config/controllers.yaml"), "-p",
                                   "lqr.weights.r_left=0"});
  ASSERT_EQ(node.wait_for_exit(20), 2);
  EXPECT_NE(node.stderr_text().find("lqr.weights.r_left"), std::string::npos) << node.stderr_text();
}
