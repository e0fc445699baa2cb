#include <gtest/gtest.h>

#include <array>
#include <fstream>
#include <optional>
#include <vector>

#include "ascento/framework/params.hpp"
#include "ascento/testing/process.hpp"

using ascento::params::ConfigError;
using ascento::params::Tree;
namespace p = ascento::params;

namespace {
std::string write_file(const std::string& dir, const std::string& name, const std::string& text) {
  std::string path = dir + "/" + name;
  std::ofstream(path) << text;
  return path;
}

// The ConfigError message of `f`, or "" if it does not throw one.
template <class F>
std::string error_of(F f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Params, ReadsValuesDefaultsAndArrays) {
  const auto t = Tree::from_string(
      "robot:\n  mass_kg: 10.4\n  name: ascento\n  wheels: [0.1, 0.2]\n", "robot.yaml");
  const auto r = t.section("robot");
  EXPECT_DOUBLE_EQ(r.require<double>("mass_kg", p::positive()), 10.4);
  EXPECT_EQ(r.get<std::string>("name", "x"), "ascento");
  EXPECT_EQ(r.get<int>("missing", 7), 7);
  const auto w = r.require_array<double, 2>("wheels");
  EXPECT_DOUBLE_EQ(w[1], 0.2);
  EXPECT_NO_THROW(r.reject_unknown_keys());
}

TEST(Params, ErrorNamesFileLineKeyAndReason) {
  const auto dir = ascento::testing::make_temp_dir("params");
  const auto f =
      write_file(dir, "robot.yaml", "# robot\nrobot:\n  wheel_radius_m: 0.1\n  mass_kg: -1\n");
  const auto t = Tree::load({f});
  const auto msg = error_of([&] { t.section("robot").require<double>("mass_kg", p::positive()); });
  EXPECT_EQ(msg, f + ":4: robot.mass_kg: must be > 0 (got -1)");
}

TEST(Params, WrongTypeAndMissingKeyAreErrors) {
  const auto t = Tree::from_string("lqr:\n  q_theta: lots\n", "c.yaml");
  const auto l = t.section("lqr");
  EXPECT_EQ(error_of([&] { l.require<double>("q_theta"); }),
            "c.yaml:2: lqr.q_theta: expected a number, got 'lots'");
  EXPECT_NE(error_of([&] { l.require<double>("r_wheel"); }).find("lqr.r_wheel: missing"),
            std::string::npos);
}

TEST(Params, UnknownKeyIsAnErrorWithItsLine) {
  const auto t = Tree::from_string("lqr:\n  q_theta: 1\n  q_thetta: 2\n", "c.yaml");
  const auto l = t.section("lqr");
  l.require<double>("q_theta");
  EXPECT_EQ(error_of([&] { l.reject_unknown_keys(); }),
            "c.yaml:3: lqr.q_thetta: unknown key (misspelt?)");
}

TEST(Params, NestedChildrenAndSequencesOfMappings) {
  const auto t = Tree::from_string(
      "world:\n  ground: {friction: 0.9}\n  steps:\n    - {x_m: 1.0, height_m: 0.1}\n    - {x_m: "
      "2.0, height_m: -0.1}\n",
      "w.yaml");
  const auto w = t.section("world");
  EXPECT_DOUBLE_EQ(w.require_child("ground").require<double>("friction"), 0.9);
  const auto steps = w.require_children("steps");
  ASSERT_EQ(steps.size(), 2u);
  EXPECT_EQ(error_of([&] { steps[1].require<double>("height_m", p::positive()); }),
            "w.yaml:5: world.steps[1].height_m: must be > 0 (got -0.1)");
}

TEST(Params, CommandLineOverridesWinAndAreNamedInErrors) {
  const auto t = Tree::from_string("lqr:\n  q_theta: 1\n  limits: {torque_nm: 3.5}\n", "c.yaml",
                                   {"lqr.q_theta=250", "lqr.limits.torque_nm=-2"});
  const auto l = t.section("lqr");
  EXPECT_DOUBLE_EQ(l.require<double>("q_theta"), 250);
  EXPECT_EQ(
      error_of([&] { l.require_child("limits").require<double>("torque_nm", p::positive()); }),
      "command line (-p lqr.limits.torque_nm): lqr.limits.torque_nm: must be > 0 (got -2)");
}

TEST(Params, BadOverridesAreRefused) {
  const std::string y = "lqr:\n  q_theta: 1\n";
  EXPECT_NE(
      error_of([&] { Tree::from_string(y, "c.yaml", {"lqr.q_theta"}); }).find("key.sub=value"),
      std::string::npos);
  // A section no file has is created for the override; nobody reading it is reported.
  const auto t0 = Tree::from_string(y, "c.yaml", {"nosuch.k=1", "lqr.q_theta=2"});
  t0.section("lqr");
  ASSERT_EQ(t0.unread_overridden_sections(), std::vector<std::string>{"nosuch.k"});
  EXPECT_NE(error_of([&] { Tree::from_string(y, "c.yaml", {"lqr.a.b=1"}); }).find("no key 'a'"),
            std::string::npos);
  // A new leaf is allowed, and a misspelt one is caught by reject_unknown_keys.
  const auto t = Tree::from_string(y, "c.yaml", {"lqr.q_thta=3"});
  const auto l = t.section("lqr");
  l.require<double>("q_theta");
  EXPECT_NE(error_of([&] { l.reject_unknown_keys(); }).find("lqr.q_thta: unknown key"),
            std::string::npos);
}

TEST(Params, FilesMergeSectionsAndRefuseDuplicates) {
  const auto dir = ascento::testing::make_temp_dir("params");
  const auto a = write_file(dir, "a.yaml", "robot: {mass_kg: 10.4}\n");
  const auto b = write_file(dir, "b.yaml", "lqr: {q_theta: 1}\n");
  const auto c = write_file(dir, "c.yaml", "x: 1\nrobot: {mass_kg: 3}\n");
  const auto t = Tree::load({a, b});
  EXPECT_TRUE(t.has_section("robot"));
  EXPECT_TRUE(t.has_section("lqr"));
  EXPECT_EQ(error_of([&] { Tree::load({a, c}); }), c + ":2: robot: section also defined in " + a);
  EXPECT_EQ(error_of([&] { Tree::load({dir + "/none.yaml"}); }),
            dir + "/none.yaml: <file>: cannot be read");
}

TEST(Params, SyntaxErrorNamesTheLine) {
  const auto dir = ascento::testing::make_temp_dir("params");
  const auto f = write_file(dir, "bad.yaml", "lqr:\n  q: [1, 2\n  r: 3\n");
  const auto msg = error_of([&] { Tree::load({f}); });
  EXPECT_EQ(msg.rfind(f + ":", 0), 0u) << msg;
  EXPECT_NE(msg.find("<syntax>"), std::string::npos) << msg;
}

TEST(Params, ChecksReportTheirBounds) {
  EXPECT_FALSE(p::in_range(0, 1)(0.5));
  EXPECT_EQ(*p::in_range(0, 1)(2.0), "must be in [0, 1] (got 2)");
  EXPECT_TRUE(p::positive()(std::nan("")));
  EXPECT_TRUE(p::non_negative()(-0.1));
  EXPECT_FALSE(p::non_negative()(0.0));
  EXPECT_EQ(*p::int_in_range(1, 3)(4), "must be in [1, 3] (got 4)");
}

// ---- Declared parameters ----
namespace decl {

enum class Mode { kSlow, kFast };

struct Leg {
  double length_m = 0.3;
  int count = 2;
};
inline auto describe(p::Tag<Leg>) {
  return p::fields(p::field("length_m", &Leg::length_m, p::positive(), "m", "leg length"),
                   p::field("count", &Leg::count, p::int_in_range(1, 4), "", "legs"));
}

struct Limits {
  double peak_nm = 3.5;  // a context value: ranges elsewhere are bounded by it
};

struct Config {
  double period_s = 0.001;
  double torque_nm = 1.0;
  double hold_nm = 0.5;  // <= torque_nm
  bool enabled = true;
  Mode mode = Mode::kSlow;
  std::array<double, 3> offset_m{0, 0, 0};
  std::array<bool, 2> wait{true, false};
  std::string name = "plain";
  Leg leg;
  std::array<Leg, 2> pair;
  std::vector<Leg> extra;
  struct Option {
    bool present = false;
    double gain = 1.0;
  } option;

