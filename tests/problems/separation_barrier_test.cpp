// The separation barrier (separation_barrier.hpp): which UAVs enter a problem (hand-made tracks),
// the penalty against its literal form (propagate() afresh, the distance to the other's track at
// each node), its gradient by central differences, the batch path bit for bit, the FHOCP file,
// and the builder's choice of conflicts.
#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "fhocp_test_support.hpp"
#include "problems/fhocp_builder.hpp"
#include "problems/fhocp_file.hpp"
#include "problems/local_fhocp.hpp"
#include "problems/scenario.hpp"
#include "problems/separation_barrier.hpp"

namespace etdmpc::problems {
namespace {

using Vector = Eigen::VectorXd;
using testing::random_point;
using Track = std::vector<Eigen::Vector2d>;

Track straight(Eigen::Vector2d start, Eigen::Vector2d step, int nodes) {
  Track t;
  for (int n = 0; n < nodes; ++n) t.push_back(start + n * step);
  return t;
}

TEST(ConflictingAgents, AreThoseWhoseTracksComeWithinTheDistanceAtSomeNode) {
  const int nodes = 41;
  const Track own = straight({0.0, 0.0}, {15.0, 0.0}, nodes);
  std::vector<Track> tracks = {
      own,                                                // agent 0: itself
      straight({600.0, 390.0}, {0.0, -10.0}, nodes),      // crosses 0's track: near at node ~40
      straight({0.0, 450.0}, {15.0, 0.0}, nodes),         // parallel, 450 m off: never within 400
      straight({0.0, 399.0}, {15.0, 0.0}, nodes),         // parallel, 399 m off: within 400
      straight({50000.0, 0.0}, {-15.0, 0.0}, nodes)};     // far: skipped before any node
  const auto track_of = [&](int j) -> const Track& { return tracks[j]; };
  EXPECT_EQ(conflicting_agents(0, 5, own, track_of, 400.0, 1000.0), (std::vector<int>{1, 3}));
  EXPECT_EQ(conflicting_agents(0, 5, own, track_of, 100.0, 1000.0), (std::vector<int>{1}));
  EXPECT_TRUE(conflicting_agents(0, 5, {}, track_of, 400.0, 1000.0).empty());
}

Scenario example(int number) {
  return read_scenario_file(std::string(ETDMPC_SOURCE_DIR) + "/data/scenarios/paper-example-" +
                            std::to_string(number) + ".json");
}

/// Example 1's first UAV with two others' tracks crossing close ahead of it.
LocalFhocpData crossing() {
  const Scenario s = example(1);
  LocalFhocpData d = local_fhocp_data(s, 0, 0.0, initial_estimates(s));
  const Eigen::Vector2d p0(d.state.px, d.state.py);
  const Eigen::Vector2d heading(std::cos(d.state.theta), std::sin(d.state.theta));
  const Eigen::Vector2d left(-heading.y(), heading.x());
  const int nodes = d.num_nodes();
  const double h = d.delta / d.substeps;
  d.separation = {true, 100.0, 300.0, 0.2, 1.0e5};
  d.separation_tracks = {straight(p0 + 300.0 * heading + 250.0 * left, -150.0 * h * left, nodes),
                         straight(p0 + 200.0 * heading - 50.0 * left, 30.0 * h * heading, nodes)};
  return d;
}

double literal_separation(const LocalFhocpData& d, const Vector& x) {
  const auto nodes = testing::literal_nodes(d.state, x, d.intervals, d.delta, d.substeps);
  const double keep = std::pow(1.0 - d.separation.gamma, 1.0 / d.substeps);
  double total = 0.0;
  for (const Track& q : d.separation_tracks) {
    const auto h = [&](std::size_t n) {
      return (testing::position(nodes[n]) - q[n]).norm() - d.separation.min;
    };
    for (std::size_t n = 1; n < nodes.size(); ++n) {
      total += d.separation.weight * std::max(0.0, keep * h(n - 1) - h(n));
    }
  }
  return total;
}

TEST(SeparationBarrier, EqualsItsLiteralFormAndItsGradientTheCentralDifferences) {
  const LocalFhocpData d = crossing();
  const LocalFhocp p(d);
  std::mt19937_64 rng(43);
  int active = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const Vector x = random_point(p, rng);
    const double separation = p.cost_terms(x).separation;
    if (separation > 0.0) ++active;
    EXPECT_NEAR(separation, literal_separation(d, x), 1e-6 * std::max(1.0, separation));
    Vector g(p.dimension());
    EXPECT_EQ(p.cost_and_gradient(x, g), p.cost(x));
    const Vector fd = testing::central_difference_gradient(p, x);
    EXPECT_LE((g - fd).cwiseAbs().maxCoeff() / fd.cwiseAbs().maxCoeff(), 1e-5);
  }
  EXPECT_GE(active, 10);
}

TEST(SeparationBarrier, BatchEqualsCostBitForBit) {
  LocalFhocpData d = crossing();
  d.zone_barrier = {true, 0.3, 1.0e4, 0.0};  // both barriers at once share the scratch buffer
  d.zones = {NoFlyZone{{d.state.px + 1500.0, d.state.py}, 300.0, 500.0}};
  if (d.weights.mu == 0.0) d.weights.mu = 3e10;
  const LocalFhocp p(d);
  std::mt19937_64 rng(47);
  int active = 0;
  for (const int columns : {1, 4, 8, 13, 40}) {
    Eigen::MatrixXd x(p.dimension(), columns);
    for (int k = 0; k < columns; ++k) x.col(k) = random_point(p, rng);
    Vector costs(columns);
    p.cost_batch(x, costs);
    for (int k = 0; k < columns; ++k) {
      ASSERT_EQ(costs[k], p.cost(x.col(k))) << "column " << k;
      if (p.cost_terms(x.col(k)).separation > 0.0) ++active;
    }
  }
  EXPECT_GT(active, 10);
}

TEST(SeparationBarrier, AnFhocpFileCarriesItsTracks) {
  const LocalFhocpData d = crossing();
  const LocalFhocpData back = local_fhocp_data_from_json(to_json(d), "fhocp");
  ASSERT_EQ(back.separation_tracks.size(), 2u);
  EXPECT_EQ(back.separation.min, 100.0);
  std::mt19937_64 rng(53);
  const LocalFhocp p(d), q(back);
  const Vector x = random_point(p, rng);
  EXPECT_EQ(p.cost(x), q.cost(x));
}

TEST(SeparationBarrier, TheBuilderBringsInOnlyUavsWithAPredictedConflict) {
  Scenario s = example(1);
  s.separation.enabled = true;
  std::vector<AgentEstimate> estimates = initial_estimates(s);
  // As shipped the UAVs start kilometres apart: no conflict, no term.
  EXPECT_TRUE(local_fhocp_data(s, 0, 0.0, estimates).separation_tracks.empty());
  // Put the second UAV 250 m beside the first: within min + buffer = 400 m.
  estimates[1].state = estimates[0].state;
  estimates[1].state.py += 250.0;
  const LocalFhocpData d = local_fhocp_data(s, 0, 0.0, estimates);
  ASSERT_EQ(d.separation_tracks.size(), 1u);
  EXPECT_NEAR((d.separation_tracks[0][0] - Eigen::Vector2d(estimates[1].state.px,
                                                           estimates[1].state.py)).norm(),
              0.0, 1e-9);
}

}  // namespace
}  // namespace etdmpc::problems
