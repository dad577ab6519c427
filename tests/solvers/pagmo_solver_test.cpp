// Tests of the pagmo2 backend (solvers/pagmo). Budgets and tolerances are stated at each test;
// the solution-quality ones were measured over seeds 1..20 with pagmo 2.18 (Debian 12) and are
// asserted on seeds 1..5 with a margin of about 10x: fixed-seed facts, not statistical claims.
#include "solvers/pagmo/pagmo_solver.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "common/input_error.hpp"
#include "solvers/registry.hpp"
#include "tests/solvers/test_problems.hpp"

namespace etdmpc::solvers {
namespace {

using test_problems::BoundedQuadratic;
using test_problems::DiskLinear;
using test_problems::LineQuadratic;
using test_problems::NanProblem;
using test_problems::NoFeasiblePoint;
using test_problems::RecordingProblem;
using test_problems::Rosenbrock;
using test_problems::Sphere;
using test_problems::ThrowingProblem;
using Vector = Eigen::VectorXd;
using Json = nlohmann::json;

constexpr double kInf = std::numeric_limits<double>::infinity();

const std::vector<std::string> kAllAlgorithms{"pso",   "pso_gen", "de",  "sade",      "de1220",
                                              "cmaes", "xnes",    "gwo", "bee_colony"};

/// `names` without those this build cannot run (cmaes and xnes under AddressSanitizer: see
/// pagmo_algorithm_available).
std::vector<std::string> available(const std::vector<std::string>& names) {
  std::vector<std::string> out;
  for (const auto& n : names) {
    if (pagmo_algorithm_available(n)) out.push_back(n);
  }
  return out;
}
const std::vector<std::string> kAlgorithms = available(kAllAlgorithms);
/// The algorithms with an ftol/xtol stopping test.
const std::set<std::string> kWithTolerances{"de", "sade", "de1220", "cmaes", "xnes"};

/// {"algorithm": name} plus `extra`.
Json spec(const std::string& algorithm, Json extra = Json::object()) {
  extra["algorithm"] = algorithm;
  return extra;
}

/// As spec(), with the ftol/xtol test off (0) where the algorithm has one, so that the run
/// always lasts its planned generations.
Json spec_without_tolerances(const std::string& algorithm, Json extra = Json::object()) {
  if (kWithTolerances.count(algorithm) != 0) {
    extra["ftol"] = 0.0;
    extra["xtol"] = 0.0;
  }
  return spec(algorithm, std::move(extra));
}

Result run(const Problem& problem, const Json& s, std::uint64_t seed,
           std::vector<Vector> starts = {}) {
  PagmoSolver solver(PagmoSettings::from_json(s, "solver"));
  SolveRequest request;
  request.seed = seed;
  request.starts = std::move(starts);
  return solver.solve(problem, request);
}

bool inside_bounds(const Problem& problem, const Vector& x) {
  return (x.array() >= problem.lower().array()).all() &&
         (x.array() <= problem.upper().array()).all();
}

/// Evaluations of one generation of P individuals.
std::int64_t per_generation(const std::string& algorithm, std::int64_t population) {
  return algorithm == "bee_colony" ? 2 * population : population;
}

// ---- solution quality ----------------------------------------------------------------------

struct Tolerances {
  std::string algorithm;
  double bounded_quadratic;  ///< on |f - f*| after the default budget (4000 evaluations)
  double sphere;             ///< on f for Sphere(5), same budget
  double disk;               ///< on |f - f*| for DiskLinear, death penalty, same budget
};

// Measured worst over seeds 1..20 in brackets (|f - f*|; bounded-quadratic / sphere-5 / disk).
const std::vector<Tolerances> kTolerances{
    {"pso", 1e-10, 1e-3, 3e-3},        // [1.5e-14 / 3.9e-5 / 3.2e-4]
    {"pso_gen", 1e-10, 1e-3, 3e-3},    // [1.2e-14 / 3.3e-5 / 2.8e-4]
    {"de", 2e-3, 3e-3, 1e-5},          // [1.6e-4 / 2.5e-4 / 7.1e-7]
    {"sade", 2e-5, 2e-6, 1e-5},        // [1.7e-6 / 1.4e-7 / 8.8e-7]
    {"de1220", 2e-4, 1e-6, 4e-5},      // [1.7e-5 / 5.3e-8 / 4.1e-6]
    {"cmaes", 1e-8, 1e-6, 1e-5},       // [3.3e-10 / 5e-8 / 7.1e-7]
    {"xnes", 1e-8, 1e-4, 1e-5},        // [4.1e-10 / 1e-5 / 7.1e-7]
    {"gwo", 1e-7, 1e-12, 4e-3},        // [6.9e-9 / 1.5e-48 / 4.2e-4]
    {"bee_colony", 1e-9, 3e-3, 6e-2},  // [8.1e-11 / 3e-4 / 6.8e-3]
};

TEST(PagmoSolver, EveryAlgorithmReachesTheOptimaWithTheDefaultBudget) {
  // Default settings: P = 40, 4000 evaluations (40 + 99 x 40; bee_colony 40 + 49 x 80). The
  // ftol/xtol algorithms may stop earlier (kConverged); everything else spends the budget.
  const BoundedQuadratic quadratic;
  const Sphere sphere(5);
  const DiskLinear disk;
  for (const Tolerances& t : kTolerances) {
    if (!pagmo_algorithm_available(t.algorithm)) continue;
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
      SCOPED_TRACE(t.algorithm + " seed " + std::to_string(seed));
      const Result q = run(quadratic, spec(t.algorithm), seed);
      EXPECT_TRUE(q.status == Status::kMaxEvaluations || q.status == Status::kConverged)
          << to_string(q.status) << ": " << q.message;
      EXPECT_LE(q.evaluations, 4000);
      EXPECT_NEAR(q.cost, quadratic.optimal_cost(), t.bounded_quadratic);
      EXPECT_TRUE(inside_bounds(quadratic, q.x));
      EXPECT_DOUBLE_EQ(q.cost, quadratic.cost(q.x));

      const Result s = run(sphere, spec(t.algorithm), seed);
      EXPECT_TRUE(is_usable(s.status)) << s.message;
      EXPECT_LT(s.cost, t.sphere);

      // The death penalty (default) keeps the answer feasible within feasibility_tolerance.
      const Result d = run(disk, spec(t.algorithm), seed);
      ASSERT_TRUE(d.status == Status::kMaxEvaluations || d.status == Status::kConverged)
          << to_string(d.status) << ": " << d.message;
      EXPECT_NEAR(d.cost, disk.optimal_cost(), t.disk);
      EXPECT_LE(disk.max_violation(d.x), 1e-6);
      EXPECT_NE(d.message.find("death penalty"), std::string::npos) << d.message;
    }
  }
}

TEST(PagmoSolver, PsoRosenbrockTwoDimensions) {
  // pagmo's default PSO (variant 5, lbest ring of 4) with 40 x 300 generations (12040
  // evaluations): measured worst over seeds 1..20 |f| 6.7e-7, |x - 1| 1.8e-3; we ask 1e-4 and
  // 0.05. The paper's peer (pso_gen, variant 1, gbest, w = 0.7298, c = 1.49618, max_velocity
  // 1) with 300 generations: measured worst 7.3e-10; we ask 1e-6.
  const Rosenbrock rosenbrock(2);
  const Json peer = spec("pso_gen", {{"variant", 1},
                                     {"neighbourhood", "gbest"},
                                     {"inertia", 0.7298},
                                     {"cognitive", 1.49618},
                                     {"social", 1.49618},
                                     {"max_velocity", 1.0},
                                     {"generations", 300}});
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    SCOPED_TRACE(seed);
    const Result r = run(rosenbrock, spec("pso", {{"budget", {{"evaluations", 12040}}}}), seed);
    EXPECT_EQ(r.status, Status::kMaxEvaluations);
    EXPECT_EQ(r.evaluations, 12040);
    EXPECT_EQ(r.iterations, 300);
    EXPECT_LT(r.cost, 1e-4);
    EXPECT_LT((r.x - rosenbrock.solution()).norm(), 0.05);
    const Result p = run(rosenbrock, peer, seed);
    EXPECT_EQ(p.status, Status::kMaxIterations);  // explicit generations
    EXPECT_EQ(p.evaluations, 40 + 40 * 300);
    EXPECT_LT(p.cost, 1e-6);
  }
}

