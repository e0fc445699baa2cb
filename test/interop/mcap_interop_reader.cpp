// Reads the files the MCAP ecosystem's TypeScript writer produced (write_mcap.js) with the
// project's reader, through the summary and by linear scan, and requires exactly the messages of
// the reference file this project wrote (interop_none.mcap): same topics, schemas, sequence
// numbers, times and payload bytes, no problem reported, the Metadata record found.
// Usage: mcap_interop_reader DATA_DIR. Exit status 0 only if everything matches.
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "ascento/mcap/reader.hpp"

namespace {

struct Msg {
  std::string topic, schema_name, schema_encoding, message_encoding;
  std::vector<std::byte> schema_data;
  std::uint32_t sequence;
  std::uint64_t log, pub;
  std::vector<std::byte> data;
  bool operator==(const Msg&) const = default;
};

std::vector<Msg> read_all(const ascento::mcap::Reader& r) {
  std::vector<Msg> out;
  auto it = r.messages();
  while (const auto* v = it.next()) {
    Msg m{v->channel->topic,
          "",
          "",
          v->channel->message_encoding,
          {},
          v->sequence,
          v->log_time_ns,
          v->publish_time_ns,
          {v->data.begin(), v->data.end()}};
    if (v->schema) {
      m.schema_name = v->schema->name;
      m.schema_encoding = v->schema->encoding;
      m.schema_data = v->schema->data;
    }
    out.push_back(std::move(m));
  }
  return out;
}

int failures = 0;
void fail(const std::string& what) {
  std::fprintf(stderr, "FAIL %s\n", what.c_str());
  ++failures;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s DATA_DIR\n", argv[0]);
    return 2;
  }
  const std::filesystem::path dir = argv[1];
  const auto reference = read_all(ascento::mcap::Reader::open(dir / "interop_none.mcap"));
  if (reference.empty()) fail("interop_none.mcap holds no messages");
  for (const char* name : {"ts_chunked.mcap", "ts_zstd.mcap", "ts_unchunked.mcap"}) {
    for (const bool use_summary : {true, false}) {
      const std::string label = std::string(name) + (use_summary ? " (summary)" : " (linear scan)");
      const auto r = ascento::mcap::Reader::open(dir / name, {use_summary});
      const auto got = read_all(r);
      for (const auto& p : r.problems()) fail(label + ": " + to_string(p));
      if (got.size() != reference.size()) {
        fail(label + ": " + std::to_string(got.size()) + " messages, expected " +
             std::to_string(reference.size()));
      }
      int shown = 0;
      for (std::size_t i = 0; i < std::min(got.size(), reference.size()); ++i) {
        if (!(got[i] == reference[i]) && shown++ < 5) {
          fail(label + ": message " + std::to_string(i) + " (" + reference[i].topic +
               ") differs from the reference");
        }
      }
      const auto info = r.info();
      if (info.message_count != reference.size()) {
        fail(label + ": info() counts " + std::to_string(info.message_count) + " messages");
      }
      if (info.library != "@mcap/core interop") fail(label + ": header library " + info.library);
      bool metadata = false;
      for (const auto& m : r.metadata()) {
        metadata |= m.name == "interop" && m.metadata.count("writer") &&
                    m.metadata.at("writer") == "@mcap/core";
      }
      if (!metadata) fail(label + ": Metadata record 'interop' not found");
    }
  }
  if (failures) {
    std::fprintf(stderr, "%d failure(s)\n", failures);
    return 1;
  }
  std::printf(
      "OK: 3 files written by @mcap/core read back (summary and linear) with %zu messages "
      "each, identical to the reference\n",
      reference.size());
  return 0;
}
