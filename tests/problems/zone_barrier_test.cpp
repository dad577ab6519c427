// The zone barrier (zone_barrier.hpp) against independent facts: the turn clearance worked by hand
// on a circle, its gradient and the FHOCP's by central differences, the penalty and constraints
// against a literal evaluation (propagate() afresh, both turn circles measured, the farther
// taken), the batch path bit for bit, and the on-demand skip against many plans.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "fhocp_test_support.hpp"
#include "problems/fhocp_builder.hpp"
#include "problems/fhocp_file.hpp"
#include "problems/local_fhocp.hpp"
#include "problems/scenario.hpp"
#include "problems/zone_barrier.hpp"

namespace etdmpc::problems {
namespace {

using Vector = Eigen::VectorXd;
using testing::random_point;
using testing::central_difference_gradient;

constexpr double kRadius = 800.0, kMargin = 30.0, kTurn = 1000.0;

BarrierZone zone_at(double cx, double cy) { return {cx, cy, kTurn + kRadius + kMargin}; }

/// h by its definition, without the side rule: both turn circles, the one farther from the
/// centre (the turn away) decides.
double literal_turn_clearance(double px, double py, double theta, double cx, double cy, double r,
                              double radius, double margin) {
  const Eigen::Vector2d p(px, py), c(cx, cy), left(-std::sin(theta), std::cos(theta));
  const double farther = std::max((p + r * left - c).norm(), (p - r * left - c).norm());
  return farther - r - radius - margin;
}

TEST(TurnClearance, IsThePlainClearanceBesideTheZoneAndTheTurnsGrazeHeadOn) {
  // Heading +x with the zone's centre 1500 m to the left: the right turn's circle is 2500 m from
  // the centre, so h = 2500 - 1000 - 830 = 670 = 1500 - R - m, the plain clearance.
  EXPECT_NEAR(turn_clearance(0.0, 0.0, 1.0, 0.0, zone_at(0.0, 1500.0), kTurn), 670.0, 1e-9);
  // And to the right, mirrored.
  EXPECT_NEAR(turn_clearance(0.0, 0.0, 1.0, 0.0, zone_at(0.0, -1500.0), kTurn), 670.0, 1e-9);
  // Heading straight at the centre from D: either circle, sqrt(D^2 + r^2) - r - R - m.
  for (const double d : {1000.0, 1500.0, 3000.0}) {
    EXPECT_NEAR(turn_clearance(0.0, 0.0, 1.0, 0.0, zone_at(d, 0.0), kTurn),
                std::sqrt(d * d + kTurn * kTurn) - kTurn - kRadius - kMargin, 1e-9);
  }
  // Zero where the turn just grazes R + m: D^2 = (r + R + m)^2 - r^2.
  const double graze = std::sqrt(std::pow(kTurn + kRadius + kMargin, 2) - kTurn * kTurn);
  EXPECT_NEAR(turn_clearance(0.0, 0.0, 1.0, 0.0, zone_at(graze, 0.0), kTurn), 0.0, 1e-9);
  // Continuous where the side flips (just left and just right of the centre line).
  const double eps = 1e-7;
  EXPECT_NEAR(turn_clearance(0.0, 0.0, std::cos(eps), std::sin(eps), zone_at(2000.0, 0.0), kTurn),
              turn_clearance(0.0, 0.0, std::cos(-eps), std::sin(-eps), zone_at(2000.0, 0.0), kTurn),
              1e-3);
}

TEST(TurnClearance, EqualsTheLiteralFormAndItsGradientTheCentralDifferences) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> where(-4000.0, 4000.0), angle(-3.1, 3.1);
  for (int trial = 0; trial < 200; ++trial) {
    const double px = where(rng), py = where(rng), theta = angle(rng);
    const BarrierZone zone = zone_at(where(rng), where(rng));
    const auto h = [&](double x, double y, double t) {
      return turn_clearance(x, y, std::cos(t), std::sin(t), zone, kTurn);
    };
    const TurnClearance g =
        turn_clearance_and_gradient(px, py, std::cos(theta), std::sin(theta), zone, kTurn);
    EXPECT_EQ(g.value, h(px, py, theta));
    EXPECT_NEAR(g.value,
                literal_turn_clearance(px, py, theta, zone.cx, zone.cy, kTurn, kRadius, kMargin),
                1e-8);
    const double step = 1e-4;
    EXPECT_NEAR(g.d_px, (h(px + step, py, theta) - h(px - step, py, theta)) / (2 * step), 1e-6);
    EXPECT_NEAR(g.d_py, (h(px, py + step, theta) - h(px, py - step, theta)) / (2 * step), 1e-6);
    const double t_step = 1e-7;
    EXPECT_NEAR(g.d_theta, (h(px, py, theta + t_step) - h(px, py, theta - t_step)) / (2 * t_step),
                1e-3 * std::max(1.0, std::abs(g.d_theta)));
  }
}

TEST(TurnClearance, PerSubstepGammaCompoundsToThePeriodsGamma) {
  for (const int substeps : {1, 5, 7}) {
    const double keep = 1.0 - barrier_substep_gamma(0.2, substeps);
    EXPECT_NEAR(std::pow(keep, substeps), 0.8, 1e-14);
  }
}

Scenario example(int number) {
  return read_scenario_file(std::string(ETDMPC_SOURCE_DIR) + "/data/scenarios/paper-example-" +
                            std::to_string(number) + ".json");
}

/// Example 3's first UAV put 1.6 km short of a zone's edge and heading at it, the barrier on.
LocalFhocpData heading_at_zone(ZoneModel model) {
  const Scenario s = example(3);
  LocalFhocpData d = local_fhocp_data(s, 0, 0.0, initial_estimates(s));
  const NoFlyZone& zone = s.zones.at(0);
  d.state = {zone.center.x() - zone.radius - 1600.0, zone.center.y() - 200.0, 0.05, 150.0};
  d.zone_model = model;
  d.zone_barrier = {true, 0.2, 1.0e5, kMargin};
  return d;
}

/// The barrier's penalty by its definition: nodes from propagate(), h from both circles.
double literal_barrier(const LocalFhocpData& d, const Vector& x) {
  const auto nodes = testing::literal_nodes(d.state, x, d.intervals, d.delta, d.substeps);
  const double r = std::abs(d.state.v) / d.limits.omega_max;
  const double keep = std::pow(1.0 - d.zone_barrier.gamma, 1.0 / d.substeps);
  double total = 0.0;
  for (const NoFlyZone& zone : d.zones) {
    const auto h = [&](const UnicycleState<double>& z) {
      return literal_turn_clearance(z.px, z.py, z.theta, zone.center.x(), zone.center.y(), r,
                                    zone.radius, d.zone_barrier.margin);
    };
    for (std::size_t n = 1; n < nodes.size(); ++n) {
      total += d.zone_barrier.weight * std::max(0.0, keep * h(nodes[n - 1]) - h(nodes[n]));
    }
  }
  return total;
}

TEST(ZoneBarrierPenalty, EqualsItsLiteralFormAndItsGradientTheCentralDifferences) {
  LocalFhocpData d = heading_at_zone(ZoneModel::kPaperPenalty);
  d.weights.mu = 0.0;  // the barrier alone: (28)'s switch would make differences jump
  const LocalFhocp p(d);
  std::mt19937_64 rng(17);
  int active = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const Vector x = random_point(p, rng);
    const double barrier = p.cost_terms(x).barrier;
    if (barrier > 0.0) ++active;
    EXPECT_NEAR(barrier, literal_barrier(d, x), 1e-6 * std::max(1.0, barrier));
    Vector g(p.dimension());
    const double f = p.cost_and_gradient(x, g);
    EXPECT_EQ(f, p.cost(x));
    const Vector fd = central_difference_gradient(p, x);
    EXPECT_LE((g - fd).cwiseAbs().maxCoeff() / fd.cwiseAbs().maxCoeff(), 1e-5);
  }
  EXPECT_GE(active, 15);  // heading at the zone, most random plans break the condition
}

