// Writes the seed inputs of the fuzz targets that need the project's encoders to be valid: small
// recordings (every compression, with and without a summary) for `mcap`; a sample of every type
// for `cdr` and `topic_pub`; the flattened IDL of every type for `idl`; IMU bridge and Multiflex
// streams; operation scripts for the CAN drivers (`epos4`, `hips`). The other text seeds are
// copies of the repository's own files (make_seeds.sh).
//   fuzz_make_seeds CORPUS_DIR
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <string>
#include <vector>

#include "ascento/hardware/serial/imu_bridge.hpp"
#include "ascento/hardware/serial/multiflex.hpp"
#include "ascento/mcap/writer.hpp"
#include "ascento/record/cdr.hpp"
#include "ascento/record/raw_dds.hpp"

namespace fs = std::filesystem;

namespace {

// A sample of the type with a header and a few members set (the rest zero).
std::vector<std::byte> sample(const ascento::record::TypeCatalog::Entry& e, std::uint32_t seq) {
  YAML::Node v(YAML::NodeType::Map);
  v["header"]["stamp_ns"] = 1'000'000LL * seq;
  v["header"]["seq"] = seq;
  v["header"]["source_id"] = 7u;
  try {
    return ascento::cdr::encode(*e.type, v);
  } catch (const ascento::cdr::CdrError&) {  // a type without a header
    return ascento::cdr::encode(*e.type, YAML::Node(YAML::NodeType::Map));
  }
}

void write_file(const fs::path& p, const std::vector<std::byte>& b) {
  std::ofstream(p, std::ios::binary)
      .write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

void write_file(const fs::path& p, const std::string& s) {
  std::ofstream(p, std::ios::binary).write(s.data(), static_cast<std::streamsize>(s.size()));
}

// The CAN drivers' operation scripts (fuzz_epos4.cpp, fuzz_hips.cpp): plain cycles, then ops.
class Script {
 public:
  explicit Script(std::uint8_t plain) { b_.push_back(static_cast<char>(plain)); }
  Script& op(std::uint8_t code, std::initializer_list<std::uint8_t> args = {}) {
    b_.push_back(static_cast<char>(code));
    for (auto a : args) b_.push_back(static_cast<char>(a));
    return *this;
  }
  Script& cycles(int n) {
    for (; n > 0; n -= 32) op(1, {static_cast<std::uint8_t>(std::min(n, 32) - 1)});
    return *this;
  }
  // Command op 2 (fuzz_actuator.hpp's layout): modes and every value.
  Script& command(std::uint8_t wheel_mode, double wheel_nm, std::uint8_t hip_mode, double hip_q,
                  double hip_nm) {
    op(2);
    b_.push_back(static_cast<char>(wheel_mode));
    for (double x : {wheel_nm, -wheel_nm, 0.5}) put(x);
    b_.push_back(static_cast<char>(hip_mode));
    b_.push_back(static_cast<char>(hip_mode));
    for (double x : {hip_q, hip_q, 0.0, 0.0, hip_nm, hip_nm, 50.0, 50.0, 1.0, 1.0}) put(x);
    return *this;
  }
  const std::string& bytes() const { return b_; }

 private:
  void put(double x) {
    char c[sizeof x];
    std::memcpy(c, &x, sizeof x);
    b_.append(c, sizeof x);
  }
  std::string b_;
};

void driver_scripts(const fs::path& dir, std::uint8_t fault_op, std::uint8_t frame_id_kind) {
  fs::create_directories(dir);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // Bring-up, torque, a NaN command, 30 ms quiet (watchdog), torque again.
  Script a(255);
  a.cycles(300).command(1, 1.0, 2, 0.8, 5.0).cycles(5).command(1, nan, 2, nan, nan).cycles(30);
  a.command(1, 50.0, 3, 9.0, 100.0).cycles(10);
  write_file(dir / "bring-up-commands.bin", a.bytes());
  // A device fault in operation, then a reset.
  Script b(255);
  b.cycles(300).command(1, 0.5, 2, 0.8, 1.0).cycles(3).op(fault_op, {0, 0x10, 0x23}).cycles(40);
  b.op(5, {0}).cycles(200);
  write_file(dir / "fault-reset.bin", b.bytes());
  // Stray frames on the devices' ids, a silent device, corrupted replies.
  Script c(100);
  c.op(0, {frame_id_kind, 1, 0, 8, 0x43, 0x76, 0x60, 0, 0, 0, 0, 0}).cycles(50);
  c.op(4, {2}).cycles(60).op(4, {0}).op(6, {0xFF, 0x20}).cycles(100);
  write_file(dir / "stray-silent-corrupt.bin", c.bytes());
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_make_seeds CORPUS_DIR\n");
    return 2;
  }
  const fs::path root = argv[1];
  const auto& catalog = ascento::record::TypeCatalog::embedded();
  for (const char* d : {"cdr", "topic_pub", "idl", "mcap", "imu_bridge", "multiflex"})
    fs::create_directories(root / d);
  std::uint16_t index = 0;
  for (const auto& [name, e] : catalog.entries()) {
    // Two bytes choose the type (fuzz_cdr.cpp, fuzz_topic_pub.cpp), then the payload or text.
    const std::string prefix = {static_cast<char>(index & 0xFF), static_cast<char>(index >> 8)};
    const auto s = sample(e, 3);
    std::vector<std::byte> b = {std::byte(index & 0xFF), std::byte(index >> 8)};
    b.insert(b.end(), s.begin(), s.end());
    const std::string id = std::to_string(index);
    write_file(root / "cdr" / ("sample-" + id + ".bin"), b);
    write_file(root / "topic_pub" / ("sample-" + id + ".txt"),
               prefix + ascento::cdr::to_yaml_text(ascento::cdr::decode(*e.type, s)));
    write_file(root / "idl" / ("flattened-" + id + ".idl"), e.flattened);
    ++index;
  }
  {
    namespace serial = ascento::hardware::serial;
    std::string imu, tof;
    for (std::uint32_t i = 0; i < 12; ++i) {
      serial::ImuRaw r;
      r.counter = 100 + i + (i == 7 ? 3 : 0);  // a gap of three samples
      r.gyro = {static_cast<std::int16_t>(i * 40), -200, 17};
      r.accel = {12, -40, 4000};
      r.temperature = 60;
      const auto f = serial::encode_imu_frame(r);
      // Reads of varying size: a length byte, then its bytes (fuzz_imu_bridge.cpp).
      const std::size_t cut = 5 + i % 17;
      imu.push_back(static_cast<char>(cut));
      imu.append(reinterpret_cast<const char*>(f.data()), cut);
      imu.push_back(static_cast<char>(f.size() - cut));
      imu.append(reinterpret_cast<const char*>(f.data() + cut), f.size() - cut);
      if (i == 4) imu += std::string("\x03\x55\x00\xAA", 4);  // three bytes of line noise
      const auto m = serial::encode_multiflex_frame(
          {static_cast<std::uint16_t>(300 + 10 * i), 400, 0, 2500, 20, 800, 900, 1000},
          static_cast<std::uint8_t>(i == 3 ? 0x7F : 0xFF));
      tof.push_back(static_cast<char>(m.size()));
      tof.append(reinterpret_cast<const char*>(m.data()), m.size());
    }
    write_file(root / "imu_bridge" / "stream.bin", imu);
    write_file(root / "multiflex" / "stream.bin", std::string(1, '\xFF') + tof);
    write_file(root / "multiflex" / "front-pair-only.bin", std::string(1, '\x00') + tof);
  }
  {
    // The bridge's client messages (fuzz_bridge_client.cpp): rights, then kind, length, bytes.
    fs::create_directories(root / "bridge_client");
    auto message = [](std::string& out, bool text, std::uint8_t ms, const std::string& b) {
      out.push_back(static_cast<char>((ms << 1) | (text ? 1 : 0)));
      out.push_back(static_cast<char>(b.size() & 0xFF));
      out.push_back(static_cast<char>(b.size() >> 8));
      out += b;
    };
    auto command = [&](const char* type, std::uint32_t channel) {
      const auto s = sample(catalog.at(type), 1);
      std::string b = {1, static_cast<char>(channel), 0, 0, 0};
      b.append(reinterpret_cast<const char*>(s.data()), s.size());
      return b;
    };
    for (const char rights : {'\x03', '\x01', '\x00'}) {
      std::string in(1, rights);
      message(in, true, 0,
              R"({"op":"advertise","channels":[{"id":1,"topic":"operator_command",)"
              R"("encoding":"cdr","schemaName":"ascento::msg::OperatorCommand"},)"
              R"({"id":2,"topic":"rt/jump_params","encoding":"cdr"}]})");
      message(in, true, 1, R"({"op":"subscribe","subscriptions":[{"id":7,"channelId":3}]})");
      for (int i = 0; i < 4; ++i)
        message(in, false, 5, command("ascento::msg::OperatorCommand", 1));
      message(in, false, 5, command("ascento::msg::JumpParams", 2));
      message(in, true, 1, R"({"op":"unsubscribe","subscriptionIds":[7]})");
      message(in, true, 1, R"({"op":"unadvertise","channelIds":[1,2]})");
      write_file(root / "bridge_client" / ("session-rights-" + std::to_string(rights) + ".bin"),
                 in);
    }
  }
  driver_scripts(root / "epos4", 3, 4);  // EMCY-ish stray frames on the SDO reply id
  driver_scripts(root / "hips", 3, 0);
  struct Variant {
    const char* file;
    ascento::mcap::Compression compression;
    std::uint64_t chunk_bytes;
  };
  for (const Variant v : {Variant{"zstd.mcap", ascento::mcap::Compression::kZstd, 1u << 20},
                          Variant{"lz4.mcap", ascento::mcap::Compression::kLz4, 512},
                          Variant{"plain.mcap", ascento::mcap::Compression::kNone, 256}}) {
    ascento::mcap::WriterOptions o;
    o.compression = v.compression;
    o.chunk_size_bytes = v.chunk_bytes;
    ascento::mcap::Writer w(root / "mcap" / v.file, o);
    std::vector<std::uint16_t> channels;
    for (const char* type : {"ascento::msg::Imu", "ascento::msg::ActuatorCommand"}) {
      const auto& e = catalog.at(type);
      const std::uint16_t schema = w.add_schema(e.idl_name, "omgidl", e.flattened);
      channels.push_back(w.add_channel(schema, type, "cdr", {{"qos", "sensor"}}));
    }
    w.add_metadata("run", {{"scenario", "seed"}});
    for (std::uint32_t i = 0; i < 6; ++i) {
      const auto& e = catalog.at(i % 2 ? "ascento::msg::ActuatorCommand" : "ascento::msg::Imu");
      w.write(channels[i % 2], 1'000'000ULL * (6 - i), 1'000'000ULL * i, sample(e, i));
    }
    w.close();
  }
  // A recording cut short by a crash: no summary, no footer.
  {
    std::ifstream in(root / "mcap" / "plain.mcap", std::ios::binary);
    std::vector<char> all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    all.resize(all.size() * 2 / 3);
    std::ofstream(root / "mcap" / "truncated.mcap", std::ios::binary)
        .write(all.data(), static_cast<std::streamsize>(all.size()));
  }
  std::printf("fuzz seeds: %u types, 4 recordings, serial streams, driver scripts in %s\n", index,
              root.c_str());
  return 0;
}