  std::optional<p::Invalid> validate() const {
    if (hold_nm > torque_nm) return p::Invalid{"group.hold_nm", "must be <= torque_nm"};
    return std::nullopt;
  }
};
inline auto describe(p::Tag<Config>, const Config& self, const Limits& limits) {
  using C = Config;
  using O = Config::Option;
  return p::fields(
      p::field("period_s", &C::period_s, p::in_range(1e-4, 0.1), "s", "step").required(),
      p::group("group",
               p::field("torque_nm", &C::torque_nm, p::up_to(p::ref(limits.peak_nm, "peak_nm")),
                        "Nm", "torque"),
               p::field("hold_nm", &C::hold_nm,
                        p::in_range(0, p::ref(self.torque_nm, "group.torque_nm")), "Nm", "hold"),
               p::field("enabled", &C::enabled, "", "on")),
      p::choice("mode", &C::mode, {{"slow", Mode::kSlow}, {"fast", Mode::kFast}}, "speed"),
      p::field("offset_m", &C::offset_m, p::in_range(-1, 1), "m", "offset"),
      p::field("wait_a", p::at(&C::wait, 0), "", "wait for a"),
      p::field("name", &C::name, "", "a name"), p::section("leg", &C::leg),
      p::section("left", p::at(&C::pair, 0)), p::list("extra", &C::extra),
      p::section("option", &C::option,
                 p::fields(p::field("gain", &O::gain, p::positive(), "", "gain")))
          .if_present(&O::present));
}

Config load(const std::string& yaml, const Limits& limits = {}) {
  return p::load<Config>(Tree::from_string(yaml, "c.yaml").section("c"), limits);
}

}  // namespace decl

TEST(DeclaredParams, ReadsEveryKindOfItemWithDefaultsFromTheStruct) {
  const auto c = decl::load(
      "c:\n  period_s: 0.002\n  group: {torque_nm: 2, hold_nm: 1.5, enabled: false}\n"
      "  mode: fast\n  offset_m: [0.1, 0, -0.1]\n  wait_a: false\n  name: x\n"
      "  leg: {count: 3}\n  left: {length_m: 0.4}\n  extra: [{count: 1}, {length_m: 0.2}]\n"
      "  option: {gain: 2}\n");
  EXPECT_DOUBLE_EQ(c.period_s, 0.002);
  EXPECT_DOUBLE_EQ(c.torque_nm, 2);
  EXPECT_DOUBLE_EQ(c.hold_nm, 1.5);
  EXPECT_FALSE(c.enabled);
  EXPECT_EQ(c.mode, decl::Mode::kFast);
  EXPECT_DOUBLE_EQ(c.offset_m[2], -0.1);
  EXPECT_FALSE(c.wait[0]);
  EXPECT_FALSE(c.wait[1]);  // not declared: untouched
  EXPECT_EQ(c.name, "x");
  EXPECT_EQ(c.leg.count, 3);
  EXPECT_DOUBLE_EQ(c.leg.length_m, 0.3);
  EXPECT_DOUBLE_EQ(c.pair[0].length_m, 0.4);
  EXPECT_DOUBLE_EQ(c.pair[1].length_m, 0.3);
  ASSERT_EQ(c.extra.size(), 2u);
  EXPECT_EQ(c.extra[0].count, 1);
  EXPECT_DOUBLE_EQ(c.extra[1].length_m, 0.2);
  EXPECT_TRUE(c.option.present);
  EXPECT_DOUBLE_EQ(c.option.gain, 2);

  const auto d = decl::load("c:\n  period_s: 0.001\n");
  EXPECT_TRUE(d.enabled);
  EXPECT_EQ(d.mode, decl::Mode::kSlow);
  EXPECT_TRUE(d.extra.empty());
  EXPECT_FALSE(d.option.present);
}

TEST(DeclaredParams, ErrorsNameFileLineKeyAndReason) {
  auto error = [](const std::string& yaml, decl::Limits limits = {}) {
    return error_of([&] { decl::load(yaml, limits); });
  };
  const std::string ok = "c:\n  period_s: 0.001\n";
  EXPECT_EQ(error("c:\n  name: x\n"), "c.yaml:2: c.period_s: missing (required)");
  EXPECT_EQ(error("c:\n  period_s: 1\n"), "c.yaml:2: c.period_s: must be in [0.0001, 0.1] (got 1)");
  EXPECT_EQ(error(ok + "  group:\n    torque_nm: 4\n"),
            "c.yaml:4: c.group.torque_nm: must be > 0 and <= peak_nm (3.5) (got 4)");
  EXPECT_EQ(error(ok + "  group:\n    torque_nm: 4\n", {5.0}), "");
  EXPECT_EQ(error(ok + "  group: {torque_nm: 2, hold_nm: 3}\n"),
            "c.yaml:3: c.group.hold_nm: must be in [0, group.torque_nm (2)] (got 3)");
  EXPECT_EQ(error(ok + "  group: {torque_nm: 0.2}\n"),
            "c.yaml:3: c.group.hold_nm: must be <= torque_nm");  // validate(), at the mapping
  EXPECT_EQ(error(ok + "  group: {torq: 1}\n"), "c.yaml:3: c.group.torq: unknown key (misspelt?)");
  EXPECT_EQ(error(ok + "  mode: medium\n"),
            "c.yaml:3: c.mode: must be slow or fast (got 'medium')");
  EXPECT_EQ(error(ok + "  offset_m: [0, 0]\n"),
            "c.yaml:3: c.offset_m: expected a sequence of 3 values");
  EXPECT_EQ(error(ok + "  offset_m: [0, 0, 2]\n"),
            "c.yaml:3: c.offset_m[2]: must be in [-1, 1] (got 2)");
  EXPECT_EQ(error(ok + "  leg: {count: 9}\n"), "c.yaml:3: c.leg.count: must be in [1, 4] (got 9)");
  EXPECT_EQ(error(ok + "  extra:\n    - {cnt: 1}\n"),
            "c.yaml:4: c.extra[0].cnt: unknown key (misspelt?)");
  EXPECT_EQ(error(ok + "  option: {}\n  wait_b: true\n"),
            "c.yaml:4: c.wait_b: unknown key (misspelt?)");
}

TEST(DeclaredParams, TableHasOneRowPerKeyWithItsRangeAndDefault) {
  const std::string t = p::markdown_table<decl::Config>(decl::Limits{});
  EXPECT_EQ(t.rfind("| key | type | default | range | unit | meaning |\n| --- |", 0), 0u) << t;
  for (const char* row : {
           "| `period_s` | number | required | [0.0001, 0.1] | s | step |",
           "| `group.torque_nm` | number | 1 | (0, peak_nm] | Nm | torque |",
           "| `group.hold_nm` | number | 0.5 | [0, group.torque_nm] | Nm | hold |",
           "| `group.enabled` | bool | true |  |  | on |",
           "| `mode` | string | `slow` | slow, fast |  | speed |",
           "| `offset_m` | number[3] | [0, 0, 0] | [-1, 1] | m | offset |",
           "| `wait_a` | bool | true |  |  | wait for a |",
           "| `name` | string | `plain` |  |  | a name |",
           "| `leg.count` | integer | 2 | [1, 4] |  | legs |",
           "| `left.length_m` | number | 0.3 | > 0 | m | leg length |",
           "| `extra[].count` | integer | 2 | [1, 4] |  | legs |",
           "| `option.gain` | number | 1 | > 0 |  | gain |",
       }) {
    EXPECT_NE(t.find(std::string(row) + "\n"), std::string::npos) << row << "\nin\n" << t;
  }
}