TEST(ZoneBarrierPenalty, BatchEqualsCostBitForBit) {
  // Shipped problems with two zones added on the track, and the barrier on: within a batch some
  // candidates break the condition at a node and others do not.
  const auto files = fhocp_files_in(std::string(ETDMPC_SOURCE_DIR) + "/data/fhocp");
  std::mt19937_64 rng(29);
  int broken = 0, kept = 0;
  for (std::size_t f = 0; f < files.size(); f += 3) {
    LocalFhocpData d = read_fhocp_file(files[f]).data;
    const Eigen::Vector2d p0(d.state.px, d.state.py);
    const Eigen::Vector2d heading(std::cos(d.state.theta), std::sin(d.state.theta));
    d.zones = {NoFlyZone{p0 + 1500.0 * heading, 300.0, 500.0},
               NoFlyZone{p0 + 600.0 * heading + Eigen::Vector2d(-heading.y(), heading.x()) * 700.0,
                         100.0, 300.0}};
    if (d.weights.mu == 0.0) d.weights.mu = 3e10;
    d.zone_model = ZoneModel::kPaperPenalty;
    d.zone_barrier = {true, 0.3, 1.0e4, 0.0};
    const LocalFhocp p(d);
    for (const int columns : {1, 5, 8, 13, 40}) {
      Eigen::MatrixXd x(p.dimension(), columns);
      for (int k = 0; k < columns; ++k) x.col(k) = random_point(p, rng);
      Vector costs(columns);
      p.cost_batch(x, costs);
      for (int k = 0; k < columns; ++k) {
        ASSERT_EQ(costs[k], p.cost(x.col(k))) << files[f] << ", column " << k;
        (p.cost_terms(x.col(k)).barrier > 0.0 ? broken : kept) += 1;
      }
    }
  }
  EXPECT_GT(broken, 20);
  EXPECT_GT(kept, 20);
}

