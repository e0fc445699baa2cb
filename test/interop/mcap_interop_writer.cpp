// Writes MCAP recordings of real stack messages for the interoperability test, and the values
// they hold as JSON. Usage: mcap_interop_writer OUT_DIR
// Output: OUT_DIR/interop_{none,zstd,lz4}.mcap (same messages, different chunk compression),
// OUT_DIR/expected.json: {"messages": [{topic, schema, sequence, log_time, publish_time, value}]}
// in the order written (log times strictly increase, so file order = log-time order).
//
// Payloads are serialized exactly as DDS puts them on the wire: the generated PubSubType's
// serialize() into a SerializedPayload_t, 4-byte CDR encapsulation header included. Values are
// pseudo-random but deterministic (fixed seed), spanning each type's range: negative zero,
// subnormals and extreme magnitudes for floating point, full-range 64-bit integers (written as
// JSON strings, which a JSON number could not carry exactly), strings with quotes and escapes.
#include <array>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "ascento/mcap/writer.hpp"
#include "ascento/msg/actuator.h"
#include "ascento/msg/actuatorPubSubTypes.h"
#include "ascento/msg/control.h"
#include "ascento/msg/controlPubSubTypes.h"
#include "ascento/msg/estimate.h"
#include "ascento/msg/estimatePubSubTypes.h"
#include "ascento/msg/idl_util.hpp"
#include "ascento/msg/operator.h"
#include "ascento/msg/operatorPubSubTypes.h"
#include "ascento/msg/sensors.h"
#include "ascento/msg/sensorsPubSubTypes.h"
#include "ascento/msg/sim.h"
#include "ascento/msg/simPubSubTypes.h"
#include "ascento/msg/system.h"
#include "ascento/msg/systemPubSubTypes.h"
#include "message_fields.hpp"

namespace {

namespace msg = ascento::msg;

// Fills fields with deterministic values and writes them as JSON at the same time, so the JSON
// is exactly what was serialized.
class Filler {
 public:
  explicit Filler(std::uint64_t seed) : rng_(seed) {}

  std::string take_json() { return std::exchange(json_, std::string()); }

  template <typename T>
  void field(const char* name, T& ref) {
    key(name);
    value(ref);
  }
  template <typename M, typename F>
  void nested(const char* name, M& m, F&& fill_fn) {
    key(name);
    open('{');
    fill_fn(m, *this);
    close('}');
  }
  void open(char c) {
    json_ += c;
    first_ = true;
  }
  void close(char c) {
    json_ += c;
    first_ = false;
  }

 private:
  void key(const char* name) {
    if (!first_) json_ += ',';
    first_ = false;
    json_ += '"';
    json_ += name;
    json_ += "\":";
  }
  void sep() {
    if (!first_) json_ += ',';
    first_ = false;
  }

  double random_double() {
    switch (rng_() % 10) {
      case 0:
        return -0.0;
      case 1:
        return std::numeric_limits<double>::denorm_min() * static_cast<double>(rng_() % 1000 + 1);
      case 2:
        return std::ldexp(uniform(-1, 1), static_cast<int>(rng_() % 2000) - 1000);
      case 3:
        return static_cast<double>(static_cast<std::int32_t>(rng_()));
      default:
        return uniform(-1000, 1000);
    }
  }
  float random_float() {
    switch (rng_() % 6) {
      case 0:
        return -0.0f;
      case 1:
        return std::numeric_limits<float>::denorm_min() * static_cast<float>(rng_() % 100 + 1);
      case 2:
        return std::ldexp(static_cast<float>(uniform(-1, 1)), static_cast<int>(rng_() % 250) - 125);
      default:
        return static_cast<float>(uniform(0, 12));
    }
  }
  double uniform(double lo, double hi) {
    return lo + (hi - lo) * static_cast<double>(rng_() >> 11) * 0x1.0p-53;
  }

