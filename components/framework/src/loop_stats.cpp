#include "ascento/framework/loop_stats.hpp"

#include <algorithm>
#include <cmath>

namespace ascento::fw {

void LoopStats::record(std::int64_t start_ns, std::int64_t end_ns) {
  std::lock_guard<std::mutex> l(mutex_);
  ++cycles_;
  if (last_start_ns_ >= 0) {
    const double p = static_cast<double>(start_ns - last_start_ns_);
    ++n_period_;
    sum_period_ += p;
    sum_period_sq_ += p * p;
    max_period_ = std::max(max_period_, p);
    if (expected_ns_ > 0 && p > 1.5 * static_cast<double>(expected_ns_)) ++overruns_;
  }
  last_start_ns_ = start_ns;
  const double e = static_cast<double>(end_ns - start_ns);
  ++n_exec_;
  sum_exec_ += e;
  max_exec_ = std::max(max_exec_, e);
}

void LoopStats::count_rejected_input() {
  std::lock_guard<std::mutex> l(mutex_);
  ++rejected_;
}

LoopStatsSnapshot LoopStats::snapshot_and_reset() {
  std::lock_guard<std::mutex> l(mutex_);
  LoopStatsSnapshot s;
  s.cycles = cycles_;
  s.overruns = overruns_;
  s.rejected_inputs = rejected_;
  if (n_period_ > 0) {
    const double mean = sum_period_ / static_cast<double>(n_period_);
    const double var = std::max(0.0, sum_period_sq_ / static_cast<double>(n_period_) - mean * mean);
    s.period_mean_us = mean / 1e3;
    s.period_jitter_us = std::sqrt(var) / 1e3;
    s.period_max_us = max_period_ / 1e3;
  }
  if (n_exec_ > 0) {
    s.exec_mean_us = sum_exec_ / static_cast<double>(n_exec_) / 1e3;
    s.exec_max_us = max_exec_ / 1e3;
  }
  n_period_ = n_exec_ = 0;
  sum_period_ = sum_period_sq_ = max_period_ = sum_exec_ = max_exec_ = 0;
  return s;
}

}  // namespace ascento::fw
