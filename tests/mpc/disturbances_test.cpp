#include "mpc/disturbances.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace etdmpc::mpc {
namespace {

// Box-Muller on 20000 pairs: mean 0 and variance 1 per component within 5 standard errors
// (sd of the mean 0.007; of the variance sqrt(2 / 20000) = 0.01), and the two uncorrelated.
TEST(Disturbances, NormalPairsAreStandardAndIndependent) {
  double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
  const int n = 20000;
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector2d z = standard_normal_pair(42, 3, static_cast<std::uint64_t>(k));
    sx += z.x();
    sy += z.y();
    sxx += z.x() * z.x();
    syy += z.y() * z.y();
    sxy += z.x() * z.y();
  }
  EXPECT_NEAR(sx / n, 0.0, 0.035);
  EXPECT_NEAR(sy / n, 0.0, 0.035);
  EXPECT_NEAR(sxx / n, 1.0, 0.05);
  EXPECT_NEAR(syy / n, 1.0, 0.05);
  EXPECT_NEAR(sxy / n, 0.0, 0.035);
}

TEST(Disturbances, ConstantWindBlowsTowardsItsDirection) {
  problems::Wind wind;
  wind.speed = 10.0;
  wind.direction_deg = 90.0;
  WindField field(wind, 1, 2, 0.1);
  ASSERT_TRUE(field.active());
  EXPECT_NEAR(field.at(1).x(), 0.0, 1e-12);
  EXPECT_NEAR(field.at(1).y(), 10.0, 1e-12);
  field.advance(1);  // no gusts: nothing moves
  EXPECT_NEAR(field.at(1).y(), 10.0, 1e-12);
}

// The gust is an exact Ornstein-Uhlenbeck discretisation: stationary sd s and lag-one
// correlation a = exp(-h / tau). Over 200000 steps with tau / h = 20 (about 5000 independent
// samples) both are within a few per cent; the tolerances are 4 to 5 standard errors.
TEST(Disturbances, GustsHaveTheirStatedSpreadAndCorrelationTime) {
  problems::Wind wind;
  wind.gust = 3.0;
  wind.gust_time = 2.0;
  const double h = 0.1;
  WindField field(wind, 9, 1, h);
  const int n = 200000;
  double sum = 0, squares = 0, lagged = 0;
  double previous = field.at(0).x();
  for (int k = 0; k < n; ++k) {
    field.advance(0);
    const double g = field.at(0).x();
    sum += g;
    squares += g * g;
    lagged += g * previous;
    previous = g;
  }
  const double variance = squares / n - (sum / n) * (sum / n);
  EXPECT_NEAR(std::sqrt(variance), 3.0, 0.1 * 3.0);
  EXPECT_NEAR(lagged / squares, std::exp(-h / 2.0), 0.01);
}

TEST(Disturbances, MeasurementNoiseIsOffByDefaultAndReproducible) {
  const problems::UnicycleState<double> truth{100.0, 200.0, 0.3, 120.0};
  const auto same = measured_state({}, 1, 0, 5, truth);
  EXPECT_EQ(same.px, truth.px);
  EXPECT_EQ(same.v, truth.v);
  problems::SensorNoise noise;
  noise.position = 2.0;
  noise.speed = 1.0;
  const auto a = measured_state(noise, 1, 0, 5, truth);
  const auto b = measured_state(noise, 1, 0, 5, truth);
  EXPECT_EQ(a.px, b.px);
  EXPECT_NE(a.px, truth.px);
  EXPECT_EQ(a.theta, truth.theta);  // no heading noise asked for
  EXPECT_NE(measured_state(noise, 1, 0, 6, truth).px, a.px);
  EXPECT_NE(measured_state(noise, 1, 1, 5, truth).px, a.px);
}

}  // namespace
}  // namespace etdmpc::mpc