TEST(PagmoSolver, EqualitiesThroughTheWeightedPenalty) {
  // min |x|^2 s.t. x0 + x1 = 1: "weighted" with w = 2 > the multiplier 1 adds 2 (|d| - tol)+, so
  // the penalised optimum lies on |d| = tol exactly and the champion lands on either side of
  // it (CMA-ES: outside on 9 of 20 seeds, by at most 2 %). A champion outside by a hair is not
  // the answer: the best feasible point evaluated is, so every run is usable and within the
  // tolerance. DE with tol = 1e-5, measured over seeds 1..20: |df| <= 1.0e-5, |dx| <= 2.1e-4.
  // We ask |df| < 1e-4, |dx| < 1e-2 of DE and CMA-ES. With the death penalty no random point
  // meets the equality: kInfeasible far from it.
  const LineQuadratic line;
  for (const std::string& a : available({"de", "cmaes"})) {
    const Json weighted =
        spec(a, {{"unconstrain", "weighted"}, {"weights", {2.0}}, {"feasibility_tolerance", 1e-5}});
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
      SCOPED_TRACE(a + " seed " + std::to_string(seed));
      const Result r = run(line, weighted, seed);
      EXPECT_TRUE(is_usable(r.status)) << r.message;
      EXPECT_NEAR(r.cost, line.optimal_cost(), 1e-4);
      EXPECT_LT((r.x - line.solution()).norm(), 1e-2);
      EXPECT_LE(line.max_violation(r.x), 1e-5);
      EXPECT_DOUBLE_EQ(r.cost, line.cost(r.x));  // J itself, not the penalised fitness
    }
  }
  const Result death = run(line, spec("pso"), 1);
  EXPECT_EQ(death.status, Status::kInfeasible);
  EXPECT_FALSE(is_usable(death.status));
  EXPECT_GT(line.max_violation(death.x), 1e-3);
  EXPECT_NE(death.message.find("feasibility_tolerance"), std::string::npos) << death.message;
}

