// The script player on its own: commands at the script's rate on sim time, a request sent at once
// with a new id, an entry waiting for a change into a mode at or after its time (and the entries
// after it with it), nothing after end_s.
#include <gtest/gtest.h>

#include <vector>

#include "ascento/operator_script/player.hpp"
#include "ascento/operator_script/script.hpp"

namespace ascento::operator_script {
namespace {

constexpr std::int64_t kMs = 1'000'000;

data::RobotMode mode_at(data::Mode m, std::int64_t stamp_ns) {
  data::RobotMode rm;
  rm.mode = m;
  rm.header.stamp_ns = stamp_ns;
  return rm;
}

// The stamps (ms) of the commands sent when the player sees every ms from `from` to `to`.
std::vector<std::int64_t> sent_ms(ScriptPlayer& player, int from, int to) {
  std::vector<std::int64_t> out;
  for (int k = from; k <= to; ++k) {
    if (const auto* c = player.on_time(k * kMs)) {
      EXPECT_EQ(c->header.stamp_ns, k * kMs);
      out.push_back(k);
    }
  }
  return out;
}

TEST(ScriptPlayer, SendsAtTheScriptRateFromTheFirstStep) {
  Script s;
  s.rate_hz = 50;
  s.initial_h_m = 0.4;
  ScriptPlayer player(s);
  const std::vector<std::int64_t> want{0, 20, 40, 60};
  EXPECT_EQ(sent_ms(player, 0, 79), want);
  const auto* c = player.on_time(80 * kMs);
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(c->h_m, 0.4);  // the initial height until the timeline sets one
  EXPECT_FALSE(c->enable);
  EXPECT_EQ(c->control, data::Control::kTakeOver);  // a script insists on control by default
}

TEST(ScriptPlayer, ControlFollowsTheScriptThenItsEntries) {
  Script s;
  s.rate_hz = 10;
  s.control = data::Control::kKeep;
  s.timeline = {{.t_s = 0.0, .enable = true},
                {.t_s = 0.1, .control = data::Control::kTakeOver},
                {.t_s = 0.2, .control = data::Control::kRelease}};
  ScriptPlayer player(s);
  const std::vector<data::Control> want{data::Control::kKeep, data::Control::kTakeOver,
                                        data::Control::kRelease, data::Control::kRelease};
  for (int i = 0; i < 4; ++i) {
    const auto* c = player.on_time(i * 100 * kMs);
    ASSERT_NE(c, nullptr);
    EXPECT_EQ(c->control, want[static_cast<std::size_t>(i)]) << i;
  }
}

TEST(ScriptPlayer, AppliesEntriesFromTheirTimeAndSendsARequestAtOnce) {
  Script s;
  s.rate_hz = 10;
  s.timeline = {{.t_s = 0.0, .enable = true},
                {.t_s = 0.05, .v = 0.5},
                {.t_s = 0.13, .request = data::Request::kJump}};
  ScriptPlayer player(s);
  const auto* c = player.on_time(0);
  ASSERT_NE(c, nullptr);
  EXPECT_TRUE(c->enable);
  EXPECT_EQ(c->v_m_s, 0.0);
  EXPECT_EQ(c->request_id, 0u);
  EXPECT_EQ(sent_ms(player, 1, 99), std::vector<std::int64_t>{});  // v set at 50 ms, not yet sent
  c = player.on_time(100 * kMs);
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(c->v_m_s, 0.5);
  EXPECT_EQ(sent_ms(player, 101, 129), std::vector<std::int64_t>{});
  c = player.on_time(130 * kMs);  // within the period, but a new request goes out at once
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(c->request, data::Request::kJump);
  EXPECT_EQ(c->request_id, 1u);
  c = player.on_time(230 * kMs);  // sent again at the rate, with the same id
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(c->request_id, 1u);
}

TEST(ScriptPlayer, AnEntryWaitsForAChangeIntoItsModeAtOrAfterItsTime) {
  Script s;
  s.rate_hz = 1000;
  s.timeline = {{.t_s = 0.0, .v = 1.0},
                {.t_s = 0.1, .v = 0.0, .on_mode = data::Mode::kBalancing},
                {.t_s = 0.1, .omega = 0.5}};  // waits with the entry before it
  ScriptPlayer player(s);
  player.on_mode(mode_at(data::Mode::kBalancing, 0));  // the first sample is no change
  player.on_mode(mode_at(data::Mode::kJumping, 50 * kMs));
  player.on_mode(mode_at(data::Mode::kBalancing, 60 * kMs));  // a change before t: not it
  const auto* c = player.on_time(150 * kMs);
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(c->v_m_s, 1.0);
  EXPECT_EQ(c->omega_rad_s, 0.0);
  player.on_mode(mode_at(data::Mode::kJumping, 160 * kMs));
  EXPECT_EQ(player.on_time(161 * kMs)->v_m_s, 1.0);
  player.on_mode(mode_at(data::Mode::kBalancing, 170 * kMs));
  c = player.on_time(171 * kMs);
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(c->v_m_s, 0.0);
  EXPECT_EQ(c->omega_rad_s, 0.5);
}

TEST(ScriptPlayer, SilentAfterTheEnd) {
  Script s;
  s.rate_hz = 1000;
  s.end_s = 0.01;
  ScriptPlayer player(s);
  EXPECT_EQ(sent_ms(player, 0, 20).size(), 11u);  // 0 .. 10 ms
}

TEST(ScriptPlayer, SendsAGoalOnceAtItsTime) {
  data::Goal g;
  g.goal_id = 3;
  g.num_waypoints = 1;
  g.x_m[0] = 2.0;
  Script s;
  s.rate_hz = 10;
  s.timeline = {{.t_s = 0.0, .enable = true}, {.t_s = 0.25, .goal = g}};
  ScriptPlayer player(s);
  std::vector<std::int64_t> goals;
  for (int k = 0; k <= 600; ++k) {
    player.on_time(k * kMs);
    if (const data::Goal* due = player.due_goal()) {
      EXPECT_EQ(due->goal_id, 3U);
      EXPECT_EQ(due->header.stamp_ns, k * kMs);
      goals.push_back(k);
    }
  }
  EXPECT_EQ(goals, std::vector<std::int64_t>{250});
}

TEST(LoadGoal, ReadsWaypointsAndRefusesBadOnes) {
  const auto load = [](const std::string& text) {
    const params::Tree t = params::Tree::from_string(text, "goal.yaml");
    return load_goal(t.section("goal"));
  };
  const data::Goal g =
      load("goal: {id: 4, waypoints: [{x: 1.5, y: -2}, {x: 3, y: 0}], heading: 1.0}");
  EXPECT_EQ(g.goal_id, 4U);
  EXPECT_EQ(g.command, data::GoalCommand::kGo);
  EXPECT_EQ(g.num_waypoints, 2);
  EXPECT_DOUBLE_EQ(g.x_m[1], 3.0);
  EXPECT_TRUE(g.use_final_heading);
  EXPECT_EQ(load("goal: {id: 5, command: explore}").command, data::GoalCommand::kExplore);
  EXPECT_THROW(load("goal: {id: 0, waypoints: [{x: 1, y: 0}]}"), params::ConfigError);
  EXPECT_THROW(load("goal: {id: 1}"), params::ConfigError);  // go needs waypoints
  EXPECT_THROW(load("goal: {id: 1, waypoints: [{x: 1}]}"), params::ConfigError);
  EXPECT_THROW(load("goal: {id: 1, command: fly, waypoints: [{x: 1, y: 0}]}"), params::ConfigError);
  EXPECT_THROW(load("goal: {id: 1, waypoints: [{x: 1, y: 0}], speed: 3}"), params::ConfigError);
}

}  // namespace
}  // namespace ascento::operator_script
