// Prints a recording's messages as the C++ side reads them, for check_mcap.js to compare with
// what the MCAP ecosystem's TypeScript reader decodes from the same file.
// Usage: mcap_interop_dump IN.mcap OUT_DIR [NAME]
// Reads IN with the project's reader, deserialises every payload with the generated message
// types (fastddsgen's code, what DDS uses), copies IN to OUT_DIR/NAME (default: IN's file name)
// and writes OUT_DIR/expected.json: {files, compression, match: "topic_sequence", filter_topic,
// messages: [{topic, schema, sequence, log_time, publish_time, size, value}]}, values printed as
// mcap_interop_writer prints them (doubles and floats to 17 digits, 64-bit integers as strings).
// Exit status 1 (naming the message) for a damaged file, a schema without a generated type, a
// payload that does not deserialise or a non-finite value (JSON has none).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <stdexcept>
#include <string>
#include <tuple>
#include <type_traits>

#include "ascento/data/all.hpp"
#include "ascento/data/json.hpp"
#include "ascento/mcap/reader.hpp"
#include "ascento/msg/convert.hpp"
#include "ascento/record/replay.hpp"

namespace {

namespace data = ascento::data;
namespace msg = ascento::msg;

using Dump = std::function<std::string(std::span<const std::byte>, const std::string& where)>;

// Deserialised with the generated (fastddsgen) type, converted to the plain struct, printed
// through the generated field visitor.
template <class T>
Dump dumper() {
  return [](std::span<const std::byte> payload, const std::string& where) {
    typename msg::WireOf<T>::type m;
    ascento::record::deserialize_payload(payload, m, where);
    return data::to_json(msg::from_wire(m));
  };
}

// Every type of the IDL, by its IDL name.
const std::map<std::string, Dump>& dumpers() {
  static const std::map<std::string, Dump> m = [] {
    std::map<std::string, Dump> out;
    std::apply(
        [&](auto... t) {
          ((out[std::string(data::MessageTraits<decltype(t)>::kIdlName)] = dumper<decltype(t)>()),
           ...);
        },
        data::AllMessages{});
    return out;
  }();
  return m;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3 && argc != 4) {
    std::fprintf(stderr, "usage: %s IN.mcap OUT_DIR [NAME]\n", argv[0]);
    return 2;
  }
  const std::filesystem::path in = argv[1], out = argv[2];
  const std::string name = argc == 4 ? argv[3] : in.filename().string();
  try {
    const auto reader = ascento::mcap::Reader::open(in);
    const auto info = reader.info();
    if (info.chunks_by_compression.size() != 1) {
      throw std::runtime_error(in.string() + ": expected one chunk compression, found " +
                               std::to_string(info.chunks_by_compression.size()));
    }
    const std::string compression = info.chunks_by_compression.begin()->first;
    std::string messages;
    std::size_t n = 0;
    std::map<std::string, std::size_t> per_topic;
    auto it = reader.messages();
    while (const auto* m = it.next()) {
      const std::string where = in.string() + ": " + m->channel->topic + " message at log time " +
                                std::to_string(m->log_time_ns);
      if (!m->schema) throw std::runtime_error(where + ": no schema");
      const auto d = dumpers().find(m->schema->name);
      if (d == dumpers().end()) {
        throw std::runtime_error(where + ": no generated type for schema " + m->schema->name);
      }
      std::string value;
      try {
        value = d->second(m->data, where);
      } catch (const std::runtime_error& e) {
        throw std::runtime_error(where + ": " + e.what());
      }
      messages += (n++ ? ",\n" : "");
      messages += "{\"topic\":\"" + m->channel->topic + "\",\"schema\":\"" + m->schema->name +
                  "\",\"sequence\":" + std::to_string(m->sequence) + ",\"log_time\":\"" +
                  std::to_string(m->log_time_ns) + "\",\"publish_time\":\"" +
                  std::to_string(m->publish_time_ns) +
                  "\",\"size\":" + std::to_string(m->data.size()) + ",\"value\":" + value + "}";
      ++per_topic[m->channel->topic];
    }
    if (!reader.problems().empty()) {
      std::string s = in.string() + ": damaged:";
      for (const auto& p : reader.problems()) s += " " + ascento::mcap::to_string(p) + ";";
      throw std::runtime_error(s);
    }
    if (n == 0) throw std::runtime_error(in.string() + ": no messages");
    std::filesystem::create_directories(out);
    std::filesystem::copy_file(in, out / name, std::filesystem::copy_options::overwrite_existing);
    // A topic filter the TypeScript side checks through the message indexes: the first topic.
    std::ofstream js(out / "expected.json");
    js << "{\"files\":[\"" << name << "\"],\"compression\":{\"" << name << "\":\"" << compression
       << "\"},\"match\":\"topic_sequence\",\"filter_topic\":\"" << per_topic.begin()->first
       << "\",\"messages\":[\n"
       << messages << "\n]}\n";
    if (!js) throw std::runtime_error("writing " + (out / "expected.json").string() + " failed");
    std::printf("%s: %zu messages on %zu topics (chunks: %s) -> %s\n", in.c_str(), n,
                per_topic.size(), compression.empty() ? "uncompressed" : compression.c_str(),
                (out / "expected.json").c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mcap_interop_dump: %s\n", e.what());
    return 1;
  }
  return 0;
}
