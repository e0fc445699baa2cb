#include <time.h>

#include "ascento/framework/clock.hpp"

namespace ascento::fw {

std::int64_t monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000LL + ts.tv_nsec;
}

std::int64_t system_ns() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000LL + ts.tv_nsec;
}

std::int64_t SteadyClock::now_ns() const { return monotonic_ns(); }

bool SimClock::update(std::int64_t stamp_ns) {
  std::int64_t cur = now_.load(std::memory_order_relaxed);
  if (started_.load(std::memory_order_relaxed) && stamp_ns < cur) {
    rejected_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  // A single writer (the clock subscription) in practice; CAS keeps it monotonic regardless.
  while (!now_.compare_exchange_weak(cur, stamp_ns, std::memory_order_release)) {
    if (stamp_ns < cur) {
      rejected_.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
  }
  started_.store(true, std::memory_order_release);
  return true;
}

}  // namespace ascento::fw
