// The controller's cost options of Problem 2 (docs/design.md, "Controller options"): the slot and
// own-share forms of the centroid term, the consistency term and the control-rate term, each
// against a hand-worked value, its gradient against central differences, the batch against
// cost() bit for bit, and the FHOCP file round trip.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "fhocp_test_support.hpp"
#include "problems/fhocp_builder.hpp"
#include "problems/fhocp_file.hpp"
#include "problems/local_fhocp.hpp"
#include "problems/prediction.hpp"
#include "problems/scenario.hpp"

namespace etdmpc::problems {
namespace {

using Vector = Eigen::VectorXd;
using testing::central_difference_gradient;
using testing::random_plan;

Scenario example1() {
  return read_scenario_file(std::string(ETDMPC_SOURCE_DIR) +
                            "/data/scenarios/paper-example-1.json");
}

/// Agent 1 of Example 1 at t = 3 s, everyone (itself included) holding random plans.
LocalFhocpData data_with(Scenario s, CentroidTerm term, double consistency, double rate,
                         std::mt19937_64& rng) {
  s.centroid_term = term;
  s.weights.consistency = consistency;
  s.weights.control_rate = rate;
  std::vector<AgentEstimate> estimates = initial_estimates(s);
  for (AgentEstimate& e : estimates) e.controls = random_plan(s.timing.intervals(), s.limits, rng);
  return local_fhocp_data(s, 1, 3.0, estimates, {3.0, -0.05});
}

/// The running cost of one quadratic term, integrated by the FHOCP's own trapezoid rule over the
/// predicted positions: the independent reading of a term's definition.
template <typename Term>
double integrate(const LocalFhocpData& d, const Vector& x, Term&& term) {
  std::vector<Eigen::Vector2d> p =
      node_positions(d.state, x.data(), d.intervals, d.delta, d.substeps);
  const double h = d.delta / d.substeps;
  double sum = 0.0;
  for (int n = 0; n < d.num_nodes(); ++n) {
    const double w = (n == 0 || n == d.num_nodes() - 1) ? h / 2 : h;
    sum += w * term(n, p[n]);
  }
  return sum;
}

TEST(CostOptions, SlotTermIsBetaTimesTheDistanceToTheSlot) {
  std::mt19937_64 rng(1);
  const Scenario s = example1();
  const LocalFhocpData d = data_with(s, CentroidTerm::kSlot, 0.0, 0.0, rng);
  const LocalFhocp p(d);
  const Vector x = random_plan(d.intervals, d.limits, rng);
  const double by_hand = integrate(d, x, [&](int n, const Eigen::Vector2d& pos) {
    return s.weights.beta * (pos - (d.reference[n] + s.slots[1])).squaredNorm();
  });
  EXPECT_NEAR(p.cost_terms(x).centroid, by_hand, 1e-9 * by_hand);
  EXPECT_NEAR(p.cost(x), p.cost_terms(x).total(), 1e-9 * p.cost(x));
}

TEST(CostOptions, OwnShareMovesByTheCentreErrorNotNTimesIt) {
  std::mt19937_64 rng(2);
  const Scenario s = example1();
  const LocalFhocpData d = data_with(s, CentroidTerm::kOwnShare, 0.0, 0.0, rng);
  const LocalFhocp p(d);
  const Vector x = random_plan(d.intervals, d.limits, rng);
  const double n_agents = s.num_agents();
  const double by_hand = integrate(d, x, [&](int n, const Eigen::Vector2d& pos) {
    const Eigen::Vector2d error = (d.own_track[n] + d.others_sum[n]) / n_agents - d.reference[n];
    return s.weights.beta * (pos - d.own_track[n] + error).squaredNorm();
  });
  EXPECT_NEAR(p.cost_terms(x).centroid, by_hand, 1e-9 * by_hand);
  // At the held plan (p = p^_i) both forms are beta ||e^||^2, but the pull differs: the gradient
  // of (21)'s term in the agent's own position is (2 beta / N) e^, the own share's 2 beta e^, so
  // with only the centroid term (alpha = gamma = 0) the whole gradient is N times larger.
  const Vector held = [&] {
    std::mt19937_64 again(2);
    std::vector<AgentEstimate> estimates = initial_estimates(s);
    for (AgentEstimate& e : estimates)
      e.controls = random_plan(s.timing.intervals(), s.limits, again);
    return estimates[1].controls;
  }();
  LocalFhocpData share = d;
  share.weights.alpha = share.weights.gamma = 0.0;
  LocalFhocpData paper = share;
  paper.centroid_term = CentroidTerm::kPaper;
  const LocalFhocp share_problem(share), paper_problem(paper);
  EXPECT_NEAR(share_problem.cost_terms(held).centroid, paper_problem.cost_terms(held).centroid,
              1e-9 * paper_problem.cost_terms(held).centroid);
  Vector g_share(held.size()), g_paper(held.size());
  share_problem.cost_and_gradient(held, g_share);
  paper_problem.cost_and_gradient(held, g_paper);
  EXPECT_LE((g_share - n_agents * g_paper).cwiseAbs().maxCoeff(),
            1e-9 * g_share.cwiseAbs().maxCoeff());
}

TEST(CostOptions, ConsistencyTermIsRhoTimesTheDeviationFromTheHeldTrack) {
  std::mt19937_64 rng(3);
  const Scenario s = example1();
  const LocalFhocpData d = data_with(s, CentroidTerm::kPaper, 7.5, 0.0, rng);
  const LocalFhocp p(d);
  const Vector x = random_plan(d.intervals, d.limits, rng);
  const double by_hand = integrate(d, x, [&](int n, const Eigen::Vector2d& pos) {
    return 7.5 * (pos - d.own_track[n]).squaredNorm();
  });
  EXPECT_NEAR(p.cost_terms(x).consistency, by_hand, 1e-9 * by_hand);
  // Folded into one quadratic per node for cost(): the same total.
  EXPECT_NEAR(p.cost(x), p.cost_terms(x).total(), 1e-9 * p.cost(x));
  // Flying the held plan itself costs no consistency.
  LocalFhocpData held = d;
  const Vector plan = [&] {
    std::mt19937_64 again(3);
    Scenario copy = s;
    copy.weights.consistency = 7.5;
    std::vector<AgentEstimate> estimates = initial_estimates(copy);
    for (AgentEstimate& e : estimates) {
      e.controls = random_plan(copy.timing.intervals(), copy.limits, again);
    }
    return estimates[1].controls;
  }();
  EXPECT_NEAR(LocalFhocp(held).cost_terms(plan).consistency, 0.0, 1e-12 * p.cost(x));
}

TEST(CostOptions, ControlRateIsTheSquaredJumpsFromTheLastAppliedControl) {
  std::mt19937_64 rng(4);
  const Scenario s = example1();
  LocalFhocpData d = data_with(s, CentroidTerm::kPaper, 0.0, 2.0, rng);
  const LocalFhocp p(d);
  // Worked by hand: u_{-1} = (3, -0.05); plan (a, w) = (3, -0.05) then (-7, 0.10) held.
  Vector x(2 * d.intervals);
  for (int k = 0; k < d.intervals; ++k) {
    x[2 * k] = k == 0 ? 3.0 : -7.0;
    x[2 * k + 1] = k == 0 ? -0.05 : 0.10;
  }
  const double jump = std::pow(10.0 / d.limits.a_max, 2) + std::pow(0.15 / d.limits.omega_max, 2);
  EXPECT_NEAR(p.cost_terms(x).control_rate, 2.0 * d.delta * jump, 1e-12);
}

TEST(CostOptions, GradientsMatchCentralDifferencesAndTheBatchMatchesCostBitForBit) {
  std::mt19937_64 rng(5);
  const Scenario s = example1();
  for (CentroidTerm term : {CentroidTerm::kPaper, CentroidTerm::kSlot, CentroidTerm::kOwnShare}) {
    for (const auto& [consistency, rate] :
         {std::pair{0.0, 0.0}, {3.0, 0.0}, {0.0, 50.0}, std::pair{3.0, 50.0}}) {
      SCOPED_TRACE(to_string(term) + " consistency " + std::to_string(consistency) + " rate " +
                   std::to_string(rate));
      const LocalFhocp p(data_with(s, term, consistency, rate, rng));
      Eigen::MatrixXd points(p.dimension(), 13);
      for (int k = 0; k < points.cols(); ++k) {
        points.col(k) = random_plan(p.data().intervals, p.data().limits, rng);
      }
      Vector batch(points.cols());
      p.cost_batch(points, batch);
      for (int k = 0; k < points.cols(); ++k) EXPECT_EQ(batch[k], p.cost(points.col(k)));
      const Vector x = points.col(0);
      Vector g(p.dimension());
      EXPECT_EQ(p.cost_and_gradient(x, g), p.cost(x));
      const Vector fd = central_difference_gradient(p, x);
      EXPECT_LE((g - fd).cwiseAbs().maxCoeff() / fd.cwiseAbs().maxCoeff(), 1e-6);
    }
  }
}

TEST(CostOptions, FhocpFilesKeepTheOptionsAndOldFilesReadAsThePapersProblem) {
  std::mt19937_64 rng(6);
  const Scenario s = example1();
  for (CentroidTerm term : {CentroidTerm::kSlot, CentroidTerm::kOwnShare}) {
    const LocalFhocpData d = data_with(s, term, 2.0, 40.0, rng);
    const LocalFhocp p(d);
    const LocalFhocpData back = local_fhocp_data_from_json(to_json(d), "problem");
    const Vector x = random_plan(d.intervals, d.limits, rng);
    EXPECT_EQ(LocalFhocp(back).cost(x), p.cost(x));
  }
  // (21)'s problem is written without the option fields, as before they existed.
  const nlohmann::json plain = to_json(data_with(s, CentroidTerm::kPaper, 0.0, 0.0, rng));
  for (const char* key : {"centroid_term", "slot", "own_track", "previous_control"}) {
    EXPECT_FALSE(plain.contains(key)) << key;
  }
  EXPECT_FALSE(plain.at("weights").contains("consistency"));
}

}  // namespace
}  // namespace etdmpc::problems
