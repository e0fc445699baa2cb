// The bridge's client messages (components/bridge/src/client_messages.hpp): the Foxglove
// WebSocket protocol's JSON and binary messages a remote client sends, as an operator (token
// given) or an observer, with clientPublish on or off.
// Input: a rights byte, then messages: a kind byte (text or binary), a two-byte length, bytes;
// each message advances the clock by the kind byte's upper bits in milliseconds.
// Invariants: nothing is published unless the bridge allows commands and this client may
// publish; what is published is a command topic's type, decodes, carries no NaN or infinity,
// is stamped by the bridge with this client's source_id; per client channel, at most
// kMaxClientRateHz samples in each of the limiter's one-second windows (so at most twice that
// in any sliding second).
#include <cmath>
#include <cstdint>
#include <deque>
#include <map>
#include <string>

#include "ascento/framework/manifest.hpp"
#include "ascento/record/cdr.hpp"
#include "ascento/record/raw_dds.hpp"
#include "client_messages.hpp"
#include "fuzz_input.hpp"

namespace {

namespace bridge = ascento::bridge;
namespace cdr = ascento::cdr;

constexpr std::uint32_t kSource = 0xC0FFEE;
constexpr std::int64_t kStamp = 987654321;

bool all_finite(const YAML::Node& n) {
  if (n.IsMap()) {
    for (const auto& kv : n)
      if (!all_finite(kv.second)) return false;
  } else if (n.IsSequence()) {
    for (const auto& e : n)
      if (!all_finite(e)) return false;
  } else if (n.IsScalar()) {
    double v = 0;
    if (YAML::convert<double>::decode(n, v) && !std::isfinite(v)) return false;
  }
  return true;
}

struct Host : bridge::ClientHost {
  bridge::ClientRights rights;
  std::int64_t now_ns = 0;
  std::uint32_t channel = 0;                                    // of the message in hand
  std::map<std::uint32_t, std::deque<std::int64_t>> published;  // client channel -> times
  std::map<std::string, std::uint32_t> seq;

  bool has_channel(std::uint32_t id) const override { return id >= 1 && id <= 40; }
  void status(int level, const std::string& message) override {
    ASCENTO_FUZZ_CHECK(level >= 0 && level <= 2 && !message.empty(), "status %d '%s'", level,
                       message.c_str());
  }
  bool publish(const std::string& topic, const ascento::record::RawSample& s) override {
    ASCENTO_FUZZ_CHECK(rights.allow_commands && rights.may_publish,
                       "published on %s without the right to", topic.c_str());
    ASCENTO_FUZZ_CHECK(bridge::kCommandTopics.count(topic) == 1, "published on %s", topic.c_str());
    const auto& info = ascento::fw::TopicManifest::embedded().at(topic);
    const auto& entry = ascento::record::TypeCatalog::embedded().at(info.type);
    ASCENTO_FUZZ_CHECK(s.bytes.size() <= entry.max_payload, "%zu bytes on %s", s.bytes.size(),
                       topic.c_str());
    YAML::Node v;
    try {
      v = cdr::decode(*entry.type, s.bytes);
    } catch (const std::exception& e) {
      ASCENTO_FUZZ_CHECK(false, "published %s does not decode: %s", topic.c_str(), e.what());
    }
    ASCENTO_FUZZ_CHECK(all_finite(v), "published %s holds a non-finite number", topic.c_str());
    const auto h = cdr::read_header(s.bytes);
    ASCENTO_FUZZ_CHECK(h && h->source_id == kSource && h->stamp_ns == kStamp,
                       "published %s not stamped by the bridge", topic.c_str());
    auto& times = published[channel];
    times.push_back(now_ns);
    while (!times.empty() && times.front() <= now_ns - 1'000'000'000) times.pop_front();
    ASCENTO_FUZZ_CHECK(times.size() <= 2 * bridge::kMaxClientRateHz,
                       "%zu samples on client channel %u within a second", times.size(), channel);
    return true;
  }
  std::int64_t stamp_now() override { return kStamp; }
  std::uint32_t next_seq(const std::string& topic) override { return seq[topic]++; }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  ascento::fuzz::Input in(data, size);
  const std::uint8_t r = in.byte();
  Host host;
  host.rights = {(r & 1) != 0, (r & 2) != 0, kSource};
  bridge::ClientMessages messages(ascento::fw::TopicManifest::embedded(), host.rights, host);
  int n = 0;
  while (!in.empty() && n++ < 4096) {
    const std::uint8_t kind = in.byte();
    const std::uint16_t len = in.take<std::uint16_t>() % 4096;
    const std::string bytes = in.bytes(len);
    host.now_ns += 1'000'000LL * (kind >> 1);
    if (kind & 1) {
      messages.on_text(bytes);
    } else {
      const auto* p = reinterpret_cast<const std::uint8_t*>(bytes.data());
      host.channel = bytes.size() >= 5 ? (std::uint32_t{p[1]} | std::uint32_t{p[2]} << 8 |
                                          std::uint32_t{p[3]} << 16 | std::uint32_t{p[4]} << 24)
                                       : 0;
      messages.on_binary(p, bytes.size(), host.now_ns);
    }
  }
  return 0;
}