  void value(bool& v) {
    v = rng_() & 1;
    json_ += v ? "true" : "false";
  }
  void value(double& v) {
    v = random_double();
    char b[40];
    std::snprintf(b, sizeof b, "%.17g", v);
    json_ += b;
  }
  void value(float& v) {
    v = random_float();
    char b[40];
    // The float widened to double, printed exactly: what a JSON reader compares with.
    std::snprintf(b, sizeof b, "%.17g", static_cast<double>(v));
    json_ += b;
  }
  template <typename T>
  requires std::is_integral_v<T>
  void value(T& v) {
    // Mostly full range, sometimes the extremes.
    const auto r = rng_();
    if (r % 8 == 0) {
      v = std::numeric_limits<T>::max();
    } else if (r % 8 == 1) {
      v = std::numeric_limits<T>::min();
    } else {
      v = static_cast<T>(rng_());
    }
    if constexpr (sizeof(T) == 8) {
      json_ += '"';
      json_ += std::to_string(v);
      json_ += '"';
    } else {
      json_ += std::to_string(static_cast<std::int64_t>(v));
    }
  }
  template <std::size_t N>
  void value(eprosima::fastrtps::fixed_string<N>& v) {
    static const char kChars[] =
        "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789 _-./:\"\\{}[],";
    const std::size_t len = rng_() % (N + 1);
    std::string s;
    for (std::size_t i = 0; i < len; ++i) s += kChars[rng_() % (sizeof kChars - 1)];
    v = s;
    json_ += '"';
    for (char c : s) {
      if (c == '"' || c == '\\') json_ += '\\';
      json_ += c;
    }
    json_ += '"';
  }
  template <typename T, std::size_t N>
  void value(std::array<T, N>& a) {
    open('[');
    for (auto& e : a) {
      sep();
      value(e);
    }
    close(']');
  }

  std::mt19937_64 rng_;
  std::string json_;
  bool first_ = true;
};


struct Sample {
  std::string topic;
  std::string type;
  std::vector<std::byte> payload;
  std::string json;
};

// One topic: a message type, its PubSubType and the DDS-style serialization.
struct TopicBase {
  std::string topic, type;
  virtual ~TopicBase() = default;
  virtual Sample make(Filler& f) = 0;
};

template <typename M, typename PubSub>
struct Topic : TopicBase {
  Sample make(Filler& f) override {
    M m;
    f.open('{');
    ascento::interop::fields(m, f);
    f.close('}');
    PubSub ps;
    eprosima::fastrtps::rtps::SerializedPayload_t payload(ps.getSerializedSizeProvider(&m)());
    if (!ps.serialize(&m, &payload)) throw std::runtime_error("serialize failed for " + type);
    Sample s{topic, type, {}, f.take_json()};
    const auto* p = reinterpret_cast<const std::byte*>(payload.data);
    s.payload.assign(p, p + payload.length);
    return s;
  }
};

template <typename M, typename PubSub>
std::unique_ptr<TopicBase> topic(const char* name, const char* type) {
  auto t = std::make_unique<Topic<M, PubSub>>();
  t->topic = name;
  t->type = type;
  return t;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUT_DIR\n", argv[0]);
    return 2;
  }
  const std::filesystem::path out = argv[1];
  std::filesystem::create_directories(out);

