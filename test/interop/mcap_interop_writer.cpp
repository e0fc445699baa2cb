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

#include "ascento/data/all.hpp"
#include "ascento/data/json.hpp"
#include "ascento/framework/cli.hpp"
#include "ascento/mcap/writer.hpp"
#include "ascento/msg/convert.hpp"
#include "ascento/msg/idl_util.hpp"
#include "ascento/msg/msg_traits.hpp"
#include "ascento/topics.hpp"

namespace {

namespace data = ascento::data;
namespace msg = ascento::msg;

// Fills every member of a message, through the generated field visitor, with deterministic
// pseudo-random values spanning each type's range.
class Filler {
 public:
  explicit Filler(std::uint64_t seed) : rng_(seed) {}

  template <class V>
  void operator()(const data::FieldInfo&, V& v) {
    value(v);
  }

  template <class V>
  void value(V& v) {
    if constexpr (data::Message<V>) {
      data::for_each_field(v, *this);
    } else if constexpr (data::is_std_array_v<V>) {
      for (auto& e : v) value(e);
    } else if constexpr (data::is_bounded_string_v<V>) {
      static const char kChars[] =
          "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789 _-./:\"\\{}[],";
      const std::size_t len = rng_() % (V::kCapacity + 1);
      std::string s;
      for (std::size_t i = 0; i < len; ++i) s += kChars[rng_() % (sizeof kChars - 1)];
      v = s;
    } else if constexpr (std::is_same_v<V, bool>) {
      v = rng_() & 1;
    } else if constexpr (std::is_same_v<V, double>) {
      v = random_double();
    } else if constexpr (std::is_same_v<V, float>) {
      v = random_float();
    } else if constexpr (std::is_enum_v<V>) {
      std::underlying_type_t<V> u{};
      value(u);  // the whole range: a wire value the IDL does not name must pass unchanged
      v = static_cast<V>(u);
    } else {
      static_assert(std::is_integral_v<V>);
      // Mostly full range, sometimes the extremes.
      const auto r = rng_();
      if (r % 8 == 0) {
        v = std::numeric_limits<V>::max();
      } else if (r % 8 == 1) {
        v = std::numeric_limits<V>::min();
      } else {
        v = static_cast<V>(rng_());
      }
    }
  }

 private:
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

  std::mt19937_64 rng_;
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

// The values are filled into the plain struct, converted by the generated conversion and
// serialized by fastddsgen's code, so the JSON (from the plain struct) is what the wire carries.
template <typename T>
struct Topic : TopicBase {
  Sample make(Filler& f) override {
    T plain;
    f.value(plain);
    auto m = msg::to_wire(plain);
    typename msg::PubSubTypeOf<decltype(m)>::type ps;
    eprosima::fastrtps::rtps::SerializedPayload_t payload(ps.getSerializedSizeProvider(&m)());
    if (!ps.serialize(&m, &payload)) throw std::runtime_error("serialize failed for " + type);
    Sample s{topic, type, {}, data::to_json(plain)};
    const auto* p = reinterpret_cast<const std::byte*>(payload.data);
    s.payload.assign(p, p + payload.length);
    return s;
  }
};

template <typename T>
std::unique_ptr<TopicBase> topic(const data::Topic<T>& handle) {
  auto t = std::make_unique<Topic<T>>();
  t->topic = handle.name;
  t->type = handle.idl_type();
  return t;
}

}  // namespace

static int run(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUT_DIR\n", argv[0]);
    return 2;
  }
  const std::filesystem::path out = argv[1];
  std::filesystem::create_directories(out);

  namespace tp = ascento::topics;
  std::vector<std::unique_ptr<TopicBase>> topics;
  topics.push_back(topic(tp::kImu));
  topics.push_back(topic(tp::kWheelState));
  topics.push_back(topic(tp::kHipState));
  topics.push_back(topic(tp::kTof));
  topics.push_back(topic(tp::kStateEstimate));
  topics.push_back(topic(tp::kCtrlLqr));
  topics.push_back(topic(tp::kCtrlJump));
  topics.push_back(topic(tp::kActuatorCommand));
  topics.push_back(topic(tp::kSetpoint));
  topics.push_back(topic(tp::kRobotMode));
  topics.push_back(topic(tp::kHeartbeat));
  topics.push_back(topic(tp::kDisturbance));
  topics.push_back(topic(tp::kPath));
  topics.push_back(topic(tp::kGroundTruth));
  topics.push_back(topic(tp::kManeuverStatus));
  topics.push_back(topic(tp::kOperatorCommand));
  topics.push_back(topic(tp::kClock));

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

int main(int argc, char** argv) {
  return ascento::cli::guarded_main("mcap_interop_writer", [&] { return run(argc, argv); });
}
