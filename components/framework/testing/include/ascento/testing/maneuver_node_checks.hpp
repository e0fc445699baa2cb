// What the maneuver node tests (jump, recovery) check over run_maneuver_node: the schedule
// "refused, then started" with the proposals and statuses it must give, and a bad parameter
// stopping a node before it starts. Header-only.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <functional>
#include <string>

#include "ascento/testing/maneuver_node_run.hpp"
#include "ascento/testing/process.hpp"

namespace ascento::testing {

// The schedule "refused, then started" and what it must give. Steps 0-39 in `before`, 40-79 in
// `maneuver` (entered from `before`: refused), 80-119 in `between`, from 120 in `maneuver` again
// (entered from `between`: started).
struct RefusedThenStarted {
  data::Mode before{}, maneuver{}, between{};
  data::Controller controller{};
  std::uint8_t refused_phase = 0;  // the proposal's phase in the refusing step
  std::uint8_t started_phase = 0;  // the proposals' phase from the start on
  data::Own ownership{};           // asked for from the start on
  std::string refusal;             // a part of the refusal's detail
};

// A balanced robot standing on the ground at 0.45 m: the estimate a maneuver node starts from.
inline void fill_standing(int, data::StateEstimate& e) {
  e.h_m = 0.45;
  e.hip_position_rad = {0.3, 0.3};
  e.ground_contact = true;
  e.contact_probability = 1.0;
}

// Runs `executable` (`config`, proposals on `topic`) through the schedule of `want` for 200
// steps, estimates from `fill`, and checks: one proposal per step with its stamp ((k + 1) ms),
// of `want.controller`; inactive up to step 119 (shown refused at step 40), active in the
// started phase from 120 on (`active_check` adds the node's own checks of those); the refusal,
// then the start, each stamped with its step. Returns the run for the node's further checks.
inline ManeuverNodeRun run_refused_then_started(
    const std::string& executable, const std::string& config,
    const data::Topic<data::ControlProposal>& topic, const RefusedThenStarted& want,
    const std::function<void(int, data::StateEstimate&)>& fill,
    const std::function<void(int, const data::ControlProposal&)>& active_check = {}) {
  constexpr int kSteps = 200;
  ManeuverNodeRun r;
  const auto mode_at = [&want](int k) {
    if (k < 40) return want.before;
    if (k < 80) return want.maneuver;
    if (k < 120) return want.between;
    return want.maneuver;
  };
  run_maneuver_node(executable, config, topic, kSteps, mode_at, fill, 79, r);
  if (::testing::Test::HasFatalFailure()) return r;
  [&] {
    ASSERT_EQ(r.proposals.size(), static_cast<std::size_t>(kSteps));
    for (int k = 0; k < kSteps; ++k) {
      const auto& p = r.proposals.at(1'000'000LL * (k + 1));
      EXPECT_EQ(p.controller, want.controller);
      if (k < 120) {
        EXPECT_FALSE(p.active) << k;
      } else {
        EXPECT_TRUE(p.active) << k;
        EXPECT_EQ(p.phase, want.started_phase) << k;
        EXPECT_EQ(p.ownership, want.ownership) << k;
        if (active_check) active_check(k, p);
      }
    }
    EXPECT_EQ(r.proposals.at(1'000'000LL * 41).phase, want.refused_phase);
    ASSERT_GE(r.status.size(), 2u);
    EXPECT_EQ(r.status_after_mark, 1u);
    EXPECT_EQ(r.status[0].result, data::ManeuverResult::kRefused);
    EXPECT_EQ(r.status[0].header.stamp_ns, 1'000'000LL * 41);
    EXPECT_NE(std::string(r.status[0].detail.view()).find(want.refusal), std::string::npos);
    EXPECT_EQ(r.status[1].phase, want.started_phase);
    EXPECT_EQ(r.status[1].header.stamp_ns, 1'000'000LL * 121);
  }();
  return r;
}

// `executable` with config/robot.yaml, config/`config` and `-p assignment` ("key=value", a value
// the loader refuses) exits 2 and names the key.
inline void expect_bad_parameter_stops(const std::string& executable, const std::string& config,
                                       const std::string& assignment) {
  auto node =
      ChildProcess::spawn({bin_path(executable), "--config", source_path("config/robot.yaml"),
                           "--config", source_path(config), "-p", assignment});
  ASSERT_EQ(node.wait_for_exit(20), 2);
  const std::string key = assignment.substr(0, assignment.find('='));
  EXPECT_NE(node.stderr_text().find(key), std::string::npos) << node.stderr_text();
}

}  // namespace ascento::testing
