#include "problems/local_fhocp.hpp"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "fhocp_test_support.hpp"
#include "problems/no_fly_zone.hpp"

namespace etdmpc::problems {
namespace {

using testing::literal_nodes;
using testing::position;
using testing::trapezoid;

LocalFhocpData base_data(int intervals = 8, int substeps = 5) {
  LocalFhocpData d;
  d.intervals = intervals;
  d.delta = 0.5;
  d.substeps = substeps;
  d.limits = UnicycleLimits{};
  d.weights = FormationWeights{1.0, 1.0, 0.0, 0.0};
  return d;
}

// Straight-line track sampled at the nodes: p(t) = p0 + v t.
std::vector<Eigen::Vector2d> line_track(const LocalFhocpData& d, Eigen::Vector2d p0,
                                        Eigen::Vector2d v) {
  std::vector<Eigen::Vector2d> track;
  const double h = d.delta / d.substeps;
  for (int n = 0; n < d.num_nodes(); ++n) track.push_back(p0 + v * (n * h));
  return track;
}

TEST(LocalFhocp, TwoAgentRunningCostWorkedByHand) {
  // Agent i at (0,0) flying +x at 100 m/s with zero controls; its neighbour j at (0,100), same
  // velocity. Desired p_ij^d = (0,-90): the relative-position error is (0,-10) throughout, so
  // alpha * 100. N = 2, the centroid is (100t, 50); the reference (100t - 10, 50) leaves an error
  // of (10, 0), so beta * 100. Both constant over Tp = 4 s: J = 4 * (100 + 100) = 800.
  LocalFhocpData d = base_data();
  d.state = {0, 0, 0, 100};
  d.num_agents = 2;
  d.neighbor_offsets = {{0, -90}};
  d.neighbor_positions = {line_track(d, {0, 100}, {100, 0})};
  d.others_sum = d.neighbor_positions[0];
  d.reference = line_track(d, {-10, 50}, {100, 0});
  const LocalFhocp problem(d);
  const Eigen::VectorXd zero = zero_plan(8);
  EXPECT_NEAR(problem.cost(zero), 800.0, 1e-9);
  const LocalCostTerms terms = problem.cost_terms(zero);
  EXPECT_NEAR(terms.formation, 400.0, 1e-9);
  EXPECT_NEAR(terms.centroid, 400.0, 1e-9);
  EXPECT_EQ(terms.penalty, 0.0);
  EXPECT_EQ(terms.control, 0.0);
}

// A random local problem with N agents, of which the first `neighbours` others are neighbours.
struct RandomCase {
  LocalFhocpData data;
  std::vector<std::vector<Eigen::Vector2d>> all_tracks;  // every other agent's track
};

RandomCase random_case(std::uint64_t seed, int n_agents, int neighbours) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> pos(-3000, 3000), vel(-150, 150), off(-1500, 1500);
  RandomCase c{base_data(), {}};
  LocalFhocpData& d = c.data;
  d.state = {pos(rng), pos(rng), 0.4, 140};
  d.num_agents = n_agents;
  d.weights = {0.7, 1.3, 0.0, 5.0};
  d.others_sum.assign(static_cast<std::size_t>(d.num_nodes()), Eigen::Vector2d::Zero());
  for (int j = 0; j < n_agents - 1; ++j) {
    c.all_tracks.push_back(line_track(d, {pos(rng), pos(rng)}, {vel(rng), vel(rng)}));
    for (int n = 0; n < d.num_nodes(); ++n) d.others_sum[n] += c.all_tracks.back()[n];
    if (j < neighbours) {
      d.neighbor_positions.push_back(c.all_tracks.back());
      d.neighbor_offsets.emplace_back(off(rng), off(rng));
    }
  }
  d.reference = line_track(d, {pos(rng), pos(rng)}, {150, 0});
  return c;
}

Eigen::VectorXd random_controls(std::uint64_t seed, const LocalFhocp& p) {
  std::mt19937_64 rng(seed);
  Eigen::VectorXd x(p.dimension());
  for (int k = 0; k < x.size(); ++k) {
    x[k] = std::uniform_real_distribution<double>(p.lower()[k], p.upper()[k])(rng);
  }
  return x;
}

TEST(LocalFhocp, CostEqualsLiteralRunningCost21) {
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const RandomCase c = random_case(seed, 6, 3);
    const LocalFhocp problem(c.data);
    const Eigen::VectorXd x = random_controls(seed + 100, problem);
    const auto& d = c.data;
    const auto nodes = literal_nodes(d.state, x, d.intervals, d.delta, d.substeps);
    const double h = d.delta / d.substeps;
    double formation = 0, centroid = 0;
    for (int n = 0; n < d.num_nodes(); ++n) {
      const Eigen::Vector2d p = position(nodes[n]);
      double f = 0;
      for (std::size_t j = 0; j < d.neighbor_offsets.size(); ++j) {  // (21), first term
        f += d.weights.alpha *
             (p - d.neighbor_positions[j][n] - d.neighbor_offsets[j]).squaredNorm();
      }
      Eigen::Vector2d sum = p;  // (21), second term: own + neighbours + non-neighbours
      for (const auto& track : c.all_tracks) sum += track[n];
      const double g = d.weights.beta * (sum / d.num_agents - d.reference[n]).squaredNorm();
      formation += trapezoid(n, d.num_nodes(), h) * f;
      centroid += trapezoid(n, d.num_nodes(), h) * g;
    }
    double effort = 0;
    for (int k = 0; k < d.intervals; ++k) {
      effort +=
          std::pow(x[2 * k] / d.limits.a_max, 2) + std::pow(x[2 * k + 1] / d.limits.omega_max, 2);
    }
    const double control = d.weights.gamma * d.delta * effort;
    const double expected = formation + centroid + control;
    EXPECT_NEAR(problem.cost(x), expected, 1e-10 * expected) << "seed " << seed;
    const LocalCostTerms terms = problem.cost_terms(x);
    EXPECT_NEAR(terms.formation, formation, 1e-10 * expected);
    EXPECT_NEAR(terms.centroid, centroid, 1e-10 * expected);
    EXPECT_NEAR(terms.control, control, 1e-12 * (1 + control));
  }
}