TEST(PagmoSolver, NoFeasiblePointIsInfeasibleAndTheOtherMethodsRun) {
  const NoFeasiblePoint nowhere;
  const Result r = run(nowhere, spec("de"), 3);
  EXPECT_EQ(r.status, Status::kInfeasible);
  ASSERT_EQ(r.x.size(), 2);
  EXPECT_DOUBLE_EQ(r.cost, nowhere.cost(r.x));
  // "ignore_o" minimises the violation alone: the result is feasible on the disk, at any cost.
  const DiskLinear disk;
  const Result o = run(disk, spec("pso", {{"unconstrain", "ignore_o"}}), 1);
  EXPECT_EQ(o.status, Status::kMaxEvaluations) << o.message;
  EXPECT_LE(disk.max_violation(o.x), 1e-6);
  // "kuri" with a single constraint is the death penalty: the same run bit for bit.
  const Result kuri = run(disk, spec("pso", {{"unconstrain", "kuri"}}), 1);
  const Result death = run(disk, spec("pso"), 1);
  EXPECT_EQ(kuri.x, death.x);
  // "ignore_c" drops the constraint from the search: its champion is near the unconstrained
  // minimum (-2, -2), outside the disk, so the answer is the best feasible point evaluated.
  const Result ignored = run(disk, spec("de", {{"unconstrain", "ignore_c"}}), 1);
  EXPECT_TRUE(is_usable(ignored.status)) << ignored.message;
  EXPECT_NE(ignored.message.find("x is the best feasible point evaluated"), std::string::npos)
      << ignored.message;
  EXPECT_LE(disk.max_violation(ignored.x), 1e-6);
  EXPECT_GE(ignored.cost, disk.optimal_cost());
  // A weight count that does not match the problem is a failure at the solve, with a message.
  const Result bad_weights =
      run(disk, spec("pso", {{"unconstrain", "weighted"}, {"weights", {1.0, 2.0}}}), 1);
  EXPECT_EQ(bad_weights.status, Status::kFailed);
  EXPECT_NE(bad_weights.message.find("2 weights, the problem has 1 constraints"), std::string::npos)
      << bad_weights.message;
}

// ---- evaluation counting and bounds --------------------------------------------------------

TEST(PagmoSolver, EvaluationsFollowTheBudgetFormulaExactly) {
  // P = 10, the ftol/xtol tests off: explicit G = 6 generations cost P + P G (bee_colony
  // P + 2P G) and the budget-derived G = (E - P) / (per generation) with E = 215 too. Every
  // cost evaluation goes through the recorder, plus one: Result::cost recomputed at x, which
  // Result::evaluations does not count. The champion is the best point ever evaluated.
  const Sphere sphere(3);
  for (const std::string& a : kAlgorithms) {
    SCOPED_TRACE(a);
    const std::int64_t step = per_generation(a, 10);
    RecordingProblem fixed(sphere);
    const Result g =
        run(fixed, spec_without_tolerances(a, {{"population", 10}, {"generations", 6}}), 1);
    EXPECT_EQ(g.status, Status::kMaxIterations) << g.message;
    EXPECT_EQ(g.evaluations, 10 + step * 6);
    EXPECT_EQ(g.iterations, 6);
    EXPECT_EQ(fixed.evaluations(), g.evaluations + 1);
    EXPECT_EQ(fixed.points().back(), g.x);
    const double best = *std::min_element(fixed.costs().begin(), fixed.costs().end());
    EXPECT_EQ(g.cost, best);

    RecordingProblem budgeted(sphere);
    const Result e = run(
        budgeted,
        spec_without_tolerances(a, {{"population", 10}, {"budget", {{"evaluations", 215}}}}), 1);
    EXPECT_EQ(e.status, Status::kMaxEvaluations) << e.message;
    EXPECT_EQ(e.iterations, 205 / step);
    EXPECT_EQ(e.evaluations, 10 + step * (205 / step));
    EXPECT_LE(e.evaluations, 215);
    EXPECT_EQ(budgeted.evaluations(), e.evaluations + 1);
  }
  // The default budget with the default population: 40 + 99 x 40 = 4000.
  EXPECT_EQ(run(sphere, spec_without_tolerances("sade"), 1).evaluations, 4000);
}

// ---- starts and seeds ----------------------------------------------------------------------

