// The latency histogram (latency_histogram.hpp) on samples whose percentiles are known.
#include "ascento/framework/latency_histogram.hpp"

#include <gtest/gtest.h>

#include <array>
#include <thread>

using ascento::fw::LatencyHistogram;

TEST(LatencyHistogram, PercentilesMaximumAndPlotBins) {
  LatencyHistogram h;
  EXPECT_EQ(h.percentile_us(0.5), 0);
  for (int us = 0; us < 1000; ++us) h.record(us * 1000 + 500);  // 0.5, 1.5, ... 999.5 us
  h.record(30'000'000);                                         // 30 ms: past the buckets
  EXPECT_EQ(h.count(), 1001u);
  EXPECT_EQ(h.beyond(), 1u);
  EXPECT_DOUBLE_EQ(h.percentile_us(0.5), 500);  // the 500th sample lies in bucket [499, 500)
  EXPECT_DOUBLE_EQ(h.percentile_us(0.99), 990);
  EXPECT_DOUBLE_EQ(h.percentile_us(1.0), 30000);  // beyond the buckets: the maximum
  EXPECT_DOUBLE_EQ(h.max_us(), 30000);
  const std::string j = h.json();
  EXPECT_NE(j.find("\"n\": 1001"), std::string::npos) << j;
  EXPECT_NE(j.find("\"over_20ms\": 1"), std::string::npos) << j;
  EXPECT_NE(j.find("\"bins_us\": [[0, 25], [25, 25]"), std::string::npos) << j;
  EXPECT_NE(j.find("[975, 25], [20000, 1]]"), std::string::npos) << j;
  h.record(-5);  // a clock step backwards counts as 0
  EXPECT_EQ(h.count(), 1002u);
}

// The live histogram (recorded by delivering threads, read by the heartbeat thread) counts every
// sample recorded concurrently and reads as the plain one does.
TEST(LiveLatencyHistogram, ConcurrentRecordingLosesNothingAndBinsAsThePlainOne) {
  ascento::fw::LiveLatencyHistogram live;
  LatencyHistogram plain;
  auto fill = [&live](int from) {
    for (int i = from; i < 100'000; i += 2) live.record(static_cast<std::int64_t>(i % 3000) * 1000);
  };
  std::thread a(fill, 0), b(fill, 1);
  for (int i = 0; i < 100'000; ++i) plain.record(static_cast<std::int64_t>(i % 3000) * 1000);
  a.join();
  b.join();
  EXPECT_EQ(live.count(), 100'000u);
  EXPECT_DOUBLE_EQ(live.max_us(), plain.max_us());
  EXPECT_EQ(live.json(), plain.json());
  constexpr std::array<int, 4> kEdges = {0, 1000, 2000, 1000000};
  std::array<std::uint64_t, 3> bins{};
  live.bin_counts(kEdges, bins);
  // 0..2999 us evenly: a third in each, 100'000 = 33 full cycles of 3000 and 1000 more (0-999).
  EXPECT_EQ(bins[0], 34'000u);
  EXPECT_EQ(bins[1], 33'000u);
  EXPECT_EQ(bins[2], 33'000u);
  constexpr std::array<double, 3> kP = {0.5, 0.99, 0.999};
  std::array<double, 3> q{};
  live.percentiles_us(kP, q);
  EXPECT_DOUBLE_EQ(q[0], plain.percentile_us(0.5));
  EXPECT_DOUBLE_EQ(q[1], plain.percentile_us(0.99));
  EXPECT_DOUBLE_EQ(q[2], plain.percentile_us(0.999));
}
