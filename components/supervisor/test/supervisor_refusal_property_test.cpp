// Property tests of the supervisor's refusals. Every floating-point member of every message the
// core takes from outside (operator_command, the three proposal topics, state_estimate), walked
// from the IDL's field lists, is set in turn to NaN, +inf, -inf and, where the supervisor has a
// limit, to values just and far beyond it; every enumerated code to codes the IDL does not name.
// Each such sample must be refused and counted (or clamped where clamping is the documented rule,
// and then nothing beyond the limit leaves), and a refused sample must change nothing the core
// sends, compared step by step with the same run without it. One case per field and value, named
// after them, so a check the supervisor lacks fails by the field's name; a field added to the IDL
// gets its cases without a line here.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <numbers>
#include <optional>
#include <ostream>
#include <set>
#include <string>
#include <type_traits>
#include <vector>

#include "ascento/supervisor/supervisor.hpp"

namespace sv = ascento::supervisor;
namespace data = ascento::data;
using namespace ascento::data;  // the messages and their constant groups, unqualified
using sv::Slot;

namespace {

constexpr std::uint64_t kHash = 0xabcdef0123456789ULL;
constexpr std::uint32_t kEstSrc = 0x11, kLqrSrc = 0x22, kJumpSrc = 0x33, kRecSrc = 0x44,
                        kOpSrc = 0x55, kNodeSrc = 0x77;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kSteps = 7;    // steps of every run
constexpr int kBadStep = 3;  // the step whose sample is malformed
const sv::SupervisorParams kParams{};

std::int64_t stamp(int k) { return 1'000'000'000LL + k * 1'000'000LL; }

// ---- the messages' members, walked from the IDL's field lists (MessageTraits::for_each) ----

template <class M, class F>
void walk(M& m, const std::string& prefix, F& f);

// Arrays element by element, nested messages recursed; f(path, leaf) for everything else.
template <class X, class F>
void walk_member(X& x, const std::string& path, F& f) {
  if constexpr (data::is_std_array_v<std::remove_cv_t<X>>) {
    for (std::size_t i = 0; i < x.size(); ++i) {
      walk_member(x[i], path + "[" + std::to_string(i) + "]", f);
    }
  } else if constexpr (data::Message<X>) {
    walk(x, path + ".", f);
  } else {
    f(path, x);
  }
}

template <class M, class F>
void walk(M& m, const std::string& prefix, F& f) {
  data::for_each_field(m, [&](const data::FieldInfo& info, auto& member) {
    walk_member(member, prefix + std::string(info.name), f);
  });
}

template <class X>
constexpr bool kIsDouble = std::is_floating_point_v<std::remove_cvref_t<X>>;
template <class X>
constexpr bool kIsCode = data::IdlEnum<std::remove_cvref_t<X>>;

// The paths ("targets.hip_kd_nm_s_rad[1]") of M's floating-point members, in IDL order.
template <class M>
std::vector<std::string> double_paths() {
  M m{};
  std::vector<std::string> out;
  auto f = [&](const std::string& path, auto& x) {
    if constexpr (kIsDouble<decltype(x)>) out.push_back(path);
  };
  walk(m, "", f);
  return out;
}

// The paths of M's enumerated members (an IDL constant group as the member's type).
template <class M>
std::vector<std::string> code_paths() {
  M m{};
  std::vector<std::string> out;
  auto f = [&](const std::string& path, auto& x) {
    if constexpr (kIsCode<decltype(x)>) out.push_back(path);
  };
  walk(m, "", f);
  return out;
}

template <class M>
void set_double(M& m, const std::string& path, double value) {
  int found = 0;
  auto f = [&](const std::string& p, auto& x) {
    if constexpr (kIsDouble<decltype(x)>) {
      if (p == path) x = value, ++found;
    }
  };
  walk(m, "", f);
  ASSERT_EQ(found, 1) << path;
}

template <class M>
void set_code(M& m, const std::string& path, unsigned code) {
  int found = 0;
  auto f = [&](const std::string& p, auto& x) {
    if constexpr (kIsCode<decltype(x)>) {
      if (p == path) x = static_cast<std::remove_cvref_t<decltype(x)>>(code), ++found;
    }
  };
  walk(m, "", f);
  ASSERT_EQ(found, 1) << path;
}

// The codes of the member at `path` that its IDL group does not name: the first one past the
// named values and the largest the type holds.
template <class M>
std::vector<unsigned> unknown_codes(const std::string& path) {
  M m{};
  std::vector<unsigned> out;
  auto f = [&](const std::string& p, auto& x) {
    using E = std::remove_cvref_t<decltype(x)>;
    if constexpr (kIsCode<decltype(x)>) {
      if (p != path) return;
      unsigned c = 0;
      while (data::is_known(static_cast<E>(c))) ++c;
      out = {c, static_cast<unsigned>(std::numeric_limits<std::underlying_type_t<E>>::max())};
    }
  };
  walk(m, "", f);
  return out;
}

}  // namespace

namespace ascento::data {
// A failure prints a message member by member ("wheel_torque_nm[0]=nan ..."); gtest finds this
// by argument-dependent lookup.
template <class M>
requires Message<M>
void PrintTo(const M& m, std::ostream* os) {
  auto f = [&](const std::string& path, const auto& x) {
    using X = std::remove_cvref_t<decltype(x)>;
    if constexpr (std::is_floating_point_v<X>) {
      *os << path << "=" << x << " ";
    } else if constexpr (std::is_enum_v<X>) {
      *os << path << "=" << +data::to_underlying(x) << " ";
    } else if constexpr (std::is_arithmetic_v<X>) {
      *os << path << "=" << +x << " ";
    }
  };
  walk(m, "", f);
}
}  // namespace ascento::data

namespace {

// A gtest case name: letters, digits and single underscores.
std::string case_name(const std::string& text) {
  std::string out;
  for (char c : text) {
    const bool word = std::isalnum(static_cast<unsigned char>(c)) != 0;
    if (word) {
      out += c;
    } else if (!out.empty() && out.back() != '_') {
      out += '_';
    }
  }
  while (!out.empty() && out.back() == '_') out.pop_back();
  return out;
}

// gtest prints a case by its name.
template <class C>
requires requires(const C& c) { std::string(c.name); }
void PrintTo(const C& c, std::ostream* os) { *os << c.name; }

// ---- bad values ----

struct Bad {
  std::string name;
  double value;
};

std::vector<Bad> non_finite() {
  return {
      {"nan", std::numeric_limits<double>::quiet_NaN()}, {"plus_inf", kInf}, {"minus_inf", -kInf}};
}

// A range the supervisor holds a field to: refused beyond it (proposals) or clamped to it.
struct Range {
  double lo, hi;
  double far_lo = -1e9, far_hi = 1e9;
};

// Just beyond each end (farther than the supervisor's tolerance for a controller saturating at
// the limit) and far beyond it.
std::vector<Bad> beyond(const Range& r) {
  const auto just = [](double x, double dir) {
    return x + dir * std::max(1e-6, 1e-6 * std::abs(x));
  };
  return {{"just_above_max", just(r.hi, +1)},
          {"far_above_max", r.far_hi},
          {"just_below_min", just(r.lo, -1)},
          {"far_below_min", r.far_lo}};
}

// The proposal limits of supervisor.cpp's validate(), by the member's path in ControlProposal.
// Hip positions are held to the joint range in the POSITION and IMPEDANCE modes, the modes of
// every proposal below.
std::optional<Range> proposal_range(const std::string& path) {
  const sv::SupervisorParams& p = kParams;
  const auto sym = [](double l) { return Range{-l, l}; };
  const std::pair<const char*, Range> table[] = {
      {"targets.wheel_torque_nm", sym(p.wheel_torque_limit_nm)},
      {"targets.wheel_damping_nm_s_rad", {0, p.wheel_damping_max_nm_s_rad}},
      {"targets.hip_position_rad", {p.hip_angle_min_rad, p.hip_angle_max_rad}},
      {"targets.hip_velocity_rad_s", sym(p.hip_speed_limit_rad_s)},
      {"targets.hip_torque_ff_nm", sym(p.hip_torque_limit_nm)},
      {"targets.hip_kp_nm_rad", {0, p.hip_kp_max_nm_rad}},
      {"targets.hip_kd_nm_s_rad", {0, p.hip_kd_max_nm_s_rad}},
  };
  for (const auto& [name, range] : table) {
    if (path.rfind(name, 0) == 0) return range;
  }
  return std::nullopt;
}

// ---- the messages of the runs ----

data::StateEstimate est(int k, double theta = 0.0, Resting resting = Resting::kNone) {
  data::StateEstimate e;
  e.header.stamp_ns = stamp(k);
  e.header.source_id = kEstSrc;
  e.theta_rad = theta;
  e.h_m = 0.45;
  e.hip_position_rad = {0.3, 0.3};
  e.ground_contact = true;
  e.resting_position = resting;
  return e;
}

data::ControlProposal proposal(int k, std::uint32_t source, Controller controller, bool active,
                               std::uint8_t phase, Own own) {
  data::ControlProposal p;
  p.header.stamp_ns = stamp(k);
  p.header.source_id = source;
  p.controller = controller;
  p.active = active;
  p.phase = phase;
  p.ownership = own;
  p.targets.wheel_mode = WheelMode::kTorque;
  return p;
}

// Every value inside its limits and none at zero, so a member the supervisor forwards is seen.
data::ControlProposal lqr(int k, Own own = Own::kBoth) {
  data::ControlProposal p = proposal(k, kLqrSrc, Controller::kLqr, true, 0, own);
  p.targets.wheel_torque_nm = {1.25, -0.75};
  p.targets.wheel_damping_nm_s_rad = 0.1;
  p.targets.hip_mode = {HipMode::kPosition, HipMode::kPosition};
  p.targets.hip_position_rad = {0.31, 0.32};
  p.targets.hip_velocity_rad_s = {0.2, -0.2};
  p.targets.hip_torque_ff_nm = {1.5, 2.5};
  p.targets.hip_kp_nm_rad = {80, 90};
  p.targets.hip_kd_nm_s_rad = {2, 3};
  return p;
}

data::ControlProposal jump(int k, bool active, std::uint8_t phase) {
  data::ControlProposal p = proposal(k, kJumpSrc, Controller::kJump, active, phase, Own::kHips);
  p.targets.wheel_torque_nm = {-0.7, -0.6};
  p.targets.hip_mode = {HipMode::kImpedance, HipMode::kImpedance};
  p.targets.hip_position_rad = {0.8, 0.79};
  p.targets.hip_velocity_rad_s = {1.0, 1.1};
  p.targets.hip_torque_ff_nm = {30, 31};
  p.targets.hip_kp_nm_rad = {200, 210};
  p.targets.hip_kd_nm_s_rad = {5, 6};
  return p;
}

data::ControlProposal rec(int k, bool active, std::uint8_t phase) {
  data::ControlProposal p = proposal(k, kRecSrc, Controller::kRecovery, active, phase, Own::kBoth);
  p.targets.wheel_torque_nm = {-2.0, -1.9};
  p.targets.hip_mode = {HipMode::kPosition, HipMode::kPosition};
  p.targets.hip_position_rad = {-0.2, -0.21};
  p.targets.hip_velocity_rad_s = {-0.5, -0.4};
  p.targets.hip_torque_ff_nm = {4, 5};
  p.targets.hip_kp_nm_rad = {100, 110};
  p.targets.hip_kd_nm_s_rad = {1, 1.5};
  return p;
}

data::OperatorCommand op(bool enable, double v, double omega, double h, double beta,
                         Request request = Request::kNone, std::uint32_t id = 0,
                         Control control = Control::kTakeOver) {
  data::OperatorCommand o;
  o.header.source_id = kOpSrc;
  o.enable = enable;
  o.v_m_s = v;
  o.omega_rad_s = omega;
  o.h_m = h;
  o.beta_rad = beta;
  o.request = request;
  o.request_id = id;
  o.control = control;
  return o;
}

// The operator in control while balancing: a command every step.
data::OperatorCommand holder() { return op(true, 0.5, 0.2, 0.5, 0.1); }

// ---- checks on what the core sends ----

bool in(double x, double lo, double hi) { return std::isfinite(x) && x >= lo && x <= hi; }

// Nothing the supervisor sends is non-finite, an unnamed code, or beyond a limit.
void expect_within_limits(const sv::StepOutput& o) {
  const sv::SupervisorParams& p = kParams;
  const data::ActuatorTargets& t = o.command.targets;
  const std::string at = "step " + std::to_string(o.command.header.stamp_ns);
  EXPECT_TRUE(data::is_known(t.wheel_mode)) << at;
  EXPECT_TRUE(in(t.wheel_damping_nm_s_rad, 0, p.wheel_damping_max_nm_s_rad)) << at;
  for (int i = 0; i < 2; ++i) {
    EXPECT_TRUE(in(t.wheel_torque_nm[i], -p.wheel_torque_limit_nm, p.wheel_torque_limit_nm)) << at;
    EXPECT_TRUE(data::is_known(t.hip_mode[i])) << at;
    EXPECT_TRUE(in(t.hip_position_rad[i], p.hip_angle_min_rad, p.hip_angle_max_rad)) << at;
    EXPECT_TRUE(in(t.hip_velocity_rad_s[i], -p.hip_speed_limit_rad_s, p.hip_speed_limit_rad_s))
        << at;
    EXPECT_TRUE(in(t.hip_torque_ff_nm[i], -p.hip_torque_limit_nm, p.hip_torque_limit_nm)) << at;
    EXPECT_TRUE(in(t.hip_kp_nm_rad[i], 0, p.hip_kp_max_nm_rad)) << at;
    EXPECT_TRUE(in(t.hip_kd_nm_s_rad[i], 0, p.hip_kd_max_nm_s_rad)) << at;
  }
  const data::Setpoint& s = o.setpoint;
  EXPECT_TRUE(in(s.v_m_s, -p.v_max_m_s, p.v_max_m_s)) << at;
  EXPECT_TRUE(in(s.omega_rad_s, -p.omega_max_rad_s, p.omega_max_rad_s)) << at;
  EXPECT_TRUE(in(s.beta_rad, -p.beta_max_rad, p.beta_max_rad)) << at;
  EXPECT_TRUE(in(s.h_m, p.height_min_m, p.height_max_m)) << at;
}

Mode mode_of(const sv::StepOutput& o) { return static_cast<Mode>(o.command.mode); }

// ---- runs ----

// The situations a malformed sample arrives in. In each, every controller publishes a proposal
// every step (jump and recovery inactive unless their maneuver runs); from step 2 on:
//   kBalancing   the LQR owns wheels and hips
//   kJumping     the LQR owns the wheels, the jump controller the hips (retract)
//   kStandingUp  the recovery controller owns wheels and hips
enum class Scene : std::uint8_t { kBalancing, kJumping, kStandingUp };

struct Step {
  data::StateEstimate e;
  data::ControlProposal p[sv::kNumSlots];
  std::vector<data::OperatorCommand> ops;  // before the step's clock tick
};

Step scene_step(Scene scene, int k) {
  Step s;
  s.e = est(k);
  s.p[0] = lqr(k);
  s.p[1] = jump(k, false, JumpPhase::kIdle);
  s.p[2] = rec(k, false, RecoveryPhase::kIdle);
  s.ops = {holder()};
  if (scene == Scene::kJumping && k >= 1) {
    if (k == 1) s.ops.push_back(op(true, 0.5, 0.2, 0.5, 0.1, Request::kJump, 1));
    if (k >= 2) s.p[1] = jump(k, true, JumpPhase::kRetract);
  }
  if (scene == Scene::kStandingUp) {
    if (k <= 1) s.e = est(k, -1.3, Resting::kLaying);
    if (k == 1) s.ops.push_back(op(true, 0.5, 0.2, 0.5, 0.1, Request::kStandUp, 1));
    if (k >= 2) {
      s.e = est(k, -0.8);
      s.p[2] = rec(k, true, RecoveryPhase::kRetract);
    }
  }
  return s;
}

struct Trace {
  explicit Trace(const sv::SupervisorParams& p = kParams)
      : sup(std::make_unique<sv::Supervisor>(p, kHash)) {}
  void take(const sv::Output& out) {
    for (const sv::Publication& p : out.publications()) {
      if (p.kind == sv::Publication::Kind::kStep) steps.push_back(p.step);
    }
  }
  // One lockstep step: the operator's commands, the clock tick, the proposals, the estimate
  // (last, so the step is decided with every proposal in). The owners after it are kept.
  void step(const Step& s) {
    for (const auto& o : s.ops) take(sup->on_operator(o));
    take(sup->on_clock(s.e.header.stamp_ns));
    take(sup->on_proposal(Slot::kJump, s.p[1]));
    take(sup->on_proposal(Slot::kRecovery, s.p[2]));
    take(sup->on_proposal(Slot::kLqr, s.p[0]));
    take(sup->on_estimate(s.e));
    owners.emplace_back(sup->report().wheel_owner, sup->report().hip_owner);
  }
  // Runs `scene`; `spoil` may change step k's inputs.
  void run(Scene scene, const std::function<void(int, Step&)>& spoil = {}) {
    for (int k = 0; k < kSteps; ++k) {
      Step s = scene_step(scene, k);
      if (spoil) spoil(k, s);
      step(s);
    }
  }
  const sv::SupervisorCounters& counters() const { return sup->counters(); }