  std::vector<std::unique_ptr<TopicBase>> topics;
  topics.push_back(topic<msg::Imu, msg::ImuPubSubType>("imu", "ascento::msg::Imu"));
  topics.push_back(
      topic<msg::WheelState, msg::WheelStatePubSubType>("wheel_state", "ascento::msg::WheelState"));
  topics.push_back(
      topic<msg::HipState, msg::HipStatePubSubType>("hip_state", "ascento::msg::HipState"));
  topics.push_back(topic<msg::Tof, msg::TofPubSubType>("tof", "ascento::msg::Tof"));
  topics.push_back(topic<msg::StateEstimate, msg::StateEstimatePubSubType>(
      "state_estimate", "ascento::msg::StateEstimate"));
  topics.push_back(topic<msg::ControlProposal, msg::ControlProposalPubSubType>(
      "ctrl/lqr", "ascento::msg::ControlProposal"));
  topics.push_back(topic<msg::ControlProposal, msg::ControlProposalPubSubType>(
      "ctrl/jump", "ascento::msg::ControlProposal"));
  topics.push_back(topic<msg::ActuatorCommand, msg::ActuatorCommandPubSubType>(
      "actuator_command", "ascento::msg::ActuatorCommand"));
  topics.push_back(
      topic<msg::Setpoint, msg::SetpointPubSubType>("setpoint", "ascento::msg::Setpoint"));
  topics.push_back(
      topic<msg::RobotMode, msg::RobotModePubSubType>("robot_mode", "ascento::msg::RobotMode"));
  topics.push_back(
      topic<msg::Heartbeat, msg::HeartbeatPubSubType>("heartbeat", "ascento::msg::Heartbeat"));
  topics.push_back(topic<msg::Disturbance, msg::DisturbancePubSubType>(
      "disturbance", "ascento::msg::Disturbance"));
  topics.push_back(topic<msg::Path, msg::PathPubSubType>("path", "ascento::msg::Path"));
  topics.push_back(topic<msg::GroundTruth, msg::GroundTruthPubSubType>(
      "ground_truth", "ascento::msg::GroundTruth"));

  // The messages, generated once and written identically into every variant.
  Filler f(20190520);
  std::vector<Sample> samples;
  constexpr int kRounds = 25;
  for (int round = 0; round < kRounds; ++round) {
    for (auto& t : topics) samples.push_back(t->make(f));
  }

  const std::pair<const char*, ascento::mcap::Compression> variants[] = {
      {"none", ascento::mcap::Compression::kNone},
      {"zstd", ascento::mcap::Compression::kZstd},
      {"lz4", ascento::mcap::Compression::kLz4}};
  std::vector<std::uint32_t> sequences(samples.size());
  for (const auto& [name, compression] : variants) {
    ascento::mcap::WriterOptions o;
    o.compression = compression;
    o.chunk_size_bytes = 8 * 1024;  // several chunks per file
    ascento::mcap::Writer w(out / (std::string("interop_") + name + ".mcap"), o);
    std::map<std::string, std::uint16_t> channel_of;
    for (const auto& t : topics) {
      const auto file = ascento::msg::idl_file_defining(t->type);
      if (!file) throw std::runtime_error("no IDL file defines " + t->type);
      const auto schema = w.add_schema(t->type, "omgidl", ascento::msg::flattened_idl(*file));
      channel_of[t->topic] = w.add_channel(schema, t->topic, "cdr",
                                           {{"dds_type", ascento::msg::ros2_type_name(t->type)}});
    }
    std::map<std::string, std::uint32_t> seq;
    for (std::size_t i = 0; i < samples.size(); ++i) {
      const std::uint64_t log = 1'000'000'000ull + i * 250'000ull;  // strictly increasing
      sequences[i] = seq[samples[i].topic]++;
      w.write(channel_of.at(samples[i].topic), sequences[i], log, log + 12'345 + i,
              samples[i].payload);
    }
    w.close();
  }

  std::ofstream js(out / "expected.json");
  js << "{\"files\":[\"interop_none.mcap\",\"interop_zstd.mcap\",\"interop_lz4.mcap\"],"
     << "\"messages\":[\n";
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const std::uint64_t log = 1'000'000'000ull + i * 250'000ull;
    js << (i ? ",\n" : "") << "{\"topic\":\"" << samples[i].topic << "\",\"schema\":\""
       << samples[i].type << "\",\"sequence\":" << sequences[i] << ",\"log_time\":\"" << log
       << "\",\"publish_time\":\"" << (log + 12'345 + i)
       << "\",\"size\":" << samples[i].payload.size() << ",\"value\":" << samples[i].json << "}";
  }
  js << "\n]}\n";
  if (!js) {
    std::fprintf(stderr, "writing expected.json failed\n");
    return 1;
  }
  std::printf("wrote %zu messages on %zu topics into 3 files in %s\n", samples.size(),
              topics.size(), out.c_str());
  return 0;
}
