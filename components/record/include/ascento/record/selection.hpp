// What the recorder records and what it lost: topic selection by name or glob pattern, and the
// per-writer sequence-gap count. Pure: no DDS, no threads, no clock.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace ascento::record {

// Selects topics by manifest name ("imu", "ctrl/lqr") or DDS name ("rt/imu", "tm/imu").
// Patterns are shell globs (fnmatch: `*`, `?`, `[...]`; `*` also matches '/', so "ctrl/*" and
// "*" both work). An empty include list means every topic. Exclude wins over include. The
// telemetry copies (tm/...) are left out unless `telemetry` is set or a pattern names them by
// their DDS name.
struct TopicSelection {
  std::vector<std::string> include;
  std::vector<std::string> exclude;
  bool telemetry = false;

  // `name` the manifest name, `dds_name` the wire name, `is_telemetry` for a tm/ copy.
  bool selects(const std::string& name, const std::string& dds_name, bool is_telemetry) const;
};

// Splits "a,b, c" into {"a", "b", "c"} (empty items dropped).
std::vector<std::string> split_list(const std::string& text);

// Counts samples missing between consecutive header.seq values of each writer of a channel:
// `writer` identifies the DDS writer (the recorder passes a hash of its GUID), not the header's
// source_id, which any participant can write: two writers with one source_id (a second operator
// tool, a forged header) each keep their own sequence. A seq lower than or equal to the last one
// is a writer restart (or a duplicate): counted in `restarts`, not as loss.
class SequenceTracker {
 public:
  // Returns the number of samples missing just before this one (0 in order).
  std::uint64_t observe(std::uint32_t channel, std::uint64_t writer, std::uint32_t seq);
  std::uint64_t gaps() const { return gaps_; }
  std::uint64_t restarts() const { return restarts_; }
  std::uint64_t gaps_of(std::uint32_t channel) const;
  std::size_t writers() const { return last_.size(); }

 private:
  std::map<std::pair<std::uint32_t, std::uint64_t>, std::uint32_t> last_;
  std::map<std::uint32_t, std::uint64_t> gaps_by_channel_;
  std::uint64_t gaps_ = 0;
  std::uint64_t restarts_ = 0;
};

}  // namespace ascento::record
