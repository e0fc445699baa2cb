// The DDS run shared by the jump and recovery node tests: the node in its own process, this
// process as its estimator and supervisor. Per step k it publishes robot_mode when mode_at(k)
// changes (first, then a pause, as the supervisor does after answering a step) and one
// state_estimate (stamp (k + 1) ms, filled by `fill`), and waits for the node's proposal of that
// stamp on `topic` (topics::kCtrlJump or kCtrlRecovery). Then it stops the node with SIGINT (exit 0
// expected). Header-only.
#pragma once

#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "ascento/framework/context.hpp"
#include "ascento/framework/node.hpp"
#include "ascento/testing/process.hpp"
#include "ascento/topics.hpp"

namespace ascento::testing {

struct ManeuverNodeRun {
  std::map<std::int64_t, data::ControlProposal> proposals;  // by stamp
  std::vector<data::ManeuverStatus> status;                 // in arrival order
  std::size_t status_after_mark = 0;                        // status count after step `mark_step`
};

inline void run_maneuver_node(const std::string& executable, const std::string& config,
                              const data::Topic<data::ControlProposal>& topic, int steps,
                              const std::function<data::Mode(int)>& mode_at,
                              const std::function<void(int, data::StateEstimate&)>& fill,
                              int mark_step, ManeuverNodeRun& out) {
  struct Peer : fw::Node {
    using Node::Node;
  };
  auto node =
      ChildProcess::spawn({bin_path(executable), "--config", source_path("config/robot.yaml"),
                           "--config", source_path(config)});
  fw::Context ctx(fw::ContextOptions{.process_name = executable + "_test",
                                     .domain_id = fw::resolve_domain_id()});
  Peer peer(ctx, "estimator");
  std::mutex m;
  int count = 0;
  peer.subscribe(topic, [&](const data::ControlProposal& p, const fw::SampleMeta&) {
    std::lock_guard<std::mutex> l(m);
    out.proposals[p.header.stamp_ns] = p;
    ++count;
  });
  peer.subscribe(topics::kManeuverStatus,
                 [&](const data::ManeuverStatus& s, const fw::SampleMeta&) {
                   std::lock_guard<std::mutex> l(m);
                   out.status.push_back(s);
                 });
  auto& est = peer.create_publisher(topics::kStateEstimate);
  auto& mode = peer.create_publisher(topics::kRobotMode);
  peer.activate();
  ASSERT_TRUE(
      wait_until([&] { return est.matched_readers() >= 1 && mode.matched_readers() >= 1; }, 30))
      << node.stderr_text();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  std::optional<data::Mode> last_mode;
  for (int k = 0; k < steps; ++k) {
    if (mode_at(k) != last_mode) {
      data::RobotMode rm;
      rm.header.stamp_ns = 1'000'000LL * k;
      rm.mode = mode_at(k);
      mode.publish(rm);
      last_mode = mode_at(k);
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    data::StateEstimate e;
    e.header.stamp_ns = 1'000'000LL * (k + 1);
    fill(k, e);
    est.publish(e);
    ASSERT_TRUE(wait_until(
        [&] {
          std::lock_guard<std::mutex> l(m);
          return count == k + 1;
        },
        10))
        << "no proposal for step " << k << "\n"
        << node.stderr_text();
    if (k == mark_step) {
      std::lock_guard<std::mutex> l(m);
      out.status_after_mark = out.status.size();
    }
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  node.send_signal(SIGINT);
  EXPECT_EQ(node.wait_for_exit(10), 0) << node.stderr_text();
  peer.shutdown();
}

}  // namespace ascento::testing
