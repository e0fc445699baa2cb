// The generated message layer against the IDL: every plain struct, filled through its field
// visitor, converted to the fastddsgen type and serialized by Fast DDS, decodes with the project's
// IDL-driven CDR decoder (an independent reading of the IDL text) to exactly the values set, member
// for member in IDL order; converting back gives the same struct. Constant groups keep unknown
// values, names round-trip, and the topic handles match the manifest.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <tuple>
#include <type_traits>

#include "ascento/data/all.hpp"
#include "ascento/idl/parser.hpp"
#include "ascento/msg/convert.hpp"
#include "ascento/msg/idl_util.hpp"
#include "ascento/msg/msg_traits.hpp"
#include "ascento/record/cdr.hpp"
#include "ascento/topics.hpp"

namespace ascento {
namespace {

// Sets every leaf to a value of its own (a running counter), so a member copied into the wrong
// wire member, or not copied at all, shows.
struct Filler {
  int k = 0;
  template <class V>
  void operator()(const data::FieldInfo&, V& v) {
    leaf(v);
  }
  template <class V>
  void leaf(V& v) {
    ++k;
    if constexpr (data::Message<V>) {
      data::for_each_field(v, *this);
    } else if constexpr (data::is_std_array_v<V>) {
      for (auto& e : v) leaf(e);
    } else if constexpr (data::is_bounded_string_v<V>) {
      v = "s" + std::to_string(k);
    } else if constexpr (std::is_same_v<V, bool>) {
      v = (k % 2) == 1;
    } else if constexpr (std::is_enum_v<V>) {
      v = static_cast<V>(k % 100);  // mostly values the IDL does not name: they must survive
    } else if constexpr (std::is_floating_point_v<V>) {
      v = static_cast<V>(k) + static_cast<V>(0.25);
    } else {
      v = static_cast<V>(k % 120);
    }
  }
};

// Compares a plain struct with its decoded YAML, member by member in IDL order.
struct Checker {
  YAML::Node node;
  std::string path;
  template <class V>
  void operator()(const data::FieldInfo& f, const V& v) {
    ASSERT_TRUE(node[std::string(f.name)]) << path << f.name << " missing from the wire";
    check(node[std::string(f.name)], v, path + std::string(f.name));
  }
  template <class V>
  static void check(const YAML::Node& n, const V& v, const std::string& where) {
    if constexpr (data::Message<V>) {
      Checker inner{n, where + "."};
      data::for_each_field(v, inner);
      EXPECT_EQ(n.size(), std::tuple_size_v<decltype(data::MessageTraits<V>::kFields)>) << where;
    } else if constexpr (data::is_std_array_v<V>) {
      ASSERT_TRUE(n.IsSequence()) << where;
      ASSERT_EQ(n.size(), v.size()) << where;
      for (std::size_t i = 0; i < v.size(); ++i) {
        check(n[i], v[i], where + "[" + std::to_string(i) + "]");
      }
    } else if constexpr (data::is_bounded_string_v<V>) {
      EXPECT_EQ(n.as<std::string>(), v.view()) << where;
    } else if constexpr (std::is_same_v<V, bool>) {
      EXPECT_EQ(n.as<bool>(), v) << where;
    } else if constexpr (std::is_enum_v<V>) {
      EXPECT_EQ(n.as<long long>(), static_cast<long long>(data::to_underlying(v))) << where;
    } else if constexpr (std::is_floating_point_v<V>) {
      EXPECT_EQ(n.as<double>(), static_cast<double>(v)) << where;
    } else {
      EXPECT_EQ(n.as<long long>(), static_cast<long long>(v)) << where;
    }
  }
};

template <class T>
void round_trip() {
  using Wire = typename msg::WireOf<T>::type;
  T plain;
  Filler fill;
  data::for_each_field(plain, fill);

  Wire wire;
  msg::to_wire(plain, wire);
  typename msg::PubSubTypeOf<Wire>::type type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&wire)());
  ASSERT_TRUE(type.serialize(&wire, &payload)) << data::MessageTraits<T>::kIdlName;

  const std::string file(data::MessageTraits<T>::kIdlFile);
  const auto schema = idl::Schema::parse(msg::flattened_idl(file), file);
  const auto& s = schema.at(data::MessageTraits<T>::kIdlName);
  ASSERT_EQ(s.fields.size(), data::MessageTraits<T>::kFields.size());
  for (std::size_t i = 0; i < s.fields.size(); ++i) {
    EXPECT_EQ(s.fields[i].name, data::MessageTraits<T>::kFields[i].name);
  }
  const YAML::Node decoded = cdr::decode(
      s,
      std::span<const std::byte>(reinterpret_cast<const std::byte*>(payload.data), payload.length));
  Checker check{decoded, std::string(data::MessageTraits<T>::kIdlName) + ": "};
  data::for_each_field(plain, check);

