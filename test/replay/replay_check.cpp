#include "replay_check.hpp"

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include "ascento/estimator/estimator.hpp"
#include "ascento/estimator/synchronizer.hpp"
#include "ascento/jump/jump_controller.hpp"
#include "ascento/jump/tof_input.hpp"
#include "ascento/lqr/lqr_stage.hpp"
#include "ascento/model/leg_kinematics.hpp"
#include "ascento/msg/convert.hpp"
#include "ascento/msg/idl_info.hpp"
#include "ascento/record/cdr.hpp"
#include "ascento/record/replay.hpp"
#include "ascento/recovery/recovery_controller.hpp"
#include "ascento/supervisor/supervisor.hpp"

namespace ascento::replay {
namespace {

// Serialized as the generated PubSubType does for DDS: CDR, encapsulation header first; and as
// a reader receives it: zero-padded to a multiple of 4 bytes (RTPS aligns the serialized data
// of a DATA submessage: Setpoint's 54 bytes arrive as 56).
template <class T>
std::vector<std::byte> serialize(const T& m) {
  std::vector<std::byte> out = record::serialize_payload(m);
  out.resize((out.size() + 3) / 4 * 4, std::byte{0});
  return out;
}

// Every message of `topic`, in log-time order; none is an error if `required`.
template <class T>
std::vector<Recorded<T>> load_topic(const mcap::Reader& reader, std::string_view topic,
                                    const std::string& what, bool required = true) {
  std::vector<Recorded<T>> out;
  record::for_each<T>(reader, std::string(topic), [&](const T& m, const mcap::MessageView& v) {
    // The replays order a node's inputs by it: the recorder writes the DDS source timestamp.
    if (v.publish_time_ns == 0) {
      throw std::runtime_error(what + ": " + std::string(topic) + " at log time " +
                               std::to_string(v.log_time_ns) + " has no publish time");
    }
    out.push_back({m, {v.data.begin(), v.data.end()}, v.log_time_ns, v.publish_time_ns});
  });
  if (required && out.empty())
    throw std::runtime_error(what + ": no message on " + std::string(topic));
  return out;
}

// The file's schema record of `type` parsed; nullptr if the file has none and it is optional.
std::shared_ptr<const idl::Schema> schema_of(const mcap::Reader& reader, const std::string& type,
                                             const std::string& what, bool required) {
  for (const auto& [id, s] : reader.schemas()) {
    if (s.name != type) continue;
    if (s.encoding != "omgidl") {
      throw std::runtime_error(what + ": schema " + type + " has encoding '" + s.encoding +
                               "', not omgidl");
    }
    const std::string text(reinterpret_cast<const char*>(s.data.data()), s.data.size());
    return std::make_shared<const idl::Schema>(idl::Schema::parse(text, what + ": " + type));
  }
  if (required) throw std::runtime_error(what + ": no schema " + type);
  return nullptr;
}

std::string scalar_text(const YAML::Node& n) {
  if (n.IsScalar()) return n.Scalar();
  std::ostringstream s;
  s << YAML::Dump(n);
  return s.str();
}

// The first leaf where the decoded values differ, depth first in declaration order.
bool first_leaf_difference(const YAML::Node& a, const YAML::Node& b, const std::string& path,
                           Difference& d) {
  if (a.IsMap() && b.IsMap()) {
    for (const auto& kv : a) {
      const std::string key = kv.first.as<std::string>();
      if (first_leaf_difference(kv.second, b[key], path.empty() ? key : path + "." + key, d)) {
        return true;
      }
    }
    return false;
  }
  if (a.IsSequence() && b.IsSequence() && a.size() == b.size()) {
    for (std::size_t i = 0; i < a.size(); ++i) {
      if (first_leaf_difference(a[i], b[i], path + "[" + std::to_string(i) + "]", d)) return true;
    }
    return false;
  }
  const std::string x = scalar_text(a), y = scalar_text(b);
  if (x == y && a.Type() == b.Type()) return false;
  d.field = path;
  d.recorded = x;
  d.replayed = y;
  return true;
}

template <class T>
std::int64_t stamp_of(const Recorded<T>& r) {
  return r.msg.header().stamp_ns();
}

template <class T>
std::string idl_name() {
  return msg::PubSubTypeOf<T>::kIdlName;
}

// A core's outputs on one topic, compared in order with the recorded messages: all of the
// topic's, or those a filter keeps (a maneuver's own statuses, the supervisor's covered steps;
// a difference still names the message by its index among all of the topic's). The first
// difference of the core, over all its topics, is the report's.
template <class T>
class TopicCheck {
 public:
  template <class Keep>
  TopicCheck(CoreReport& rep, std::string_view topic, const Recording& r,
             const std::vector<Recorded<T>>& recorded, Keep keep)
      : rep_(rep), topic_(topic), type_(idl_name<T>()), recorded_(recorded) {
    const auto it = r.schemas.find(type_);
    if (it == r.schemas.end() || !it->second) {
      throw std::invalid_argument("the recording has no schema " + type_);
    }
    schema_ = it->second.get();
    for (std::size_t i = 0; i < recorded.size(); ++i) {
      if (keep(recorded[i].msg)) selected_.push_back(i);
    }
  }
  TopicCheck(CoreReport& rep, std::string_view topic, const Recording& r,
             const std::vector<Recorded<T>>& recorded)
      : TopicCheck(rep, topic, r, recorded, [](const T&) { return true; }) {}