TEST(ZoneBarrierPenalty, ZonesOutOfReachAddNothingAndLeaveTheCostAsWithoutTheBarrier) {
  // A zone whose turn clearance is just beyond what barrier_can_act lets matter: skipped, so the
  // cost is the barrier-less one bit for bit; and no plan within the bounds breaks its condition.
  LocalFhocpData d = heading_at_zone(ZoneModel::kPaperPenalty);
  const double r = d.state.v / d.limits.omega_max;
  const double h = d.delta / d.substeps;
  const double gamma_s = barrier_substep_gamma(d.zone_barrier.gamma, d.substeps);
  const double step = (d.state.v + d.limits.a_max * d.delta * d.intervals + r * d.limits.omega_max) * h;
  const double reach = step / gamma_s + (d.num_nodes() - 2) * step;  // least h0 that is skipped
  // Straight ahead, h0 = sqrt(D^2 + r^2) - r - R - m: put the zone where h0 = reach + 1 m.
  const double radius = d.zones[0].radius;
  const double offset = reach + 1.0 + r + radius + d.zone_barrier.margin;
  const double distance = std::sqrt(offset * offset - r * r);
  d.zones = {NoFlyZone{{d.state.px + distance * std::cos(d.state.theta),
                        d.state.py + distance * std::sin(d.state.theta)},
                       radius, radius}};
  d.weights.mu = 0.0;
  LocalFhocpData off = d;
  off.zone_barrier.enabled = false;
  const LocalFhocp with(d), without(off);
  std::mt19937_64 rng(31);
  for (int trial = 0; trial < 300; ++trial) {
    Vector x = random_point(with, rng);
    if (trial % 3 == 0) {  // full throttle straight ahead: the fastest approach
      for (int k = 0; k < d.intervals; ++k) x[2 * k] = d.limits.a_max, x[2 * k + 1] = 0.0;
    }
    EXPECT_EQ(with.cost(x), without.cost(x));
    EXPECT_EQ(literal_barrier(d, x), 0.0);
  }
  // Near (h0 = 200 m), full throttle at the zone breaks the condition and the barrier says so.
  const double near = 200.0 + r + radius + d.zone_barrier.margin;
  const double near_distance = std::sqrt(near * near - r * r);
  d.zones[0].center = {d.state.px + near_distance * std::cos(d.state.theta),
                       d.state.py + near_distance * std::sin(d.state.theta)};
  const LocalFhocp kept(d);
  Vector x(kept.dimension());
  for (int k = 0; k < d.intervals; ++k) x[2 * k] = d.limits.a_max, x[2 * k + 1] = 0.0;
  EXPECT_GT(kept.cost_terms(x).barrier, 0.0);
  EXPECT_NEAR(kept.cost_terms(x).barrier, literal_barrier(d, x),
              1e-6 * kept.cost_terms(x).barrier);
}

