// Statistics of a node's control callback: period, jitter, execution time and overruns, measured
// on the machine's monotonic clock (monitoring only). Reported in every heartbeat.
#pragma once

#include <cstdint>
#include <mutex>

namespace ascento::fw {

struct LoopStatsSnapshot {
  std::uint64_t cycles = 0;     // since start
  double period_mean_us = 0;    // over the window since the last snapshot
  double period_jitter_us = 0;  // standard deviation of the period, same window
  double period_max_us = 0;
  double exec_mean_us = 0;
  double exec_max_us = 0;
  std::uint32_t overruns = 0;  // since start: periods > 1.5x the expected period
  std::uint32_t rejected_inputs = 0;
};

class LoopStats {
 public:
  // expected_period_ns <= 0: no overrun accounting.
  explicit LoopStats(std::int64_t expected_period_ns = 0) : expected_ns_(expected_period_ns) {}
  void set_expected_period_ns(std::int64_t ns) {
    std::lock_guard<std::mutex> l(mutex_);
    expected_ns_ = ns;
  }
  // One callback that started at `start_ns` and ended at `end_ns` (monotonic).
  void record(std::int64_t start_ns, std::int64_t end_ns);
  void count_rejected_input();
  // The window's figures; starts a new window.
  LoopStatsSnapshot snapshot_and_reset();

 private:
  std::mutex mutex_;  // uncontended but for the 10 Hz heartbeat snapshot
  std::int64_t expected_ns_;
  std::int64_t last_start_ns_ = -1;
  std::uint64_t cycles_ = 0;
  std::uint32_t overruns_ = 0;
  std::uint32_t rejected_ = 0;
  // window
  std::uint64_t n_period_ = 0;
  double sum_period_ = 0, sum_period_sq_ = 0, max_period_ = 0;
  std::uint64_t n_exec_ = 0;
  double sum_exec_ = 0, max_exec_ = 0;
};

}  // namespace ascento::fw
