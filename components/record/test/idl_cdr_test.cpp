// The IDL-driven CDR codec against fastddsgen's generated serialisation, for every message type;
// the IDL parser's errors; topic selection; sequence gaps; the for_each replay API.
#include <gtest/gtest.h>

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>

#include <cmath>
#include <filesystem>
#include <random>
#include <set>

#include "ascento/mcap/writer.hpp"
#include "ascento/msg/idl_util.hpp"
#include "ascento/msg/msg_traits.hpp"
#include "ascento/record/cdr.hpp"
#include "ascento/record/playback.hpp"
#include "ascento/record/raw_dds.hpp"
#include "ascento/record/replay.hpp"
#include "ascento/record/selection.hpp"

namespace ascento::record {
namespace {

using eprosima::fastrtps::rtps::SerializedPayload_t;

template <class T>
std::vector<std::byte> generated_serialize(T& obj) {
  typename msg::PubSubTypeOf<T>::type ts;
  SerializedPayload_t pl(ts.m_typeSize);
  EXPECT_TRUE(ts.serialize(&obj, &pl));
  const auto* p = reinterpret_cast<const std::byte*>(pl.data);
  return {p, p + pl.length};
}

template <class T>
T generated_deserialize(const std::vector<std::byte>& bytes) {
  typename msg::PubSubTypeOf<T>::type ts;
  SerializedPayload_t pl(static_cast<std::uint32_t>(bytes.size()));
  std::memcpy(pl.data, bytes.data(), bytes.size());
  pl.length = static_cast<std::uint32_t>(bytes.size());
  T obj;
  EXPECT_TRUE(ts.deserialize(&pl, &obj));
  return obj;
}

// A random value of every member, within its type's range.
YAML::Node random_value(const idl::Struct& s, std::mt19937_64& rng);

YAML::Node random_element(const idl::Field& f, std::mt19937_64& rng) {
  using idl::Prim;
  auto bits = [&] { return rng(); };
  switch (f.type) {
    case Prim::kBool:
      return YAML::Node((bits() & 1) == 1);
    case Prim::kChar:
      return YAML::Node(std::string(1, static_cast<char>('a' + bits() % 26)));
    case Prim::kOctet:
    case Prim::kUint8:
      return YAML::Node(static_cast<unsigned>(bits() % 256));
    case Prim::kInt8:
      return YAML::Node(static_cast<int>(bits() % 256) - 128);
    case Prim::kInt16:
      return YAML::Node(static_cast<int>(bits() % 65536) - 32768);
    case Prim::kUint16:
      return YAML::Node(static_cast<unsigned>(bits() % 65536));
    case Prim::kInt32:
      return YAML::Node(static_cast<std::int32_t>(bits()));
    case Prim::kUint32:
      return YAML::Node(static_cast<std::uint32_t>(bits()));
    case Prim::kInt64:
      return YAML::Node(static_cast<long long>(bits()));
    case Prim::kUint64:
      return YAML::Node(static_cast<unsigned long long>(bits()));
    case Prim::kFloat:
      return YAML::Node(static_cast<float>(static_cast<std::int32_t>(bits()) / 1024.0f / 3.0f));
    case Prim::kDouble:
      return YAML::Node(static_cast<double>(static_cast<std::int64_t>(bits())) / 7.0e9);
    case Prim::kString: {
      const std::size_t max = f.string_bound ? f.string_bound : 20;
      std::string t(bits() % (max + 1), 'x');
      for (auto& c : t) c = static_cast<char>('a' + bits() % 26);
      return YAML::Node(t);
    }
    case Prim::kStruct:
      return random_value(*f.nested, rng);
  }
  return {};
}

YAML::Node random_value(const idl::Struct& s, std::mt19937_64& rng) {
  YAML::Node out(YAML::NodeType::Map);
  for (const auto& f : s.fields) {
    if (f.dims.empty()) {
      out[f.name] = random_element(f, rng);
    } else {
      if (f.dims.size() != 1)
        throw std::logic_error("multi-dimensional arrays: extend the generator");
      YAML::Node seq(YAML::NodeType::Sequence);
      for (std::uint32_t i = 0; i < f.dims[0]; ++i) seq.push_back(random_element(f, rng));
      out[f.name] = seq;
    }
  }
  return out;
}

// Structural equality with numbers compared by value (text forms may differ: 1e+20 vs 1e20).
void expect_same(const YAML::Node& a, const YAML::Node& b, const std::string& path) {
  ASSERT_EQ(a.Type(), b.Type()) << path;
  if (a.IsMap()) {
    ASSERT_EQ(a.size(), b.size()) << path;
    for (const auto& kv : a) {
      const auto key = kv.first.as<std::string>();
      ASSERT_TRUE(b[key]) << path << "." << key << " missing";
      expect_same(kv.second, b[key], path + "." + key);
    }
  } else if (a.IsSequence()) {
    ASSERT_EQ(a.size(), b.size()) << path;
    for (std::size_t i = 0; i < a.size(); ++i)
      expect_same(a[i], b[i], path + "[" + std::to_string(i) + "]");
  } else {
    const std::string& x = a.Scalar();
    const std::string& y = b.Scalar();
    if (x == y) return;
    double dx = 0, dy = 0;
    ASSERT_TRUE(YAML::convert<double>::decode(a, dx) && YAML::convert<double>::decode(b, dy))
        << path << ": '" << x << "' vs '" << y << "'";
    EXPECT_EQ(dx, dy) << path << ": '" << x << "' vs '" << y << "'";
  }
}

template <class T>
void check_type(std::set<std::string>& covered) {
  const std::string name = msg::PubSubTypeOf<T>::kIdlName;
  SCOPED_TRACE(name);
  covered.insert(name);
  const auto& entry = TypeCatalog::embedded().at(name);
  std::mt19937_64 rng(std::hash<std::string>{}(name));
  for (int trial = 0; trial < 20; ++trial) {
    const YAML::Node value = random_value(*entry.type, rng);
    // Ours -> generated: the generated code reads what we wrote...
    const std::vector<std::byte> ours = cdr::encode(*entry.type, value);
    T obj = generated_deserialize<T>(ours);
    // ... and writes exactly the same bytes back.
    const std::vector<std::byte> theirs = generated_serialize(obj);
    ASSERT_EQ(theirs, ours) << "encoder disagrees with fastddsgen for " << cdr::to_yaml_text(value);
    // Generated -> ours: decoding the generated bytes gives back every member's value.
    expect_same(value, cdr::decode(*entry.type, theirs), name);
    EXPECT_LE(theirs.size(), entry.max_payload);
    // Big endian, as written by Fast CDR, decodes to the same values.
    const std::vector<std::byte> big =
        serialize_payload(obj, eprosima::fastcdr::Cdr::BIG_ENDIANNESS);
    ASSERT_EQ(big[1], std::byte{cdr::kCdrBe});
    expect_same(value, cdr::decode(*entry.type, big), name + " (big endian)");
  }
}

template <class... T>
void check_types(std::set<std::string>& covered) {
  (check_type<T>(covered), ...);
}

TEST(IdlCdr, EveryMessageTypeAgreesWithFastddsgen) {
  std::set<std::string> covered;
  check_types<msg::ActuatorTargets, msg::ActuatorCommand, msg::ControlProposal, msg::Setpoint,
              msg::RobotMode, msg::ManeuverStatus, msg::StateEstimate, msg::Header,
              msg::OperatorCommand, msg::JumpParams, msg::Goal, msg::Path, msg::NavigationStatus,
              msg::MapTile, msg::Imu, msg::WheelState, msg::HipState, msg::Tof, msg::GroundTruth,
              msg::Disturbance, msg::LoopStats, msg::LatencyStats, msg::Heartbeat, msg::Clock>(
      covered);
  // A struct added to the IDL must be added above.
  std::set<std::string> all;
  for (const auto& [name, e] : TypeCatalog::embedded().entries()) all.insert(name);
  EXPECT_EQ(covered, all);
}

TEST(IdlCdr, DecodesGeneratedSamplesFieldByField) {
  const auto& cat = TypeCatalog::embedded();
  msg::Imu imu;
  imu.header().stamp_ns(-123456789012345);
  imu.header().seq(77);
  imu.header().source_id(0xdeadbeef);
  imu.angular_velocity_rad_s({0.25, -1.5e-300, 3.0});
  imu.linear_acceleration_m_s2({9.81, 0, -0.0});
  imu.temperature_c(36.6);
  imu.sample_counter(4000000000u);
  imu.status(msg::IMU_STATUS_SAMPLE_MISSED);
  auto bytes = generated_serialize(imu);
  YAML::Node d = cdr::decode(*cat.at("ascento::msg::Imu").type, bytes);
  EXPECT_EQ(d["header"]["stamp_ns"].as<long long>(), -123456789012345);
  EXPECT_EQ(d["header"]["seq"].as<unsigned>(), 77u);
  EXPECT_EQ(d["header"]["source_id"].as<unsigned>(), 0xdeadbeefu);
  EXPECT_EQ(d["angular_velocity_rad_s"][1].as<double>(), -1.5e-300);
  EXPECT_EQ(d["linear_acceleration_m_s2"][0].as<double>(), 9.81);
  EXPECT_EQ(d["temperature_c"].as<double>(), 36.6);
  EXPECT_EQ(d["sample_counter"].as<unsigned>(), 4000000000u);
  EXPECT_EQ(d["status"].as<unsigned>(), msg::IMU_STATUS_SAMPLE_MISSED);
  const auto h = cdr::read_header(bytes);
  ASSERT_TRUE(h);
  EXPECT_EQ(h->stamp_ns, -123456789012345);
  EXPECT_EQ(h->seq, 77u);
  EXPECT_EQ(h->source_id, 0xdeadbeefu);

  msg::Heartbeat hb;
  hb.name("recorder");
  hb.host(std::string(64, 'h'));
  hb.state(msg::NODE_STATE_ACTIVE);
  hb.idl_hash(0xfedcba9876543210ull);
  hb.loop().overruns(5);
  hb.loop().exec_max_us(12.5);
  d = cdr::decode(*cat.at("ascento::msg::Heartbeat").type, generated_serialize(hb));
  EXPECT_EQ(d["name"].as<std::string>(), "recorder");
  EXPECT_EQ(d["host"].as<std::string>(), std::string(64, 'h'));
  EXPECT_EQ(d["state"].as<unsigned>(), msg::NODE_STATE_ACTIVE);
  EXPECT_EQ(d["idl_hash"].as<unsigned long long>(), 0xfedcba9876543210ull);
  EXPECT_EQ(d["loop"]["overruns"].as<unsigned>(), 5u);
  EXPECT_EQ(d["loop"]["exec_max_us"].as<double>(), 12.5);

  msg::Tof tof;
  tof.distance_m()[7] = 1.25f;
  tof.valid_mask(0x80);
  tof.num_sensors(2);
  d = cdr::decode(*cat.at("ascento::msg::Tof").type, generated_serialize(tof));
  EXPECT_EQ(d["distance_m"].size(), 8u);
  EXPECT_EQ(d["distance_m"][7].as<float>(), 1.25f);
  EXPECT_EQ(d["valid_mask"].as<unsigned>(), 0x80u);
  EXPECT_EQ(d["num_sensors"].as<unsigned>(), 2u);
}

TEST(IdlCdr, EncoderErrorsNameTheMember) {
  const auto& imu = *TypeCatalog::embedded().at("ascento::msg::Imu").type;
  auto error_of = [&](const std::string& yaml) -> std::string {
    try {
      cdr::encode(imu, YAML::Load(yaml));
    } catch (const cdr::CdrError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(error_of("{status: 70000}").find("status"), std::string::npos);
  EXPECT_NE(error_of("{status: -1}").find("status"), std::string::npos);
  EXPECT_NE(error_of("{angular_velocity_rad_s: [1, 2]}").find("angular_velocity_rad_s"),
            std::string::npos);
  EXPECT_NE(error_of("{angular_velocity_rad_s: [1, x, 2]}").find("angular_velocity_rad_s[1]"),
            std::string::npos);
  EXPECT_NE(error_of("{header: {stampns: 1}}").find("header.stampns"), std::string::npos);
  EXPECT_NE(error_of("{temperature: 1}").find("no member 'temperature'"), std::string::npos);
  const auto& hb = *TypeCatalog::embedded().at("ascento::msg::Heartbeat").type;
  EXPECT_THROW(cdr::encode(hb, YAML::Load("{name: " + std::string(65, 'a') + "}")), cdr::CdrError);
  // Missing members are zero.
  const auto bytes = cdr::encode(imu, YAML::Load("{sample_counter: 5}"));
  const auto d = cdr::decode(imu, bytes);
  EXPECT_EQ(d["sample_counter"].as<unsigned>(), 5u);
  EXPECT_EQ(d["temperature_c"].as<double>(), 0.0);
}

TEST(IdlCdr, DecoderRejectsBadPayloads) {
  const auto& imu = *TypeCatalog::embedded().at("ascento::msg::Imu").type;
  auto bytes = cdr::encode(imu, YAML::Load("{}"));
  auto truncated = bytes;
  truncated.resize(bytes.size() - 1);  // cuts into the last member, status (uint16)
  try {
    cdr::decode(imu, truncated);
    FAIL() << "a truncated payload decoded";
  } catch (const cdr::CdrError& e) {
    EXPECT_NE(std::string(e.what()).find("status"), std::string::npos) << e.what();
  }
  auto bad = bytes;
  bad[1] = std::byte{0x07};
  EXPECT_THROW(cdr::decode(imu, bad), cdr::CdrError);
  EXPECT_FALSE(cdr::read_header(bad));
}

TEST(Idl, ParserErrorsGiveLineAndColumn) {
  auto error_of = [](const std::string& text) -> std::string {
    try {
      idl::Schema::parse(text, "t.idl");
    } catch (const idl::IdlError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_EQ(error_of("module m {\n struct S {\n  sequence<double> x;\n };\n};"),
            "t.idl:3:3: type 'sequence' is not supported");
  EXPECT_EQ(error_of("struct S { Foo f; };"),
            "t.idl:1:12: unknown type 'Foo' (structs must be defined before use)");
  EXPECT_EQ(error_of("struct S { double x[N]; };"),
            "t.idl:1:21: array dimension: 'N' is not an integer constant");
  EXPECT_EQ(error_of("@extensibility(APPENDABLE) struct S { double x; };"),
            "t.idl:1:1: @extensibility(APPENDABLE) is not supported (only FINAL)");
  EXPECT_EQ(error_of("struct S { double x };"), "t.idl:1:21: expected ';', got '}'");
  EXPECT_EQ(error_of("union U switch (long) { case 1: long a; };"),
            "t.idl:1:1: unsupported IDL construct 'union' (supported: module, const, struct)");
  // Constants as dimensions, nested scopes, unsigned forms, several declarators.
  const auto s = idl::Schema::parse(
      "module a { const uint8 N = 4; module b { struct In { unsigned long long u; };\n"
      "struct Out { In i[N]; unsigned short s, t; string<5> txt; }; }; };",
      "x.idl");
  const auto& out = s.at("a::b::Out");
  ASSERT_EQ(out.fields.size(), 4u);
  EXPECT_EQ(out.fields[0].nested, s.find("a::b::In"));
  EXPECT_EQ(out.fields[0].dims, std::vector<std::uint32_t>{4});
  EXPECT_EQ(out.fields[2].name, "t");
  EXPECT_EQ(out.fields[3].string_bound, 5u);
  EXPECT_EQ(s.find("a::b::dds_::Out_"), &out);
  EXPECT_EQ(s.constants().at("a::N").int_value, 4);
}

TEST(Selection, IncludeExcludeGlobsAndTelemetry) {
  TopicSelection all;
  EXPECT_TRUE(all.selects("imu", "rt/imu", false));
  EXPECT_FALSE(all.selects("imu", "tm/imu", true));
  TopicSelection s;
  s.include = split_list("imu, ctrl/*");
  s.exclude = {"ctrl/jump"};
  EXPECT_TRUE(s.selects("imu", "rt/imu", false));
  EXPECT_TRUE(s.selects("ctrl/lqr", "rt/ctrl/lqr", false));
  EXPECT_FALSE(s.selects("ctrl/jump", "rt/ctrl/jump", false));
  EXPECT_FALSE(s.selects("wheel_state", "rt/wheel_state", false));
  TopicSelection tm;
  tm.include = {"tm/*"};
  EXPECT_TRUE(tm.selects("imu", "tm/imu", true));
  EXPECT_FALSE(tm.selects("imu", "rt/imu", false));
  TopicSelection with_tm;
  with_tm.telemetry = true;
  EXPECT_TRUE(with_tm.selects("imu", "tm/imu", true));
}

TEST(Selection, SequenceGapsPerWriter) {
  SequenceTracker t;
  EXPECT_EQ(t.observe(0, 1, 0), 0u);
  EXPECT_EQ(t.observe(0, 1, 1), 0u);
  EXPECT_EQ(t.observe(0, 2, 10), 0u);  // another writer, first sample
  EXPECT_EQ(t.observe(0, 1, 5), 3u);
  EXPECT_EQ(t.observe(0, 2, 11), 0u);
  EXPECT_EQ(t.observe(1, 1, 0), 0u);  // same writer id, other channel
  EXPECT_EQ(t.observe(0, 1, 0), 0u);  // restart
  EXPECT_EQ(t.gaps(), 3u);
  EXPECT_EQ(t.gaps_of(0), 3u);
  EXPECT_EQ(t.gaps_of(1), 0u);
  EXPECT_EQ(t.restarts(), 1u);
}

TEST(Replay, ForEachDecodesATopicInLogTimeOrder) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("replay_test_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const auto path = dir / "r.mcap";
  {
    mcap::Writer w(path);
    const auto se_schema =
        w.add_schema("ascento::msg::StateEstimate", "omgidl", msg::flattened_idl("estimate.idl"));
    const auto imu_schema =
        w.add_schema("ascento::msg::Imu", "omgidl", msg::flattened_idl("sensors.idl"));
    const auto se = w.add_channel(se_schema, "rt/state_estimate", "cdr");
    const auto imu = w.add_channel(imu_schema, "rt/imu", "cdr");
    for (int i = 9; i >= 0; --i) {  // written backwards: for_each sorts by log time
      msg::StateEstimate s;
      s.header().stamp_ns(1000 + i);
      s.theta_rad(0.1 * i);
      w.write(se, 1000 + i, 5, generated_serialize(s));
      msg::Imu m;
      w.write(imu, 1000 + i, 5, generated_serialize(m));
    }
  }
  const auto reader = mcap::Reader::open(path);
  std::vector<double> theta;
  const auto n = for_each<msg::StateEstimate>(
      reader, "rt/state_estimate", [&](const msg::StateEstimate& s, const mcap::MessageView& m) {
        EXPECT_EQ(static_cast<std::uint64_t>(s.header().stamp_ns()), m.log_time_ns);
        theta.push_back(s.theta_rad());
      });
  EXPECT_EQ(n, 10u);
  ASSERT_EQ(theta.size(), 10u);
  for (int i = 0; i < 10; ++i) EXPECT_DOUBLE_EQ(theta[i], 0.1 * i);
  EXPECT_THROW(for_each<msg::StateEstimate>(reader, "rt/imu", [](auto&&, auto&&) {}),
               std::invalid_argument);
  std::filesystem::remove_all(dir);
}

}  // namespace
TEST(PlaybackSchedule, PacesEveryMessageAgainstTheFirstOnesWallTime) {
  constexpr std::int64_t kWall0 = 5'000'000'000;
  constexpr std::uint64_t kLog0 = 7'000'000'000;
  // Recorded speed: due exactly as far after the first as it was logged after it.
  EXPECT_EQ(playback_due_ns(kWall0, kLog0, kLog0, 1.0), kWall0);
  EXPECT_EQ(playback_due_ns(kWall0, kLog0, kLog0 + 495'000'000, 1.0), kWall0 + 495'000'000);
  // Twice as fast: half the spacing; a quarter as fast: four times.
  EXPECT_EQ(playback_due_ns(kWall0, kLog0, kLog0 + 495'000'000, 2.0), kWall0 + 247'500'000);
  EXPECT_EQ(playback_due_ns(kWall0, kLog0, kLog0 + 5'000'000, 0.25), kWall0 + 20'000'000);
  // As fast as possible: never waits.
  EXPECT_FALSE(playback_due_ns(kWall0, kLog0, kLog0 + 5'000'000, 0.0).has_value());
  EXPECT_FALSE(playback_due_ns(kWall0, kLog0, kLog0 + 5'000'000, -1.0).has_value());
}

}  // namespace ascento::record
