// The latency histogram (latency_histogram.hpp) on samples whose percentiles are known.
#include "ascento/framework/latency_histogram.hpp"

#include <gtest/gtest.h>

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