TEST(PagmoSolver, StartsReplaceTheFirstIndividualsClipped) {
  const Sphere sphere(3, 1.0);
  const std::vector<Vector> starts{Vector::Constant(3, 0.25),
                                   (Vector(3) << 3.0, -0.5, -7.0).finished()};
  RecordingProblem recorder(sphere);
  run(recorder, spec("pso", {{"population", 5}, {"generations", 1}}), 1, starts);
  EXPECT_EQ(recorder.points()[0], starts[0]);
  EXPECT_EQ(recorder.points()[1], (Vector(3) << 1.0, -0.5, -1.0).finished());
  // The individuals not replaced are the same as without starts; starts beyond P are ignored.
  RecordingProblem plain(sphere);
  run(plain, spec("pso", {{"population", 5}, {"generations", 1}}), 1);
  EXPECT_NE(plain.points()[0], recorder.points()[0]);
  for (std::size_t k = 2; k < 5; ++k) EXPECT_EQ(plain.points()[k], recorder.points()[k]);
  RecordingProblem crowded(sphere);
  const Result r = run(crowded, spec("gwo", {{"population", 3}, {"generations", 1}}), 1,
                       {starts[0], starts[0], starts[0], starts[1]});
  EXPECT_EQ(r.evaluations, 6);
  for (std::size_t k = 0; k < 3; ++k) EXPECT_EQ(crowded.points()[k], starts[0]);
}

TEST(PagmoSolver, AStartAtTheOptimumIsNeverLost) {
  // The champion is the best point ever in the population: a start at the unique minimiser
  // (f = 0) stays the answer whatever the algorithm does, even the non-elitist CMA-ES/xNES.
  const Rosenbrock rosenbrock(4);
  for (const std::string& a : kAlgorithms) {
    SCOPED_TRACE(a);
    const Result r = run(rosenbrock, spec(a, {{"generations", 10}}), 3, {rosenbrock.solution()});
    EXPECT_TRUE(is_usable(r.status)) << r.message;
    EXPECT_EQ(r.cost, 0.0);
    EXPECT_EQ(r.x, rosenbrock.solution());
  }
  // A tiny feasible disk (radius 1e-3, ~2e-7 of the box): only the start makes it feasible.
  const DiskLinear tiny(1.0, 1e-3);
  const Result r = run(tiny, spec("pso"), 1, {tiny.solution()});
  EXPECT_EQ(r.status, Status::kMaxEvaluations) << r.message;
  EXPECT_LE(r.cost, tiny.cost(tiny.solution()));
  EXPECT_LE(tiny.max_violation(r.x), 1e-6);
}

TEST(PagmoSolver, TheSmallestLegalPopulationsRun) {
  // Each algorithm at the minimum population from_json accepts (pagmo's own check), and the
  // lbest ring at its largest legal radius (neighbourhood_size / 2 = P): no crash, a usable
  // answer, the budget formula kept. Under AddressSanitizer this also guards pagmo's indexing.
  const Sphere sphere(3);
  const std::vector<std::pair<std::string, int>> smallest{
      {"pso", 1},   {"pso_gen", 1}, {"de", 5},  {"sade", 7},      {"de1220", 7},
      {"cmaes", 5}, {"xnes", 5},    {"gwo", 3}, {"bee_colony", 2}};
  for (const auto& [a, p] : smallest) {
    if (!pagmo_algorithm_available(a)) continue;
    SCOPED_TRACE(a);
    Json extra = {{"population", p}, {"generations", 5}};
    if (a == "pso" || a == "pso_gen") extra["neighbourhood"] = "gbest";
    const Result r = run(sphere, spec_without_tolerances(a, extra), 1);
    EXPECT_EQ(r.status, Status::kMaxIterations) << r.message;
    EXPECT_EQ(r.evaluations, p + per_generation(a, p) * 5);
  }
  for (const std::string a : {"pso", "pso_gen"}) {
    const Result r =
        run(sphere, spec(a, {{"population", 2}, {"neighbourhood_size", 5}, {"generations", 5}}), 1);
    EXPECT_EQ(r.status, Status::kMaxIterations) << r.message;
    const Result one =
        run(sphere,
            spec(a, {{"population", 1}, {"neighbourhood", "von-neumann"}, {"generations", 5}}), 1);
    EXPECT_EQ(one.status, Status::kMaxIterations) << one.message;
  }
}

TEST(PagmoSolver, BadStartsFailWithAMessage) {
  const Sphere sphere(3);
  const Result wrong = run(sphere, spec("pso"), 1, {Vector::Zero(3), Vector::Zero(2)});
  EXPECT_EQ(wrong.status, Status::kFailed);
  EXPECT_NE(wrong.message.find("start 1 has 2 values"), std::string::npos) << wrong.message;
  EXPECT_EQ(wrong.evaluations, 0);
  Vector nan_start = Vector::Zero(3);
  nan_start[2] = std::numeric_limits<double>::quiet_NaN();
  const Result nan = run(sphere, spec("de"), 1, {nan_start});
  EXPECT_EQ(nan.status, Status::kFailed);
  EXPECT_NE(nan.message.find("non-finite"), std::string::npos) << nan.message;
}

