#include <gtest/gtest.h>

#include <fstream>

#include "ascento/framework/params.hpp"
#include "ascento/testing/process.hpp"

using ascento::params::ConfigError;
using ascento::params::Tree;
namespace p = ascento::params;

namespace {
std::string write_file(const std::string& dir, const std::string& name, const std::string& text) {
  const std::string path = dir + "/" + name;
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