  std::unique_ptr<sv::Supervisor> sup;
  std::vector<sv::StepOutput> steps;
  std::vector<std::pair<Controller, Controller>> owners;  // wheels, hips after each step
};

// Every step answered once, and each within the limits.
void expect_sound(const Trace& r) {
  ASSERT_EQ(r.steps.size(), static_cast<std::size_t>(kSteps));
  for (int k = 0; k < kSteps; ++k) {
    EXPECT_EQ(r.steps[k].command.header.stamp_ns, stamp(k));
    expect_within_limits(r.steps[k]);
  }
}

// Steps [from, to) of two runs are the same commands and setpoints.
void expect_same_steps(const Trace& got, const Trace& want, int from, int to) {
  ASSERT_GE(got.steps.size(), static_cast<std::size_t>(to));
  ASSERT_GE(want.steps.size(), static_cast<std::size_t>(to));
  for (int k = from; k < to; ++k) {
    EXPECT_EQ(got.steps[k].command, want.steps[k].command) << "step " << k;
    EXPECT_EQ(got.steps[k].setpoint, want.steps[k].setpoint) << "step " << k;
  }
}

// Step k of `r` is the supervisor's safe command, decided in SAFE_STOP.
void expect_safe_at(const Trace& r, int k) {
  ASSERT_GT(r.steps.size(), static_cast<std::size_t>(k));
  EXPECT_EQ(r.steps[k].command.targets, r.sup->shutdown_command().targets) << "step " << k;
  EXPECT_EQ(mode_of(r.steps[k]), Mode::kSafeStop) << "step " << k;
}

// ---- proposals ----

constexpr const char* kSlotName[sv::kNumSlots] = {"lqr", "jump", "recovery"};
constexpr Controller kSlotController[sv::kNumSlots] = {Controller::kLqr, Controller::kJump,
                                                       Controller::kRecovery};
// The highest phase each controller's IDL group names.
constexpr std::uint8_t kSlotPhaseMax[sv::kNumSlots] = {LqrPhase::kSaturated, JumpPhase::kAborted,
                                                       RecoveryPhase::kAborted};

struct ProposalCase {
  Slot slot;
  std::string name;
  std::function<void(data::ControlProposal&)> spoil;  // empty: a member without a limit
};

std::string ProposalName(const testing::TestParamInfo<ProposalCase>& info) {
  return case_name(std::string(kSlotName[static_cast<int>(info.param.slot)]) + "_" +
                   info.param.name);
}

// Every floating-point member non-finite and beyond its limits, every enumerated member at codes
// its group does not name, the phase past the slot's group, the controller of another slot.
std::vector<ProposalCase> proposal_cases() {
  std::vector<ProposalCase> out;
  for (int s = 0; s < sv::kNumSlots; ++s) {
    const Slot slot = static_cast<Slot>(s);
    for (const std::string& path : double_paths<data::ControlProposal>()) {
      std::vector<Bad> bad = non_finite();
      if (const auto r = proposal_range(path)) {
        for (const Bad& b : beyond(*r)) bad.push_back(b);
      } else {
        out.push_back({slot, path + " has no limit", nullptr});  // fails, naming the member
      }
      for (const Bad& b : bad) {
        out.push_back({slot, path + " " + b.name,
                       [path, v = b.value](data::ControlProposal& p) { set_double(p, path, v); }});
      }
    }
    for (const std::string& path : code_paths<data::ControlProposal>()) {
      for (unsigned code : unknown_codes<data::ControlProposal>(path)) {
        out.push_back({slot, path + " " + std::to_string(code),
                       [path, code](data::ControlProposal& p) { set_code(p, path, code); }});
      }
    }
    for (unsigned phase : {kSlotPhaseMax[s] + 1u, 255u}) {
      out.push_back({slot, "phase " + std::to_string(phase), [phase](data::ControlProposal& p) {
                       p.phase = static_cast<std::uint8_t>(phase);
                     }});
    }
    for (Controller c : data::EnumTraits<Controller>::kValues) {
      if (c == kSlotController[s]) continue;
      out.push_back({slot, "controller " + std::string(data::to_string(c)),
                     [c](data::ControlProposal& p) { p.controller = c; }});
    }
  }
  return out;
}

// A malformed proposal of a controller that owns actuators in that step: refused and counted;
// the step is the safe command, never a value of the proposal; the steps before are untouched.
class OwnerProposal : public testing::TestWithParam<ProposalCase> {};

TEST_P(OwnerProposal, IsRefusedCountedAndAnsweredWithTheSafeCommand) {
  const ProposalCase& c = GetParam();
  ASSERT_TRUE(c.spoil) << c.name << ": give it a limit in the supervisor's validate() and here";
  const int s = static_cast<int>(c.slot);
  const Scene scene = c.slot == Slot::kLqr    ? Scene::kBalancing
                      : c.slot == Slot::kJump ? Scene::kJumping
                                              : Scene::kStandingUp;
  Trace ref;
  ref.run(scene);
  expect_sound(ref);
  ASSERT_TRUE(ref.owners[kBadStep].first == kSlotController[s] ||
              ref.owners[kBadStep].second == kSlotController[s])
      << "the scene does not give " << kSlotName[s] << " the actuators";
  ASSERT_EQ(ref.counters().rejected_proposals, 0u);

  Trace bad;
  bad.run(scene, [&](int k, Step& st) {
    if (k == kBadStep) c.spoil(st.p[s]);
  });
  expect_sound(bad);
  EXPECT_EQ(bad.counters().rejected_proposals, 1u);
  EXPECT_EQ(bad.sup->report().rejected_proposals, 1u);
  EXPECT_EQ(bad.counters().safety_trips, 1u);
  EXPECT_EQ(bad.sup->report().reason, Reason::kProposalInvalid);
  expect_same_steps(bad, ref, 0, kBadStep);
  expect_safe_at(bad, kBadStep);
}

// The same sample from a controller that owns nothing in that step: refused and counted, and
// every command and setpoint is the one of the run without it.
class NonOwnerProposal : public testing::TestWithParam<ProposalCase> {};

TEST_P(NonOwnerProposal, IsRefusedCountedAndChangesNothing) {
  const ProposalCase& c = GetParam();
  ASSERT_TRUE(c.spoil) << c.name << ": give it a limit in the supervisor's validate() and here";
  const int s = static_cast<int>(c.slot);
  const Scene scene = c.slot == Slot::kLqr ? Scene::kStandingUp : Scene::kBalancing;
  Trace ref;
  ref.run(scene);
  expect_sound(ref);
  ASSERT_NE(ref.owners[kBadStep].first, kSlotController[s]);
  ASSERT_NE(ref.owners[kBadStep].second, kSlotController[s]);

  Trace bad;
  bad.run(scene, [&](int k, Step& st) {
    if (k == kBadStep) c.spoil(st.p[s]);
  });
  expect_sound(bad);
  EXPECT_EQ(bad.counters().rejected_proposals, 1u);
  EXPECT_EQ(bad.counters().safety_trips, ref.counters().safety_trips);
  EXPECT_EQ(bad.sup->mode(), ref.sup->mode());
  expect_same_steps(bad, ref, 0, kSteps);
}

INSTANTIATE_TEST_SUITE_P(Fields, OwnerProposal, testing::ValuesIn(proposal_cases()), ProposalName);
INSTANTIATE_TEST_SUITE_P(Fields, NonOwnerProposal, testing::ValuesIn(proposal_cases()),
                         ProposalName);

// A proposal at a limit exactly is passed on as it is (a controller saturating is not refused).
TEST(ProposalLimits, ValuesAtTheLimitsArePassedOn) {
  const sv::SupervisorParams& p = kParams;
  Trace r;
  r.run(Scene::kBalancing, [&](int k, Step& st) {
    if (k != kBadStep) return;
    data::ActuatorTargets& t = st.p[0].targets;
    t.wheel_torque_nm = {p.wheel_torque_limit_nm, -p.wheel_torque_limit_nm};
    t.wheel_damping_nm_s_rad = p.wheel_damping_max_nm_s_rad;
    t.hip_position_rad = {p.hip_angle_min_rad, p.hip_angle_max_rad};
    t.hip_velocity_rad_s = {-p.hip_speed_limit_rad_s, p.hip_speed_limit_rad_s};
    t.hip_torque_ff_nm = {p.hip_torque_limit_nm, -p.hip_torque_limit_nm};
    t.hip_kp_nm_rad = {0, p.hip_kp_max_nm_rad};
    t.hip_kd_nm_s_rad = {p.hip_kd_max_nm_s_rad, 0};
  });
  expect_sound(r);
  EXPECT_EQ(r.counters().rejected_proposals, 0u);
  EXPECT_EQ(r.sup->mode(), Mode::kBalancing);
  EXPECT_EQ(r.steps[kBadStep].command.targets.wheel_torque_nm[1], -p.wheel_torque_limit_nm);
  EXPECT_EQ(r.steps[kBadStep].command.targets.hip_kp_nm_rad[1], p.hip_kp_max_nm_rad);
}

// ---- operator_command ----

// A message spoiled one way, named after the member and the value.
template <class Msg>
struct SpoilCase {
  std::string name;
  std::function<void(Msg&)> spoil;
};

template <class Msg>
std::string spoil_name(const testing::TestParamInfo<SpoilCase<Msg>>& info) {
  return case_name(info.param.name);
}

// Each double member that `take(path)` selects, made non-finite each way; with `codes`, each
// code member given each code the IDL does not name.
template <class Msg, class Take>
std::vector<SpoilCase<Msg>> spoil_cases(Take take, bool codes) {
  std::vector<SpoilCase<Msg>> out;
  for (const std::string& path : double_paths<Msg>()) {
    if (!take(path)) continue;
    for (const Bad& b : non_finite()) {
      out.push_back({path + " " + b.name, [path, v = b.value](Msg& m) { set_double(m, path, v); }});
    }
  }
  if (codes) {
    for (const std::string& path : code_paths<Msg>()) {
      for (unsigned code : unknown_codes<Msg>(path)) {
        out.push_back(
            {path + " " + std::to_string(code), [path, code](Msg& m) { set_code(m, path, code); }});
      }
    }
  }
  return out;
}

using OperatorCase = SpoilCase<data::OperatorCommand>;
constexpr auto OperatorName = spoil_name<data::OperatorCommand>;

std::vector<OperatorCase> operator_refusal_cases() {
  return spoil_cases<data::OperatorCommand>([](const std::string&) { return true; }, true);
}

// A malformed command of the source in control, sent after its good one of the step: refused
// and counted, and every command and setpoint is the one of the run without it. Taken, it would
// show: it disables, asks for a jump and moves every reference.
class OperatorRefusal : public testing::TestWithParam<OperatorCase> {};

TEST_P(OperatorRefusal, IsRefusedCountedAndChangesNothing) {
  Trace ref;
  ref.run(Scene::kBalancing);
  expect_sound(ref);
  Trace bad;
  bad.run(Scene::kBalancing, [&](int k, Step& st) {
    if (k != kBadStep) return;
    data::OperatorCommand o = op(false, -1.0, -0.5, 0.6, -0.15, Request::kJump, 9, Control::kKeep);
    GetParam().spoil(o);
    st.ops.push_back(o);
  });
  expect_sound(bad);
  EXPECT_EQ(bad.counters().refused_operator, 1u);
  EXPECT_EQ(bad.counters().refused_commands, 0u);
  EXPECT_EQ(bad.sup->mode(), Mode::kBalancing);
  expect_same_steps(bad, ref, 0, kSteps);
}

INSTANTIATE_TEST_SUITE_P(Fields, OperatorRefusal, testing::ValuesIn(operator_refusal_cases()),
                         OperatorName);

// The operator's references are clamped, not refused (supervisor README, setpoint gating): the
// setpoint ramps to the limit and never past it.
struct ClampCase {
  std::string name;
  std::string field;  // in OperatorCommand
  double value;
  double expect;                      // the setpoint it ends at
  double data::Setpoint::*reference;  // the setpoint member it drives
};

std::string ClampName(const testing::TestParamInfo<ClampCase>& info) {
  return case_name(info.param.name);
}

std::vector<ClampCase> operator_clamp_cases() {
  const sv::SupervisorParams& p = kParams;
  struct Rule {
    Range range;
    double data::Setpoint::*reference;
  };
  const auto rule = [&](const std::string& field) -> std::optional<Rule> {
    if (field == "v_m_s") return Rule{{-p.v_max_m_s, p.v_max_m_s}, &data::Setpoint::v_m_s};
    if (field == "omega_rad_s") {
      return Rule{{-p.omega_max_rad_s, p.omega_max_rad_s}, &data::Setpoint::omega_rad_s};
    }
    if (field == "beta_rad") {
      return Rule{{-p.beta_max_rad, p.beta_max_rad}, &data::Setpoint::beta_rad};
    }
    // h <= 0 is "no height request": the far value below the range is the smallest request.
    if (field == "h_m") {
      return Rule{{p.height_min_m, p.height_max_m, 1e-9, 1e9}, &data::Setpoint::h_m};
    }
    return std::nullopt;
  };
  std::vector<ClampCase> out;
  for (const std::string& field : double_paths<data::OperatorCommand>()) {
    const auto r = rule(field);
    if (!r) {
      // A member without a range: a case that fails, naming it.
      out.push_back({field + " has no range", field, 0, std::nan(""), nullptr});
      continue;
    }
    for (const Bad& b : beyond(r->range)) {
      out.push_back({field + " " + b.name, field, b.value,
                     std::clamp(b.value, r->range.lo, r->range.hi), r->reference});
    }
  }
  return out;
}

class OperatorClamp : public testing::TestWithParam<ClampCase> {};

TEST_P(OperatorClamp, ReferenceEndsAtTheLimitAndNeverBeyond) {
  const ClampCase& c = GetParam();
  ASSERT_NE(c.reference, nullptr) << "operator_command." << c.field
                                  << ": give it a range in the supervisor (and here)";
  Trace r;
  // Long enough for every reference to ramp across its whole range at its rate limit.
  const int steps = 2000;
  for (int k = 0; k < steps; ++k) {
    data::OperatorCommand o = holder();
    set_double(o, c.field, c.value);
    r.take(r.sup->on_operator(o));
    r.take(r.sup->on_clock(stamp(k)));
    r.take(r.sup->on_proposal(Slot::kLqr, lqr(k)));
    r.take(r.sup->on_estimate(est(k)));
    ASSERT_EQ(r.steps.size(), static_cast<std::size_t>(k + 1));
    expect_within_limits(r.steps.back());
  }
  EXPECT_EQ(r.counters().refused_operator, 0u);
  EXPECT_EQ(r.sup->mode(), Mode::kBalancing);
  EXPECT_NEAR(r.steps.back().setpoint.*c.reference, c.expect, 1e-9);
}

INSTANTIATE_TEST_SUITE_P(Fields, OperatorClamp, testing::ValuesIn(operator_clamp_cases()),
                         ClampName);

// ---- state_estimate ----

// The members the supervisor reads (supervisor.hpp, on_estimate); the others it passes by.
const std::set<std::string> kEstimateRead = {
    "theta_rad",
    "theta_dot_rad_s",
    "v_m_s",
    "omega_rad_s",
    "h_m",
    "roll_rad",
    "hip_position_rad[0]",
    "hip_position_rad[1]",
    "hip_velocity_rad_s[0]",
    "hip_velocity_rad_s[1]",
};

using EstimateCase = SpoilCase<data::StateEstimate>;
constexpr auto EstimateName = spoil_name<data::StateEstimate>;

// The members the supervisor reads (read) or does not (!read); unknown codes only among the
// read ones.
std::vector<EstimateCase> estimate_cases(bool read) {
  return spoil_cases<data::StateEstimate>(
      [read](const std::string& path) { return kEstimateRead.contains(path) == read; }, read);
}

// A malformed estimate: refused and counted, its step answered with the safe command (the
// estimate is the step's only view of the robot); the steps before are untouched.
class EstimateRefusal : public testing::TestWithParam<EstimateCase> {};

TEST_P(EstimateRefusal, IsRefusedCountedAndAnsweredWithTheSafeCommand) {
  Trace ref;
  ref.run(Scene::kBalancing);
  Trace bad;
  bad.run(Scene::kBalancing, [&](int k, Step& st) {
    if (k == kBadStep) GetParam().spoil(st.e);
  });
  expect_sound(bad);
  EXPECT_EQ(bad.counters().rejected_estimates, 1u);
  expect_same_steps(bad, ref, 0, kBadStep);
  expect_safe_at(bad, kBadStep);
}

INSTANTIATE_TEST_SUITE_P(ReadFields, EstimateRefusal, testing::ValuesIn(estimate_cases(true)),
                         EstimateName);

// A non-finite member the supervisor does not read changes nothing.
class EstimateUnread : public testing::TestWithParam<EstimateCase> {};

TEST_P(EstimateUnread, ChangesNothing) {
  Trace ref;
  ref.run(Scene::kBalancing);
  Trace bad;
  bad.run(Scene::kBalancing, [&](int k, Step& st) {
    if (k == kBadStep) GetParam().spoil(st.e);
  });
  expect_sound(bad);
  EXPECT_EQ(bad.counters().rejected_estimates, 0u);
  expect_same_steps(bad, ref, 0, kSteps);
}

INSTANTIATE_TEST_SUITE_P(UnreadFields, EstimateUnread, testing::ValuesIn(estimate_cases(false)),
                         EstimateName);

// Tilt or roll beyond the safety limits while balancing: the step is the safe command.
struct TiltCase {
  std::string name;
  std::string field;
  double value;
};

std::vector<TiltCase> tilt_cases() {
  const sv::SupervisorParams& p = kParams;
  std::vector<TiltCase> out;
  for (const auto& [field, limit] :
       {std::pair{"theta_rad", p.tilt_limit_rad}, std::pair{"roll_rad", p.roll_limit_rad}}) {
    // Full circle: the farthest an angle gets is pi.
    for (const Bad& b : beyond({-limit, limit, -std::numbers::pi, std::numbers::pi})) {
      out.push_back({std::string(field) + " " + b.name, field, b.value});
    }
  }
  return out;
}

class EstimateTilt : public testing::TestWithParam<TiltCase> {};

TEST_P(EstimateTilt, BeyondTheLimitTripsToTheSafeCommand) {
  const TiltCase& c = GetParam();
  Trace ref;
  ref.run(Scene::kBalancing);
  Trace bad;
  bad.run(Scene::kBalancing, [&](int k, Step& st) {
    if (k == kBadStep) set_double(st.e, c.field, c.value);
  });
  expect_sound(bad);
  EXPECT_EQ(bad.counters().safety_trips, 1u);
  EXPECT_EQ(bad.sup->report().reason, Reason::kTiltLimit);
  expect_same_steps(bad, ref, 0, kBadStep);
  expect_safe_at(bad, kBadStep);
}

INSTANTIATE_TEST_SUITE_P(Fields, EstimateTilt, testing::ValuesIn(tilt_cases()),
                         [](const testing::TestParamInfo<TiltCase>& info) {
                           return case_name(info.param.name);
                         });

// What the supervisor makes of an estimate's values is clamped to the robot's ranges: the hip
// hold to the joint range, the references outside balancing (which follow the robot) to theirs.
TEST(EstimateClamp, HipHoldIsClampedToTheJointRange) {
  const sv::SupervisorParams& p = kParams;
  for (int i = 0; i < 2; ++i) {
    for (const Bad& b : beyond({p.hip_angle_min_rad, p.hip_angle_max_rad})) {
      SCOPED_TRACE("hip_position_rad[" + std::to_string(i) + "] " + b.name);
      Trace r;
      r.take(r.sup->on_operator(holder()));
      data::StateEstimate e = est(0);
      e.hip_position_rad[i] = b.value;
      r.take(r.sup->on_clock(stamp(0)));
      r.take(r.sup->on_proposal(Slot::kLqr, lqr(0, Own::kWheels)));  // the supervisor holds hips
      r.take(r.sup->on_estimate(e));
      ASSERT_EQ(r.steps.size(), 1u);
      EXPECT_EQ(r.sup->mode(), Mode::kBalancing);
      EXPECT_EQ(r.sup->report().hip_owner, Controller::kSupervisor);
      expect_within_limits(r.steps[0]);
      EXPECT_EQ(r.steps[0].command.targets.hip_position_rad[i],
                std::clamp(b.value, p.hip_angle_min_rad, p.hip_angle_max_rad));
    }
  }
}

TEST(EstimateClamp, ReferencesOutsideBalancingAreClampedToTheirRanges) {
  const sv::SupervisorParams& p = kParams;
  const auto first_step = [](const data::StateEstimate& e) {
    Trace r;  // no operator: starting, the references follow the robot
    r.take(r.sup->on_clock(stamp(0)));
    r.take(r.sup->on_proposal(Slot::kLqr, lqr(0)));
    r.take(r.sup->on_estimate(e));
    EXPECT_EQ(r.steps.size(), 1u);
    EXPECT_EQ(r.sup->mode(), Mode::kStartup);
    if (!r.steps.empty()) expect_within_limits(r.steps[0]);
    return r.steps.empty() ? sv::StepOutput{} : r.steps[0];
  };
  for (const Bad& b : beyond({-p.v_max_m_s, p.v_max_m_s})) {
    SCOPED_TRACE("v_m_s " + b.name);
    data::StateEstimate e = est(0);
    e.v_m_s = b.value;
    EXPECT_EQ(first_step(e).setpoint.v_m_s, std::clamp(b.value, -p.v_max_m_s, p.v_max_m_s));
  }
  for (const Bad& b : beyond({p.height_min_m, p.height_max_m})) {
    SCOPED_TRACE("h_m " + b.name);
    data::StateEstimate e = est(0);
    e.h_m = b.value;
    EXPECT_EQ(first_step(e).setpoint.h_m, std::clamp(b.value, p.height_min_m, p.height_max_m));
  }
}

// ---- the command itself ----

// The last check before a command leaves: a non-finite value that got past every input check
// (here through a hold gain the parameter loader would have refused) is never sent: the step is
// the safe command, and the supervisor latches FAULT.
TEST(CommandCheck, NonFiniteCommandNeverLeaves) {
  for (double bad : {std::numeric_limits<double>::quiet_NaN(), kInf}) {
    SCOPED_TRACE(bad);
    sv::SupervisorParams p = kParams;
    p.hold_hip_kp_nm_rad = bad;
    Trace r(p);
    r.take(r.sup->on_operator(holder()));
    r.take(r.sup->on_clock(stamp(0)));
    r.take(r.sup->on_proposal(Slot::kLqr, lqr(0, Own::kWheels)));  // the supervisor holds hips
    r.take(r.sup->on_estimate(est(0)));
    ASSERT_EQ(r.steps.size(), 1u);
    expect_within_limits(r.steps[0]);
    EXPECT_EQ(r.steps[0].command.targets, r.sup->shutdown_command().targets);
    EXPECT_EQ(mode_of(r.steps[0]), Mode::kFault);
    EXPECT_EQ(r.sup->mode(), Mode::kFault);
    EXPECT_EQ(r.sup->report().reason, Reason::kProposalInvalid);
  }
}

// ---- heartbeat ----

// A node request the IDL does not name is read as the strongest one: a safe stop from any mode.
TEST(HeartbeatRequest, UnknownCodeStopsSafely) {
  for (unsigned code : {3u, 255u}) {
    ASSERT_FALSE(data::is_known(static_cast<NodeRequest>(code)));
    SCOPED_TRACE(code);
    Trace r;
    r.run(Scene::kBalancing, [&](int k, Step&) {
      if (k != kBadStep) return;
      data::Heartbeat hb;
      hb.header.source_id = kNodeSrc;
      hb.idl_hash = kHash;
      hb.request = static_cast<NodeRequest>(code);
      r.take(r.sup->on_heartbeat(hb));
    });
    expect_sound(r);
    EXPECT_EQ(r.sup->report().reason, Reason::kNodeRequest);
    expect_safe_at(r, kBadStep);
  }
}

}  // namespace
