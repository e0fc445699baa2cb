// The stale-command watchdog of the CAN drivers (wheels and hips): a command is fresh for a
// timeout after the driver accepted it, stale before the first one. Pure: stamps in, a flag out;
// no clock, no allocation.
#pragma once

#include <cstdint>

namespace ascento::hardware {

class CommandWatchdog {
 public:
  // A valid command was accepted at now_ns.
  void accept(std::int64_t now_ns) noexcept {
    last_ns_ = now_ns;
    seen_ = true;
  }

  // True while the last accepted command is at most timeout_ns old at now_ns. Each check also
  // says whether the command went stale at it (tripped()).
  bool check(std::int64_t now_ns, std::int64_t timeout_ns) noexcept {
    const bool fresh = seen_ && now_ns - last_ns_ <= timeout_ns;
    tripped_ = !fresh && !active_;
    active_ = !fresh;
    return fresh;
  }

  bool active() const noexcept { return active_; }    // stale at the last check (or none yet)
  bool tripped() const noexcept { return tripped_; }  // fresh before the last check, stale at it

 private:
  std::int64_t last_ns_ = 0;
  bool seen_ = false;
  bool active_ = true;
  bool tripped_ = false;
};

}  // namespace ascento::hardware