  // The core's next output on the topic.
  void check(T replayed) {
    const std::size_t n = outputs_++;
    if (rep_.first_difference) return;
    if (n >= selected_.size()) {
      const std::size_t index = selected_.empty() ? 0 : selected_.back() + 1;
      rep_.first_difference =
          Difference{std::string(topic_),
                     index,
                     replayed.header().stamp_ns(),
                     "(message not recorded)",
                     "nothing after " + std::to_string(selected_.size()) + " messages",
                     "a message"};
      return;
    }
    const auto& rec = recorded_[selected_[n]];
    replayed.header().seq(rec.msg.header().seq());
    replayed.header().source_id(rec.msg.header().source_id());
    const auto bytes = serialize(replayed);
    if (auto d = compare_payloads(*schema_, type_, rec.payload, bytes)) {
      d->topic = std::string(topic_);
      d->index = selected_[n];
      d->stamp_ns = stamp_of(rec);
      rep_.first_difference = *d;
      return;
    }
    ++matched_;
  }

  // After the last output: a recorded message never replayed is a difference too.
  void finish() {
    if (!rep_.first_difference && outputs_ < selected_.size()) {
      const auto& r = recorded_[selected_[outputs_]];
      rep_.first_difference = Difference{
          std::string(topic_), selected_[outputs_],
          stamp_of(r),         "(message not replayed)",
          "a message",         "nothing after " + std::to_string(outputs_) + " messages"};
    }
    rep_.outputs += outputs_;
    rep_.recorded += selected_.size();
    rep_.matched += matched_;
    rep_.topics.push_back({std::string(topic_), outputs_, selected_.size(), matched_});
  }

