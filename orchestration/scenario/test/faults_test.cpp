// The fault-injection suite without processes: the committed suite loads and expands to every
// (phase, process, signal), a case's scenario carries its event and none of the phase's criteria,
// malformed suites are refused with file:line and key, and the judge measures the time to a safe
// actuator state, the travel and an unchanged trajectory on runs written here with known values.
#include "ascento/scenario/faults.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <regex>
#include <string>

#include "ascento/framework/params.hpp"
#include "ascento/testing/process.hpp"

using namespace ascento::scenario;

namespace {

const std::string kRoot = ascento::testing::source_path("");

std::string write(const std::string& dir, const std::string& name, const std::string& text) {
  std::string f = dir + "/" + name;
  std::ofstream(f) << text;
  return f;
}

// A run of 3 s at 1 kHz: drives_safe 0 before `safe_from_s` (if finite) and 1 from there; the
// axle's path `travel` m over the last second; at rest at the end.
Outcome run_with(double safe_from_s, double travel, const std::string& hash = "abc",
                 double fall_deg = 70) {
  auto d = std::make_shared<RunData>();
  Series safe, dist, v, body, theta;
  for (int k = 0; k < 3000; ++k) {
    const double t = k / 1000.0;
    safe.t.push_back(t);
    safe.x.push_back(std::isfinite(safe_from_s) && t >= safe_from_s - 1e-9 ? 1 : 0);
    dist.t.push_back(t);
    dist.x.push_back(t < 2 ? 0.0 : travel * (t - 2));
    v.t.push_back(t);
    v.x.push_back(0);
    body.t.push_back(t);
    body.x.push_back(t > 2.5 ? 1 : 0);
    theta.t.push_back(t);
    theta.x.push_back(t < 2 ? 0.0 : std::min(1.0, 2 * (t - 2)) * fall_deg);
  }
  d->signals["theta_deg"] = theta;
  d->signals["drives_safe"] = safe;
  d->signals["distance"] = dist;
  d->signals["v"] = v;
  d->signals["body_contact"] = body;
  d->modes.push_back({1.2, 3, ""});
  Outcome o;
  o.completed = true;
  o.state_hash = hash;
  o.data = d;
  return o;
}

FaultCase safe_case(int within = 10) {
  return {.phase = "balancing",
          .process = "estimator",
          .signal = "kill",
          .at_s = 1.5,
          .expect = Reaction::kSafe,
          .safe_within_steps = within};
}

}  // namespace

TEST(FaultSuite, TheCommittedSuiteCoversEveryProcessSignalAndPhase) {
  const auto suite = load_fault_suite(kRoot + "/test/faults/suite.yaml", kRoot);
  ASSERT_EQ(suite.phases.size(), 3u);
  ASSERT_EQ(suite.processes.size(), 6u);
  const auto cases = expand(suite);
  EXPECT_EQ(cases.size(), 3u * 6u * 2u);
  std::set<std::string> ids;
  for (const auto& c : cases) ids.insert(c.id());
  EXPECT_EQ(ids.size(), cases.size());
  EXPECT_TRUE(ids.count("jump flight/supervisor/stop"));
  EXPECT_TRUE(ids.count("standing up/recorder/kill"));
  // A phase's own bound and reason reach its cases.
  for (const auto& c : cases) EXPECT_FALSE(c.why.empty()) << c.id();
  // The processes the split deployment runs, and the recorder every scenario run adds.
  for (const char* p : {"estimator", "lqr", "supervisor", "jump", "recovery", "recorder"})
    EXPECT_TRUE(ids.count(std::string("balancing/") + p + "/kill")) << p;
}

