#include "mpc/closed_loop.hpp"

#include <gtest/gtest.h>

#include "common/json_path.hpp"
#include "common/json_reader.hpp"
#include "mpc/run_result.hpp"
#include "solvers/registry.hpp"

namespace etdmpc::mpc {
namespace {

using nlohmann::json;

// Example 1 with overrides (e.g. a small PSO so the test is quick; the behaviour under test does
// not depend on the solver's quality).
problems::Scenario example1(const std::vector<std::string>& overrides) {
  json document =
      read_json_file(std::string(ETDMPC_SOURCE_DIR) + "/data/scenarios/paper-example-1.json");
  for (const auto& o : overrides) apply_override(document, o);
  return problems::scenario_from_json(document);
}

const std::vector<std::string> kCheapSolver = {
    R"(solver={"backend":"pso","particles":6,"iterations":3})"};

std::vector<int> solves(const ClosedLoopResult& r) {
  std::vector<int> out;
  for (const auto& agent : r.steps) {
    int n = 0;
    for (const auto& s : agent) n += s.solved();
    out.push_back(n);
  }
  return out;
}

TEST(ClosedLoop, TimeTriggeredSolvesAtEveryInstant) {
  auto overrides = kCheapSolver;
  overrides.push_back("controller=distributed");
  const auto scenario = example1(overrides);
  const auto result = fly(scenario, closed_loop_options(scenario)).loop;
  // 108 s / 0.5 s = 216 update instants, each one a solve (Tables 3-4's "traditional" column).
  EXPECT_EQ(solves(result), (std::vector<int>{216, 216, 216}));
  EXPECT_EQ(result.steps[0].size(), 216u);
  EXPECT_EQ(result.steps[0][1].fired, std::vector<std::string>{"always"});
}

TEST(ClosedLoop, HorizonOnlyPolicySolvesOncePerHorizon) {
  auto overrides = kCheapSolver;
  overrides.push_back(R"(trigger={"policy":"event","conditions":["E6"]})");
  const auto scenario = example1(overrides);
  const auto result = fly(scenario, closed_loop_options(scenario)).loop;
  // E6 alone: t = 0, 4, 8, ..., 104 s: 108 / 4 = 27 solves, each plan flown to its end.
  EXPECT_EQ(solves(result), (std::vector<int>{27, 27, 27}));
  EXPECT_TRUE(result.steps[1][8].solved());
  EXPECT_EQ(result.steps[1][8].fired, std::vector<std::string>{"E6"});
  EXPECT_FALSE(result.steps[1][7].solved());
}

TEST(ClosedLoop, ShortLoopShrinksCentroidErrorTenfold) {
  const auto scenario = example1({"controller=distributed", "timing.duration_s=30",
                                  R"(solver={"backend":"pso","particles":20,"iterations":50})"});
  const auto result = fly(scenario, closed_loop_options(scenario)).loop;
  const FormationErrors errors = formation_errors(scenario, result);
  ASSERT_GT(errors.centroid.front(), 400.0);  // Table 1's centroid is ~440 m from the reference
  EXPECT_LT(errors.centroid.back(), errors.centroid.front() / 10) << errors.centroid.back();
}

// The record with every wall-clock time removed.
json without_wall_times(json record) {
  record["summary"].erase("wall_seconds");
  record["summary"].erase("solver_seconds");
  for (auto& agent : record["agents"]) {
    for (auto& step : agent["steps"]) step["solver"].erase("seconds");
  }
  return record;
}

TEST(ClosedLoop, SameSeedSameRecordForAnyThreadCount) {
  auto overrides = kCheapSolver;
  overrides.push_back("timing.duration_s=20");
  const auto scenario = example1(overrides);
  ClosedLoopOptions options = closed_loop_options(scenario);
  const json one = without_wall_times(run_record(fly(scenario, options)));
  const json again = without_wall_times(run_record(fly(scenario, options)));
  options.threads = 2;
  const json two = without_wall_times(run_record(fly(scenario, options)));
  EXPECT_EQ(one, again);
  EXPECT_EQ(one, two);
  // And a different seed does change it (the check above can fail).
  ClosedLoopOptions other = closed_loop_options(scenario);
  other.seed = 2;
  EXPECT_NE(one, without_wall_times(run_record(fly(scenario, other))));
}

class AlwaysFails final : public solvers::Solver {
 public:
  solvers::Result solve(const solvers::Problem&, const solvers::SolveRequest&) override {
    solvers::Result r;
    r.status = solvers::Status::kFailed;
    r.message = "this solver always fails";
    return r;
  }
  std::string name() const override { return "always-fails"; }
  json settings() const override { return {{"backend", "always-fails"}}; }
};

TEST(ClosedLoop, FailingSolverLeavesTheLoopFlyingShiftedPlans) {
  const auto scenario = example1({"controller=distributed", "timing.duration_s=10"});
  ClosedLoopOptions options = closed_loop_options(scenario);
  options.make_solver = [] { return std::make_unique<AlwaysFails>(); };
  const RunResult run = fly(scenario, options);
  const ClosedLoopResult& result = run.loop;
  ASSERT_EQ(result.steps[0].size(), 20u);
  for (const auto& agent : result.steps) {
    for (const auto& s : agent) {
      EXPECT_TRUE(s.solved());
      EXPECT_EQ(s.solver_status, solvers::Status::kFailed);
      EXPECT_EQ(s.control.a, 0.0);  // the zero plan of t_0, shifted and held
      EXPECT_EQ(s.control.omega, 0.0);
    }
  }
  // The plant kept flying: straight lines at the initial airspeed.
  const auto& last = result.steps[0].back();
  EXPECT_NEAR(last.state.v, scenario.agents[0].initial_state.v, 1e-12);
  EXPECT_GT(std::hypot(last.state.px - scenario.agents[0].initial_state.px,
                       last.state.py - scenario.agents[0].initial_state.py),
            1000.0);
  EXPECT_EQ(run.summary.failed_solves, 60);
}

TEST(ClosedLoop, RejectsUnknownController) {
  problems::Scenario scenario = example1({});
  scenario.controller = "centralised";
  try {
    closed_loop_options(scenario);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.path(), "controller");
    EXPECT_NE(std::string(e.what()).find("centralized"), std::string::npos);
  }
}

}  // namespace
}  // namespace etdmpc::mpc