 private:
  CoreReport& rep_;
  std::string_view topic_;
  std::string type_;
  const idl::Schema* schema_ = nullptr;
  const std::vector<Recorded<T>>& recorded_;
  std::vector<std::size_t> selected_;
  std::size_t outputs_ = 0, matched_ = 0;
};

template <class T>
void require(const std::vector<Recorded<T>>& v, std::string_view topic, const char* core) {
  if (v.empty()) {
    throw std::invalid_argument(std::string(core) + " replay: the recording has no " +
                                std::string(topic));
  }
}

template <class T>
const T& require(const std::optional<T>& c, const char* section) {
  if (!c) {
    throw std::invalid_argument(std::string(section) + " replay: the configuration has no `" +
                                section + "` section");
  }
  return *c;
}

// Feeds a node's other input, before each recorded state estimate (what drives the node's
// step), every recorded sample of it published before that estimate: the node had received them
// by then. In lockstep that is what the loop's order gives (the supervisor answers step k-1,
// setpoint and mode included, before step k's sensors exist; the simulator publishes a step's
// tof before its sensors) and also holds when a writer was descheduled between two samples (a
// robot_mode change leaving the supervisor after the next estimate reaches the controllers a
// step late: the reference recording holds one).
template <class T>
class Feed {
 public:
  explicit Feed(const std::vector<Recorded<T>>& v) : v_(v) {}
  template <class Fn>
  void until(const Recorded<msg::StateEstimate>& e, CoreReport& rep, Fn fn) {
    while (next_ < v_.size() && v_[next_].publish_time_ns < e.publish_time_ns) {
      fn(msg::from_wire(v_[next_++].msg));
      ++rep.inputs;
    }
  }

