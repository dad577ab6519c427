// The contract every registered backend keeps (solvers/solver.hpp), one suite run for each of
// solvers::solver_names() and for the interesting algorithms of those that have several. A new
// backend is in the suite as soon as it is in the registry (with its default spec); listing
// algorithm variants below is optional. Every fact is checked independently of the backend:
// counts by a recording wrapper, feasibility and costs by the problem itself.
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "solvers/registry.hpp"
#include "solvers/solver.hpp"
#include "tests/solvers/test_problems.hpp"
#ifdef ETDMPC_WITH_PAGMO
#include "solvers/pagmo/pagmo_solver.hpp"
#endif

namespace etdmpc::solvers {
namespace {

using test_problems::BoundedQuadratic;
using test_problems::DiskLinear;
using test_problems::NanProblem;
using test_problems::NoFeasiblePoint;
using test_problems::RecordingProblem;
using test_problems::Rosenbrock;
using test_problems::Sphere;
using test_problems::ThrowingProblem;
using test_problems::WithoutGradient;
using Json = nlohmann::json;
using Vector = Eigen::VectorXd;

constexpr double kInf = std::numeric_limits<double>::infinity();

struct BackendCase {
  std::string label;  ///< the test's name: letters, digits and underscores
  Json spec;
};

/// Algorithms worth running through the contract, per backend; every other field is the
/// backend's default. A registered backend missing here runs with {"backend": name} alone.
const std::map<std::string, std::vector<BackendCase>>& variants() {
  static const std::map<std::string, std::vector<BackendCase>> table{
      {"nlopt",
       {{"LD_LBFGS", {{"algorithm", "LD_LBFGS"}}},  // constraints through AUGLAG
        {"LD_SLSQP", {{"algorithm", "LD_SLSQP"}}},
        {"LD_MMA", {{"algorithm", "LD_MMA"}}},
        {"LN_COBYLA", {{"algorithm", "LN_COBYLA"}}},
        {"LN_BOBYQA", {{"algorithm", "LN_BOBYQA"}}},
        {"LN_NELDERMEAD", {{"algorithm", "LN_NELDERMEAD"}}},
        {"GN_ISRES", {{"algorithm", "GN_ISRES"}}},
        {"GN_CRS2_LM", {{"algorithm", "GN_CRS2_LM"}}},
        {"AUGLAG_LN_SBPLX", {{"algorithm", "AUGLAG"}, {"local_algorithm", "LN_SBPLX"}}}}},
      {"pagmo",
       {{"pso", {{"algorithm", "pso"}}},
        {"pso_gen_v1_gbest",
         {{"algorithm", "pso_gen"}, {"variant", 1}, {"neighbourhood", "gbest"}}},
        {"de", {{"algorithm", "de"}}},
        {"sade", {{"algorithm", "sade"}}},
        {"de1220", {{"algorithm", "de1220"}}},
        {"cmaes", {{"algorithm", "cmaes"}}},
        {"cmaes_unforced", {{"algorithm", "cmaes"}, {"force_bounds", false}}},  // samples outside
        {"xnes", {{"algorithm", "xnes"}}},
        {"xnes_unforced", {{"algorithm", "xnes"}, {"force_bounds", false}}},
        {"gwo", {{"algorithm", "gwo"}}},
        {"bee_colony", {{"algorithm", "bee_colony"}}},
        {"de_weighted", {{"algorithm", "de"}, {"unconstrain", "weighted"}, {"weights", {10.0}}}}}},
  };
  return table;
}

bool runnable(const std::string& backend, const Json& spec) {
#ifdef ETDMPC_WITH_PAGMO
  if (backend == "pagmo") return pagmo_algorithm_available(spec.value("algorithm", "pso"));
#endif
  (void)backend;
  (void)spec;
  return true;
}

std::vector<BackendCase> backend_cases() {
  std::vector<BackendCase> cases;
  for (const std::string& name : solver_names()) {
    const auto it = variants().find(name);
    if (it == variants().end()) {
      cases.push_back({name, {{"backend", name}}});
      continue;
    }
    for (const BackendCase& v : it->second) {
      if (!runnable(name, v.spec)) continue;
      Json spec = v.spec;
      spec["backend"] = name;
      cases.push_back({name + "_" + v.label, spec});
    }
  }
  return cases;
}

/// For gtest's messages: the case's spec rather than its bytes.
void PrintTo(const BackendCase& c, std::ostream* out) { *out << c.spec.dump(); }

bool inside_bounds(const Problem& problem, const Vector& x) {
  return x.size() == problem.dimension() && (x.array() >= problem.lower().array()).all() &&
         (x.array() <= problem.upper().array()).all();
}

class BackendContract : public testing::TestWithParam<BackendCase> {
 protected:
  /// The case's spec with `extra` fields merged in (e.g. a budget).
  std::unique_ptr<Solver> solver(const Json& extra = Json::object()) const {
    Json spec = GetParam().spec;
    spec.update(extra);
    return make_solver(spec, "solver");
  }
  static SolveRequest request(std::uint64_t seed, std::vector<Vector> starts = {},
                              bool trace = false) {
    SolveRequest r;
    r.seed = seed;
    r.starts = std::move(starts);
    r.record_trace = trace;
    return r;
  }
};

TEST_P(BackendContract, SettingsRoundTripThroughMakeSolver) {
  const auto first = solver();
  const Json resolved = first->settings();
  EXPECT_EQ(resolved.at("backend"), GetParam().spec.at("backend"));
  EXPECT_EQ(first->name(), GetParam().spec.at("backend"));
  EXPECT_EQ(make_solver(resolved, "solver")->settings(), resolved);
}

// What the centralized baseline gets for a problem N times larger (Solver::
// settings_with_budget_scaled): a valid spec whose budget limits are the factor times the
// original's, the backend's own budget (PSO's iterations, pagmo's generations) included.
TEST_P(BackendContract, AScaledBudgetIsAValidSpecWithTheLimitsMultiplied) {
  const auto base = solver({{"budget", {{"evaluations", 157}, {"seconds", 2.5}}}});
  EXPECT_EQ(base->settings_with_budget_scaled(1.0), base->settings());
  const Json scaled = base->settings_with_budget_scaled(3.0);
  const auto bigger = make_solver(scaled, "solver");
  const Json settings = bigger->settings();
  EXPECT_EQ(settings.at("budget").at("evaluations"), 471);
  EXPECT_DOUBLE_EQ(settings.at("budget").at("seconds").get<double>(), 7.5);
  Json rest = settings, original = base->settings();
  for (Json* j : {&rest, &original}) {
    (*j)["budget"].erase("evaluations");
    (*j)["budget"].erase("seconds");
  }
  const std::string backend = GetParam().spec.at("backend");
  if (backend == "pso") {
    EXPECT_EQ(settings.at("iterations"), 3 * original.at("iterations").get<int>());
    rest.erase("iterations");
    original.erase("iterations");
  }
  if (backend == "pagmo") {
    EXPECT_EQ(settings.at("generations"), 3 * original.at("generations").get<int>());
    rest.erase("generations");
    original.erase("generations");
  }
  EXPECT_EQ(rest, original);  // nothing else changes
}

TEST_P(BackendContract, AnEvaluationBudgetIsNeverExceeded) {
  // Counted independently by the recorder: every cost call the backend made, plus at most one
  // after the solve (Result::cost, when the backend did not know it), which is not counted.
  const Rosenbrock rosenbrock(2);
  const DiskLinear disk;
  const WithoutGradient differenced(rosenbrock);
  for (const std::int64_t budget : {157, 400}) {
    for (const Problem* p : std::vector<const Problem*>{&rosenbrock, &disk, &differenced}) {
      SCOPED_TRACE(p->name() + ", budget " + std::to_string(budget));
      const RecordingProblem recorder(*p);
      const Result r = solver({{"budget", {{"evaluations", budget}}}})->solve(recorder, request(1));
      EXPECT_LE(r.evaluations, budget) << r.message;
      EXPECT_GE(recorder.evaluations(), r.evaluations);
      EXPECT_LE(recorder.evaluations(), r.evaluations + 1);
      EXPECT_GT(r.evaluations, 0);
      ASSERT_TRUE(is_usable(r.status)) << to_string(r.status) << ": " << r.message;
      EXPECT_TRUE(inside_bounds(*p, r.x));
      EXPECT_EQ(r.cost, p->cost(r.x));
      EXPECT_LE(p->max_violation(r.x), kFeasibilityTolerance);
    }
  }
}

TEST_P(BackendContract, ATargetStopsEarlyWithTargetReached) {
  // Sphere(3) from (3, -2, 1), f = 14: every backend gets below 0.1 well within its budget.
  const Sphere sphere(3);
  const std::vector<Vector> start{(Vector(3) << 3.0, -2.0, 1.0).finished()};
  const Result full = solver()->solve(sphere, request(3, start));
  const Result r = solver({{"budget", {{"target", 0.1}}}})->solve(sphere, request(3, start));
  ASSERT_EQ(r.status, Status::kTargetReached) << r.message;
  EXPECT_LE(r.cost, 0.1);
  EXPECT_EQ(r.cost, sphere.cost(r.x));
  EXPECT_LE(r.evaluations, full.evaluations);
  EXPECT_LT(r.evaluations, 4000);
}

TEST_P(BackendContract, AThrowingProblemFailsWithItsMessageAndNothingEscapes) {
  // Thrown at the first call, and halfway through the calls the solve makes when nothing
  // throws (from (3, -2), so that local backends too make several).
  const std::vector<Vector> start{(Vector(2) << 3.0, -2.0).finished()};
  const ThrowingProblem never("never", std::numeric_limits<std::int64_t>::max());
  const Result full = solver()->solve(never, request(1, start));
  ASSERT_GE(full.evaluations, 2) << full.message;
  for (const std::int64_t good_calls : {std::int64_t{0}, full.evaluations / 2}) {
    SCOPED_TRACE(good_calls);
    const ThrowingProblem problem("cost exploded", good_calls);
    Result r;
    EXPECT_NO_THROW(r = solver()->solve(problem, request(1, start)));
    EXPECT_EQ(r.status, Status::kFailed);
    EXPECT_NE(r.message.find("cost exploded"), std::string::npos) << r.message;
    EXPECT_LE(r.evaluations, good_calls);  // the throwing call is not counted
    EXPECT_EQ(r.cost, kInf);
  }
}

TEST_P(BackendContract, ANanEverywhereProblemFails) {
  const NanProblem everywhere(-10.0);
  Result r;
  EXPECT_NO_THROW(r = solver()->solve(everywhere, request(1)));
  EXPECT_EQ(r.status, Status::kFailed) << r.message;
  EXPECT_FALSE(is_usable(r.status));
  EXPECT_EQ(r.cost, kInf);
  EXPECT_FALSE(r.message.empty());
}

TEST_P(BackendContract, AnInfeasibleProblemIsInfeasible) {
  // c(x) = 1 + |x|^2 > 0 everywhere.
  const NoFeasiblePoint problem;
  Result r;
  EXPECT_NO_THROW(r = solver()->solve(problem, request(2)));
  EXPECT_EQ(r.status, Status::kInfeasible) << r.message;
  EXPECT_FALSE(is_usable(r.status));
  EXPECT_TRUE(inside_bounds(problem, r.x));
  EXPECT_FALSE(r.message.empty());
}

TEST_P(BackendContract, BadStartsFailWithAMessageBeforeAnyEvaluation) {
  const Sphere sphere(3);
  const RecordingProblem recorder(sphere);
  Result r = solver()->solve(recorder, request(1, {Vector::Zero(2)}));
  EXPECT_EQ(r.status, Status::kFailed);
  EXPECT_NE(r.message.find("start 0 has 2 values, the problem has 3 variables"), std::string::npos)
      << r.message;
  Vector nan_start = Vector::Zero(3);
  nan_start[1] = std::nan("");
  r = solver()->solve(recorder, request(1, {nan_start}));
  EXPECT_EQ(r.status, Status::kFailed);
  EXPECT_NE(r.message.find("start 0 has a non-finite value"), std::string::npos) << r.message;
  EXPECT_EQ(recorder.evaluations(), 0);
}

TEST_P(BackendContract, TheSameSeedGivesTheSameAnswerAlsoOnAReusedSolver) {
  const Rosenbrock rosenbrock(4);
  const Result a = solver()->solve(rosenbrock, request(42));
  const Result b = solver()->solve(rosenbrock, request(42));
  EXPECT_EQ(a.x, b.x);  // bit for bit
  EXPECT_EQ(a.cost, b.cost);
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.evaluations, b.evaluations);
  EXPECT_EQ(a.message, b.message);
  // A solver that solved other problems before (another size, constraints) answers the same.
  const auto reused = solver();
  reused->solve(DiskLinear(), request(7));
  reused->solve(Sphere(6), request(8));
  const Result c = reused->solve(rosenbrock, request(42));
  EXPECT_EQ(c.x, a.x);
  EXPECT_EQ(c.evaluations, a.evaluations);
  EXPECT_EQ(c.message, a.message);
}

TEST_P(BackendContract, EveryEvaluatedPointIsInsideTheBounds) {
  // The optimum (10, -10, 0.1) clipped is on the bounds, so the search pushes outwards; the
  // start is outside them too. Also with a differenced gradient.
  const BoundedQuadratic quadratic((Vector(3) << 10.0, -10.0, 0.1).finished(),
                                   (Vector(3) << -1.0, -3.0, 0.0).finished(),
                                   (Vector(3) << 2.0, 0.5, 0.2).finished());
  const WithoutGradient differenced(quadratic);
  for (const Problem* p : std::vector<const Problem*>{&quadratic, &differenced}) {
    SCOPED_TRACE(p->name());
    const RecordingProblem recorder(*p);
    const Result r =
        solver()->solve(recorder, request(5, {(Vector(3) << 5.0, -5.0, 1.0).finished()}));
    ASSERT_TRUE(is_usable(r.status)) << r.message;
    ASSERT_GT(recorder.evaluations(), 0);
    for (const Vector& x : recorder.points()) ASSERT_TRUE(inside_bounds(*p, x)) << x.transpose();
    EXPECT_TRUE(inside_bounds(*p, r.x));
  }
}

TEST_P(BackendContract, TheTraceIsEveryImprovementOfTheBestFeasibleCost) {
  // Recomputed from the recorder's points: an evaluation enters the trace exactly when it is
  // feasible within the tolerance and cheaper than every feasible one before. Asking for the
  // trace changes nothing else.
  const DiskLinear disk;
  const RecordingProblem recorder(disk);
  const Result r = solver()->solve(recorder, request(4, {}, /*trace=*/true));
  ASSERT_GT(r.evaluations, 0) << r.message;
  std::vector<std::pair<std::int64_t, double>> expected;
  double best = kInf;
  for (std::int64_t k = 0; k < r.evaluations; ++k) {
    const auto i = static_cast<std::size_t>(k);
    const double f = recorder.costs()[i];
    if (std::isfinite(f) && f < best &&
        disk.max_violation(recorder.points()[i]) <= kFeasibilityTolerance) {
      best = f;
      expected.emplace_back(k + 1, f);
    }
  }
  ASSERT_EQ(r.trace.size(), expected.size());
  for (std::size_t k = 0; k < expected.size(); ++k) {
    EXPECT_EQ(r.trace[k].evaluations, expected[k].first) << k;
    EXPECT_EQ(r.trace[k].cost, expected[k].second) << k;
    if (k > 0) {
      EXPECT_GE(r.trace[k].seconds, r.trace[k - 1].seconds);
    }
  }
  EXPECT_FALSE(r.trace.empty());
  const Result untraced = solver()->solve(disk, request(4));
  EXPECT_TRUE(untraced.trace.empty());
  EXPECT_EQ(untraced.x, r.x);
  EXPECT_EQ(untraced.status, r.status);
  EXPECT_EQ(untraced.evaluations, r.evaluations);
}

INSTANTIATE_TEST_SUITE_P(AllBackends, BackendContract, testing::ValuesIn(backend_cases()),
                         [](const testing::TestParamInfo<BackendCase>& param_info) {
                           return param_info.param.label;
                         });

}  // namespace
}  // namespace etdmpc::solvers
