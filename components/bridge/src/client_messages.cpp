#include "client_messages.hpp"

#include <cmath>
#include <cstring>
#include <iostream>

#include "ascento/record/cdr.hpp"

namespace ascento::bridge {

namespace {

using json = nlohmann::json;

std::uint32_t get_u32(const std::uint8_t* p) {
  return std::uint32_t{p[0]} | (std::uint32_t{p[1]} << 8) | (std::uint32_t{p[2]} << 16) |
         (std::uint32_t{p[3]} << 24);
}

// The path of the first number of a decoded sample that is NaN or infinite, "" if none (the
// command types carry no strings, so every scalar is a number).
std::string non_finite_field(const YAML::Node& node, const std::string& path) {
  if (node.IsMap()) {
    for (const auto& kv : node) {
      const std::string key = kv.first.as<std::string>();
      if (auto f = non_finite_field(kv.second, path.empty() ? key : path + "." + key); !f.empty())
        return f;
    }
  } else if (node.IsSequence()) {
    for (std::size_t i = 0; i < node.size(); ++i)
      if (auto f = non_finite_field(node[i], path + "[" + std::to_string(i) + "]"); !f.empty())
        return f;
  } else if (node.IsScalar()) {
    double v = 0;
    if (YAML::convert<double>::decode(node, v) && !std::isfinite(v)) return path;
  }
  return "";
}

}  // namespace

void ClientMessages::on_text(const std::string& text) {
  const json msg = json::parse(text, nullptr, false);
  if (msg.is_discarded()) return host_.status(2, "malformed JSON message refused");
  if (!msg.is_object() || !msg.contains("op") || !msg["op"].is_string())
    return host_.status(2, "message refused: not a JSON object with a string 'op'");
  const std::string op = msg["op"];
  try {
    if (op == "subscribe") return on_subscribe(msg);
    if (op == "unsubscribe") return on_unsubscribe(msg);
    if (op == "advertise") return on_advertise(msg);
    if (op == "unadvertise") return on_unadvertise(msg);
  } catch (const json::exception& e) {
    return host_.status(2, op + ": malformed message: " + e.what());
  }
  host_.status(2, "unknown op '" + op + "'");
}

std::optional<std::uint32_t> ClientMessages::subscription_of(std::uint32_t channel) const {
  std::lock_guard<std::mutex> l(m_);
  const auto it = by_channel_.find(channel);
  if (it == by_channel_.end()) return std::nullopt;
  return it->second;
}

std::map<std::uint32_t, std::uint64_t> ClientMessages::rate_dropped() const {
  std::map<std::uint32_t, std::uint64_t> out;
  for (const auto& [id, c] : client_channels_)
    if (c.rate_dropped > 0) out[id] = c.rate_dropped;
  return out;
}

void ClientMessages::on_subscribe(const json& msg) {
  for (const auto& s : msg.at("subscriptions")) {
    const std::uint32_t id = s.at("id").get<std::uint32_t>();
    const std::uint32_t channel = s.at("channelId").get<std::uint32_t>();
    if (!host_.has_channel(channel)) {
      host_.status(2, "subscribe: unknown channel id " + std::to_string(channel));
      continue;
    }
    bool taken = false;
    {
      std::lock_guard<std::mutex> l(m_);
      taken = by_subscription_.count(id) || by_channel_.count(channel);
      if (!taken) {
        by_subscription_[id] = channel;
        by_channel_[channel] = id;
      }
    }
    if (taken) {
      host_.status(2, "subscribe: subscription id " + std::to_string(id) + " or channel " +
                          std::to_string(channel) + " already subscribed");
    }
  }
}

void ClientMessages::on_unsubscribe(const json& msg) {
  for (const auto& j : msg.at("subscriptionIds")) {
    const std::uint32_t id = j.get<std::uint32_t>();
    bool known = false;
    {
      std::lock_guard<std::mutex> l(m_);
      const auto it = by_subscription_.find(id);
      if (it != by_subscription_.end()) {
        known = true;
        by_channel_.erase(it->second);
        by_subscription_.erase(it);
      }
    }
    if (!known) host_.status(2, "unsubscribe: unknown subscription id " + std::to_string(id));
  }
}

void ClientMessages::on_advertise(const json& msg) {
  for (const auto& c : msg.at("channels")) {
    const std::uint32_t id = c.at("id").get<std::uint32_t>();
    const std::string topic = c.at("topic").get<std::string>();
    const std::string encoding = c.value("encoding", "");
    const std::string what = "advertise: channel " + std::to_string(id) + " ('" + topic + "')";
    if (!rights_.may_publish) {
      host_.status(2, what + (rights_.allow_commands
                                  ? " refused: this connection is an observer (connect with "
                                    "?token=T to command)"
                                  : " refused: this bridge does not accept commands "
                                    "(clientPublish is off; start it with --allow-commands "
                                    "--token T)"));
      continue;
    }
    const fw::TopicInfo* info = manifest_.find(topic);
    if (!info) {
      info = manifest_.find_dds(topic);
      if (info && topic != info->dds_name) info = nullptr;  // never the telemetry copy
    }
    if (!info || !kCommandTopics.count(info->name)) {
      std::string allowed;
      for (const auto& t : kCommandTopics) allowed += (allowed.empty() ? "" : ", ") + t;
      host_.status(2, what + " refused: clients may publish on " + allowed + " only");
      continue;
    }
    if (encoding != "cdr") {
      host_.status(2, what + " refused: encoding '" + encoding + "', expected cdr");
      continue;
    }
    if (client_channels_.count(id)) {
      host_.status(2, what + " refused: channel id already advertised");
      continue;
    }
    ClientChannel cc;
    cc.info = info;
    cc.entry = &record::TypeCatalog::embedded().at(info->type);
    client_channels_[id] = cc;
  }
}

void ClientMessages::on_unadvertise(const json& msg) {
  for (const auto& j : msg.at("channelIds")) {
    const std::uint32_t id = j.get<std::uint32_t>();
    const auto it = client_channels_.find(id);
    if (it == client_channels_.end()) {
      host_.status(2, "unadvertise: unknown client channel id " + std::to_string(id));
      continue;
    }
    if (it->second.rate_dropped > 0)
      std::cerr << "ascento bridge: client channel " << id << " on " << it->second.info->name
                << ": " << it->second.rate_dropped << " sample(s) over " << kMaxClientRateHz
                << "/s dropped\n";
    client_channels_.erase(it);
  }
}

void ClientMessages::on_binary(const std::uint8_t* p, std::size_t n, std::int64_t now_ns) {
  if (n < 5)
    return host_.status(2, "binary message of " + std::to_string(n) + " bytes refused: too short");
  if (p[0] != 0x01)
    return host_.status(2, "binary message refused: unknown opcode " + std::to_string(p[0]));
  if (!rights_.allow_commands)
    return host_.status(2, "client message refused: this bridge does not accept commands");
  if (!rights_.may_publish)
    return host_.status(2, "client message refused: this connection may not publish commands");
  const std::uint32_t id = get_u32(p + 1);
  const auto it = client_channels_.find(id);
  if (it == client_channels_.end())
    return host_.status(2,
                        "client message refused: unknown client channel id " + std::to_string(id));
  ClientChannel& cc = it->second;
  const std::size_t size = n - 5;
  const std::string what =
      "client message on channel " + std::to_string(id) + " (" + cc.info->name + ")";
  if (size > cc.entry->max_payload) {
    return host_.status(2, what + " refused: " + std::to_string(size) + " bytes, " +
                               cc.entry->idl_name + " takes at most " +
                               std::to_string(cc.entry->max_payload));
  }
  record::RawSample s;
  s.bytes.resize(size);
  std::memcpy(s.bytes.data(), p + 5, size);
  try {
    const YAML::Node decoded = cdr::decode(*cc.entry->type, s.bytes);
    // Bounded here as well as in the supervisor: a NaN or an infinity is never forwarded.
    if (const std::string field = non_finite_field(decoded, ""); !field.empty())
      return host_.status(2, what + " refused: " + field + " is not a finite number");
  } catch (const cdr::CdrError& e) {
    return host_.status(2, what + " refused: not a " + cc.entry->idl_name + ": " + e.what());
  }
  if (now_ns - cc.window_start_ns >= 1'000'000'000) {
    cc.window_start_ns = now_ns;
    cc.in_window = 0;
  }
  if (++cc.in_window > kMaxClientRateHz) {
    if (cc.rate_dropped++ == 0 || cc.in_window == kMaxClientRateHz + 1)
      host_.status(1, what + ": over " + std::to_string(kMaxClientRateHz) +
                          " samples/s, dropping (" + std::to_string(cc.rate_dropped) + " so far)");
    return;
  }
  // The header is the bridge's (bytes 4..19, in the encapsulation's byte order): stamp_ns, since
  // the stack judges freshness by it and a remote client's clock is not the robot's; seq, one
  // sequence per DDS writer; source_id, this client's.
  const bool little = static_cast<std::uint8_t>(s.bytes[1]) == cdr::kCdrLe;
  auto put = [&](std::size_t at, std::uint64_t v, int bytes) {
    for (int i = 0; i < bytes; ++i) {
      const int shift = little ? 8 * i : 8 * (bytes - 1 - i);
      s.bytes[at + static_cast<std::size_t>(i)] = static_cast<std::byte>((v >> shift) & 0xff);
    }
  };
  put(4, static_cast<std::uint64_t>(host_.stamp_now()), 8);
  put(12, host_.next_seq(cc.info->name), 4);
  put(16, rights_.source_id, 4);
  if (!host_.publish(cc.info->name, s)) host_.status(2, what + ": DDS write failed");
}

}  // namespace ascento::bridge