 private:
  const std::vector<Recorded<T>>& v_;
  std::size_t next_ = 0;
};

}  // namespace

StackConfig load_stack_config(const params::Tree& tree) {
  StackConfig c;
  c.robot = model::load_robot_params(tree.section("robot"));
  c.estimator = estimator::load_estimator_params(tree.optional_section("estimator"));
  c.lqr = lqr::load_lqr_config(tree.section("lqr"), c.robot);
  c.schedule = std::make_shared<const lqr::GainSchedule>(
      lqr::GainSchedule::design(c.robot, model::make_leg_kinematics(c.robot), c.lqr));
  if (tree.has_section("jump")) c.jump = jump::load_jump_config(tree.section("jump"), c.robot);
  if (tree.has_section("recovery")) {
    c.recovery = recovery::load_recovery_config(tree.section("recovery"), c.robot);
  }
  if (tree.has_section("supervisor")) {
    c.supervisor = supervisor::load_supervisor_params(tree, "supervisor");
  }
  return c;
}

StackConfig load_stack_config(const std::vector<std::string>& files,
                              const std::vector<std::string>& overrides) {
  return load_stack_config(params::Tree::load(files, overrides));
}

StackConfig load_maneuvers_config(const std::string& config_dir,
                                  std::vector<std::string> overrides) {
  overrides.insert(overrides.begin(), {"supervisor.fusion.wait_for_jump=true",
                                       "supervisor.fusion.wait_for_recovery=true"});
  return load_stack_config({config_dir + "/robot.yaml", config_dir + "/controllers.yaml",
                            config_dir + "/jump.yaml", config_dir + "/recovery.yaml"},
                           overrides);
}

Recording load_recording(const mcap::Reader& reader, const std::string& what) {
  Recording r;
  r.imu = load_topic<msg::Imu>(reader, kImuTopic, what);
  r.wheel = load_topic<msg::WheelState>(reader, kWheelTopic, what);
  r.hip = load_topic<msg::HipState>(reader, kHipTopic, what);
  r.estimate = load_topic<msg::StateEstimate>(reader, kEstimateTopic, what);
  r.setpoint = load_topic<msg::Setpoint>(reader, kSetpointTopic, what);
  r.mode = load_topic<msg::RobotMode>(reader, kModeTopic, what);
  r.lqr = load_topic<msg::ControlProposal>(reader, kLqrTopic, what);
  r.tof = load_topic<msg::Tof>(reader, kTofTopic, what, false);
  r.jump_params = load_topic<msg::JumpParams>(reader, kJumpParamsTopic, what, false);
  r.jump = load_topic<msg::ControlProposal>(reader, kJumpTopic, what, false);
  r.recovery = load_topic<msg::ControlProposal>(reader, kRecoveryTopic, what, false);
  r.status = load_topic<msg::ManeuverStatus>(reader, kStatusTopic, what, false);
  r.operator_command = load_topic<msg::OperatorCommand>(reader, kOperatorTopic, what, false);
  r.command = load_topic<msg::ActuatorCommand>(reader, kCommandTopic, what, false);
  if (!reader.problems().empty()) {
    std::string s = what + ": damaged recording:";
    for (const auto& p : reader.problems()) s += " " + mcap::to_string(p) + ";";
    throw std::runtime_error(s);
  }
  // The compared types; the first two every recording has.
  const std::pair<std::string, bool> types[] = {
      {idl_name<msg::StateEstimate>(), true},   {idl_name<msg::ControlProposal>(), true},
      {idl_name<msg::ManeuverStatus>(), false}, {idl_name<msg::Setpoint>(), false},
      {idl_name<msg::RobotMode>(), false},      {idl_name<msg::ActuatorCommand>(), false}};
  for (const auto& [type, required] : types) {
    if (auto s = schema_of(reader, type, what, required)) r.schemas[type] = std::move(s);
  }
  return r;
}

Recording load_recording(const std::string& path) {
  return load_recording(mcap::Reader::open(path), path);
}

std::string to_string(const Difference& d) {
  std::ostringstream s;
  s << d.topic << " message " << d.index << " (stamp " << d.stamp_ns << " ns): " << d.field
    << ": recorded " << d.recorded << ", replayed " << d.replayed;
  return s.str();
}

std::string summary(const CoreReport& r) {
  std::string s = r.core + ":";
  for (std::size_t i = 0; i < r.topics.size(); ++i) {
    const TopicReport& t = r.topics[i];
    s += (i ? ", " : " ") + t.topic + " " + std::to_string(t.matched) + " of " +
         std::to_string(t.recorded) + " reproduced (" + std::to_string(t.outputs) + " replayed)";
  }
  if (r.steps != 0) {
    s += "; " + std::to_string(r.covered_steps) + " of " + std::to_string(r.steps) +
         " steps covered";
  }
  if (r.first_difference) s += "; first difference: " + to_string(*r.first_difference);
  return s;
}

std::optional<Difference> compare_payloads(const idl::Schema& schema, const std::string& type,
                                           const std::vector<std::byte>& recorded,
                                           const std::vector<std::byte>& replayed) {
  if (recorded == replayed) return std::nullopt;
  Difference d;
  const auto& st = schema.at(type);
  YAML::Node a, b;
  try {
    a = cdr::decode(st, recorded);
  } catch (const std::exception& e) {
    d.field = "(payload)";
    d.recorded = std::string("undecodable: ") + e.what();
    d.replayed = std::to_string(replayed.size()) + " bytes";
    return d;
  }
  b = cdr::decode(st, replayed);
  if (first_leaf_difference(a, b, "", d)) return d;
  std::size_t k = 0;
  while (k < recorded.size() && k < replayed.size() && recorded[k] == replayed[k]) ++k;
  d.field = "(payload byte " + std::to_string(k) + ")";
  d.recorded = std::to_string(recorded.size()) + " bytes";
  d.replayed = std::to_string(replayed.size()) + " bytes";
  return d;
}

CoreReport replay_estimator(const Recording& r, const StackConfig& c) {
  CoreReport rep;
  rep.core = "estimator";
  // The simulator publishes a step's wheel_state, hip_state, then imu (and, if step 0 had to be
  // published again before the chain answered it, the same three again): the n-th sample of a
  // stamp on each topic belong together. The synchronizer pairs by stamp whatever the order;
  // the order fixes when an output comes out and which input a rejected repeat is counted with.
  struct Event {
    std::int64_t stamp;
    int repeat;  // how many samples of this stamp the topic had before
    int topic;   // 0 wheel, 1 hip, 2 imu
    std::size_t index;
  };
  std::vector<Event> events;
  events.reserve(r.imu.size() + r.wheel.size() + r.hip.size());
  auto add = [&](const auto& v, int topic) {
    std::int64_t last = 0;
    int repeat = 0;
    for (std::size_t i = 0; i < v.size(); ++i) {
      const std::int64_t t = stamp_of(v[i]);
      repeat = (i > 0 && t == last) ? repeat + 1 : 0;
      last = t;
      events.push_back({t, repeat, topic, i});
    }
  };
  add(r.wheel, 0);
  add(r.hip, 1);
  add(r.imu, 2);
  std::stable_sort(events.begin(), events.end(), [](const Event& a, const Event& b) {
    if (a.stamp != b.stamp) return a.stamp < b.stamp;
    if (a.repeat != b.repeat) return a.repeat < b.repeat;
    return a.topic < b.topic;
  });

  estimator::Synchronizer sync(c.estimator.sync);
  estimator::Estimator core(c.robot, c.estimator);
  msg::StateEstimate out;
  TopicCheck<msg::StateEstimate> estimates(rep, kEstimateTopic, r, r.estimate);
  // As the node: each sample converted from its wire form (what the framework hands the
  // node's callback), the estimate's message part converted back (what its publisher writes).
  for (const auto& e : events) {
    estimator::Ready ready;
    if (e.topic == 0)
      ready = sync.push_wheel(msg::from_wire(r.wheel[e.index].msg));
    else if (e.topic == 1)
      ready = sync.push_hip(msg::from_wire(r.hip[e.index].msg));
    else
      ready = sync.push_imu(msg::from_wire(r.imu[e.index].msg));
    ++rep.inputs;
    for (int i = 0; i < ready.count; ++i) {
      const estimator::Estimate& est = core.update(ready.items[static_cast<std::size_t>(i)]);
      if (!est.valid) continue;  // the node publishes nothing for it
      msg::to_wire(static_cast<const data::StateEstimate&>(est), out);
      estimates.check(out);
    }
  }
  estimates.finish();
  return rep;
}

CoreReport replay_lqr(const Recording& r, const StackConfig& c) {
  CoreReport rep;
  rep.core = "lqr";
  lqr::LqrStage stage(c.robot, c.lqr, *c.schedule);
  TopicCheck<msg::ControlProposal> proposals(rep, kLqrTopic, r, r.lqr);
  Feed<msg::Setpoint> setpoints(r.setpoint);
  Feed<msg::RobotMode> modes(r.mode);
  for (const auto& e : r.estimate) {
    setpoints.until(e, rep, [&](const data::Setpoint& s) { stage.set_setpoint(s); });
    modes.until(e, rep, [&](const data::RobotMode& m) { stage.set_robot_mode(m); });
    ++rep.inputs;
    proposals.check(msg::to_wire(lqr::control_proposal(stage.step(msg::from_wire(e.msg)))));
  }
  proposals.finish();
  return rep;
}

namespace {

// A maneuver controller (jump, recovery): per recorded estimate, `step(estimate, report)` feeds
// the node's other inputs and returns the core's output, whose proposal is the next recorded on
// `topic` and whose status (when a phase changed) the next maneuver_status that `mine` keeps.
template <class Mine, class Step>
CoreReport replay_maneuver(const Recording& r, const char* core, std::string_view topic,
                           const std::vector<Recorded<msg::ControlProposal>>& recorded, Mine mine,
                           Step step) {
  require(recorded, topic, core);
  CoreReport rep;
  rep.core = core;
  TopicCheck<msg::ControlProposal> proposals(rep, topic, r, recorded);
  TopicCheck<msg::ManeuverStatus> statuses(rep, kStatusTopic, r, r.status, mine);
  for (const auto& e : r.estimate) {
    const auto o = step(e, rep);
    ++rep.inputs;
    proposals.check(msg::to_wire(o.proposal));
    if (o.has_status) statuses.check(msg::to_wire(o.status));
  }
  proposals.finish();
  statuses.finish();
  return rep;
}

}  // namespace

CoreReport replay_jump(const Recording& r, const StackConfig& c) {
  const jump::JumpConfig& config = require(c.jump, "jump");
  jump::JumpController core(c.robot, config);
  // The node's inputs beside the estimate: the latest mode and ToF reading, and jump_params.
  data::Mode mode = data::Mode::kStartup;
  jump::TofInput tof(config.tof_max_age_s, config.tof_sensors);
  Feed<msg::RobotMode> modes(r.mode);
  Feed<msg::Tof> tofs(r.tof);
  Feed<msg::JumpParams> params(r.jump_params);
  const auto mine = [](const auto& s) { return s.maneuver() == msg::MANEUVER_JUMP; };
  return replay_maneuver(r, "jump", kJumpTopic, r.jump, mine, [&](const auto& e, auto& rep) {
    modes.until(e, rep, [&](const data::RobotMode& m) { mode = m.mode; });
    tofs.until(e, rep, [&](const data::Tof& t) { tof.take(t); });
    params.until(e, rep, [&](const data::JumpParams& p) { core.set_request(p); });
    jump::JumpInput in;
    in.estimate = msg::from_wire(e.msg);
    in.mode = mode;
    tof.apply(in.estimate.header.stamp_ns, in);
    return core.update(in);
  });
}

CoreReport replay_recovery(const Recording& r, const StackConfig& c) {
  recovery::RecoveryController core(c.robot, require(c.recovery, "recovery"));
  recovery::RecoveryInput in;
  Feed<msg::RobotMode> modes(r.mode);
  const auto mine = [](const auto& s) {
    return s.maneuver() == msg::MANEUVER_STAND_UP || s.maneuver() == msg::MANEUVER_SIT_DOWN;
  };
  return replay_maneuver(r, "recovery", kRecoveryTopic, r.recovery, mine,
                         [&](const auto& e, auto& rep) {
                           modes.until(e, rep, [&](const data::RobotMode& m) { in.mode = m.mode; });
                           in.estimate = msg::from_wire(e.msg);
                           return core.update(in);
                         });
}

namespace {

// The supervisor's inputs of one recording, each with the time it was published.
struct SupervisorEvent {
  enum Kind : std::uint8_t { kTick, kOperator, kEstimate, kProposal };
  std::uint64_t published_ns;
  Kind kind;
  int slot;  // kProposal: the supervisor::Slot
  std::size_t index;
  std::int64_t stamp_ns;
};

template <class T>
std::set<std::int64_t> stamps_of(const std::vector<Recorded<T>>& v) {
  std::set<std::int64_t> s;
  for (const auto& x : v) s.insert(stamp_of(x));
  return s;
}

// The recording's steps in order (the simulator's sensor stamps), each with the publish time
// of its first sensor sample: the simulator publishes the step's clock tick just before.
std::map<std::int64_t, std::uint64_t> step_starts(const Recording& r) {
  std::map<std::int64_t, std::uint64_t> steps;
  auto add = [&](const auto& v) {
    for (const auto& x : v) {
      auto [it, added] = steps.emplace(stamp_of(x), x.publish_time_ns);
      if (!added) it->second = std::min(it->second, x.publish_time_ns);
    }
  };
  add(r.wheel);
  add(r.hip);
  add(r.imu);
  return steps;
}

// The supervisor's proposal topics, in its slot order.
using SlotTopics =
    std::array<const std::vector<Recorded<msg::ControlProposal>>*, supervisor::kNumSlots>;

// The covered steps: from step 0 on, each with its estimate and every recorded proposal topic's.
// Counts the steps and the covered ones in `rep`; returns the last covered one's stamp (-1:
// none).
std::int64_t last_covered_step(const Recording& r, const SlotTopics& proposals,
                               const std::map<std::int64_t, std::uint64_t>& steps,
                               CoreReport& rep) {
  std::vector<std::set<std::int64_t>> needed = {stamps_of(r.estimate)};
  for (const auto* p : proposals) {
    if (!p->empty()) needed.push_back(stamps_of(*p));
  }
  std::int64_t last = -1;
  rep.steps = steps.size();
  for (const auto& [stamp, published] : steps) {
    bool all = true;
    for (const auto& s : needed) all = all && s.count(stamp) != 0;
    if (!all) break;
    last = stamp;
    ++rep.covered_steps;
  }
  return last;
}

// The inputs stamped up to `last`, in the order they were published (ties: the kinds' order).
std::vector<SupervisorEvent> supervisor_inputs(const Recording& r, const SlotTopics& proposals,
                                               const std::map<std::int64_t, std::uint64_t>& steps,
                                               std::int64_t last) {
  std::vector<SupervisorEvent> events;
  for (const auto& [stamp, published] : steps) {
    if (stamp <= last) events.push_back({published, SupervisorEvent::kTick, 0, 0, stamp});
  }
  auto add = [&](const auto& v, SupervisorEvent::Kind kind, int slot) {
    for (std::size_t i = 0; i < v.size(); ++i) {
      const std::int64_t stamp = stamp_of(v[i]);
      if (stamp <= last) events.push_back({v[i].publish_time_ns, kind, slot, i, stamp});
    }
  };
  add(r.operator_command, SupervisorEvent::kOperator, 0);
  add(r.estimate, SupervisorEvent::kEstimate, 0);
  for (int s = 0; s < supervisor::kNumSlots; ++s) add(*proposals[s], SupervisorEvent::kProposal, s);
  std::stable_sort(events.begin(), events.end(), [](const auto& a, const auto& b) {
    if (a.published_ns != b.published_ns) return a.published_ns < b.published_ns;
    return a.kind < b.kind;
  });
  return events;
}

}  // namespace

CoreReport replay_supervisor(const Recording& r, const StackConfig& c) {
  const supervisor::SupervisorParams& config = require(c.supervisor, "supervisor");
  require(r.command, kCommandTopic, "supervisor");
  CoreReport rep;
  rep.core = "supervisor";
  const SlotTopics proposals = {&r.lqr, &r.jump, &r.recovery};
  const auto steps = step_starts(r);
  const std::int64_t last = last_covered_step(r, proposals, steps, rep);
  const bool every_step = rep.covered_steps == rep.steps;

  // Its outputs over the covered steps, and the shutdown command after the last.
  const auto covered = [last](const auto& m) { return m.header().stamp_ns() <= last; };
  TopicCheck<msg::Setpoint> setpoints(rep, kSetpointTopic, r, r.setpoint, covered);
  TopicCheck<msg::ActuatorCommand> commands(
      rep, kCommandTopic, r, r.command, [&](const auto& m) { return covered(m) || every_step; });
  TopicCheck<msg::RobotMode> modes(rep, kModeTopic, r, r.mode, covered);
  // As the node publishes an input's outputs: each answered step's setpoint, then its command;
  // each robot_mode report.
  auto put = [&](const supervisor::Output& out) {
    for (const supervisor::Publication& p : out.publications()) {
      if (p.kind == supervisor::Publication::Kind::kStep) {
        setpoints.check(msg::to_wire(p.step.setpoint));
        commands.check(msg::to_wire(p.step.command));
      } else {
        modes.check(msg::to_wire(p.mode));
      }
    }
  };
  supervisor::Supervisor core(config, msg::kIdlHash);
  for (const auto& e : supervisor_inputs(r, proposals, steps, last)) {
    ++rep.inputs;
    switch (e.kind) {
      case SupervisorEvent::kTick:
        put(core.on_clock(e.stamp_ns));
        break;
      case SupervisorEvent::kOperator:
        put(core.on_operator(msg::from_wire(r.operator_command[e.index].msg)));
        break;
      case SupervisorEvent::kEstimate:
        put(core.on_estimate(msg::from_wire(r.estimate[e.index].msg)));
        break;
      case SupervisorEvent::kProposal:
        put(core.on_proposal(static_cast<supervisor::Slot>(e.slot),
                             msg::from_wire((*proposals[e.slot])[e.index].msg)));
        break;
    }
  }
  // The node's last word on shutdown, if the recorder was still there to take it.
  if (every_step && r.command.size() > rep.covered_steps) {
    commands.check(msg::to_wire(core.shutdown_command()));
  }
  setpoints.finish();
  commands.finish();
  modes.finish();
  return rep;
}

}  // namespace ascento::replay
