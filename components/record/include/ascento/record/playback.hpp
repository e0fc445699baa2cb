// The player's schedule: when a recorded message is due on the wall clock. Pure.
#pragma once

#include <cstdint>
#include <optional>

namespace ascento::record {

// Due time [ns, monotonic] of a message logged at `log_ns`, when the first message played (logged
// at `log0_ns`) went out at `wall0_ns`, playing at `rate` x recorded speed. Every message is paced
// against this absolute schedule, so a stall delays the messages it holds up but shifts none
// after it. nullopt for rate <= 0: as fast as possible, no waiting.
inline std::optional<std::int64_t> playback_due_ns(std::int64_t wall0_ns, std::uint64_t log0_ns,
                                                   std::uint64_t log_ns, double rate) {
  if (!(rate > 0)) return std::nullopt;
  return wall0_ns + static_cast<std::int64_t>(static_cast<double>(log_ns - log0_ns) / rate);
}

}  // namespace ascento::record
