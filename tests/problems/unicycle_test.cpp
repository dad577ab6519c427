#include "problems/unicycle.hpp"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "problems/prediction.hpp"

namespace etdmpc::problems {
namespace {

using State = UnicycleState<double>;
using Control = UnicycleControl<double>;

// Relative error of the displacement: positions are O(1e3) m but what propagation computes is
// the displacement, so that is the scale the accuracy claim refers to.
double displacement_error(const State& z0, const State& a, const State& b) {
  const double scale = std::hypot(b.px - z0.px, b.py - z0.py) + std::abs(b.v - z0.v) + 1e-300;
  const double err = std::hypot(a.px - b.px, a.py - b.py) + std::abs(a.v - b.v);
  return err / scale;
}

TEST(Unicycle, ClosedFormMatchesFineRk4) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> pos(-2000, 2000), ang(-3.1, 3.1), speed(60, 250),
      accel(-10, 10), turn(-0.15, 0.15);
  for (int trial = 0; trial < 200; ++trial) {
    const State z{pos(rng), pos(rng), ang(rng), speed(rng)};
    // Include turn rates far beyond the paper's limit so both branches (series and trig) run.
    const double omega = trial % 4 == 0 ? 8.0 * turn(rng) * 10.0 : turn(rng);
    const Control u{accel(rng), omega};
    const double t = 0.5;
    const State exact = propagate(z, u, t);
    // RK4 with 2000 steps: global error ~ (t/2000)^4 * |f''''| is far below 1e-12 here.
    const State rk4 = propagate_rk4(z, u, t, 2000);
    EXPECT_LT(displacement_error(z, exact, rk4), 1e-9) << "trial " << trial;
    EXPECT_NEAR(exact.theta, rk4.theta, 1e-12);
  }
}

TEST(Unicycle, StraightLineWhenNotTurning) {
  const State z{10, -20, 0.3, 100};
  const Control u{4, 0};
  const State e = propagate(z, u, 2.0);
  const double s = 100 * 2.0 + 0.5 * 4 * 4.0;  // v t + a t^2 / 2
  EXPECT_NEAR(e.px, 10 + s * std::cos(0.3), 1e-12);
  EXPECT_NEAR(e.py, -20 + s * std::sin(0.3), 1e-12);
  EXPECT_DOUBLE_EQ(e.v, 108);
  EXPECT_DOUBLE_EQ(e.theta, 0.3);
}

TEST(Unicycle, QuarterCircleAtConstantSpeed) {
  // v = 100, omega = pi/2 over 1 s: a quarter of a circle of radius 200/pi.
  const double r = 100 / (M_PI / 2);
  const State e = propagate(State{0, 0, 0, 100}, Control{0, M_PI / 2}, 1.0);
  EXPECT_NEAR(e.px, r, 1e-10);
  EXPECT_NEAR(e.py, r, 1e-10);
}

TEST(Unicycle, ContinuousThroughZeroTurnRate) {
  const State z{0, 0, 0.7, 150};
  const double t = 0.5;
  const State at_zero = propagate(z, Control{3, 0.0}, t);
  for (double omega : {1e-15, -1e-15, 1e-9, -1e-9}) {
    const State near = propagate(z, Control{3, omega}, t);
    // First-order change: the lateral displacement grows like omega * t * (v t)/2.
    const double bound = std::abs(omega) * t * 150 * t + 1e-12;
    EXPECT_LT(std::hypot(near.px - at_zero.px, near.py - at_zero.py), bound) << omega;
  }
}

TEST(Unicycle, SeriesAndClosedFormAgreeAtTheSwitch) {
  // Both formulas at phi just below and just above kSeriesLimit: no visible jump.
  for (double sign : {1.0, -1.0}) {
    const double below = sign * std::nextafter(kSeriesLimit, 0.0);
    const double above = sign * kSeriesLimit;
    const auto a = interval_coefficients(below);
    const auto b = interval_coefficients(above);
    EXPECT_NEAR(a.c1, b.c1, 1e-15);
    EXPECT_NEAR(a.s1, b.s1, 1e-15);
    EXPECT_NEAR(a.c2, b.c2, 1e-14);
    EXPECT_NEAR(a.s2, b.s2, 1e-14);
    EXPECT_NEAR(a.cos_phi, std::cos(below), 1e-16);
    EXPECT_NEAR(a.sin_phi, std::sin(below), 1e-16);
  }
}

TEST(Unicycle, RolloutNodesEqualFreshPropagation) {
  // The rotation recurrence inside an interval must give the same nodes as propagating each
  // node afresh from the interval start.
  const State z0{-708, -1796, 1.18, 131};
  const double controls[] = {10, 0.15, -10, -0.15, 3, 0.05, 0, 0};
  const int intervals = 4, substeps = 5;
  const double delta = 0.5, h = delta / substeps;
  State start = z0;
  std::vector<State> expected;
  for (int k = 0; k < intervals; ++k) {
    const Control u{controls[2 * k], controls[2 * k + 1]};
    for (int j = 1; j <= substeps; ++j) expected.push_back(propagate(start, u, j * h));
    start = propagate(start, u, delta);
  }
  rollout_nodes(z0, controls, intervals, delta, substeps, [&](int node, const NodeState& s) {
    const State& e = expected[node - 1];
    EXPECT_NEAR(s.px, e.px, 1e-9) << node;
    EXPECT_NEAR(s.py, e.py, 1e-9) << node;
    EXPECT_NEAR(s.v, e.v, 1e-12) << node;
    EXPECT_NEAR(s.theta, e.theta, 1e-14) << node;
    EXPECT_NEAR(s.cos_theta, std::cos(e.theta), 1e-14) << node;
    EXPECT_NEAR(s.sin_theta, std::sin(e.theta), 1e-14) << node;
  });
  const State end = state_after_intervals(z0, controls, intervals, delta);
  EXPECT_NEAR(end.px, start.px, 1e-9);
  EXPECT_NEAR(end.py, start.py, 1e-9);
}

TEST(Unicycle, ClipHonoursLimits) {
  const UnicycleLimits limits;
  const Control c = clip(Control{25, -0.4}, limits);
  EXPECT_EQ(c.a, 10);
  EXPECT_EQ(c.omega, -0.15);
  const Control inside = clip(Control{-3, 0.1}, limits);
  EXPECT_EQ(inside.a, -3);
  EXPECT_EQ(inside.omega, 0.1);
}

}  // namespace
}  // namespace etdmpc::problems
