// The stage latency histogram: percentiles within a bin of the exact ones, exact maximum.
#include <gtest/gtest.h>

#include "dartcatch/rt/pipeline/latency_histogram.hpp"

namespace dartcatch::rt {
namespace {

TEST(LatencyHistogram, PercentilesAreTheUpperEdgeOfTheirBin) {
  LatencyHistogram h;
  EXPECT_EQ(h.percentile_us(0.5), 0.0);
  for (int us = 1; us <= 100; ++us) h.add(us * 1000 - 500);  // 0.5 .. 99.5 µs
  EXPECT_EQ(h.count(), 100u);
  EXPECT_DOUBLE_EQ(h.percentile_us(0.5), 50.0);
  EXPECT_DOUBLE_EQ(h.percentile_us(0.99), 99.0);
  EXPECT_DOUBLE_EQ(h.max_us(), 99.5);
  EXPECT_DOUBLE_EQ(h.percentile_us(1.0), 99.5) << "never above the exact maximum";
}

TEST(LatencyHistogram, CoarseBinsAndOverflowKeepTheMaximumExact) {
  LatencyHistogram h;
  h.add(2'345'678);       // 2.35 ms: 100 µs bins
  h.add(500'000'000);     // 0.5 s: overflow
  EXPECT_DOUBLE_EQ(h.percentile_us(0.5), 2400.0);
  EXPECT_DOUBLE_EQ(h.max_us(), 500'000.0);
  EXPECT_DOUBLE_EQ(h.percentile_us(1.0), 500'000.0);
  LatencyHistogram other;
  other.add(-5);  // clock steps backwards count as 0
  h.merge(other);
  EXPECT_EQ(h.count(), 3u);
  EXPECT_DOUBLE_EQ(h.percentile_us(0.0), 1.0);
}

}  // namespace
}  // namespace dartcatch::rt