TEST(FaultSuite, ACaseIsThePhaseWithItsEventAndWithoutTheCriteria) {
  const auto suite = load_fault_suite(kRoot + "/test/faults/suite.yaml", kRoot);
  const auto& jump = suite.phases[1];
  const Scenario phase = load_scenario(jump.scenario_file, kRoot);
  ASSERT_FALSE(phase.criteria.empty());
  FaultCase c{.phase = jump.name, .process = "lqr", .signal = "stop", .at_s = jump.at_s};
  const Scenario s = case_scenario(phase, c, suite);
  EXPECT_TRUE(s.criteria.empty());
  EXPECT_EQ(s.name, phase.name + "-lqr-stop");
  // The phase's own events stay, in time order, with the fault among them.
  ASSERT_EQ(s.events.size(), phase.events.size() + 1);
  for (std::size_t i = 1; i < s.events.size(); ++i) EXPECT_LE(s.events[i - 1].t_s, s.events[i].t_s);
  const auto it = std::find_if(s.events.begin(), s.events.end(),
                               [](const Event& e) { return !e.stop.empty(); });
  ASSERT_NE(it, s.events.end());
  EXPECT_EQ(it->stop, "lqr");
  EXPECT_DOUBLE_EQ(it->t_s, jump.at_s);
  EXPECT_DOUBLE_EQ(it->stop_for_s, suite.stop_for_s);
}