TEST(PagmoSolver, SameSeedIsIdenticalDifferentSeedDiffers) {
  const Rosenbrock rosenbrock(4);
  for (const std::string& a : kAlgorithms) {
    SCOPED_TRACE(a);
    const Json s = spec(a, {{"generations", 30}});
    const Result first = run(rosenbrock, s, 42);
    const Result again = run(rosenbrock, s, 42);
    const Result other = run(rosenbrock, s, 43);
    EXPECT_EQ(first.x, again.x);
    EXPECT_EQ(first.cost, again.cost);
    EXPECT_EQ(first.evaluations, again.evaluations);
    EXPECT_NE(first.x, other.x);
  }
}

TEST(PagmoSolver, MemoryCarriesTheAdaptedStateToTheNextSolve) {
  // memory = true keeps the algorithm between solves: the first solve is the memoryless one,
  // the second (same seed) continues from the adapted state and so differs from a fresh solve.
  // A change of dimension resets it (pagmo would index the old state out of range).
  const Rosenbrock rosenbrock(2);
  for (const std::string& a : available({"pso", "pso_gen", "sade", "de1220", "cmaes", "xnes"})) {
    SCOPED_TRACE(a);
    const Json base = spec_without_tolerances(a, {{"generations", 20}});
    Json with_memory = base;
    with_memory["memory"] = true;
    PagmoSolver solver(PagmoSettings::from_json(with_memory, "solver"));
    SolveRequest request;
    request.seed = 5;
    const Result fresh = run(rosenbrock, base, 5);
    const Result first = solver.solve(rosenbrock, request);
    const Result second = solver.solve(rosenbrock, request);
    EXPECT_EQ(first.x, fresh.x);
    EXPECT_NE(second.x, fresh.x);
    const Result other_dimension = solver.solve(Sphere(5), request);
    EXPECT_TRUE(is_usable(other_dimension.status)) << other_dimension.message;
    EXPECT_EQ(solver.solve(rosenbrock, request).x, fresh.x);  // reset by the dimension change
  }
}

// ---- budgets -------------------------------------------------------------------------------

TEST(PagmoSolver, TargetStopsAtTheEvaluationThatReachesIt) {
  const Sphere sphere(5);
  for (const std::string& a : available({"pso", "sade", "cmaes"})) {
    SCOPED_TRACE(a);
    RecordingProblem recorder(sphere);
    const Result r = run(recorder, spec(a, {{"budget", {{"target", 1e-2}}}}), 2);
    ASSERT_EQ(r.status, Status::kTargetReached) << r.message;
    EXPECT_LE(r.cost, 1e-2);
    EXPECT_LT(r.evaluations, 4000);
    ASSERT_EQ(recorder.evaluations(), r.evaluations);  // Result::cost as evaluated
    const auto last = static_cast<std::size_t>(r.evaluations - 1);
    EXPECT_EQ(recorder.costs()[last], r.cost);
    for (std::size_t k = 0; k < last; ++k) ASSERT_GT(recorder.costs()[k], 1e-2) << k;
    EXPECT_EQ(r.iterations, (r.evaluations - 40) / 40);
  }
}

TEST(PagmoSolver, TimeBudgetStopsAfterTheEvaluationThatSpendsIt) {
  // 1 ns is spent by the first evaluation: the solve ends there with a usable point.
  const Result r = run(Sphere(), spec("de", {{"budget", {{"seconds", 1e-9}}}}), 1);
  EXPECT_EQ(r.status, Status::kMaxTime);
  EXPECT_TRUE(is_usable(r.status));
  EXPECT_EQ(r.evaluations, 1);
  EXPECT_EQ(r.iterations, 0);
  EXPECT_TRUE(std::isfinite(r.cost));
  // Seconds alone (no evaluation budget) is a legal, time-limited run.
  const Result timed =
      run(Sphere(), spec("pso", {{"budget", {{"evaluations", 0}, {"seconds", 0.05}}}}), 1);
  // (How many evaluations fit in 50 ms depends on the machine: not asserted.)
  EXPECT_EQ(timed.status, Status::kMaxTime);
  EXPECT_GT(timed.evaluations, 0);
  EXPECT_GE(timed.seconds, 0.05);
}

