// LocalFhocp::cost_batch evaluates several candidates per SIMD register (batch_rollout.hpp); it
// must return, column by column, exactly what cost() returns: PSO evaluates its swarm through
// cost_batch, so any difference would change closed-loop records.
#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "problems/fhocp_file.hpp"
#include "problems/local_fhocp.hpp"

namespace etdmpc::problems {
namespace {

const std::string kLibrary = std::string(ETDMPC_SOURCE_DIR) + "/data/fhocp";
// Single columns, a partial block, one block, block + tail, several blocks, the paper's swarm.
const int kColumnCounts[] = {1, 3, 4, 5, 8, 40, 41};

/// Candidates uniform in the bounds (a swarm's first iteration) and, from column 1 on every other
/// column, near `centre` (a converging swarm).
Eigen::MatrixXd candidates(const LocalFhocp& p, int columns, const Eigen::VectorXd& centre,
                           std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Eigen::MatrixXd x(p.dimension(), columns);
  for (int k = 0; k < columns; ++k) {
    for (int j = 0; j < p.dimension(); ++j) {
      const double width = p.upper()[j] - p.lower()[j];
      const double near = centre[j] + 0.05 * width * (unit(rng) - 0.5);
      x(j, k) = k % 2 == 1 ? std::clamp(near, p.lower()[j], p.upper()[j])
                           : p.lower()[j] + unit(rng) * width;
    }
  }
  return x;
}

/// Compares cost_batch with cost() column by column, bit for bit; returns how many columns have
/// a positive zone penalty.
int expect_batch_equals_cost(const LocalFhocp& p, const Eigen::MatrixXd& points) {
  Eigen::VectorXd costs = Eigen::VectorXd::Constant(points.cols(), -1.0);
  p.cost_batch(points, costs);
  int penalised = 0;
  for (Eigen::Index k = 0; k < points.cols(); ++k) {
    EXPECT_EQ(costs[k], p.cost(points.col(k))) << "column " << k << " of " << points.cols();
    if (p.cost_terms(points.col(k)).penalty > 0.0) ++penalised;
  }
  return penalised;
}

/// Two zones of the paper's size on the UAV's track: one ahead that it flies into, one beside its
/// path that it passes (cos(sigma) changes sign there), so that within one batch some candidates
/// are penalised at a node and others are not.
void add_zones_on_track(LocalFhocpData& d) {
  const Eigen::Vector2d p0(d.state.px, d.state.py);
  const Eigen::Vector2d heading(std::cos(d.state.theta), std::sin(d.state.theta));
  const Eigen::Vector2d left(-heading.y(), heading.x());
  d.zones = {NoFlyZone{p0 + 900.0 * heading, 500.0, 700.0},
             NoFlyZone{p0 + 300.0 * heading + 250.0 * left, 100.0, 400.0}};
  if (d.weights.mu == 0.0) d.weights.mu = 3e10;
}

TEST(LocalFhocpBatch, EqualsCostOnEveryLibraryProblemForBothZoneModels) {
  const std::vector<std::string> files = fhocp_files_in(kLibrary);
  ASSERT_GE(files.size(), 30u);
  std::mt19937_64 rng(5);
  int penalised = 0, unpenalised = 0;
  for (const std::string& name : files) {
    const FhocpFile f = read_fhocp_file(name);
    for (const ZoneModel model : {ZoneModel::kPaperPenalty, ZoneModel::kClearanceConstraint}) {
      LocalFhocpData d = f.data;
      if (d.zones.empty()) add_zones_on_track(d);  // zones active on every problem
      d.zone_model = model;
      const LocalFhocp p(d);
      for (const int columns : kColumnCounts) {
        SCOPED_TRACE(name + ", " + to_string(model) + ", " + std::to_string(columns) + " columns");
        const Eigen::MatrixXd x = candidates(p, columns, f.best_known.x, rng);
        const int n = expect_batch_equals_cost(p, x);
        if (model == ZoneModel::kPaperPenalty) {
          penalised += n;
          unpenalised += columns - n;
        } else {
          EXPECT_EQ(n, 0);  // the clearance model has no penalty in the cost
        }
      }
    }
  }
  // The comparison covered both kinds of candidate, so the lanes' masks were exercised.
  EXPECT_GT(penalised, 100);
  EXPECT_GT(unpenalised, 100);
}

TEST(LocalFhocpBatch, EqualsCostWhenLanesMixSeriesAndClosedFormCoefficients) {
  // |omega h| >= 0.5 takes interval_coefficients' closed form; the paper's limits never reach it
  // (0.15 rad/s * 0.1 s), so cost() is called outside the bounds here, with omega up to 8 rad/s
  // and the boundary 0.5 itself (closed form) beside 0 (series) in one block.
  const FhocpFile f = read_fhocp_file(kLibrary + "/paper-example-3-event-a1-k105.json");
  const LocalFhocp p(f.data);
  const double h = f.data.delta / f.data.substeps;
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> turn(-8.0, 8.0), accel(-10.0, 10.0);
  for (const int columns : kColumnCounts) {
    SCOPED_TRACE(std::to_string(columns) + " columns");
    Eigen::MatrixXd x(p.dimension(), columns);
    for (int k = 0; k < columns; ++k) {
      for (int i = 0; i < f.data.intervals; ++i) {
        x(2 * i, k) = accel(rng);
        x(2 * i + 1, k) = turn(rng);
      }
    }
    x(1, 0) = 0.5 / h;
    if (columns > 1) x(1, 1) = 0.0;
    if (columns > 2) x(1, 2) = -0.5 / h;
    expect_batch_equals_cost(p, x);
  }
}

/// A synthetic problem of K intervals and s sub-steps (the library has only K = 8, s = 5): two
/// neighbours on straight tracks, a reference line, one zone ahead, control weight gamma.
LocalFhocpData synthetic(int intervals, int substeps, double gamma) {
  LocalFhocpData d;
  d.intervals = intervals;
  d.substeps = substeps;
  d.delta = 0.5;
  d.state = {100.0, -50.0, 0.3, 150.0};
  d.num_agents = 4;
  d.weights = {1.0, 1.0, gamma, 1e9};
  const int nodes = d.num_nodes();
  const double h = d.delta / substeps;
  auto track = [&](Eigen::Vector2d start, Eigen::Vector2d velocity) {
    std::vector<Eigen::Vector2d> t;
    for (int n = 0; n < nodes; ++n) t.push_back(start + velocity * (n * h));
    return t;
  };
  d.neighbor_offsets = {{-200.0, 100.0}, {-200.0, -100.0}};
  d.neighbor_positions = {track({300, 50}, {140, 20}), track({250, -200}, {150, 0})};
  d.others_sum = track({900, -300}, {440, 20});
  d.reference = track({0, 0}, {150, 0});
  d.zones = {NoFlyZone{{450.0, 50.0}, 150.0, 300.0}};
  return d;
}

TEST(LocalFhocpBatch, EqualsCostForAnyHorizonSubstepsAndControlWeight) {
  std::mt19937_64 rng(13);
  for (const int intervals : {1, 3, 8}) {
    for (const int substeps : {1, 2, 5}) {
      for (const double gamma : {0.0, 100.0}) {
        const LocalFhocp p(synthetic(intervals, substeps, gamma));
        for (const int columns : kColumnCounts) {
          SCOPED_TRACE("K = " + std::to_string(intervals) + ", s = " + std::to_string(substeps) +
                       ", gamma = " + std::to_string(gamma) + ", " + std::to_string(columns) +
                       " columns");
          expect_batch_equals_cost(
              p, candidates(p, columns, Eigen::VectorXd::Zero(p.dimension()), rng));
        }
      }
    }
  }
}

TEST(LocalFhocpBatch, ReadsColumnsOfABlockWithALargerStride) {
  // A block of a taller matrix: column k starts at data + k * outerStride, not k * rows.
  const FhocpFile f = read_fhocp_file(kLibrary + "/paper-example-1-distributed-a1-k000.json");
  const LocalFhocp p(f.data);
  std::mt19937_64 rng(17);
  const Eigen::MatrixXd x = candidates(p, 9, f.best_known.x, rng);
  Eigen::MatrixXd tall = Eigen::MatrixXd::Constant(p.dimension() + 3, 9, 1e6);
  tall.topRows(p.dimension()) = x;
  Eigen::VectorXd from_block(9), from_matrix(9);
  p.cost_batch(tall.topRows(p.dimension()), from_block);
  p.cost_batch(x, from_matrix);
  for (int k = 0; k < 9; ++k) {
    EXPECT_EQ(from_block[k], p.cost(x.col(k))) << "column " << k;
    EXPECT_EQ(from_matrix[k], from_block[k]) << "column " << k;
  }
}

}  // namespace
}  // namespace etdmpc::problems
