// Low battery from the motor controllers' supply readings -> a sit-down request, with hysteresis.
// Pure: readings with their receive stamps in, a flag and a reason out; no clock, no allocation.
// Shared by the wheel (EPOS4 0x2200:01) and hip (status frame) drivers.
//
//   requested:  one channel's readings all below `low_v` for at least `low_time_ns`
//   cleared:    every channel's readings all at or above `clear_v` for at least `clear_time_ns`
// Between the two thresholds nothing changes: the sag of a loaded pack (a jump draws the peak
// current of four motors) neither raises the request nor, once the robot sat down and the pack
// recovered a little at rest, clears it.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>

namespace ascento::hardware {

struct SupplyLimits {
  double low_v = 39.6;                         // request below this [V] (0: never)
  std::int64_t low_time_ns = 2'000'000'000;    // ... continuously for this long
  double clear_v = 45.6;                       // clear at or above this [V], > low_v
  std::int64_t clear_time_ns = 5'000'000'000;  // ... on every channel for this long
};

// What is wrong with `l` ("" if nothing): for the drivers' validate().
inline const char* supply_limits_error(const SupplyLimits& l) noexcept {
  if (!std::isfinite(l.low_v) || l.low_v < 0) return "low_voltage_v must be >= 0";
  if (!std::isfinite(l.clear_v) || !(l.clear_v > l.low_v))
    return "low_voltage_clear_v must exceed low_voltage_v (hysteresis)";
  if (l.low_time_ns < 0 || l.clear_time_ns < 0) return "low-voltage times must be >= 0";
  return "";
}

class SupplyMonitor {
 public:
  static constexpr int kChannels = 2;
  static constexpr std::size_t kReasonSize = 64;  // Heartbeat.request_reason is string<64>

  // `what` names the supply in the reason ("wheel", "hip"); `channel` the two channels.
  SupplyMonitor(const SupplyLimits& limits, const char* what,
                std::array<const char*, kChannels> channel = {"left", "right"}) noexcept
      : limits_(limits), what_(what), channel_(channel) {}

  // One reading of channel `i`, received at `stamp_ns`. Non-finite readings are ignored.
  // Returns true if requested() changed.
  bool add(int i, double volts, std::int64_t stamp_ns) noexcept {
    if (i < 0 || i >= kChannels || !std::isfinite(volts)) return false;
    Channel& c = ch_[i];
    if (volts < limits_.low_v) {
      c.above_since = -1;
      if (c.below_since < 0) c.below_since = stamp_ns;
      if (!requested_ && stamp_ns - c.below_since >= limits_.low_time_ns) {
        requested_ = true;
        std::snprintf(reason_, sizeof reason_, "%s supply %.1f V below %.1f V for %.1f s (%s)",
                      what_, volts, limits_.low_v, 1e-9 * (stamp_ns - c.below_since), channel_[i]);
        return true;
      }
      return false;
    }
    c.below_since = -1;
    if (volts >= limits_.clear_v) {
      if (c.above_since < 0) c.above_since = stamp_ns;
    } else {
      c.above_since = -1;
    }
    if (!requested_) return false;
    for (const Channel& o : ch_) {
      if (o.above_since < 0 || stamp_ns - o.above_since < limits_.clear_time_ns) return false;
    }
    requested_ = false;
    reason_[0] = '\0';
    return true;
  }

  bool requested() const noexcept { return requested_; }
  // Why it is requested, e.g. "wheel supply 38.9 V below 39.6 V for 2.0 s (right)"; "" if not.
  const char* reason() const noexcept { return reason_; }
  const SupplyLimits& limits() const noexcept { return limits_; }

 private:
  struct Channel {
    std::int64_t below_since = -1;  // first stamp of the current run below low_v
    std::int64_t above_since = -1;  // first stamp of the current run at or above clear_v
  };
  SupplyLimits limits_;
  const char* what_;
  std::array<const char*, kChannels> channel_;
  std::array<Channel, kChannels> ch_{};
  bool requested_ = false;
  char reason_[kReasonSize] = "";
};

}  // namespace ascento::hardware
