// One WebSocket client's side of the Foxglove protocol as the bridge speaks it, without sockets
// or DDS: its JSON messages (subscribe, unsubscribe, advertise, unadvertise) checked and kept,
// and every binary clientPublish message checked (channel, size, type, finite numbers, rate)
// and restamped before it is handed to the host to write. Every refusal is a status message to
// the client; nothing malformed is ever handed on.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

#include "ascento/framework/manifest.hpp"
#include "ascento/record/raw_dds.hpp"

namespace ascento::bridge {

// The topics a client may publish on (with --allow-commands and the token only): the
// operator's inputs, which the supervisor arbitrates anyway.
inline const std::set<std::string> kCommandTopics = {"operator_command", "jump_params", "goal"};
// Client publishing: at most this many samples per channel and second.
inline constexpr int kMaxClientRateHz = 100;

// What the messages act on: the bridge's channels, the client's socket, the DDS writers.
class ClientHost {
 public:
  virtual ~ClientHost() = default;
  virtual bool has_channel(std::uint32_t id) const = 0;
  // A status message to this client (level 0 info, 1 warning, 2 error).
  virtual void status(int level, const std::string& message) = 0;
  // Writes a checked, restamped sample on `topic` (one of kCommandTopics); false if it failed.
  virtual bool publish(const std::string& topic, const record::RawSample& sample) = 0;
  // The stamp a client's sample gets (the robot's clock, not the client's).
  virtual std::int64_t stamp_now() = 0;
  // header.seq of the next sample on `topic`'s writer.
  virtual std::uint32_t next_seq(const std::string& topic) = 0;
};

struct ClientRights {
  bool allow_commands = false;  // the bridge runs with --allow-commands
  bool may_publish = false;     // this client gave the token (an operator)
  std::uint32_t source_id = 0;  // header.source_id of everything this client publishes
};

class ClientMessages {
 public:
  ClientMessages(const fw::TopicManifest& manifest, ClientRights rights, ClientHost& host)
      : manifest_(manifest), rights_(rights), host_(host) {}
  // The host's thread (one at a time).
  void on_text(const std::string& text);
  void on_binary(const std::uint8_t* p, std::size_t n, std::int64_t now_ns);
  // Any thread: the subscription of `channel`, if any.
  std::optional<std::uint32_t> subscription_of(std::uint32_t channel) const;
  // Client channels and the samples each dropped over the rate limit (the host logs them).
  std::map<std::uint32_t, std::uint64_t> rate_dropped() const;

 private:
  struct ClientChannel {
    const fw::TopicInfo* info = nullptr;
    const record::TypeCatalog::Entry* entry = nullptr;
    std::int64_t window_start_ns = 0;
    int in_window = 0;
    std::uint64_t rate_dropped = 0;
  };
  void on_subscribe(const nlohmann::json& msg);
  void on_unsubscribe(const nlohmann::json& msg);
  void on_advertise(const nlohmann::json& msg);
  void on_unadvertise(const nlohmann::json& msg);

  const fw::TopicManifest& manifest_;
  const ClientRights rights_;
  ClientHost& host_;
  mutable std::mutex m_;                               // the subscriptions: read by the DDS threads
  std::map<std::uint32_t, std::uint32_t> by_channel_;  // channel -> subscription
  std::map<std::uint32_t, std::uint32_t> by_subscription_;  // subscription -> channel
  std::map<std::uint32_t, ClientChannel> client_channels_;  // the host's thread only
};

}  // namespace ascento::bridge
