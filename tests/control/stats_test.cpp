// Duration histogram percentiles and tracking error statistics.
#include "rotrax/control/stats.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace rotrax {
namespace {

TEST(DurationHistogram, nearest_rank_percentiles_at_bin_resolution) {
  DurationHistogram h(100, 1000);
  for (int i = 1; i <= 100; ++i) h.record(i * 1000);  // 1 us .. 100 us
  EXPECT_EQ(h.count(), 100U);
  // p50: the 50th sample, 50 us, in bin [50000, 50100): reported as the bin's upper edge.
  EXPECT_EQ(h.percentile_ns(0.5), 50'100);
  EXPECT_EQ(h.percentile_ns(0.99), 99'100);
  EXPECT_EQ(h.percentile_ns(1.0), 100'000);  // capped by the exact max
  EXPECT_EQ(h.max_ns(), 100'000);
  EXPECT_EQ(h.min_ns(), 1'000);
  EXPECT_DOUBLE_EQ(h.mean_ns(), 50'500.0);
}

TEST(DurationHistogram, overflow_falls_back_to_the_exact_max) {
  DurationHistogram h(100, 10);  // 0 .. 1 us in bins
  h.record(500);
  h.record(5'000'000);
  EXPECT_EQ(h.percentile_ns(0.5), 600);
  EXPECT_EQ(h.percentile_ns(0.99), 5'000'000);
  h.clear();
  EXPECT_EQ(h.count(), 0U);
  EXPECT_EQ(h.percentile_ns(0.5), 0);
}

TEST(DurationHistogram, negative_durations_count_as_zero) {
  DurationHistogram h(100, 10);
  h.record(-50);
  EXPECT_EQ(h.max_ns(), 0);
  EXPECT_EQ(h.percentile_ns(0.5), 0);
}

TEST(TrackingStats, max_and_rms_per_axis) {
  TrackingStats t;
  t.axes = 2;
  t.record({0.3, -0.1});
  t.record({-0.4, 0.1});
  EXPECT_DOUBLE_EQ(t.max_abs[0], 0.4);
  EXPECT_DOUBLE_EQ(t.max_abs[1], 0.1);
  EXPECT_DOUBLE_EQ(t.rms(0), std::sqrt((0.09 + 0.16) / 2.0));
  EXPECT_DOUBLE_EQ(t.rms(1), 0.1);
  EXPECT_EQ(t.rms(5), 0.0);
}

}  // namespace
}  // namespace rotrax
