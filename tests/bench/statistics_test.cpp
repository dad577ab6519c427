// The studies' statistics against values worked out by hand: nearest-rank percentiles, the
// median of an even count, COCO's expected running time, and null for what JSON cannot hold.
#include "bench/statistics.hpp"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

namespace etdmpc::bench {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(Statistics, PercentileIsTheNearestRank) {
  // Sorted: 1 2 3 4 5. Rank ceil(p/100 * 5): p50 -> 3, p95 -> 5, p0 -> 1 (the minimum), p100 -> 5.
  EXPECT_EQ(percentile({5, 1, 4, 2, 3}, 50), 3);
  EXPECT_EQ(percentile({5, 1, 4, 2, 3}, 95), 5);
  EXPECT_EQ(percentile({5, 1, 4, 2, 3}, 0), 1);
  EXPECT_EQ(percentile({5, 1, 4, 2, 3}, 100), 5);
  // 10 20 30 40: p25 -> rank 1, p26 -> rank ceil(1.04) = 2, p75 -> 3, p90 -> ceil(3.6) = 4.
  EXPECT_EQ(percentile({40, 10, 30, 20}, 25), 10);
  EXPECT_EQ(percentile({40, 10, 30, 20}, 26), 20);
  EXPECT_EQ(percentile({40, 10, 30, 20}, 75), 30);
  EXPECT_EQ(percentile({40, 10, 30, 20}, 90), 40);
  EXPECT_EQ(percentile({7}, 99), 7);
  EXPECT_TRUE(std::isnan(percentile({}, 50)));
}

TEST(Statistics, MedianOfAnEvenCountIsTheLowerMiddleValue) {
  EXPECT_EQ(median({4, 1, 3, 2}), 2);  // not the interpolated 2.5
  EXPECT_EQ(median({3, 1, 2}), 2);
  EXPECT_EQ(median({7}), 7);
  EXPECT_TRUE(std::isnan(median({})));
  // Unusable runs count as infinite gaps: the median is finite while fewer than half are.
  EXPECT_EQ(median({kInf, 1, 2}), 2);
  EXPECT_EQ(median({kInf, kInf, 1}), kInf);
}

TEST(Statistics, SpreadIsMedianAndRangeOfTheFiniteValues) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const Spread s = spread({4.0, nan, 1.0, 9.0, 2.0});
  EXPECT_EQ(s.median, 2.0);  // lower middle of {1, 2, 4, 9}
  EXPECT_EQ(s.min, 1.0);
  EXPECT_EQ(s.max, 9.0);
  EXPECT_EQ(s.count, 4);
  EXPECT_EQ(s.missing, 1);
  EXPECT_EQ(s.to_json()["median"], 2.0);
  const Spread none = spread({nan});
  EXPECT_TRUE(std::isnan(none.median));
  EXPECT_EQ(none.count, 0);
  EXPECT_TRUE(none.to_json()["max"].is_null());
}

TEST(Statistics, ExpectedRunningTimeDividesAllEffortByTheRunsThatReachedTheTarget) {
  // Reached after 100 and 300; one run never did and stopped after 500: (100 + 500 + 300) / 2.
  EXPECT_EQ(expected_running_time({{100, true}, {500, false}, {300, true}}), 450);
  // One success in four: (200 + 3 * 1000) / 1.
  EXPECT_EQ(expected_running_time({{1000, false}, {200, true}, {1000, false}, {1000, false}}),
            3200);
  // Every run reached it: the mean effort.
  EXPECT_EQ(expected_running_time({{10, true}, {20, true}}), 15);
  EXPECT_TRUE(std::isnan(expected_running_time({{10, false}, {20, false}})));
  EXPECT_TRUE(std::isnan(expected_running_time({})));
}

TEST(Statistics, ShiftedGeometricMeanByHand) {
  // Shift 10: (0 + 10)(10 + 10)(30 + 10) = 8000, cube root 20, minus the shift: 10 (the
  // arithmetic mean is 13.3, the plain geometric mean 0 because of the 0).
  EXPECT_NEAR(shifted_geometric_mean({0, 10, 30}, 10), 10.0, 1e-12);
  // Shift 1: sqrt((0 + 1)(3 + 1)) - 1 = 1.
  EXPECT_NEAR(shifted_geometric_mean({3, 0}, 1), 1.0, 1e-12);
  // Equal values: the value itself, whatever the shift.
  EXPECT_NEAR(shifted_geometric_mean({0.25, 0.25, 0.25}, 10), 0.25, 1e-12);
  // Times far below the shift: close to the arithmetic mean (here 0.002 s vs 0.00200 s).
  EXPECT_NEAR(shifted_geometric_mean({0.001, 0.003}, 10), 0.002, 1e-6);
  EXPECT_TRUE(std::isnan(shifted_geometric_mean({}, 10)));
  EXPECT_TRUE(std::isnan(shifted_geometric_mean({1, -1}, 10)));
  EXPECT_TRUE(std::isnan(shifted_geometric_mean({1, kInf}, 10)));
  EXPECT_TRUE(std::isnan(shifted_geometric_mean({1}, 0)));
}

TEST(Statistics, NumberOrNullKeepsFiniteNumbers) {
  EXPECT_EQ(number_or_null(1.5), nlohmann::json(1.5));
  EXPECT_EQ(number_or_null(0.0), nlohmann::json(0.0));
  EXPECT_TRUE(number_or_null(kInf).is_null());
  EXPECT_TRUE(number_or_null(-kInf).is_null());
  EXPECT_TRUE(number_or_null(std::numeric_limits<double>::quiet_NaN()).is_null());
}

}  // namespace
}  // namespace etdmpc::bench
