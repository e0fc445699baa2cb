// Time sources. No control logic reads the wall clock (ARCHITECTURE.md, "Time and the lockstep
// simulation"): work is stamped with the stamp of the input that triggered it. Where a node needs
// "now" (heartbeats, timeouts in real time), it asks a Clock, which follows either the steady
// clock or the simulator's `clock` topic.
#pragma once

#include <atomic>
#include <cstdint>

namespace ascento::fw {

class Clock {
 public:
  virtual ~Clock() = default;
  // Current time [ns]: CLOCK_MONOTONIC for the steady clock, sim time for the sim clock.
  virtual std::int64_t now_ns() const = 0;
  // True when time follows the simulator (or a player) instead of the machine.
  virtual bool is_sim_time() const = 0;
};

// CLOCK_MONOTONIC, the time base the hardware drivers stamp samples with.
class SteadyClock final : public Clock {
 public:
  std::int64_t now_ns() const override;
  bool is_sim_time() const override { return false; }
};

// Follows the `clock` topic: `update()` is called with every received stamp. Time never goes
// backwards: an older stamp is ignored and counted (a replay restarting is a new clock).
class SimClock final : public Clock {
 public:
  std::int64_t now_ns() const override { return now_.load(std::memory_order_acquire); }
  bool is_sim_time() const override { return true; }
  // Returns false (and leaves the time as it is) if `stamp_ns` is older than the current time.
  bool update(std::int64_t stamp_ns);
  // True once a first stamp arrived.
  bool started() const { return started_.load(std::memory_order_acquire); }
  std::uint64_t rejected_updates() const { return rejected_.load(std::memory_order_relaxed); }

 private:
  std::atomic<std::int64_t> now_{0};
  std::atomic<bool> started_{false};
  std::atomic<std::uint64_t> rejected_{0};
};

// Monotonic machine time [ns] for measurements (latency, loop statistics), never for control.
std::int64_t monotonic_ns();
// The system clock [ns since the epoch]: DDS source timestamps are on it (delivery latency).
std::int64_t system_ns();

}  // namespace ascento::fw