  T back;
  msg::from_wire(wire, back);
  EXPECT_TRUE(back == plain) << data::MessageTraits<T>::kIdlName;
}

TEST(MessageLayer, EveryStructRoundTripsThroughTheWireMemberForMember) {
  static_assert(std::tuple_size_v<data::AllMessages> >= 20);
  std::apply([](auto... t) { (round_trip<decltype(t)>(), ...); }, data::AllMessages{});
}

TEST(MessageLayer, ConstantGroupsKeepTheIdlValuesAndNames) {
  static_assert(static_cast<int>(data::Mode::kBalancing) == 3);
  static_assert(data::HipMode::kDamping == static_cast<data::HipMode>(4));
  static_assert(data::ImuStatus::kSampleMissed == 4);  // bits: plain constants
  static_assert(data::EstimateCov::kGamma == 7);       // indices: plain constants
  static_assert(data::JumpPhase::kFlight == 4);        // controller-specific phases
  static_assert(std::is_same_v<decltype(data::RobotMode::mode), data::Mode>);
  static_assert(std::is_same_v<decltype(data::Disturbance::kind), data::DisturbanceKind>);
  static_assert(std::is_same_v<decltype(data::Imu::status), std::uint16_t>);
  static_assert(data::kTofMaxSensors == 8);

  EXPECT_EQ(data::to_string(data::Mode::kSafeStop), "safe_stop");
  data::Mode m = data::Mode::kStartup;
  EXPECT_TRUE(data::from_string("sitting_down", m));
  EXPECT_EQ(m, data::Mode::kSittingDown);
  EXPECT_FALSE(data::from_string("SITTING_DOWN", m));
  EXPECT_EQ(m, data::Mode::kSittingDown);
  for (auto v : data::EnumTraits<data::Reason>::kValues) {
    data::Reason r{};
    ASSERT_TRUE(data::from_string(data::to_string(v), r)) << data::to_string(v);
    EXPECT_EQ(r, v);
  }
  EXPECT_EQ(data::JumpPhase::name(data::JumpPhase::kExtract), "extract");
  EXPECT_EQ(data::JumpPhase::name(200), "");

  // An unknown value crosses the wire unchanged, for the reader to refuse.
  data::ControlProposal p;
  p.controller = static_cast<data::Controller>(42);
  EXPECT_FALSE(data::is_known(p.controller));
  EXPECT_TRUE(data::is_known(data::Controller::kJump));
  EXPECT_EQ(data::to_string(p.controller), "");
  const auto w = msg::to_wire(p);
  EXPECT_EQ(w.controller(), 42);
  EXPECT_EQ(msg::from_wire(w).controller, p.controller);
}

TEST(MessageLayer, BoundedStringsKeepTheirBound) {
  data::RobotMode m;
  m.detail = std::string(200, 'x');
  EXPECT_EQ(m.detail.size(), 96u);
  EXPECT_EQ(msg::to_wire(m).detail().size(), 96u);
  m.detail = "tilt limit";
  EXPECT_EQ(msg::from_wire(msg::to_wire(m)).detail, "tilt limit");
}

TEST(MessageLayer, TopicHandlesCarryTheManifestsTypes) {
  static_assert(std::is_same_v<decltype(topics::kCtrlJump)::Type, data::ControlProposal>);
  static_assert(topics::kCtrlJump.name == "ctrl/jump");
  EXPECT_EQ(topics::kImu.idl_type(), "ascento::msg::Imu");
  ASSERT_GE(topics::kAll.size(), 20u);
  EXPECT_EQ(topics::kAll[0].name, topics::kImu.name);
}

// ---- the parser's documentation comments, which the generator's groups and enums rest on ----

