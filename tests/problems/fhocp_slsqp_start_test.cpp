// NLopt's SLSQP on library FHOCPs whose warm start it could not leave: a start with saturated
// controls (every acceleration on its bound) and a start that breaks an airspeed row (26). With
// the backend's defaults (project_start, objective_scaling "auto") it reaches the best known cost;
// with both off it stops at the start after one call and says it converged.
#include <string>

#include <gtest/gtest.h>

#include "problems/fhocp_file.hpp"
#include "problems/fhocp_point.hpp"
#include "problems/local_fhocp.hpp"
#include "problems/prediction.hpp"
#include "solvers/nlopt/nlopt_solver.hpp"

namespace etdmpc::problems {
namespace {

solvers::Result solve(const FhocpFile& file, bool expert_setup) {
  solvers::NloptSettings settings;
  settings.algorithm = "LD_SLSQP";
  settings.project_start = expert_setup;
  settings.objective_scaling = expert_setup ? "auto" : "none";
  solvers::NloptSolver solver(settings);
  solvers::SolveRequest request;
  request.starts = {file.start};
  return solver.solve(LocalFhocp(file.data), request);
}

TEST(FhocpSlsqpStart, SaturatedWarmStartIsLeftWithTheDefaultsOnly) {
  // Example 1, UAV 1, instant 1: the shifted plan accelerates at a_max = 10 throughout.
  const FhocpFile file = read_fhocp_file(std::string(ETDMPC_SOURCE_DIR) +
                                         "/data/fhocp/paper-example-1-distributed-a1-k001.json");
  const double start_gap =
      gap_to_best_known(LocalFhocp(file.data).cost(file.start), file.best_known.cost);
  ASSERT_GT(start_gap, 1e-3);

  // The default build's fact: NLopt's SLSQP never moves from this start. The fast-kernels build's
  // last digits differ (prediction.hpp's kHeadingRecurrence), and from this degenerate start
  // SLSQP's first step then happens to be taken; nothing else below depends on it.
  if constexpr (!kHeadingRecurrence) {
    const solvers::Result raw = solve(file, false);
    EXPECT_EQ(raw.evaluations, 1) << raw.message;  // NLopt's SLSQP never moved
    EXPECT_DOUBLE_EQ(gap_to_best_known(raw.cost, file.best_known.cost), start_gap);
  }

  const solvers::Result fixed = solve(file, true);
  EXPECT_EQ(fixed.status, solvers::Status::kConverged) << fixed.message;
  EXPECT_LT(gap_to_best_known(fixed.cost, file.best_known.cost), 1e-8) << fixed.message;
}

TEST(FhocpSlsqpStart, EveryLibraryProblemEndsFeasibleAndNoWorseThanItsStart) {
  for (const std::string& name : fhocp_files_in(std::string(ETDMPC_SOURCE_DIR) + "/data/fhocp")) {
    const FhocpFile file = read_fhocp_file(name);
    const LocalFhocp problem(file.data);
    const solvers::Result r = solve(file, true);
    EXPECT_TRUE(solvers::is_usable(r.status)) << name << ": " << r.message;
    EXPECT_LE(problem.max_violation(r.x), solvers::kFeasibilityTolerance) << name;
    EXPECT_LE(r.cost, problem.cost(file.start) * (1 + 1e-12)) << name << ": " << r.message;
  }
}

}  // namespace
}  // namespace etdmpc::problems
