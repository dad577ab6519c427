// The two gaps of problems/fhocp_point.hpp, worked by hand.
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "problems/fhocp_point.hpp"

namespace etdmpc::problems {
namespace {

TEST(FhocpGap, RelativeGapIsOverTheBestKnownCost) {
  EXPECT_DOUBLE_EQ(gap_to_best_known(101.0, 100.0), 0.01);
  EXPECT_DOUBLE_EQ(gap_to_best_known(-99.0, -100.0), 0.01);  // |f_best| for a negative best
}

TEST(FhocpGap, NormalisedGapIsTheShareOfTheImprovableCostLeft) {
  // f_best = 100, f_start = 104: 4 could be improved.
  EXPECT_DOUBLE_EQ(*normalised_gap(104.0, 100.0, 104.0), 1.0);  // nothing improved
  EXPECT_DOUBLE_EQ(*normalised_gap(100.0, 100.0, 104.0), 0.0);  // everything
  EXPECT_DOUBLE_EQ(*normalised_gap(101.0, 100.0, 104.0), 0.25);
  EXPECT_DOUBLE_EQ(*normalised_gap(99.0, 100.0, 104.0), -0.25);  // better than the best known
  EXPECT_DOUBLE_EQ(*normalised_gap(110.0, 100.0, 104.0), 2.5);   // worse than the start
  // The relative gap of 101 is 0.01: the normalised one is 25 times larger here.
  EXPECT_DOUBLE_EQ(gap_to_best_known(101.0, 100.0) * 25, *normalised_gap(101.0, 100.0, 104.0));
}

TEST(FhocpGap, NormalisedGapIsUndefinedWhenTheStartLeavesNothingToImprove) {
  EXPECT_FALSE(normalised_gap(100.0, 100.0, 100.0).has_value());  // start = best
  EXPECT_FALSE(normalised_gap(100.0, 100.0, 99.0).has_value());   // start better than best
  // f_start - f_best = 5e-9 |f_best| and 5e-11 |f_best|: above and below the floor 1e-10.
  EXPECT_TRUE(normalised_gap(1e6, 1e6, 1e6 + 5e-3).has_value());
  EXPECT_FALSE(normalised_gap(1e6, 1e6, 1e6 + 5e-5).has_value());
  EXPECT_FALSE(normalised_gap(1.0, 1.0, std::numeric_limits<double>::quiet_NaN()).has_value());
  EXPECT_FALSE(normalised_gap(1.0, 1.0, std::numeric_limits<double>::infinity()).has_value());
}

}  // namespace
}  // namespace etdmpc::problems
