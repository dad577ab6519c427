// Riding out late messages (docs/network.md, "Late messages"): the ages and origins late plans
// are applied with, the delay compensation's cost terms, commitment, and their settings.
#include "mpc/delay_compensation.hpp"

#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "closed_loop_support.hpp"
#include "mpc/closed_loop.hpp"
#include "mpc/committed_plan.hpp"
#include "mpc/run_result.hpp"
#include "problems/local_fhocp.hpp"
#include "problems/unicycle.hpp"
#include "tests/input_error_support.hpp"

namespace etdmpc::mpc {
namespace {

using nlohmann::json;

// Example 1 (three UAVs on a line 1 - 2 - 3, delta = 0.5 s, K = 8) with a cheap PSO.
problems::Scenario example1(std::vector<std::string> overrides) {
  overrides.insert(overrides.begin(), R"(solver={"backend":"pso","particles":6,"iterations":3})");
  return test_support::example1(overrides);
}

double distance(const problems::UnicycleState<double>& a,
                const problems::UnicycleState<double>& b) {
  return std::hypot(a.px - b.px, a.py - b.py);
}

// With a delay of d = 2 periods a message sent at the end of t_c is read at t_{c+3}. So UAV 1
// knows UAV 2 (a neighbour) as of 3 periods ago, and UAV 3 (two hops, relayed by UAV 2) as of
// 6 periods ago; before anything has arrived it holds the t_0 knowledge, c periods old. And what
// it knows of UAV 2 at t_c is UAV 2's state at t_{c-3} rolled forward along the plan UAV 2 held
// then, from that plan's node for t_{c-3} on: worked here by hand with the unicycle's exact
// propagation, period by period.
TEST(DelayCompensation, ALatePlanIsAppliedFromItsOriginWithItsTrueAge) {
  const auto scenario = example1({"timing.duration_s=8", "network.delay_periods=2"});
  ClosedLoop loop(scenario, closed_loop_options(scenario));
  const int uav1 = scenario.index_of(1), uav2 = scenario.index_of(2), uav3 = scenario.index_of(3);
  const double delta = scenario.timing.update_period;
  std::vector<Plan> plans_of_2;  // [c]: the plan UAV 2 held (and sent) after deciding at t_c
  while (!loop.done()) {
    const int c = loop.instant();
    const InformationExchange& info = loop.flight().information;
    EXPECT_EQ(info.information_age(uav1, uav2), std::min(c, 3)) << c;
    // UAV 3's instant-0 entry reaches UAV 2 at instant 3 and, relayed, UAV 1 at instant 6.
    EXPECT_EQ(info.information_age(uav1, uav3), std::min(c, 6)) << c;
    EXPECT_DOUBLE_EQ(loop.trigger_context(uav1).oldest_information_age, std::min(c, 6) * delta);
    if (c >= 3) {
      const int origin = c - 3;
      const Plan& plan = plans_of_2[origin];
      problems::UnicycleState<double> z = loop.steps()[uav2][origin].state;
      for (int p = origin; p < c; ++p)
        z = problems::propagate(z, plan.control_at(p * delta, delta), delta);
      const auto& known = info.known(uav1, uav2).estimate.state;
      EXPECT_DOUBLE_EQ(known.px, z.px) << c;
      EXPECT_DOUBLE_EQ(known.py, z.py) << c;
      EXPECT_DOUBLE_EQ(known.theta, z.theta) << c;
      EXPECT_DOUBLE_EQ(known.v, z.v) << c;
    }
    loop.step();
    plans_of_2.push_back(loop.flight().plans[uav2]);
  }
}

// Without a delay the compensation is off ("auto"): the scenario the agents fly is the given one
// and the record is the one "off" flies, field by field but for the echo of the setting itself.
TEST(DelayCompensation, WithoutADelayNothingChanges) {
  const auto lossy = example1({"timing.duration_s=10", "network.loss=0.2"});
  EXPECT_EQ(problems::to_json(delay_compensated(lossy)), problems::to_json(lossy));
  const auto off =
      example1({"timing.duration_s=10", "network.loss=0.2", R"(network.delay_compensation="off")"});
  json a = test_support::without_wall_times(run_record(fly(lossy, closed_loop_options(lossy))));
  json b = test_support::without_wall_times(run_record(fly(off, closed_loop_options(off))));
  EXPECT_EQ(b["scenario"]["network"]["delay_compensation"], "off");
  a.erase("scenario");
  b.erase("scenario");
  a.erase("build");
  b.erase("build");
  EXPECT_EQ(a, b);
  // A shipped example on the ideal network: the scenario flown is the file's.
  const auto ideal = test_support::example1({});
  EXPECT_EQ(problems::to_json(delay_compensated(ideal)), problems::to_json(ideal));
}

// Under a delay the agents fly the slot centroid term and the consistency term rho = 1; the
// record keeps the scenario as given; a scenario's own choices are kept; "off" turns it off.
TEST(DelayCompensation, UnderADelayTheAgentsFlyTheSlotAndConsistencyTerms) {
  const auto late = example1({"timing.duration_s=4", "network.delay_jitter_periods=1"});
  ClosedLoop loop(late, closed_loop_options(late));
  const problems::LocalFhocp problem = loop.local_problem(0);  // held: data() refers into it
  const problems::LocalFhocpData& flown = problem.data();
  EXPECT_EQ(flown.centroid_term, problems::CentroidTerm::kSlot);
  EXPECT_EQ(flown.weights.consistency, kDelayConsistency);
  EXPECT_EQ(loop.scenario().centroid_term, problems::CentroidTerm::kPaper);  // as given
  EXPECT_EQ(loop.scenario().weights.consistency, 0.0);

  const auto own = delay_compensated(example1(
      {"network.delay_periods=1", R"(centroid_term="own-share")", "weights.consistency=3"}));
  EXPECT_EQ(own.centroid_term, problems::CentroidTerm::kOwnShare);
  EXPECT_EQ(own.weights.consistency, 3.0);
  const auto off = delay_compensated(
      example1({"network.delay_periods=1", R"(network.delay_compensation="off")"}));
  EXPECT_EQ(off.centroid_term, problems::CentroidTerm::kPaper);
  EXPECT_EQ(off.weights.consistency, 0.0);
  const auto on = delay_compensated(example1({R"(network.delay_compensation="on")"}));
  EXPECT_EQ(on.centroid_term, problems::CentroidTerm::kSlot);
}

// Commitment: with F = d = 2 kept intervals every plan a UAV held over the last 3 periods agrees
// with the control it flies, so a neighbour's estimate of its state at t_c is its true state
// (Example 1's plant is the model). Without commitment the same flight's estimates are off.
TEST(DelayCompensation, CommitmentMakesANeighboursEstimateExact) {
  const auto worst_error = [](int commit) {
    const auto scenario = example1({"timing.duration_s=10", "network.delay_periods=2",
                                    "network.commit_periods=" + std::to_string(commit)});
    ClosedLoop loop(scenario, closed_loop_options(scenario));
    double worst = 0.0;
    while (!loop.done()) {
      for (const auto& [i, j] : scenario.edges()) {
        const auto& f = loop.flight();
        worst = std::max(worst, distance(f.information.known(i, j).estimate.state, f.states[j]));
        worst = std::max(worst, distance(f.information.known(j, i).estimate.state, f.states[i]));
      }
      loop.step();
    }
    return worst;
  };
  EXPECT_LT(worst_error(2), 1e-6);
  EXPECT_GT(worst_error(0), 1.0);
}

// The committed problem is the full one with the prefix fixed: the same cost at the expanded
// point, and the free variables' part of its gradient.
TEST(DelayCompensation, TheCommittedProblemIsTheFullOneWithItsPrefixFixed) {
  const auto scenario = example1({"timing.duration_s=4"});
  ClosedLoop loop(scenario, closed_loop_options(scenario));
  const problems::LocalFhocp full = loop.local_problem(1);
  Eigen::VectorXd x(full.dimension());
  for (Eigen::Index k = 0; k < x.size(); ++k)
    x[k] = (k % 2 == 0 ? 3.0 : 0.05) * std::sin(static_cast<double>(k) + 1.0);
  const CommittedPrefixProblem rest(full, x.head(4));
  ASSERT_EQ(rest.dimension(), full.dimension() - 4);
  const Eigen::VectorXd free = x.tail(x.size() - 4);
  EXPECT_EQ(rest.expand(free), x);
  EXPECT_EQ(rest.cost(free), full.cost(x));
  Eigen::VectorXd g_full(full.dimension()), g_rest(rest.dimension());
  full.cost_and_gradient(x, g_full);
  rest.cost_and_gradient(free, g_rest);
  EXPECT_EQ(g_rest, g_full.tail(rest.dimension()));
  EXPECT_EQ(rest.lower(), full.lower().tail(rest.dimension()));
  EXPECT_THROW(CommittedPrefixProblem(full, x), std::invalid_argument);
}

// Bad settings get one line naming the field.
TEST(DelayCompensation, BadSettingsNameTheField) {
  const InputError whole = ::etdmpc::test_support::error_of([] {
    closed_loop_options(example1({"network.commit_periods=8"}));  // K = 8
  });
  EXPECT_EQ(whole.path(), "network.commit_periods");
  EXPECT_NE(std::string(whole.reason()).find("at most 7"), std::string::npos) << whole.reason();
  const InputError name =
      ::etdmpc::test_support::error_of([] { example1({R"(network.delay_compensation="maybe")"}); });
  EXPECT_EQ(name.path(), "network.delay_compensation");
  const InputError negative =
      ::etdmpc::test_support::error_of([] { example1({"network.commit_periods=-1"}); });
  EXPECT_EQ(negative.path(), "network.commit_periods");
}

}  // namespace
}  // namespace etdmpc::mpc
