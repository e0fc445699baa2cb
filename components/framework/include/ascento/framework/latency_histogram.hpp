// A latency histogram for long runs: 1 us buckets up to 20 ms (a control period is 1 ms), larger
// values counted past the end with the exact maximum kept. Recording is O(1), allocates nothing
// and takes no lock (one writer thread); percentiles read the buckets. No DDS.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdio>
#include <string>

namespace ascento::fw {

class LatencyHistogram {
 public:
  static constexpr std::size_t kBuckets = 20000;  // 1 us each

  void record(std::int64_t ns) {
    const std::int64_t us = std::max<std::int64_t>(ns, 0) / 1000;
    if (us < static_cast<std::int64_t>(kBuckets))
      ++buckets_[static_cast<std::size_t>(us)];
    else
      ++beyond_;
    ++count_;
    max_ns_ = std::max(max_ns_, ns);
    sum_ns_ += static_cast<double>(ns);
  }
  std::uint64_t count() const { return count_; }
  std::uint64_t beyond() const { return beyond_; }
  double max_us() const { return static_cast<double>(max_ns_) / 1e3; }
  double mean_us() const { return count_ ? sum_ns_ / 1e3 / static_cast<double>(count_) : 0; }
  // The value (upper edge of its 1 us bucket) below which a fraction p of the samples lie; past
  // the buckets, the maximum.
  double percentile_us(double p) const {
    if (count_ == 0) return 0;
    const auto rank = static_cast<std::uint64_t>(std::max(1.0, p * static_cast<double>(count_)));
    std::uint64_t seen = 0;
    for (std::size_t i = 0; i < kBuckets; ++i) {
      seen += buckets_[i];
      if (seen >= rank) return static_cast<double>(i + 1);
    }
    return max_us();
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
    char b[256];
    std::snprintf(b, sizeof b,
                  "{\"n\": %llu, \"mean_us\": %.1f, \"p50_us\": %.0f, \"p99_us\": %.0f, "
                  "\"p999_us\": %.0f, \"max_us\": %.1f, \"over_20ms\": %llu, \"bins_us\": [",
                  static_cast<unsigned long long>(count_), mean_us(), percentile_us(0.5),
                  percentile_us(0.99), percentile_us(0.999), max_us(),
                  static_cast<unsigned long long>(beyond_));
    std::string out = b;
    bool first = true;
    for (std::size_t e = 0; e + 1 < kPlotEdgesUs.size(); ++e) {
      std::uint64_t n = 0;
      for (int us = kPlotEdgesUs[e]; us < kPlotEdgesUs[e + 1] && us < static_cast<int>(kBuckets);
           ++us)
        n += buckets_[static_cast<std::size_t>(us)];
      if (e + 2 == kPlotEdgesUs.size()) n += beyond_;
      if (n == 0) continue;
      out +=
          (first ? "[" : ", [") + std::to_string(kPlotEdgesUs[e]) + ", " + std::to_string(n) + "]";
      first = false;
    }
    return out + "]}";
  }

 private:
  std::array<std::uint32_t, kBuckets> buckets_{};
  std::uint64_t count_ = 0, beyond_ = 0;
  std::int64_t max_ns_ = 0;
  double sum_ns_ = 0;
};

}  // namespace ascento::fw
