#include "replay_check.hpp"

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>

#include <algorithm>
#include <cstring>
#include <sstream>
#include <stdexcept>

#include "ascento/estimator/estimator.hpp"
#include "ascento/estimator/synchronizer.hpp"
#include "ascento/lqr/lqr_stage.hpp"
#include "ascento/model/leg_kinematics.hpp"
#include "ascento/msg/convert.hpp"
#include "ascento/record/cdr.hpp"
#include "ascento/record/replay.hpp"

namespace ascento::replay {
namespace {

// Serialized as the generated PubSubType does for DDS: CDR, encapsulation header first.
template <class T>
std::vector<std::byte> serialize(const T& m) {
  std::vector<char> buf(T::getMaxCdrSerializedSize() + 8);
  eprosima::fastcdr::FastBuffer fb(buf.data(), buf.size());
  eprosima::fastcdr::Cdr ser(fb, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN,
                             eprosima::fastcdr::Cdr::DDS_CDR);
  ser.serialize_encapsulation();
  m.serialize(ser);
  const auto* p = reinterpret_cast<const std::byte*>(buf.data());
  return {p, p + ser.getSerializedDataLength()};
}

template <class T>
std::vector<Recorded<T>> load_topic(const mcap::Reader& reader, const std::string& topic,
                                    const std::string& what) {
  std::vector<Recorded<T>> out;
  record::for_each<T>(reader, topic, [&](const T& m, const mcap::MessageView& v) {
    out.push_back({m, {v.data.begin(), v.data.end()}, v.log_time_ns});
  });
  if (out.empty()) throw std::runtime_error(what + ": no message on " + topic);
  return out;
}

std::shared_ptr<const idl::Schema> schema_of(const mcap::Reader& reader, const std::string& type,
                                             const std::string& what) {
  for (const auto& [id, s] : reader.schemas()) {
    if (s.name != type) continue;
    if (s.encoding != "omgidl") {
      throw std::runtime_error(what + ": schema " + type + " has encoding '" + s.encoding +
                               "', not omgidl");
    }
    const std::string text(reinterpret_cast<const char*>(s.data.data()), s.data.size());
    return std::make_shared<const idl::Schema>(idl::Schema::parse(text, what + ": " + type));
  }
  throw std::runtime_error(what + ": no schema " + type);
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

// Compares one replayed output with recorded output `index` and fills the report.
template <class T>
bool check_output(CoreReport& rep, std::string_view topic, const std::string& type,
                  const idl::Schema& schema, const std::vector<Recorded<T>>& recorded, T replayed) {
  const std::size_t index = rep.outputs++;
  if (rep.first_difference) return false;
  if (index >= recorded.size()) {
    rep.first_difference =
        Difference{std::string(topic),
                   index,
                   replayed.header().stamp_ns(),
                   "(message not recorded)",
                   "nothing after " + std::to_string(recorded.size()) + " messages",
                   "a message"};
    return false;
  }
  const auto& rec = recorded[index];
  replayed.header().seq(rec.msg.header().seq());
  replayed.header().source_id(rec.msg.header().source_id());
  const auto bytes = serialize(replayed);
  if (auto d = compare_payloads(schema, type, rec.payload, bytes)) {
    d->topic = std::string(topic);
    d->index = index;
    d->stamp_ns = stamp_of(rec);
    rep.first_difference = *d;
    return false;
  }
  ++rep.matched;
  return true;
}

template <class T>
void check_all_replayed(CoreReport& rep, std::string_view topic,
                        const std::vector<Recorded<T>>& rec) {
  rep.recorded = rec.size();
  if (!rep.first_difference && rep.outputs < rec.size()) {
    const auto& r = rec[rep.outputs];
    rep.first_difference = Difference{
        std::string(topic), rep.outputs,
        stamp_of(r),        "(message not replayed)",
        "a message",        "nothing after " + std::to_string(rep.outputs) + " messages"};
  }
}

}  // namespace

StackConfig load_stack_config(const params::Tree& tree) {
  StackConfig c;
  c.robot = model::load_robot_params(tree.section("robot"));
  c.estimator = estimator::load_estimator_params(tree.optional_section("estimator"));
  c.lqr = lqr::load_lqr_config(tree.section("lqr"), c.robot);
  c.schedule = std::make_shared<const lqr::GainSchedule>(
      lqr::GainSchedule::design(c.robot, model::make_leg_kinematics(c.robot), c.lqr));
  return c;
}

StackConfig load_stack_config(const std::vector<std::string>& files,
                              const std::vector<std::string>& overrides) {
  return load_stack_config(params::Tree::load(files, overrides));
}

Recording load_recording(const mcap::Reader& reader, const std::string& what) {
  Recording r;
  r.imu = load_topic<msg::Imu>(reader, std::string(kImuTopic), what);
  r.wheel = load_topic<msg::WheelState>(reader, std::string(kWheelTopic), what);
  r.hip = load_topic<msg::HipState>(reader, std::string(kHipTopic), what);
  r.estimate = load_topic<msg::StateEstimate>(reader, std::string(kEstimateTopic), what);
  r.setpoint = load_topic<msg::Setpoint>(reader, std::string(kSetpointTopic), what);
  r.mode = load_topic<msg::RobotMode>(reader, std::string(kModeTopic), what);
  r.lqr = load_topic<msg::ControlProposal>(reader, std::string(kLqrTopic), what);
  if (!reader.problems().empty()) {
    std::string s = what + ": damaged recording:";
    for (const auto& p : reader.problems()) s += " " + mcap::to_string(p) + ";";
    throw std::runtime_error(s);
  }
  r.estimate_schema = schema_of(reader, "ascento::msg::StateEstimate", what);
  r.proposal_schema = schema_of(reader, "ascento::msg::ControlProposal", what);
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
  const std::string type = "ascento::msg::StateEstimate";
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
      check_output(rep, kEstimateTopic, type, *r.estimate_schema, r.estimate, out);
    }
  }
  check_all_replayed(rep, kEstimateTopic, r.estimate);
  return rep;
}

CoreReport replay_lqr(const Recording& r, const StackConfig& c) {
  CoreReport rep;
  rep.core = "lqr";
  lqr::LqrStage stage(c.robot, c.lqr, *c.schedule);
  msg::ControlProposal out;
  const std::string type = "ascento::msg::ControlProposal";
  std::size_t next_setpoint = 0, next_mode = 0;
  for (const auto& e : r.estimate) {
    const std::int64_t t = stamp_of(e);
    while (next_setpoint < r.setpoint.size() && stamp_of(r.setpoint[next_setpoint]) < t) {
      stage.set_setpoint(msg::from_wire(r.setpoint[next_setpoint++].msg));
      ++rep.inputs;
    }
    while (next_mode < r.mode.size() && stamp_of(r.mode[next_mode]) < t) {
      stage.set_robot_mode(msg::from_wire(r.mode[next_mode++].msg));
      ++rep.inputs;
    }
    ++rep.inputs;
    msg::to_wire(lqr::control_proposal(stage.step(msg::from_wire(e.msg))), out);
    check_output(rep, kLqrTopic, type, *r.proposal_schema, r.lqr, out);
  }
  check_all_replayed(rep, kLqrTopic, r.lqr);
  return rep;
}

}  // namespace ascento::replay
