// A latency histogram for long runs: 1 us buckets up to 20 ms (a control period is 1 ms), larger
// values counted past the end with the exact maximum kept. Recording is O(1), allocates nothing
// and takes no lock; percentiles read the buckets. No DDS.
//   LatencyHistogram       one thread records and reads (benchmarks, the simulator's figures)
//   LiveLatencyHistogram   recorded on the delivering threads, read by another (the heartbeat
//                          thread) while running: relaxed atomics, the same layout and reads
#pragma once

#include <algorithm>
#include <array>
#include <atomic>
#include <cstdint>
#include <cstdio>
#include <span>
#include <string>

namespace ascento::fw {

namespace histogram_detail {
template <class T>
using Plain = T;
template <class T>
T get(const T& v) {
  return v;
}
template <class T>
T get(const std::atomic<T>& v) {
  return v.load(std::memory_order_relaxed);
}
template <class T>
void add(T& v, T x) {
  v += x;
}
template <class T>
void add(std::atomic<T>& v, T x) {
  v.fetch_add(x, std::memory_order_relaxed);
}
template <class T>
void raise_to(T& v, T x) {
  v = std::max(v, x);
}
template <class T>
void raise_to(std::atomic<T>& v, T x) {
  T seen = v.load(std::memory_order_relaxed);
  while (seen < x && !v.compare_exchange_weak(seen, x, std::memory_order_relaxed)) {
  }
}
}  // namespace histogram_detail

template <template <class> class Cell>
class BasicLatencyHistogram {
 public:
  static constexpr std::size_t kBuckets = 20000;  // 1 us each

  void record(std::int64_t ns) {
    using namespace histogram_detail;
    const std::int64_t us = std::max<std::int64_t>(ns, 0) / 1000;
    if (us < static_cast<std::int64_t>(kBuckets))
      add<std::uint32_t>(buckets_[static_cast<std::size_t>(us)], 1);
    else
      add<std::uint64_t>(beyond_, 1);
    add<std::uint64_t>(count_, 1);
    raise_to(max_ns_, ns);
    add(sum_ns_, static_cast<double>(ns));
  }
  std::uint64_t count() const { return histogram_detail::get(count_); }
  std::uint64_t beyond() const { return histogram_detail::get(beyond_); }
  double max_us() const { return static_cast<double>(histogram_detail::get(max_ns_)) / 1e3; }
  double mean_us() const {
    const std::uint64_t n = count();
    return n ? histogram_detail::get(sum_ns_) / 1e3 / static_cast<double>(n) : 0;
  }
  // The value (upper edge of its 1 us bucket) below which a fraction p of the samples lie; past
  // the buckets, the maximum.
  double percentile_us(double p) const {
    double out = 0;
    percentiles_us(std::span<const double>(&p, 1), std::span<double>(&out, 1));
    return out;
  }
  // Several percentiles (`p` ascending) in one pass over the buckets.
  void percentiles_us(std::span<const double> p, std::span<double> out) const {
    const std::uint64_t n = count();
    std::size_t next = 0;
    if (n == 0) {
      std::fill(out.begin(), out.end(), 0.0);
      return;
    }
    std::uint64_t seen = 0;
    for (std::size_t i = 0; i < kBuckets && next < p.size(); ++i) {
      seen += histogram_detail::get(buckets_[i]);
      while (next < p.size() && seen >= rank(p[next], n)) out[next++] = static_cast<double>(i + 1);
    }
    for (; next < p.size(); ++next) out[next] = max_us();
  }
  // Counts in [edges[i], edges[i+1]) us, i < out.size(); the last bin also holds everything
  // beyond 20 ms (edges: ascending, at least out.size() + 1 of them).
  void bin_counts(std::span<const int> edges, std::span<std::uint64_t> out) const {
    for (std::size_t e = 0; e < out.size(); ++e) {
      std::uint64_t c = 0;
      for (int us = edges[e]; us < edges[e + 1] && us < static_cast<int>(kBuckets); ++us)
        c += histogram_detail::get(buckets_[static_cast<std::size_t>(us)]);
      if (e + 1 == out.size()) c += beyond();
      out[e] = c;
    }
  }
  // Counts in [edges[i], edges[i+1]) us for the plot of a distribution: 25 us wide to 1 ms, then
  // 1-2, 2-5, 5-20 ms (the last bin also holds everything beyond 20 ms).
  static constexpr std::array<int, 45> kPlotEdgesUs = {
      0,   25,  50,  75,  100, 125, 150, 175, 200, 225, 250,  275,  300,  325,   350,
      375, 400, 425, 450, 475, 500, 525, 550, 575, 600, 625,  650,  675,  700,   725,
      750, 775, 800, 825, 850, 875, 900, 925, 950, 975, 1000, 2000, 5000, 20000, 1000000};
  // {"n": .., "mean_us": .., "p50_us": .., "p99_us": .., "p999_us": .., "max_us": ..,
  //  "over_20ms": .., "bins_us": [[from, count], ...]} (bins with a count only)
  std::string json() const {
    constexpr std::array<double, 3> kP = {0.5, 0.99, 0.999};
    std::array<double, 3> q{};
    percentiles_us(kP, q);
    char b[256];
    std::snprintf(b, sizeof b,
                  "{\"n\": %llu, \"mean_us\": %.1f, \"p50_us\": %.0f, \"p99_us\": %.0f, "
                  "\"p999_us\": %.0f, \"max_us\": %.1f, \"over_20ms\": %llu, \"bins_us\": [",
                  static_cast<unsigned long long>(count()), mean_us(), q[0], q[1], q[2], max_us(),
                  static_cast<unsigned long long>(beyond()));
    std::string out = b;
    std::array<std::uint64_t, kPlotEdgesUs.size() - 1> bins{};
    bin_counts(kPlotEdgesUs, bins);
    bool first = true;
    for (std::size_t e = 0; e < bins.size(); ++e) {
      if (bins[e] == 0) continue;
      out += (first ? "[" : ", [") + std::to_string(kPlotEdgesUs[e]) + ", " +
             std::to_string(bins[e]) + "]";
      first = false;
    }
    return out + "]}";
  }

 private:
  static std::uint64_t rank(double p, std::uint64_t n) {
    return static_cast<std::uint64_t>(std::max(1.0, p * static_cast<double>(n)));
  }
  std::array<Cell<std::uint32_t>, kBuckets> buckets_{};
  Cell<std::uint64_t> count_{0}, beyond_{0};
  Cell<std::int64_t> max_ns_{0};
  Cell<double> sum_ns_{0};
};

using LatencyHistogram = BasicLatencyHistogram<histogram_detail::Plain>;
using LiveLatencyHistogram = BasicLatencyHistogram<std::atomic>;

}  // namespace ascento::fw
