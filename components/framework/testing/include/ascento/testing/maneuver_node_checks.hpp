// What the maneuver node tests (jump, recovery) check over run_maneuver_node: the schedule
// "refused, then started" and its expected proposals and statuses, and a bad parameter stopping
// a node before it starts. Header-only.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <functional>
#include <string>

#include "ascento/testing/maneuver_node_run.hpp"
#include "ascento/testing/process.hpp"

namespace ascento::testing {

// Steps 0-39 in `before`, 40-79 in `maneuver` (entered from `before`: refused), 80-119 in
// `between`, from 120 in `maneuver` again (entered from `between`: started).
inline std::function<data::Mode(int)> refused_then_started_modes(data::Mode before,
                                                                 data::Mode maneuver,
                                                                 data::Mode between) {
  return [=](int k) {
    if (k < 40) return before;
    if (k < 80) return maneuver;
    if (k < 120) return between;
    return maneuver;
  };
}
inline constexpr int kRefusedThenStartedMark = 79;  // run_maneuver_node's mark_step

struct RefusedThenStarted {
  data::Controller controller{};
  std::uint8_t refused_phase = 0;  // the proposal's phase in the refusing step
  std::uint8_t started_phase = 0;  // the proposals' phase from the start on
  data::Own ownership{};           // asked for from the start on
  std::string refusal;             // a part of the refusal's detail
};

// One proposal per step with its stamp ((k + 1) ms), of `want.controller`; inactive up to step
// 119 (shown refused at step 40), active in the started phase from 120 on (`active_check` adds
// the node's own checks of those); the refusal, then the start, each stamped with its step.
inline void expect_refused_then_started(
    const ManeuverNodeRun& r, int steps, const RefusedThenStarted& want,
    const std::function<void(int, const data::ControlProposal&)>& active_check = {}) {
  ASSERT_EQ(r.proposals.size(), static_cast<std::size_t>(steps));
  for (int k = 0; k < steps; ++k) {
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