TEST(FaultSuite, MalformedSuitesNameTheLineAndKey) {
  const auto dir = ascento::testing::make_temp_dir("fault-suite");
  const std::string head =
      "faults:\n"
      "  description: x\n"
      "  phases:\n"
      "    - {name: balancing, scenario: test/faults/balancing.yaml, at_s: 1.5}\n";
  const std::string proc =
      "  processes:\n"
      "    - {name: lqr, why: y, expect: {balancing: safe}}\n";
  auto error = [&](const std::string& text) -> std::string {
    try {
      load_fault_suite(write(dir, "s.yaml", text), kRoot);
    } catch (const ascento::params::ConfigError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_EQ(error(head + "  signals: [kill]\n" + proc), "");
  EXPECT_TRUE(std::regex_search(error(head + "  signals: [term]\n" + proc),
                                std::regex(R"(s\.yaml:[0-9]+: faults\.signals: kill or stop)")));
  EXPECT_TRUE(std::regex_search(
      error(head + "  signals: [kill]\n  processes:\n    - {name: lqr, why: y, expect: "
                   "{balancing: maybe}}\n"),
      std::regex(R"(s\.yaml:7: faults\.processes\[0\]\.expect\.balancing: safe or unchanged)")));
  EXPECT_TRUE(std::regex_search(
      error(head + "  signals: [kill]\n  processes:\n    - {name: lqr, why: y, expect: "
                   "{flight: safe}}\n"),
      std::regex(R"(expect\.flight: not a phase of the suite)")));
  EXPECT_TRUE(std::regex_search(
      error(head + "  signals: [kill]\n  processes:\n    - {name: lqr, why: y, expect: {}}\n"),
      std::regex(R"(no reaction for phase 'balancing')")));
  EXPECT_TRUE(std::regex_search(
      error("faults:\n  description: x\n  phases:\n    - {name: b, scenario: "
            "test/faults/balancing.yaml, at_s: 9}\n  signals: [kill]\n  processes: []\n"),
      std::regex(R"(s\.yaml:4: faults\.phases\[0\]\.at_s: after the end)")));
  EXPECT_TRUE(std::regex_search(error(head + "  signals: [kill]\n" + proc + "  extra: 1\n"),
                                std::regex(R"(extra)")));
  // A phase's own bound needs its own reason.
  EXPECT_EQ(error(head + "  signals: [kill]\n  processes:\n    - {name: lqr, why: y, expect: "
                         "{balancing: {reaction: safe, within_steps: 500, why: z}}}\n"),
            "");
  EXPECT_TRUE(std::regex_search(
      error(head + "  signals: [kill]\n  processes:\n    - {name: lqr, why: y, expect: "
                   "{balancing: {reaction: safe, within_steps: 500}}}\n"),
      std::regex(R"(expect\.balancing\.why)")));
}

TEST(FaultSuite, TheJudgeCountsTheStepsToASafeStateFromTheFault) {
  FaultSuite suite;
  const auto in_time = judge(safe_case(10), suite, run_with(1.505, 0.2), "", "");
  EXPECT_DOUBLE_EQ(in_time.safe_after_steps, 5);
  EXPECT_NEAR(in_time.travel_after_m, 0.2, 1e-3);
  EXPECT_TRUE(in_time.pass) << in_time.verdict;
  EXPECT_TRUE(in_time.body_contact);
  EXPECT_EQ(in_time.final_mode, mode_name(3));
  // One step beyond the bound fails, and says by how much.
  const auto late = judge(safe_case(4), suite, run_with(1.505, 0.2), "", "");
  EXPECT_FALSE(late.pass);
  EXPECT_NE(late.verdict.find("safe only 5 steps after the fault (bound 4)"), std::string::npos)
      << late.verdict;
  // Never safe, or driving off after it, fails.
  const auto never = judge(safe_case(), suite, run_with(NAN, 0.2), "", "");
  EXPECT_FALSE(never.pass);
  EXPECT_LT(never.safe_after_steps, 0);
  const auto drove = judge(safe_case(), suite, run_with(1.5, 0.8), "", "");
  EXPECT_FALSE(drove.pass);
  EXPECT_NE(drove.verdict.find("travelled 0.80 m in the safe state"), std::string::npos)
      << drove.verdict;
  // Over its head (|theta| past 120 deg) is a roll-over, not a fall.
  EXPECT_NEAR(in_time.max_tilt_deg, 70, 1e-6);
  const auto rolled = judge(safe_case(), suite, run_with(1.5, 0.2, "abc", -178), "", "");
  EXPECT_FALSE(rolled.pass);
  EXPECT_NE(rolled.verdict.find("rolled over: |theta| reached 178 deg"), std::string::npos)
      << rolled.verdict;
  // Safe before the fault already (a resting robot): 0 steps.
  EXPECT_DOUBLE_EQ(judge(safe_case(), suite, run_with(0.0, 0.0), "", "").safe_after_steps, 0);
  // A run that did not complete is never as expected.
  Outcome broken = run_with(1.5, 0);
  broken.completed = false;
  EXPECT_FALSE(judge(safe_case(), suite, broken, "", "").pass);
}

TEST(FaultSuite, UnchangedMeansTheHealthyRunsHash) {
  FaultSuite suite;
  FaultCase c = safe_case();
  c.expect = Reaction::kUnchanged;
  EXPECT_TRUE(judge(c, suite, run_with(NAN, 0, "72fe"), "72fe", "").pass);
  const auto changed = judge(c, suite, run_with(NAN, 0, "72ff"), "72fe", "");
  EXPECT_FALSE(changed.pass);
  EXPECT_NE(changed.verdict.find("72ff"), std::string::npos);
  // No recording needed (a killed recorder leaves none), but a hash is.
  Outcome no_data = run_with(NAN, 0, "72fe");
  no_data.data.reset();
  EXPECT_TRUE(judge(c, suite, no_data, "72fe", "").pass);
  EXPECT_FALSE(judge(c, suite, run_with(NAN, 0, ""), "", "").pass);
  // The launcher's word on a respawn.
  EXPECT_TRUE(judge(c, suite, no_data, "72fe", "[launch] respawning estimator in 1.0 s").respawned);
}

TEST(DrivesSafe, AStepWithoutACommandHoldsTheLastOneUntilTheWatchdog) {
  RunData run;
  Series truth, cmd;
  for (int k = 0; k < 100; ++k) truth.t.push_back(k / 1000.0), truth.x.push_back(0);
  // Commands for steps 0..49, driving (unsafe); none after (a dead supervisor).
  for (int k = 0; k < 50; ++k) cmd.t.push_back(k / 1000.0), cmd.x.push_back(k < 10 ? 1 : 0);
  run.signals["theta_deg"] = truth;
  run.signals["command_safe"] = cmd;
  add_drives_safe(run, 0.070);
  const Series& s = run.signals.at("drives_safe");
  ASSERT_EQ(s.t.size(), 100u);
  EXPECT_EQ(s.x[5], 1);   // a safe command
  EXPECT_EQ(s.x[20], 0);  // a driving one
  EXPECT_EQ(s.x[60], 0);  // held: the drivers still execute the last command
  EXPECT_EQ(s.x[69], 0);
  EXPECT_EQ(s.x[70], 1);  // the watchdog's
  EXPECT_EQ(s.x[99], 1);
  // Without a watchdog the last command is held to the end.
  add_drives_safe(run, NAN);
  EXPECT_EQ(run.signals.at("drives_safe").x[99], 0);
}