TEST(ZoneBarrierConstraints, RowsAreTheConditionAndTheJacobianTheCentralDifferences) {
  const LocalFhocpData d = heading_at_zone(ZoneModel::kClearanceConstraint);
  const LocalFhocp p(d);
  const int k2 = 2 * d.intervals;
  ASSERT_EQ(p.num_inequalities(), k2 + d.intervals * d.substeps);
  std::mt19937_64 rng(37);
  const double r = d.state.v / d.limits.omega_max;
  const double keep = std::pow(1.0 - d.zone_barrier.gamma, 1.0 / d.substeps);
  const NoFlyZone& zone = d.zones[0];
  for (int trial = 0; trial < 5; ++trial) {
    const Vector x = random_point(p, rng);
    EXPECT_EQ(p.cost_terms(x).barrier, 0.0);  // constraints, not a penalty, under this model
    Vector c(p.num_inequalities());
    p.inequalities(x, c);
    const auto nodes = testing::literal_nodes(d.state, x, d.intervals, d.delta, d.substeps);
    const auto h = [&](const UnicycleState<double>& z) {
      return literal_turn_clearance(z.px, z.py, z.theta, zone.center.x(), zone.center.y(), r,
                                    zone.radius, d.zone_barrier.margin);
    };
    for (int n = 1; n < d.num_nodes(); ++n) {
      EXPECT_NEAR(c[k2 + n - 1], keep * h(nodes[n - 1]) - h(nodes[n]), 1e-6);
    }
    Eigen::MatrixXd jacobian(p.num_inequalities(), p.dimension());
    p.inequality_jacobian(x, jacobian);
    const Eigen::MatrixXd fd = testing::central_difference_jacobian(p, x);
    EXPECT_LE((jacobian - fd).cwiseAbs().maxCoeff() / fd.cwiseAbs().maxCoeff(), 1e-5);
  }
}

TEST(ZoneBarrierFile, AnFhocpFileCarriesTheBarrier) {
  const LocalFhocpData d = heading_at_zone(ZoneModel::kPaperPenalty);
  const LocalFhocpData back = local_fhocp_data_from_json(to_json(d), "fhocp");
  EXPECT_TRUE(back.zone_barrier.enabled);
  EXPECT_EQ(back.zone_barrier.gamma, d.zone_barrier.gamma);
  EXPECT_EQ(back.zone_barrier.weight, d.zone_barrier.weight);
  EXPECT_EQ(back.zone_barrier.margin, d.zone_barrier.margin);
  std::mt19937_64 rng(41);
  const LocalFhocp p(d), q(back);
  const Vector x = random_point(p, rng);
  EXPECT_EQ(p.cost(x), q.cost(x));
}

}  // namespace
}  // namespace etdmpc::problems