TEST(LocalFhocp, CentroidTermEqualsBruteForceSumOverAllAgents) {
  // With alpha = 0 only the centroid term is left; it must equal a brute-force sum over all N
  // agents' positions at every node, though the problem only ever sees their precomputed sum.
  RandomCase c = random_case(42, 12, 2);
  c.data.weights = {0.0, 1.0, 0.0, 0.0};
  const LocalFhocp problem(c.data);
  const Eigen::VectorXd x = random_controls(43, problem);
  const auto& d = c.data;
  const auto nodes = literal_nodes(d.state, x, d.intervals, d.delta, d.substeps);
  double expected = 0;
  for (int n = 0; n < d.num_nodes(); ++n) {
    std::vector<Eigen::Vector2d> everyone{position(nodes[n])};
    for (const auto& track : c.all_tracks) everyone.push_back(track[n]);
    Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
    for (const auto& p : everyone) centroid += p;
    centroid /= static_cast<double>(everyone.size());
    expected += trapezoid(n, d.num_nodes(), d.delta / d.substeps) *
                (centroid - d.reference[n]).squaredNorm();
  }
  ASSERT_EQ(c.all_tracks.size() + 1, 12u);
  EXPECT_NEAR(problem.cost(x), expected, 1e-10 * expected);
}

TEST(LocalFhocp, PenaltyIsSummedOverNodesAndZones) {
  // One agent flying at a zone: the penalty equals the literal (28)-(29) summed over nodes 1..K*s.
  LocalFhocpData d = base_data();
  d.state = {0, 0, 0.05, 150};
  d.num_agents = 1;
  d.others_sum.assign(static_cast<std::size_t>(d.num_nodes()), Eigen::Vector2d::Zero());
  d.reference = line_track(d, {0, 0}, {150, 0});
  d.weights = {1.0, 1.0, 3e10, 0.0};
  d.zones = {NoFlyZone{{1500, 0}, 600, 1200}, NoFlyZone{{900, 400}, 200, 500}};
  const LocalFhocp problem(d);
  Eigen::VectorXd x = zero_plan(8);
  x[1] = 0.1;
  x[3] = -0.15;
  const auto nodes = literal_nodes(d.state, x, d.intervals, d.delta, d.substeps);
  double expected = 0;
  for (int n = 1; n < d.num_nodes(); ++n) {
    for (const auto& zone : d.zones) {
      const Eigen::Vector2d p = position(nodes[n]);
      const double dist = (zone.center - p).norm();
      const double sigma = line_of_sight_angle(p, nodes[n].theta, zone.center);
      expected +=
          d.weights.mu * zone_switch(dist, sigma, zone.d_safe) * std::cos(sigma) / (dist * dist);
    }
  }
  ASSERT_GT(expected, 0.0);
  EXPECT_NEAR(problem.cost_terms(x).penalty, expected, 1e-9 * expected);
}

