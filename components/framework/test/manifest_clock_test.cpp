#include <gtest/gtest.h>

#include <set>
#include <thread>

#include "ascento/framework/clock.hpp"
#include "ascento/framework/loop_stats.hpp"
#include "ascento/framework/manifest.hpp"
#include "ascento/framework/params.hpp"
#include "ascento/msg/idl_info.hpp"
#include "ascento/msg/idl_util.hpp"
#include "ascento/msg/msg_traits.hpp"

using ascento::fw::TopicManifest;

TEST(Manifest, EmbeddedManifestHasTheTopicGraph) {
  const auto& m = TopicManifest::embedded();
  for (const char* t : {"imu",
                        "wheel_state",
                        "hip_state",
                        "tof",
                        "state_estimate",
                        "ctrl/lqr",
                        "ctrl/jump",
                        "ctrl/recovery",
                        "actuator_command",
                        "setpoint",
                        "robot_mode",
                        "operator_command",
                        "jump_params",
                        "maneuver_status",
                        "heartbeat",
                        "ground_truth",
                        "clock",
                        "disturbance",
                        "goal",
                        "path",
                        "navigation_status",
                        "map"}) {
    EXPECT_NE(m.find(t), nullptr) << t;
  }
  const auto& imu = m.at("imu");
  EXPECT_EQ(imu.dds_name, "rt/imu");
  EXPECT_EQ(imu.dds_type, "ascento::msg::dds_::Imu_");
  EXPECT_EQ(imu.telemetry_dds_name, "tm/imu");
  EXPECT_DOUBLE_EQ(imu.rate_hz, 1000);
  EXPECT_EQ(m.find_dds("rt/ctrl/lqr"), m.find("ctrl/lqr"));
  EXPECT_THROW(m.at("no_such_topic"), std::out_of_range);
}

TEST(Manifest, EveryTypeIsAGeneratedMessageWithItsRos2Name) {
  // The manifest's types and the generated code agree: the type support registers the ROS 2 name
  // the manifest derives, and the IDL defining the type is embedded.
  const auto& m = TopicManifest::embedded();
  std::set<std::string> idl_types;
  for (const auto& t : m.topics()) {
    EXPECT_EQ(t.dds_type, ascento::msg::ros2_type_name(t.type));
    EXPECT_TRUE(ascento::msg::idl_file_defining(t.type).has_value()) << t.type;
  }
  ascento::msg::PubSubTypeOf<ascento::msg::Imu>::type imu_support;
  EXPECT_EQ(std::string(imu_support.getName()), m.at("imu").dds_type);
  ascento::msg::PubSubTypeOf<ascento::msg::ControlProposal>::type prop_support;
  EXPECT_EQ(std::string(prop_support.getName()), m.at("ctrl/jump").dds_type);
}

TEST(Manifest, MalformedEntriesAreClearErrors) {
  auto error_of = [](const std::string& y) -> std::string {
    try {
      TopicManifest::parse(y, "topics.yaml");
    } catch (const ascento::params::ConfigError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_EQ(error_of("manifest:\n  topics:\n    - {name: a, type: ascento::msg::Imu, rate_hz: 1, "
                     "qos: fast}\n"),
            "topics.yaml:3: manifest.topics[0].qos: unknown QoS family 'fast'");
  EXPECT_EQ(
      error_of("manifest:\n  topics:\n    - {name: a, type: Imu, rate_hz: 1, qos: control}\n"),
      "topics.yaml:3: manifest.topics[0].type: expected an IDL type ascento::msg::Name (got "
      "'Imu')");
  EXPECT_NE(error_of("manifest:\n  topics:\n    - {name: a, type: ascento::msg::Imu, rate_hz: 1, "
                     "qos: control}\n"
                     "    - {name: a, type: ascento::msg::Imu, rate_hz: 1, qos: control}\n")
                .find("duplicate topic 'a'"),
            std::string::npos);
  EXPECT_NE(error_of("manifest:\n  topics:\n    - {name: a, type: ascento::msg::Imu, rate_hz: 1, "
                     "qos: control, telemetry_hz: 5}\n")
                .find("telemetry_hz: needs a rate_hz"),
            std::string::npos);
}

TEST(Idl, FlattenedIdlDeclaresDependenciesFirstWithoutDirectives) {
  const std::string flat = ascento::msg::flattened_idl("control.idl");
  const auto header = flat.find("struct Header");
  const auto targets = flat.find("struct ActuatorTargets");
  const auto proposal = flat.find("struct ControlProposal");
  ASSERT_NE(header, std::string::npos);
  EXPECT_LT(header, targets);
  EXPECT_LT(targets, proposal);
  EXPECT_EQ(flat.find("#include"), std::string::npos);
  EXPECT_EQ(flat.find("#ifndef"), std::string::npos);
  // header.idl is included by both control.idl and actuator.idl: once only.
  EXPECT_EQ(flat.find("struct Header", header + 1), std::string::npos);
  EXPECT_THROW(ascento::msg::flattened_idl("nosuch.idl"), std::invalid_argument);
  EXPECT_NE(ascento::msg::kIdlHash, 0u);
  EXPECT_EQ(ascento::msg::idl_file_defining("ascento::msg::StateEstimate"), "estimate.idl");
}

TEST(Clock, SimClockFollowsStampsAndNeverGoesBack) {
  ascento::fw::SimClock c;
  EXPECT_FALSE(c.started());
  EXPECT_TRUE(c.update(1000));
  EXPECT_TRUE(c.started());
  EXPECT_EQ(c.now_ns(), 1000);
  EXPECT_FALSE(c.update(999));
  EXPECT_EQ(c.now_ns(), 1000);
  EXPECT_EQ(c.rejected_updates(), 1u);
  EXPECT_TRUE(c.update(1000));  // equal stamps are not a step back
  EXPECT_TRUE(c.is_sim_time());
}

TEST(Clock, SteadyClockIsMonotonic) {
  ascento::fw::SteadyClock c;
  const auto a = c.now_ns();
  std::this_thread::sleep_for(std::chrono::milliseconds(2));
  EXPECT_GE(c.now_ns() - a, 2'000'000);
  EXPECT_FALSE(c.is_sim_time());
}

TEST(LoopStats, PeriodJitterAndOverruns) {
  ascento::fw::LoopStats s(1'000'000);
  // 1 ms periods, one 2 ms gap (an overrun), 100 us of work each.
  std::int64_t t = 0;
  for (int i = 0; i < 10; ++i) {
    t += (i == 5 ? 2'000'000 : 1'000'000);
    s.record(t, t + 100'000);
  }
  s.count_rejected_input();
  const auto snap = s.snapshot_and_reset();
  EXPECT_EQ(snap.cycles, 10u);
  EXPECT_EQ(snap.overruns, 1u);
  EXPECT_EQ(snap.rejected_inputs, 1u);
  EXPECT_NEAR(snap.period_mean_us, 10000.0 / 9, 1e-6);
  EXPECT_NEAR(snap.period_max_us, 2000, 1e-9);
  EXPECT_GT(snap.period_jitter_us, 300);
  EXPECT_NEAR(snap.exec_mean_us, 100, 1e-9);
  // A new window.
  EXPECT_EQ(s.snapshot_and_reset().period_mean_us, 0);
}