TEST(PagmoSolver, IterationCapAndConvergence) {
  const Result capped = run(Sphere(), spec("gwo", {{"budget", {{"iterations", 7}}}}), 1);
  EXPECT_EQ(capped.status, Status::kMaxIterations);
  EXPECT_EQ(capped.iterations, 7);
  EXPECT_EQ(capped.evaluations, 40 + 7 * 40);
  // DE's own ftol/xtol ends a Rosenbrock run early (measured over seeds 1..20: always, after
  // at most 3120 of the 4000 evaluations).
  const Result converged = run(Rosenbrock(2), spec("de"), 1);
  EXPECT_EQ(converged.status, Status::kConverged);
  EXPECT_LT(converged.evaluations, 4000);
  EXPECT_NE(converged.message.find("ftol"), std::string::npos) << converged.message;
}

// ---- failures ------------------------------------------------------------------------------

TEST(PagmoSolver, ThrowingProblemGivesFailedWithTheMessage) {
  for (const std::string a : {"pso", "de", "bee_colony"}) {
    SCOPED_TRACE(a);
    Result r;
    EXPECT_NO_THROW(r = run(ThrowingProblem("cost exploded"), spec(a), 1));
    EXPECT_EQ(r.status, Status::kFailed);
    EXPECT_NE(r.message.find("cost exploded"), std::string::npos) << r.message;
    EXPECT_EQ(r.evaluations, 0);
    // Failing inside evolve (after the initial 40 and 10 more): the 50 are counted.
    EXPECT_NO_THROW(r = run(ThrowingProblem("late failure", 50), spec(a), 1));
    EXPECT_EQ(r.status, Status::kFailed);
    EXPECT_NE(r.message.find("late failure"), std::string::npos) << r.message;
    EXPECT_EQ(r.evaluations, 50);
    EXPECT_EQ(r.x.size(), 2);  // the best point before the failure, for the record
  }
}

TEST(PagmoSolver, NanCostsRankAsWorst) {
  // NaN for x0 > 1 on [-5, 5]^2 (40 % of the box): every algorithm still finds the origin
  // (measured worst f over seeds 1..20: 1.5e-8, de); NaN everywhere is kFailed, not a NaN.
  const NanProblem partly_nan(1.0);
  for (const std::string& a : kAlgorithms) {
    SCOPED_TRACE(a);
    const Result r = run(partly_nan, spec(a), 1);
    EXPECT_TRUE(is_usable(r.status)) << r.message;
    EXPECT_LT(r.cost, 1e-6);
  }
  Result all_nan;
  EXPECT_NO_THROW(all_nan = run(NanProblem(-10.0), spec("sade"), 1));
  EXPECT_EQ(all_nan.status, Status::kFailed);
  EXPECT_EQ(all_nan.cost, kInf);
  EXPECT_NE(all_nan.message.find("non-finite"), std::string::npos) << all_nan.message;
  // bee_colony picks onlookers with probabilities 1 / (1 + f): all 0 for f = +inf, on which
  // pagmo 2.18 loops forever. The worst fitness pagmo sees is DBL_MAX, so it ends.
  EXPECT_EQ(run(NanProblem(-10.0), spec("bee_colony"), 1).status, Status::kFailed);
}

// ---- settings ------------------------------------------------------------------------------

TEST(PagmoSettingsTest, DefaultsArePagmosWithOurPopulationAndBudget) {
  const PagmoSettings s;
  EXPECT_EQ(s.validation_error(), "");
  const Json j = s.to_json();
  EXPECT_EQ(j["backend"], "pagmo");
  EXPECT_EQ(j["algorithm"], "pso");
  EXPECT_EQ(j["population"], 40);
  EXPECT_EQ(j["variant"], 5);
  EXPECT_EQ(j["neighbourhood"], "lbest");
  EXPECT_EQ(j["neighbourhood_size"], 4);
  EXPECT_EQ(j["inertia"], 0.7298);
  EXPECT_EQ(j["cognitive"], 2.05);
  EXPECT_EQ(j["max_velocity"], 0.5);
  EXPECT_EQ(j["unconstrain"], "death penalty");
  EXPECT_EQ(j["budget"]["evaluations"], 4000);
  EXPECT_FALSE(j.contains("F"));  // only the chosen algorithm's fields
  EXPECT_EQ(PagmoSettings::from_json(spec("de"), "solver").to_json()["variant"], 2);
  if (pagmo_algorithm_available("cmaes")) {
    EXPECT_EQ(PagmoSettings::from_json(spec("xnes"), "solver").sigma0, -1.0);
    EXPECT_EQ(PagmoSettings::from_json(spec("cmaes"), "solver").to_json()["force_bounds"], true);
  }
  // Settings built in C++ carry the same defaults as an empty spec.
  EXPECT_EQ(PagmoSettings::defaults("de").to_json(),
            PagmoSettings::from_json(spec("de"), "solver").to_json());
  // Explicit generations drop the default evaluation budget.
  EXPECT_EQ(
      PagmoSettings::from_json(spec("de", {{"generations", 500}}), "solver").budget.max_evaluations,
      0);
  // The registry builds it.
  const auto solver = make_solver({{"backend", "pagmo"}});
  EXPECT_EQ(solver->name(), "pagmo");
  EXPECT_EQ(solver->settings(), j);
}

