// The disturbance timeline loader (simulator.disturbances, scenario.disturbances): what it
// reads, and that what it refuses is named by file, line and key.
#include "ascento/sim/disturbances.hpp"

#include <gtest/gtest.h>

#include <regex>
#include <string>

#include "ascento/sim/setup.hpp"
#include "ascento/sim/sim_core.hpp"

namespace ascento::sim {
namespace {

using Kind = data::DisturbanceKind;

std::vector<data::Disturbance> load(const std::string& entries, DisturbanceRules rules = {}) {
  const auto tree = params::Tree::from_string("simulator:\n  disturbances:\n" + entries, "t.yaml");
  const auto n = tree.section("simulator");
  auto out = load_disturbances(n, rules);
  n.reject_unknown_keys();
  return out;
}

// The error of loading `entries`, "" if they load.
std::string error_of(const std::string& entries, DisturbanceRules rules = {}) {
  try {
    load(entries, rules);
  } catch (const params::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(DisturbanceTimeline, ReadsEveryKeyInFileOrder) {
  const auto d = load(
      "    - {kind: impulse, start_s: 2.0, vector: [0, 3, 0], point_body_m: [0.1, 0, 0.1]}\n"
      "    - {kind: sensor_bias, sensor: hip, start_s: 0.5, duration_s: 1.5, magnitude: 0.2}\n"
      "    - {kind: payload, start_s: 1, magnitude: 2}\n");
  ASSERT_EQ(d.size(), 3u);
  EXPECT_EQ(d[0].id, 1u);
  EXPECT_EQ(d[0].kind, Kind::kImpulse);
  EXPECT_EQ(d[0].start_ns, 2'000'000'000);
  EXPECT_EQ(d[0].duration_ns, 0);
  EXPECT_EQ(d[0].vector, (std::array<double, 3>{0, 3, 0}));
  EXPECT_EQ(d[0].point_body_m, (std::array<double, 3>{0.1, 0, 0.1}));
  EXPECT_EQ(d[0].sensor, data::Sensor::kImu);  // the default
  EXPECT_EQ(d[1].id, 2u);
  EXPECT_EQ(d[1].sensor, data::Sensor::kHip);
  EXPECT_EQ(d[1].duration_ns, 1'500'000'000);
  EXPECT_DOUBLE_EQ(d[1].magnitude, 0.2);
  EXPECT_EQ(d[2].vector, (std::array<double, 3>{}));
}

TEST(DisturbanceTimeline, NoListIsNoDisturbance) {
  const auto tree = params::Tree::from_string("simulator:\n  seed: 1\n", "t.yaml");
  const auto n = tree.section("simulator");
  EXPECT_TRUE(load_disturbances(n).empty());
  n.get<int>("seed", 0);
  EXPECT_NO_THROW(n.reject_unknown_keys());
}

TEST(DisturbanceTimeline, EverythingItReturnsTheSimulatorAccepts) {
  const auto d = load(
      "    - {kind: force, start_s: 0.1, duration_s: 0.2, vector: [1, 0, 0]}\n"
      "    - {kind: sensor_dropout, sensor: tof, start_s: 0.1}\n"
      "    - {kind: command_delay, start_s: 0.2, duration_s: 1, magnitude: 5}\n");
  const SimSetup s = load_sim_setup({}, "standing");
  SimCore core(s.robot, s.sim, s.world, s.initial, 1);
  for (const auto& x : d) EXPECT_TRUE(core.apply_disturbance(x)) << x.id;
}

TEST(DisturbanceTimeline, RefusalsNameFileLineAndKey) {
  auto expect = [](const std::string& err, const std::string& pattern) {
    EXPECT_TRUE(std::regex_search(err, std::regex(pattern)))
        << "error: '" << err << "'\nwanted: " << pattern;
  };
  const std::string ok = "    - {kind: impulse, start_s: 1}\n";
  EXPECT_EQ(error_of(ok), "");
  // Each refused entry as the second of a list: its line (4), the key path and the reason (a
  // missing key: the line of the entry that lacks it).
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"{kind: earthquake, start_s: 1}",
       R"(:4: simulator\.disturbances\[1\]\.kind: unknown disturbance kind 'earthquake' \(.*impulse, force)"},
      {"{kind: sensor_noise, sensor: lidar, start_s: 1}",
       R"(:4: simulator\.disturbances\[1\]\.sensor: unknown sensor 'lidar' \(sensors: imu, wheel, hip, tof\))"},
      {"{kind: impulse}", R"(:4: simulator\.disturbances\[1\]\.start_s: missing)"},
      {"{kind: impulse, start_s: -1}", R"(:4: simulator\.disturbances\[1\]\.start_s: .*>= 0)"},
      {"{kind: impulse, start_s: 1, duration_s: -1}",
       R"(:4: simulator\.disturbances\[1\]\.duration_s: .*>= 0)"},
      {"{kind: force, start_s: 1, vector: [1, 0, 0]}",
       R"(:4: simulator\.disturbances\[1\]\.duration_s: a force needs a duration > 0)"},
      {"{kind: force, start_s: 1, duration_s: 0}",
       R"(:4: simulator\.disturbances\[1\]\.duration_s: a force needs a duration > 0)"},
      {"{kind: payload, start_s: 1}",
       R"(:4: simulator\.disturbances\[1\]\.magnitude: a payload needs a mass > 0)"},
      {"{kind: impulse, start_s: 1, vector: [1, 0]}",
       R"(:4: simulator\.disturbances\[1\]\.vector: )"},
      {"{kind: impulse, start_s: 1, vector: [1, .nan, 0]}",
       R"(:4: simulator\.disturbances\[1\]\.vector: must be finite)"},
      {"{kind: sensor_bias, start_s: 1, magnitude: .inf}",
       R"(:4: simulator\.disturbances\[1\]\.magnitude: must be finite)"},
      {"{kind: impulse, start_s: 1, strength: 3}",
       R"(:4: simulator\.disturbances\[1\]\.strength: unknown key)"},
  };
  for (const auto& [entry, pattern] : bad) {
    expect(error_of(ok + "    - " + entry + "\n"), R"(^t\.yaml)" + pattern);
  }
  std::string many;
  for (int i = 0; i < 65; ++i) many += ok;
  expect(error_of(many), R"(t\.yaml:3: simulator\.disturbances: at most 64 entries)");
}

TEST(DisturbanceTimeline, PermanentDropoutOnlyWhereTheRulesAllowIt) {
  const std::string dropout = "    - {kind: sensor_dropout, sensor: imu, start_s: 1}\n";
  EXPECT_EQ(error_of(dropout), "");
  EXPECT_TRUE(std::regex_search(
      error_of(dropout, {.dropouts_end = true}),
      std::regex(R"(disturbances\[0\]\.duration_s: a sensor_dropout needs a duration > 0)")));
  EXPECT_EQ(error_of("    - {kind: sensor_dropout, start_s: 1, duration_s: 0.1}\n",
                     {.dropouts_end = true}),
            "");
}

}  // namespace
}  // namespace ascento::sim
