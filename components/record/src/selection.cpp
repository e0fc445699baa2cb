#include "ascento/record/selection.hpp"

#include <fnmatch.h>

namespace ascento::record {
namespace {
bool matches(const std::string& pattern, const std::string& text) {
  return fnmatch(pattern.c_str(), text.c_str(), 0) == 0;
}
}  // namespace

bool TopicSelection::selects(const std::string& name, const std::string& dds_name,
                             bool is_telemetry) const {
  for (const auto& p : exclude) {
    if (matches(p, dds_name) || (!is_telemetry && matches(p, name))) return false;
  }
  if (is_telemetry && !telemetry) {
    // Only an explicit pattern on the wire name ("tm/imu", "tm/*") brings a copy in.
    for (const auto& p : include) {
      if (p.rfind("tm/", 0) == 0 && matches(p, dds_name)) return true;
    }
    return false;
  }
  if (include.empty()) return true;
  for (const auto& p : include) {
    if (matches(p, dds_name) || matches(p, name)) return true;
  }
  return false;
}

std::vector<std::string> split_list(const std::string& text) {
  std::vector<std::string> out;
  std::string item;
  auto flush = [&] {
    const auto b = item.find_first_not_of(" \t");
    const auto e = item.find_last_not_of(" \t");
    if (b != std::string::npos) out.push_back(item.substr(b, e - b + 1));
    item.clear();
  };
  for (char c : text) {
    if (c == ',') {
      flush();
    } else {
      item += c;
    }
  }
  flush();
  return out;
}

std::uint64_t SequenceTracker::observe(std::uint32_t channel, std::uint64_t writer,
                                       std::uint32_t seq) {
  const auto key = std::make_pair(channel, writer);
  auto it = last_.find(key);
  if (it == last_.end()) {
    last_.emplace(key, seq);
    return 0;
  }
  const std::uint32_t last = it->second;
  it->second = seq;
  if (seq <= last) {
    ++restarts_;
    return 0;
  }
  const std::uint64_t missing = static_cast<std::uint64_t>(seq - last - 1);
  gaps_ += missing;
  gaps_by_channel_[channel] += missing;
  return missing;
}

std::uint64_t SequenceTracker::gaps_of(std::uint32_t channel) const {
  auto it = gaps_by_channel_.find(channel);
  return it == gaps_by_channel_.end() ? 0 : it->second;
}

}  // namespace ascento::record