TEST(PagmoSettingsTest, JsonRoundTripKeepsEverySetting) {
  // (Every algorithm's defaults round-trip in backend_contract_test.cpp.)
  const Json pso = {{"backend", "pagmo"},
                    {"algorithm", "pso_gen"},
                    {"population", 12},
                    {"generations", 34},
                    {"variant", 1},
                    {"neighbourhood", "gbest"},
                    {"neighbourhood_size", 3},
                    {"inertia", 0.5},
                    {"cognitive", 1.5},
                    {"social", 1.25},
                    {"max_velocity", 1.0},
                    {"memory", true},
                    {"unconstrain", "weighted"},
                    {"weights", {1.0, 2.5}},
                    {"feasibility_tolerance", 1e-4},
                    {"budget", {{"evaluations", 0}, {"seconds", 0.5}, {"target", -2.0}}}};
  const PagmoSettings s = PagmoSettings::from_json(pso, "solver");
  EXPECT_EQ(s.population, 12);
  EXPECT_EQ(s.generations, 34);
  EXPECT_EQ(s.neighbourhood, "gbest");
  EXPECT_EQ(s.weights, (std::vector<double>{1.0, 2.5}));
  EXPECT_EQ(s.budget.target_cost, -2.0);
  EXPECT_EQ(s.to_json(), pso);
  const Json cmaes = {{"backend", "pagmo"},
                      {"algorithm", "cmaes"},
                      {"population", 20},
                      {"generations", 0},
                      {"cc", 0.5},
                      {"cs", -1.0},
                      {"c1", 0.1},
                      {"cmu", 0.2},
                      {"sigma0", 0.3},
                      {"ftol", 1e-8},
                      {"xtol", 0.0},
                      {"memory", false},
                      {"force_bounds", false},
                      {"unconstrain", "kuri"},
                      {"feasibility_tolerance", 0.0},
                      {"budget", {{"evaluations", 1000}, {"seconds", 0.0}, {"iterations", 9}}}};
  if (pagmo_algorithm_available("cmaes")) {
    EXPECT_EQ(PagmoSettings::from_json(cmaes, "solver").to_json(), cmaes);
  }
  const Json de1220 = spec("de1220", {{"allowed_variants", {1, 18}}, {"variant_adptv", 2}});
  EXPECT_EQ(PagmoSettings::from_json(de1220, "solver").allowed_variants, (std::vector<int>{1, 18}));
}

