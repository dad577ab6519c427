#include "problems/central_fhocp.hpp"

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

CentralFhocpData three_agents() {
  CentralFhocpData d;
  d.states = {{-708, -1796, 1.18, 131}, {-1848, -53, 0.38, 154}, {-1546, 1130, -0.16, 138}};
  d.weights = {1.0, 1.0, 3e10, 100.0};
  d.edges = {{0, 1}, {1, 2}};
  d.edge_offsets = {{1000, -1000}, {-1000, -1000}};
  d.zones = {NoFlyZone{{-400, -1000}, 300, 1200}};
  for (int n = 0; n < d.num_nodes(); ++n) d.reference.emplace_back(-1000 + 150 * n * 0.1, 0);
  return d;
}

TEST(CentralFhocp, CostEqualsLiteral16PlusPenaltyAndControl) {
  const CentralFhocpData d = three_agents();
  const CentralFhocp problem(d);
  ASSERT_EQ(problem.dimension(), 48);
  ASSERT_EQ(problem.num_inequalities(), 48);
  std::mt19937_64 rng(5);
  for (int trial = 0; trial < 10; ++trial) {
    Eigen::VectorXd x(problem.dimension());
    for (int k = 0; k < x.size(); ++k) {
      x[k] = std::uniform_real_distribution<double>(problem.lower()[k], problem.upper()[k])(rng);
    }
    std::vector<std::vector<UnicycleState<double>>> nodes;
    double expected = 0;
    for (int i = 0; i < 3; ++i) {
      const Eigen::VectorXd u = x.segment(16 * i, 16);
      nodes.push_back(literal_nodes(d.states[i], u, d.intervals, d.delta, d.substeps));
      for (int k = 0; k < 8; ++k) {
        expected += d.weights.gamma * d.delta *
                    (std::pow(u[2 * k] / 10, 2) + std::pow(u[2 * k + 1] / 0.15, 2));
      }
      for (int n = 1; n < d.num_nodes(); ++n) {
        const Eigen::Vector2d p = position(nodes[i][n]);
        const auto& zone = d.zones[0];
        const double dist = (zone.center - p).norm();
        const double sigma = line_of_sight_angle(p, nodes[i][n].theta, zone.center);
        expected +=
            d.weights.mu * zone_switch(dist, sigma, zone.d_safe) * std::cos(sigma) / (dist * dist);
      }
    }
    for (int n = 0; n < d.num_nodes(); ++n) {  // (16) with A = {(1,2), (2,3)}
      const Eigen::Vector2d p1 = position(nodes[0][n]), p2 = position(nodes[1][n]),
                            p3 = position(nodes[2][n]);
      const double f = (p1 - p2 - d.edge_offsets[0]).squaredNorm() +
                       (p2 - p3 - d.edge_offsets[1]).squaredNorm() +
                       ((p1 + p2 + p3) / 3 - d.reference[n]).squaredNorm();
      expected += trapezoid(n, d.num_nodes(), 0.1) * f;
    }
    EXPECT_NEAR(problem.cost(x), expected, 1e-10 * expected) << trial;
  }
}

TEST(CentralFhocp, AirspeedConstraintsPerAgentBlock) {
  const CentralFhocp problem(three_agents());
  Eigen::VectorXd x = Eigen::VectorXd::Zero(48);
  x[16] = 10;  // agent 2 (v0 = 154) accelerates in its first interval: v_1 = 159
  Eigen::VectorXd c(48);
  problem.inequalities(x, c);
  EXPECT_DOUBLE_EQ(c[0], 60.0 - 131.0);
  EXPECT_DOUBLE_EQ(c[16], 60.0 - 159.0);
  EXPECT_DOUBLE_EQ(c[17], 159.0 - 250.0);
  EXPECT_DOUBLE_EQ(c[47], 138.0 - 250.0);
}

TEST(CentralFhocp, RejectsBadEdges) {
  CentralFhocpData d = three_agents();
  d.edges.emplace_back(0, 7);
  d.edge_offsets.emplace_back(0, 0);
  EXPECT_THROW(CentralFhocp{d}, std::invalid_argument);
}

}  // namespace
}  // namespace etdmpc::problems
