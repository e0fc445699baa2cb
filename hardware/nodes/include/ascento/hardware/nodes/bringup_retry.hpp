// When to start a CAN driver's bring-up again after it failed. A failed bring-up (an SDO that
// timed out, a device that did not answer in time: a glitch at power-up, a drive still booting)
// is retried after a delay that doubles up to a limit, so one glitch does not leave the bus dead
// until the process restarts. Not retried, by the caller's choice of `failed`: a device that
// identified as something else (never enabled) and a fault in operation (the operator resets it).
// Pure: no clock, no threads.
#pragma once

#include <algorithm>
#include <cstdint>

namespace ascento::hardware::nodes {

class BringupRetry {
 public:
  explicit BringupRetry(std::int64_t first_delay_ns = 1'000'000'000,
                        std::int64_t max_delay_ns = 30'000'000'000) noexcept
      : first_ns_(first_delay_ns),
        max_ns_(std::max(max_delay_ns, first_delay_ns)),
        delay_ns_(first_delay_ns) {}

  // Once per cycle: `failed` the driver is in its failed bring-up phase, `operational` it runs.
  // True when the caller should start the bring-up again now.
  bool update(bool failed, bool operational, std::int64_t now_ns) noexcept {
    if (operational) {
      delay_ns_ = first_ns_;
      attempts_ = 0;
    }
    if (!failed) {
      scheduled_ = false;
      return false;
    }
    if (!scheduled_) {
      due_ns_ = now_ns + delay_ns_;
      scheduled_ = true;
      return false;
    }
    if (now_ns < due_ns_) return false;
    scheduled_ = false;
    ++attempts_;
    delay_ns_ = std::min(2 * delay_ns_, max_ns_);
    return true;
  }

  int attempts() const noexcept { return attempts_; }  // since the last operational cycle
  std::int64_t next_delay_ns() const noexcept { return delay_ns_; }

 private:
  std::int64_t first_ns_, max_ns_, delay_ns_;
  std::int64_t due_ns_ = 0;
  bool scheduled_ = false;
  int attempts_ = 0;
};

}  // namespace ascento::hardware::nodes