TEST(IdlParser, KeepsTheCommentsOfMembersConstantsAndStructs) {
  const auto s = idl::Schema::parse(R"(module m {
  // Colours.
  const uint8 COLOR_RED = 0;   // warm
  const uint8 COLOR_BLUE = 1;

  // A paint pot.
  // Two lines.
  @extensibility(FINAL)
  struct Pot {
    uint8 color;           // COLOR_*
    double a[2], b;        // [m]
    /* skipped */ double c;
  };
};
)",
                                    "t.idl");
  const auto& order = s.constants_in_order();
  ASSERT_EQ(order.size(), 2u);
  EXPECT_EQ(order[0]->name, "m::COLOR_RED");
  EXPECT_EQ(order[0]->doc, "Colours.");
  EXPECT_EQ(order[0]->comment, "warm");
  EXPECT_EQ(order[0]->line, 3);
  EXPECT_EQ(order[1]->line, 4);
  EXPECT_EQ(order[1]->source, "t.idl");
  const auto& pot = s.at("m::Pot");
  EXPECT_EQ(pot.doc, "A paint pot.\nTwo lines.");
  EXPECT_EQ(pot.source, "t.idl");
  EXPECT_EQ(pot.fields[0].comment, "COLOR_*");
  EXPECT_EQ(pot.fields[1].comment, "[m]");
  EXPECT_EQ(pot.fields[2].comment, "[m]");
  EXPECT_EQ(pot.fields[3].comment, "");
}

TEST(IdlParser, ParsesSeveralFilesIntoOneSchema) {
  const auto s =
      idl::Schema::parse_files({{"h.idl", "module m { struct H { int64 t; }; };"},
                                {"x.idl", "#include \"h.idl\"\nmodule m { struct X { H h; }; };"}});
  EXPECT_EQ(s.at("m::H").source, "h.idl");
  EXPECT_EQ(s.at("m::X").source, "x.idl");
  EXPECT_EQ(s.at("m::X").fields[0].nested, &s.at("m::H"));
  EXPECT_THROW(idl::Schema::parse_files({{"x.idl", "module m { struct X { H h; }; };"}}),
               idl::IdlError);
}

// ---- the generator's refusals ----

struct Run {
  int status = 0;
  std::string err;
};

Run run_generator(const std::string& idl_text, const std::string& manifest_text) {
  namespace fs = std::filesystem;
  const fs::path dir =
      fs::temp_directory_path() / ("msggen_test_" + std::to_string(::getpid()) + "_" +
                                   ::testing::UnitTest::GetInstance()->current_test_info()->name());
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "a.idl") << idl_text;
  std::ofstream(dir / "topics.yaml") << manifest_text;
  const std::string cmd = std::string(ASCENTO_MSGGEN) + " --manifest " +
                          (dir / "topics.yaml").string() + " --data-out " + (dir / "d").string() +
                          " --wire-out " + (dir / "w").string() + " " + (dir / "a.idl").string() +
                          " 2>" + (dir / "err").string();
  Run r;
  r.status = std::system(cmd.c_str());
  std::ifstream in(dir / "err");
  r.err.assign(std::istreambuf_iterator<char>(in), {});
  r.err += fs::exists(dir / "d") ? "[wrote output]" : "";
  fs::remove_all(dir);
  return r;
}

constexpr const char* kGoodIdl = R"(module ascento { module msg {
  const uint8 COLOR_RED = 0;
  const uint8 COLOR_BLUE = 1;
  @extensibility(FINAL)
  struct Paint {
    uint8 color;    // COLOR_*
  };
}; };
)";

TEST(MessageGenerator, AcceptsAGoodFile) {
  const auto r = run_generator(
      kGoodIdl, "manifest:\n  topics:\n    - {name: paint, type: ascento::msg::Paint}\n");
  EXPECT_EQ(r.status, 0) << r.err;
}

TEST(MessageGenerator, RefusesAdjacentConstantsWithoutACommonPrefix) {
  const auto r = run_generator(R"(module ascento { module msg {
  const uint8 RED = 0;
  const uint8 BLUE = 1;
}; };
)",
                               "manifest:\n  topics: []\n");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("a.idl:2: constants on lines 2-3 share no prefix"), std::string::npos)
      << r.err;
  EXPECT_EQ(r.err.find("[wrote output]"), std::string::npos);
}

TEST(MessageGenerator, RefusesATopicWhoseTypeIsNotInTheIdl) {
  const auto r = run_generator(
      kGoodIdl, "manifest:\n  topics:\n    - {name: paint, type: ascento::msg::Brush}\n");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("topics.yaml:3: topic paint: type ascento::msg::Brush is not an IDL struct"),
            std::string::npos)
      << r.err;
}

TEST(MessageGenerator, RefusesAnIdlSyntaxError) {
  const auto r = run_generator("module ascento { module msg { struct X { double; }; }; };\n",
                               "manifest:\n  topics: []\n");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("a.idl:1:"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace ascento