TEST(LocalFhocp, AirspeedConstraintsAtIntervalEnds) {
  LocalFhocpData d = base_data(3, 2);
  d.state = {0, 0, 0, 65};
  d.num_agents = 1;
  d.others_sum.assign(static_cast<std::size_t>(d.num_nodes()), Eigen::Vector2d::Zero());
  d.reference = d.others_sum;
  const LocalFhocp problem(d);
  Eigen::VectorXd x(6);
  x << -10, 0, -10, 0, 10, 0;  // v: 65 -> 60 -> 55 -> 60
  Eigen::VectorXd c(6);
  problem.inequalities(x, c);
  EXPECT_DOUBLE_EQ(c[0], 0.0);  // v_min - 60
  EXPECT_DOUBLE_EQ(c[2], 5.0);  // v_min - 55 > 0: violated
  EXPECT_DOUBLE_EQ(c[5], 60.0 - 250.0);
  EXPECT_DOUBLE_EQ(problem.max_violation(x), 5.0);
  Eigen::MatrixXd jac(6, 6);
  problem.inequality_jacobian(x, jac);
  // Finite differences of a linear function are exact up to rounding.
  for (int k = 0; k < 6; ++k) {
    Eigen::VectorXd xp = x;
    xp[k] += 1.0;
    Eigen::VectorXd cp(6);
    problem.inequalities(xp, cp);
    EXPECT_TRUE(((cp - c) - jac.col(k)).cwiseAbs().maxCoeff() < 1e-12) << k;
  }
}

TEST(LocalFhocp, BoundsAreControlLimits) {
  LocalFhocpData d = base_data(2, 1);
  d.num_agents = 1;
  d.others_sum.assign(3, Eigen::Vector2d::Zero());
  d.reference = d.others_sum;
  const LocalFhocp problem(d);
  EXPECT_EQ(problem.dimension(), 4);
  EXPECT_EQ(problem.num_inequalities(), 4);
  EXPECT_DOUBLE_EQ(problem.upper()[0], 10.0);
  EXPECT_DOUBLE_EQ(problem.lower()[1], -0.15);
}

TEST(LocalFhocp, RejectsInconsistentData) {
  LocalFhocpData d = base_data();
  d.num_agents = 2;
  d.neighbor_offsets = {{0, 0}};  // an offset but no track
  d.others_sum.assign(static_cast<std::size_t>(d.num_nodes()), Eigen::Vector2d::Zero());
  d.reference = d.others_sum;
  EXPECT_THROW(LocalFhocp{d}, std::invalid_argument);
}

}  // namespace
}  // namespace etdmpc::problems
