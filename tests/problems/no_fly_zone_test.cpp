#include "problems/no_fly_zone.hpp"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

namespace etdmpc::problems {
namespace {

TEST(NoFlyZone, SwitchIsExactlyAtSafeDistance) {
  // (29): D = 1 iff d < d_safe (strict) and |sigma| < pi/2 (strict).
  EXPECT_EQ(zone_switch(1200.0, 0.0, 1200.0), 0.0);
  EXPECT_EQ(zone_switch(std::nextafter(1200.0, 0.0), 0.0, 1200.0), 1.0);
  EXPECT_EQ(zone_switch(1300.0, 0.0, 1200.0), 0.0);
}

TEST(NoFlyZone, SwitchIsExactlyAtRightAngle) {
  const double half_pi = M_PI / 2;
  EXPECT_EQ(zone_switch(1000.0, half_pi, 1200.0), 0.0);
  EXPECT_EQ(zone_switch(1000.0, -half_pi, 1200.0), 0.0);
  EXPECT_EQ(zone_switch(1000.0, std::nextafter(half_pi, 0.0), 1200.0), 1.0);
  EXPECT_EQ(zone_switch(1000.0, -std::nextafter(half_pi, 0.0), 1200.0), 1.0);
  EXPECT_EQ(zone_switch(1000.0, 3.0, 1200.0), 0.0);
}

TEST(NoFlyZone, PenaltyWorkedByHand) {
  // UAV at the origin heading straight at a centre 1000 m away: sigma = 0, cos = 1,
  // penalty = mu / d^2 = 3e10 / 1e6 = 3e4.
  const NoFlyZone zone{{1000.0, 0.0}, 800.0, 1200.0};
  EXPECT_DOUBLE_EQ(zone_penalty(0, 0, 1, 0, zone, 3e10), 3e4);
  // Heading 60 degrees off the line of sight: half of it.
  EXPECT_NEAR(zone_penalty(0, 0, std::cos(M_PI / 3), std::sin(M_PI / 3), zone, 3e10), 1.5e4, 1e-9);
  // Heading away: nothing; beyond d_safe: nothing.
  EXPECT_EQ(zone_penalty(0, 0, -1, 0, zone, 3e10), 0.0);
  EXPECT_EQ(zone_penalty(-300, 0, 1, 0, zone, 3e10), 0.0);
}

TEST(NoFlyZone, FastPenaltyEqualsLiteralFormula) {
  // zone_penalty avoids trigonometry; it must equal mu * D(d, sigma) * cos(sigma) / d^2 with sigma
  // from atan2, as (28)-(29) are written.
  const NoFlyZone zone{{7500.0, -1850.0}, 1000.0, 1800.0};
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> x(5000, 10000), y(-4000, 500), th(-M_PI, M_PI);
  int active = 0;
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector2d p(x(rng), y(rng));
    const double theta = th(rng);
    const double d = (zone.center - p).norm();
    const double sigma = line_of_sight_angle(p, theta, zone.center);
    const double literal = 3e10 * zone_switch(d, sigma, zone.d_safe) * std::cos(sigma) / (d * d);
    const double fast = zone_penalty(p.x(), p.y(), std::cos(theta), std::sin(theta), zone, 3e10);
    EXPECT_NEAR(fast, literal, 1e-9 * (1 + literal)) << i;
    active += literal > 0;
  }
  EXPECT_GT(active, 100);  // the sample really exercises the active branch
}

TEST(NoFlyZone, ClearanceIsSignedDistanceToEdge) {
  const NoFlyZone zone{{0.0, 0.0}, 1000.0, 1200.0};
  EXPECT_DOUBLE_EQ(zone_clearance({1500.0, 0.0}, zone), 500.0);
  EXPECT_DOUBLE_EQ(zone_clearance({0.0, 400.0}, zone), -600.0);
}

}  // namespace
}  // namespace etdmpc::problems
