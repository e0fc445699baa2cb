// Disturbances through the `disturbance` topic, live: a test harness in another process asks for
// a 2 kg payload from t = 1 s and a 3 N push from t = 1.5 s for 0.5 s; the simulator's ground
// truth reports them from those sim times on, and not before.
#include <gtest/gtest.h>
#include <signal.h>

#include <map>
#include <mutex>

#include "ascento/framework/context.hpp"
#include "ascento/framework/node.hpp"
#include "ascento/testing/process.hpp"
#include "ascento/topics.hpp"

namespace fw = ascento::fw;
namespace data = ascento::data;
namespace topics = ascento::topics;
using ascento::testing::ChildProcess;

TEST(SimDisturbanceTopic, PayloadAndPushApplyAtTheirSimTimes) {
  std::vector<std::string> argv = {ascento::testing::bin_path("ascento_test_container"), "--node",
                                   "simulator", "--node", "standin_controller"};
  for (const char* c :
       {"config/robot.yaml", "config/controllers.yaml", "config/sim.yaml", "config/simulator.yaml",
        "sim/worlds/flat.yaml", "sim/initial_states.yaml"}) {
    argv.emplace_back("--config");
    argv.push_back(ascento::testing::source_path(c));
  }
  for (const char* p : {"simulator.duration_s=3", "simulator.lockstep.expect_readers.wheel_state=0",
                        "simulator.lockstep.expect_readers.hip_state=0",
                        "simulator.lockstep.expect_readers.ground_truth=2"}) {
    argv.emplace_back("-p");
    argv.emplace_back(p);
  }
  auto sim = ChildProcess::spawn(argv, {"ASCENTO_QOS_VARIANT=reliable"});

  fw::ContextOptions co{.process_name = "harness", .domain_id = fw::resolve_domain_id()};
  co.qos_variant = "reliable";
  fw::Context ctx(co);
  fw::Node h(ctx, "harness");
  std::mutex mu;
  std::map<std::int64_t, std::pair<double, double>> truth;  // stamp -> (payload, force x)
  h.subscribe(topics::kGroundTruth, [&](const data::GroundTruth& g, const fw::SampleMeta&) {
    std::lock_guard<std::mutex> l(mu);
    truth[g.header.stamp_ns] = {g.payload_kg, g.external_force_n[0]};
  });
  auto& pub = h.create_publisher(topics::kDisturbance);
  h.activate();
  ASSERT_TRUE(ascento::testing::wait_until([&] { return pub.matched_readers() >= 1; }, 30))
      << sim.stderr_text();
  data::Disturbance payload{.id = 1,
                            .kind = data::DisturbanceKind::kPayload,
                            .start_ns = 1'000'000'000,
                            .point_body_m = {0.0, 0.0, 0.05},
                            .magnitude = 2.0};
  pub.publish(payload);
  data::Disturbance push{.id = 2,
                         .kind = data::DisturbanceKind::kForce,
                         .start_ns = 1'500'000'000,
                         .duration_ns = 500'000'000,
                         .vector = {3.0, 0.0, 0.0},
                         .point_body_m = {0.0, 0.0, 0.1}};
  pub.publish(push);

  const auto rc = sim.wait_for_exit(120);
  ASSERT_TRUE(rc.has_value());
  ASSERT_EQ(*rc, 0) << sim.stderr_text();
  std::lock_guard<std::mutex> l(mu);
  ASSERT_EQ(truth.size(), 3000u);  // reliable in lockstep: every step
  int before = 0, after = 0, pushed = 0, not_pushed = 0;
  for (const auto& [t, v] : truth) {
    if (t < 1'000'000'000) {
      EXPECT_EQ(v.first, 0.0) << "payload before its start, t = " << t;
      ++before;
    } else if (t > 1'010'000'000) {
      EXPECT_DOUBLE_EQ(v.first, 2.0) << "t = " << t;
      ++after;
    }
    if (t > 1'510'000'000 && t < 1'990'000'000) {
      EXPECT_NEAR(v.second, 3.0, 1e-9) << "t = " << t;
      ++pushed;
    } else if (t < 1'490'000'000 || t > 2'010'000'000) {
      EXPECT_EQ(v.second, 0.0) << "t = " << t;
      ++not_pushed;
    }
  }
  EXPECT_GT(before, 900);
  EXPECT_GT(after, 1900);
  EXPECT_GT(pushed, 450);
  h.shutdown();
}
