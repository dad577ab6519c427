// The escape turn (problems/zone_escape.hpp) against geometry worked by hand.
#include "problems/zone_escape.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <gtest/gtest.h>

#include "problems/no_fly_zone.hpp"

namespace etdmpc::problems {
namespace {

const UnicycleLimits kLimits{10.0, 0.15, 60.0, 250.0};
constexpr double kDelta = 0.5;
constexpr int kSubsteps = 5;

TEST(ZoneEscape, ControlSlowsToVMinAndTurnsHardest) {
  const UnicycleState<double> fast{0, 0, 0, 150};
  EXPECT_EQ(escape_control(fast, TurnDirection::kLeft, kLimits, kDelta).a, -10.0);
  EXPECT_EQ(escape_control(fast, TurnDirection::kLeft, kLimits, kDelta).omega, 0.15);
  EXPECT_EQ(escape_control(fast, TurnDirection::kRight, kLimits, kDelta).omega, -0.15);
  // 2 m/s above v_min: slow by exactly that over one period, not below it.
  EXPECT_DOUBLE_EQ(escape_control({0, 0, 0, 62}, TurnDirection::kLeft, kLimits, kDelta).a, -4.0);
  EXPECT_EQ(escape_control({0, 0, 0, 60}, TurnDirection::kLeft, kLimits, kDelta).a, 0.0);
}

TEST(ZoneEscape, EndsOnTheVMinCircle) {
  // From v = v_min the escape is a circle of radius v_min / omega_max = 400 m about the point
  // 400 m to the left of the start: a zone of radius 100 m centred there is 300 m clear.
  const UnicycleState<double> z{0, 0, 0, 60};
  const NoFlyZone inside_circle{{0.0, 400.0}, 100.0, 100.0};
  EXPECT_NEAR(
      escape_clearance(z, TurnDirection::kLeft, kLimits, {inside_circle}, kDelta, kSubsteps), 300.0,
      1e-6);
  // The circle's farthest point is 800 m left of the start: a zone of radius 10 m centred 810 m
  // away touches it from outside, so the clearance is 0 (to the sampling of the sub-steps).
  const NoFlyZone on_circle{{0.0, 810.0}, 10.0, 10.0};
  EXPECT_NEAR(escape_clearance(z, TurnDirection::kLeft, kLimits, {on_circle}, kDelta, kSubsteps),
              0.0, 0.5);
  // Turning the other way never comes near it.
  EXPECT_GT(escape_clearance(z, TurnDirection::kRight, kLimits, {on_circle}, kDelta, kSubsteps),
            700.0);
}

TEST(ZoneEscape, HeadOnTheTurnMustStartFarEnough) {
  // Heading straight at a zone of radius R = 800 m at v = 60 m/s (no slowing): the turn of radius
  // r = 400 m clears the zone iff the distance to the centre is at least sqrt(R^2 + 2 R r)
  // = sqrt(640000 + 640000) = 1131.4 m.
  const NoFlyZone zone{{0.0, 0.0}, 800.0, 800.0};
  const double needed = std::sqrt(800.0 * 800.0 + 2 * 800.0 * 400.0);
  const auto clearance = [&](double distance) {
    return escape_clearance({-distance, 0, 0, 60}, TurnDirection::kLeft, kLimits, {zone}, kDelta,
                            kSubsteps);
  };
  EXPECT_GT(clearance(needed + 5.0), 0.0);
  EXPECT_LT(clearance(needed - 5.0), 0.0);
  // Closest approach from sqrt(D^2 + r^2) - r - R, sampled at the sub-steps.
  const double d = needed + 100.0;
  EXPECT_NEAR(clearance(d), std::sqrt(d * d + 400.0 * 400.0) - 400.0 - 800.0, 0.5);
}

TEST(ZoneEscape, HeadOnEscapeDistanceIsTheCircleGeometryAtVMin) {
  // At v_min nothing slows: the least distance is sqrt(R^2 + 2 R r), r = v_min / omega_max.
  EXPECT_NEAR(head_on_escape_distance(800.0, 60.0, kLimits, kDelta, kSubsteps),
              std::sqrt(800.0 * 800.0 + 2 * 800.0 * 400.0), 1.0);
  // Faster UAVs need more room (they turn wider while they slow).
  EXPECT_GT(head_on_escape_distance(800.0, 150.0, kLimits, kDelta, kSubsteps),
            head_on_escape_distance(800.0, 60.0, kLimits, kDelta, kSubsteps) + 100.0);
}

TEST(ZoneEscape, RequiredSafeDistanceIsTheWorstAirspeedsEscapeLessItsLookAhead) {
  const double needed = required_safe_distance(800.0, kLimits, 4.0, kDelta, kSubsteps);
  double worst = 800.0;
  for (int k = 0; k <= 8; ++k) {
    const double v = 60.0 + 190.0 * k / 8.0;
    worst =
        std::max(worst, head_on_escape_distance(800.0, v, kLimits, kDelta, kSubsteps) - v * 3.5);
  }
  EXPECT_EQ(needed, worst);
  // At v_min the bound alone is sqrt(R^2 + 2 R r) - v_min (Tp - delta) = 1131.4 - 210 m.
  EXPECT_GE(needed, std::sqrt(800.0 * 800.0 + 2 * 800.0 * 400.0) - 210.0 - 1.0);
  // A longer horizon sees farther: it needs less; with no look-ahead left, more.
  EXPECT_LT(required_safe_distance(800.0, kLimits, 8.0, kDelta, kSubsteps), needed);
  EXPECT_GT(required_safe_distance(800.0, kLimits, 0.5, kDelta, kSubsteps), needed);
  // Never less than the radius.
  EXPECT_GE(required_safe_distance(10.0, kLimits, 40.0, kDelta, kSubsteps), 10.0);
}

TEST(ZoneEscape, FarZonesAreOutOfReach) {
  const UnicycleState<double> z{0, 0, 0, 250};
  const double reach = escape_reach(250.0, kLimits);
  // Slowing from 250 to 60 m/s at 10 m/s^2 flies (250^2 - 60^2)/20 = 2945 m; the circle at 60 m/s
  // is 800 m across.
  EXPECT_NEAR(reach, 2945.0 + 800.0, 1.0);
  const NoFlyZone far{{0.0, reach + 2000.0}, 500.0, 500.0};
  const double c = escape_clearance(z, TurnDirection::kLeft, kLimits, {far}, kDelta, kSubsteps);
  EXPECT_NEAR(c, zone_clearance({0.0, 0.0}, far), 1e-9);  // its clearance from the start
  EXPECT_EQ(escape_clearance(z, TurnDirection::kLeft, kLimits, {}, kDelta, kSubsteps),
            std::numeric_limits<double>::infinity());
}

}  // namespace
}  // namespace etdmpc::problems