/// The InputError from_json throws (path and message); "(no error)" when it throws none.
std::string error_of(const Json& s) {
  try {
    PagmoSettings::from_json(s, "solver");
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(PagmoSettingsTest, BadSpecsNameTheirField) {
  const auto has = [](const std::string& text, const std::string& part) {
    return text.find(part) != std::string::npos;
  };
  std::string e = error_of({{"algorithm", "psoo"}});
  EXPECT_TRUE(has(e, "solver.algorithm: unknown pagmo algorithm \"psoo\"; did you mean \"pso\"?"))
      << e;
  e = error_of({{"algorithm", "cmaess"}});
  EXPECT_TRUE(has(e, "did you mean \"cmaes\"")) << e;
  e = error_of(spec("pso", {{"variant", 7}}));
  EXPECT_TRUE(has(e, "solver.variant: expected a whole number in [1, 6], got 7")) << e;
  EXPECT_TRUE(has(error_of(spec("de", {{"variant", 11}})), "solver.variant"));
  EXPECT_TRUE(has(error_of(spec("sade", {{"variant", 19}})), "solver.variant"));
  e = error_of(spec("de", {{"population", 1}}));
  EXPECT_TRUE(has(e, "solver.population: pagmo's de needs at least 5 individuals, got 1")) << e;
  EXPECT_EQ(error_of(spec("de", {{"population", 5}})), "(no error)");
  EXPECT_TRUE(has(error_of(spec("sade", {{"population", 6}})), "at least 7"));
  if (pagmo_algorithm_available("cmaes")) {
    EXPECT_TRUE(has(error_of(spec("cmaes", {{"population", 4}})), "at least 5"));
    EXPECT_TRUE(has(error_of(spec("cmaes", {{"cc", 2.0}})), "solver.cc: expected -1"));
    EXPECT_TRUE(has(error_of(spec("cmaes", {{"sigma0", 0.0}})), "solver.sigma0"));
    EXPECT_TRUE(has(error_of(spec("xnes", {{"eta_mu", 0.0}})), "solver.eta_mu"));
  } else {
    // This build cannot run them (see pagmo_algorithm_available): a clear InputError.
    EXPECT_TRUE(has(error_of(spec("cmaes")), "solver.algorithm: pagmo's cmaes is unavailable"))
        << error_of(spec("cmaes"));
    EXPECT_THROW(make_solver({{"backend", "pagmo"}, {"algorithm", "xnes"}}), InputError);
  }
  EXPECT_TRUE(has(error_of(spec("gwo", {{"population", 2}})), "at least 3"));
  EXPECT_TRUE(has(error_of(spec("bee_colony", {{"population", 1}})), "at least 2"));
  EXPECT_TRUE(has(error_of(spec("pso", {{"population", 0}})), "solver.population"));
  // The lbest ring crashes pagmo outside these limits; gbest has none.
  EXPECT_TRUE(has(error_of(spec("pso", {{"neighbourhood_size", 1}})), "solver.neighbourhood_size"));
  EXPECT_TRUE(has(error_of(spec("pso", {{"population", 1}})), "solver.neighbourhood_size"));
  EXPECT_EQ(error_of(spec("pso", {{"population", 1}, {"neighbourhood", "gbest"}})), "(no error)");
  e = error_of(spec("pso", {{"inertai", 0.5}}));
  EXPECT_TRUE(has(e, "solver.inertai: unknown field; did you mean \"inertia\"?")) << e;
  e = error_of(spec("pso", {{"F", 0.5}}));
  EXPECT_TRUE(has(e, "solver.F: not a setting of pagmo algorithm \"pso\" (it is one of de)")) << e;
  e = error_of(spec("pso", {{"neighbourhood", "gbets"}}));
  EXPECT_TRUE(has(e,
                  "solver.neighbourhood: unknown neighbourhood \"gbets\"; did you mean "
                  "\"gbest\"?"))
      << e;
  EXPECT_TRUE(has(error_of(spec("pso", {{"inertia", 1.5}})), "solver.inertia"));
  EXPECT_TRUE(has(error_of(spec("pso", {{"max_velocity", 0.0}})), "solver.max_velocity"));
  EXPECT_TRUE(has(error_of(spec("de", {{"CR", 2.0}})), "solver.CR"));
  EXPECT_TRUE(has(error_of(spec("sade", {{"variant_adptv", 3}})), "solver.variant_adptv"));
  EXPECT_TRUE(
      has(error_of(spec("de1220", {{"allowed_variants", {2, 19}}})), "solver.allowed_variants[1]"));
  EXPECT_TRUE(has(error_of(spec("de1220", {{"allowed_variants", Json::array()}})),
                  "solver.allowed_variants"));
  EXPECT_TRUE(has(error_of(spec("bee_colony", {{"limit", 0}})), "solver.limit"));
  EXPECT_TRUE(has(error_of(spec("pso", {{"memory", 1}})), "solver.memory"));
  e = error_of(spec("pso", {{"unconstrain", "death"}}));
  EXPECT_TRUE(has(e, "solver.unconstrain: unknown unconstrain method \"death\"")) << e;
  EXPECT_TRUE(has(error_of(spec("pso", {{"weights", {1.0}}})), "solver.weights: only used"));
  EXPECT_TRUE(has(error_of(spec("pso", {{"unconstrain", "weighted"}})), "solver.weights"));
  EXPECT_TRUE(has(error_of(spec("pso", {{"unconstrain", "weighted"}, {"weights", {1.0, -1.0}}})),
                  "solver.weights[1]"));
  EXPECT_TRUE(has(error_of(spec("pso", {{"feasibility_tolerance", -1.0}})),
                  "solver.feasibility_tolerance"));
  // The field's old name is unknown; the reader points to the new one.
  EXPECT_EQ(error_of(spec("pso", {{"constraint_tolerance", 1e-6}})),
            "solver.constraint_tolerance: unknown field; did you mean \"feasibility_tolerance\"?");
  // Generations and the evaluation budget must agree; some limit must exist.
  e = error_of(spec("pso", {{"generations", 100}, {"budget", {{"evaluations", 4000}}}}));
  EXPECT_TRUE(has(e, "solver.generations: 100 generations of 40 cost 4040 evaluations")) << e;
  EXPECT_EQ(error_of(spec("pso", {{"generations", 99}, {"budget", {{"evaluations", 4000}}}})),
            "(no error)");
  EXPECT_TRUE(has(error_of(spec("pso", {{"budget", {{"evaluations", 0}}}})), "solver.budget"));
  EXPECT_TRUE(
      has(error_of(spec("pso", {{"budget", {{"evaluations", 39}}}})), "solver.budget.evaluations"));
  EXPECT_TRUE(has(error_of(spec("pso", {{"generations", -1}})), "solver.generations"));
  EXPECT_TRUE(
      has(error_of(spec("pso", {{"budget", {{"evaluation", 9}}}})), "solver.budget.evaluation"));
  EXPECT_TRUE(has(error_of({{"backend", "pso"}}), "solver.backend"));
  EXPECT_TRUE(has(error_of(Json::array()), "solver"));

  PagmoSettings s;
  s.variant = 0;
  EXPECT_TRUE(has(s.validation_error(), "variant"));
  EXPECT_THROW(PagmoSolver{s}, std::invalid_argument);
}

}  // namespace
}  // namespace etdmpc::solvers
