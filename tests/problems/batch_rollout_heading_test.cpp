// The fast-kernels build carries the prediction's heading cosine and sine across intervals by the
// rotation recurrence instead of taking them from libm at each interval start (batch_rollout.hpp,
// CarryHeading). Both forms are checked here, in every build, against node states propagated
// afresh in closed form from each interval's start (fhocp_test_support.hpp): the carried form
// drifts by rounding only, a bound the fast-kernels build's docs state.
#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "fhocp_test_support.hpp"
#include "problems/batch_rollout.hpp"
#include "problems/fhocp_file.hpp"
#include "problems/local_fhocp.hpp"

namespace etdmpc::problems {
namespace {

constexpr int kLanes = 8;
/// m: far below anything a position means here (the horizon flies about 600 m).
constexpr double kPositionBound = 1e-10;

/// The largest distance between rollout_lanes' node positions (lane l: column l of `plans`) and
/// the literal closed-form ones.
template <bool CarryHeading>
double worst_position_error(const LocalFhocpData& d, const Eigen::MatrixXd& plans) {
  std::vector<std::vector<UnicycleState<double>>> literal;
  for (int l = 0; l < kLanes; ++l) {
    literal.push_back(
        testing::literal_nodes(d.state, plans.col(l), d.intervals, d.delta, d.substeps));
  }
  double worst = 0.0;
  rollout_lanes<kLanes, CarryHeading>(
      d.state, plans.data(), plans.outerStride(), d.intervals, d.delta, d.substeps,
      [&](int node, const LaneNodes<kLanes>& s) {
        for (int l = 0; l < kLanes; ++l) {
          const Eigen::Vector2d p(s.px[l], s.py[l]);
          worst = std::max(worst, (p - testing::position(literal[l][node])).norm());
        }
      });
  return worst;
}

TEST(BatchRolloutHeading, BothFormsFollowTheClosedFormOnEveryLibraryProblem) {
  const auto files = fhocp_files_in(std::string(ETDMPC_SOURCE_DIR) + "/data/fhocp");
  ASSERT_GE(files.size(), 30u);
  std::mt19937_64 rng(7);
  double worst_libm = 0.0, worst_carried = 0.0;
  for (const std::string& name : files) {
    const FhocpFile f = read_fhocp_file(name);
    const LocalFhocpData& d = f.data;
    // The recorded and best-known solutions, then random plans within the limits (turning hard
    // both ways: the recurrence's rounding grows with the angle turned).
    Eigen::MatrixXd plans(2 * d.intervals, kLanes);
    plans.col(0) = f.recorded.x;
    plans.col(1) = f.best_known.x;
    for (int l = 2; l < kLanes; ++l)
      plans.col(l) = testing::random_plan(d.intervals, d.limits, rng);
    const double libm = worst_position_error<false>(d, plans);
    const double carried = worst_position_error<true>(d, plans);
    EXPECT_LE(libm, kPositionBound) << name;
    EXPECT_LE(carried, kPositionBound) << name;
    worst_libm = std::max(worst_libm, libm);
    worst_carried = std::max(worst_carried, carried);
  }
  RecordProperty("worst_libm_heading_m", std::to_string(worst_libm));
  RecordProperty("worst_carried_heading_m", std::to_string(worst_carried));
}

TEST(BatchRolloutHeading, TheCarriedHeadingIsNotTheLibmOneBitForBit) {
  // The two forms are different arithmetic: were they equal, the check above would not be
  // checking the recurrence across intervals at all.
  std::mt19937_64 rng(3);
  const FhocpFile f = read_fhocp_file(std::string(ETDMPC_SOURCE_DIR) +
                                      "/data/fhocp/paper-example-1-distributed-a1-k000.json");
  const LocalFhocpData& d = f.data;
  Eigen::MatrixXd plans(2 * d.intervals, kLanes);
  for (int l = 0; l < kLanes; ++l) plans.col(l) = testing::random_plan(d.intervals, d.limits, rng);
  Lanes<kLanes> last_libm, last_carried;
  rollout_lanes<kLanes, false>(d.state, plans.data(), plans.outerStride(), d.intervals, d.delta,
                               d.substeps,
                               [&](int, const LaneNodes<kLanes>& s) { last_libm = s.px; });
  rollout_lanes<kLanes, true>(d.state, plans.data(), plans.outerStride(), d.intervals, d.delta,
                              d.substeps,
                              [&](int, const LaneNodes<kLanes>& s) { last_carried = s.px; });
  EXPECT_FALSE((last_libm == last_carried).all());
}

}  // namespace
}  // namespace etdmpc::problems
