// Tests of the Ipopt backend (solvers/ipopt). Tolerances are stated at each test; Ipopt is
// deterministic, so every number here is a fixed fact of this build (Ipopt 3.11.9, MUMPS),
// checked with margin.
#include "solvers/ipopt/ipopt_solver.hpp"

#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <unistd.h>

#include "common/input_error.hpp"
#include "solvers/derivatives.hpp"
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
using test_problems::WithoutGradient;
using Vector = Eigen::VectorXd;

Result run(const Problem& problem, const IpoptSettings& settings = {},
           std::vector<Vector> starts = {}) {
  IpoptSolver solver(settings);
  SolveRequest request;
  request.starts = std::move(starts);
  return solver.solve(problem, request);
}

Vector vec2(double a, double b) { return (Vector(2) << a, b).finished(); }

bool inside_bounds(const Problem& problem, const Vector& x) {
  return x.size() == problem.dimension() && (x.array() >= problem.lower().array()).all() &&
         (x.array() <= problem.upper().array()).all();
}

/// The contract's invariants of every result: x inside the bounds and cost = f(x).
void expect_consistent(const Problem& problem, const Result& r) {
  ASSERT_TRUE(inside_bounds(problem, r.x)) << r.message;
  EXPECT_EQ(r.cost, problem.cost(r.x)) << r.message;
  EXPECT_FALSE(r.message.empty());
  EXPECT_GE(r.seconds, 0.0);
}

/// Rosenbrock whose every cost evaluation sleeps, for the time budget. It notes when each
/// evaluation started, so a test can count those that started after the budget was spent: a
/// count that does not depend on how fast the machine is.
class SlowRosenbrock final : public Problem {
 public:
  using Clock = std::chrono::steady_clock;
  SlowRosenbrock() : Problem(Vector::Constant(2, -2.0), Vector::Constant(2, 2.0)) {}
  double cost(const ConstVectorRef& x) const override {
    note_and_sleep();
    return inner_.cost(x);
  }
  bool has_gradient() const override { return true; }
  double cost_and_gradient(const ConstVectorRef& x, VectorRef gradient) const override {
    note_and_sleep();
    return inner_.cost_and_gradient(x, gradient);
  }
  /// Evaluations that started after `deadline`.
  int started_after(Clock::time_point deadline) const {
    int n = 0;
    for (const auto& t : starts_) n += t > deadline;
    return n;
  }

 private:
  void note_and_sleep() const {
    starts_.push_back(Clock::now());
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  Rosenbrock inner_{2};
  mutable std::vector<Clock::time_point> starts_;
};

IpoptSettings with_budget(std::int64_t evaluations, std::int64_t iterations = 0,
                          double seconds = 0.0,
                          double target = -std::numeric_limits<double>::infinity()) {
  IpoptSettings s;
  s.budget.max_evaluations = evaluations;
  s.budget.max_iterations = iterations;
  s.budget.max_seconds = seconds;
  s.budget.target_cost = target;
  return s;
}

// ---- solution quality
// ----------------------------------------------------------------------------

TEST(IpoptSolver, BoundedQuadraticReachesTheOptimumOnTheBounds) {
  // Two of three coordinates of the optimum sit on a bound; with bound_relax_factor 0 Ipopt
  // approaches them from inside. Tolerance 1e-7 in x and f (tol is 1e-8).
  const BoundedQuadratic problem;
  const Result r = run(problem);
  expect_consistent(problem, r);
  EXPECT_EQ(r.status, Status::kConverged) << r.message;
  EXPECT_NE(r.message.find("Solve_Succeeded"), std::string::npos) << r.message;
  EXPECT_LT((r.x - problem.solution()).lpNorm<Eigen::Infinity>(), 1e-7);
  EXPECT_NEAR(r.cost, problem.optimal_cost(), 1e-7);
  EXPECT_GT(r.iterations, 0);
}

TEST(IpoptSolver, RosenbrockFromTheClassicStart) {
  // (-1.2, 1), the textbook start: the valley must be followed. Tolerance 1e-6 in x.
  const Rosenbrock problem(2);
  const Result r = run(problem, {}, {vec2(-1.2, 1.0)});
  expect_consistent(problem, r);
  EXPECT_EQ(r.status, Status::kConverged) << r.message;
  EXPECT_LT((r.x - problem.solution()).norm(), 1e-6) << r.x.transpose();
  EXPECT_LT(r.cost, 1e-12);
  // Exact gradient: one evaluation per point, far below the 4000 default budget.
  EXPECT_GT(r.evaluations, 10);
  EXPECT_LT(r.evaluations, 200);
}

TEST(IpoptSolver, InequalityConstrainedOptimumIsFeasible) {
  // The unit disk: the optimum is on the circle. 1e-6 in x; the constraint holds to
  // constr_viol_tol = 1e-8.
  const DiskLinear problem;
  const Result r = run(problem);
  expect_consistent(problem, r);
  EXPECT_EQ(r.status, Status::kConverged) << r.message;
  EXPECT_LT((r.x - problem.solution()).norm(), 1e-6) << r.x.transpose();
  EXPECT_NEAR(r.cost, problem.optimal_cost(), 1e-6);
  EXPECT_LE(problem.max_violation(r.x), 1e-8);
}

TEST(IpoptSolver, TinyFeasibleSetIsFound) {
  // DiskLinear(1, 1e-3): a disk of radius 1e-3 around (1, 1), started away from it.
  const DiskLinear problem(1.0, 1e-3);
  const Result r = run(problem, {}, {vec2(-1.0, -1.0)});
  expect_consistent(problem, r);
  EXPECT_EQ(r.status, Status::kConverged) << r.message;
  EXPECT_LT((r.x - problem.solution()).norm(), 1e-6);
  EXPECT_LE(problem.max_violation(r.x), 1e-8);
}

TEST(IpoptSolver, EqualityConstrainedOptimum) {
  // x0 + x1 = 1 with a differenced Jacobian (the interface has none): 1e-6 in x.
  const LineQuadratic problem;
  const Result r = run(problem);
  expect_consistent(problem, r);
  EXPECT_EQ(r.status, Status::kConverged) << r.message;
  EXPECT_LT((r.x - problem.solution()).norm(), 1e-6) << r.x.transpose();
  EXPECT_NEAR(r.cost, 0.5, 1e-6);
  EXPECT_LE(problem.max_violation(r.x), 1e-8);
}

TEST(IpoptSolver, EveryStandardProblemFromTheBoxCentre) {
  // Including Rosenbrock-4, whose local minimum near (-1, 1, 1, 1) the centre start avoids.
  for (const auto& problem : test_problems::standard_problems()) {
    SCOPED_TRACE(problem->name());
    const Result r = run(*problem);
    expect_consistent(*problem, r);
    EXPECT_EQ(r.status, Status::kConverged) << r.message;
    EXPECT_LT((r.x - problem->solution()).norm(), 1e-5) << r.x.transpose();
    EXPECT_LE(problem->max_violation(r.x), 1e-8);
  }
}

// ---- evaluation counting
// -------------------------------------------------------------------------

TEST(IpoptSolver, ExactGradientCountsOneEvaluationPerPoint) {
  // Ipopt asks f and grad f at the same points: with the cache, each point is one
  // cost_and_gradient() call, never repeated back to back.
  const Rosenbrock inner(2);
  const RecordingProblem problem(inner);
  const Result r = run(problem, {}, {vec2(-1.2, 1.0)});
  EXPECT_EQ(r.status, Status::kConverged) << r.message;
  // Result::cost is the cost Ipopt's final point was evaluated at (it is among the last points
  // evaluated): nothing is evaluated after the solve.
  EXPECT_EQ(problem.evaluations(), r.evaluations);
  for (std::size_t k = 1; k < problem.points().size(); ++k) {
    EXPECT_NE(problem.points()[k], problem.points()[k - 1]) << "k = " << k;
  }
  // The first point is the start.
  ASSERT_FALSE(problem.points().empty());
  EXPECT_EQ(problem.points().front(), vec2(-1.2, 1.0));
}

TEST(IpoptSolver, DifferenceGradientCountsNPlusOnePerGradient) {
  // Sphere-5 without its gradient: each gradient is f at a point then n forward steps of
  // difference_step along the coordinates in order (the f is reused, so n + 1, not n + 2).
  const Sphere sphere(5);
  const WithoutGradient hidden(sphere);
  const RecordingProblem problem(hidden);
  const Result r = run(problem);
  expect_consistent(hidden, r);  // (not through `problem`: that would record one more)
  EXPECT_EQ(r.status, Status::kConverged) << r.message;
  EXPECT_LT(r.x.norm(), 1e-6);
  EXPECT_EQ(problem.evaluations(), r.evaluations);  // Result::cost as evaluated: not recomputed

  const int n = 5;
  const auto& points = problem.points();
  std::int64_t gradients = 0;
  std::size_t k = 0;
  while (k < points.size()) {
    const Vector& base = points[k++];
    int steps = 0;  // perturbations of `base` that follow it, in coordinate order
    while (k < points.size() && steps < n) {
      Vector expected = base;
      expected[steps] +=
          difference_step(base[steps], problem.lower()[steps], problem.upper()[steps]);
      if (points[k] != expected) break;
      ++steps;
      ++k;
    }
    EXPECT_TRUE(steps == 0 || steps == n) << "a gradient with " << steps << " steps at " << k;
    if (steps == n) ++gradients;
  }
  EXPECT_GT(gradients, 1);
  // Every evaluation is either a point or one of a full gradient's steps.
  EXPECT_GE(r.evaluations, gradients * (n + 1));
}

// ---- starts
// ------------------------------------------------------------------------------------------

TEST(IpoptSolver, StartIsClippedIntoTheBoundsElseTheBoxCentre) {
  const Rosenbrock inner(2);
  {
    const RecordingProblem problem(inner);
    run(problem, {}, {vec2(5.0, -7.0)});
    ASSERT_FALSE(problem.points().empty());
    EXPECT_EQ(problem.points().front(), vec2(2.0, -2.0));
  }
  {
    const RecordingProblem problem(inner);
    run(problem);
    ASSERT_FALSE(problem.points().empty());
    EXPECT_EQ(problem.points().front(), vec2(0.0, 0.0));
  }
}

// ---- budgets
// -----------------------------------------------------------------------------------------

TEST(IpoptSolver, IterationBudgetGivesMaxIterationsWithAUsablePoint) {
  const Rosenbrock problem(2);
  const Vector start = vec2(-1.2, 1.0);
  const Result r = run(problem, with_budget(0, 5), {start});
  expect_consistent(problem, r);
  EXPECT_EQ(r.status, Status::kMaxIterations) << r.message;
  EXPECT_NE(r.message.find("Maximum_Iterations_Exceeded"), std::string::npos) << r.message;
  EXPECT_EQ(r.iterations, 5);
  EXPECT_TRUE(is_usable(r.status));
  EXPECT_LT(r.cost, problem.cost(start));  // progress was made and kept
  EXPECT_GT(r.cost, 1e-6);                 // but the optimum was not reached
}

TEST(IpoptSolver, EvaluationBudgetIsAHardLimit) {
  // Exact gradient (1 per point) and differenced (n + 1 per gradient): never more than the
  // budget, counted as the problem saw it, and a usable point. Progress is expected from the
  // budgets where it was measured (exact: f 24.2 -> 0.0085 in 15 evaluations; differenced: the
  // first line search alone takes 10 trial points, so 40 for f 0.0085), not from the smallest.
  const Rosenbrock rosenbrock(2);
  const WithoutGradient hidden(rosenbrock);
  struct Case {
    const Problem* problem;
    std::int64_t budget;
    bool progress;
  };
  for (const Case& c :
       {Case{&rosenbrock, 4, false}, Case{&rosenbrock, 15, true}, Case{&rosenbrock, 25, true},
        Case{&hidden, 4, false}, Case{&hidden, 15, false}, Case{&hidden, 40, true}}) {
    const Problem& p = *c.problem;
    SCOPED_TRACE(std::to_string(c.budget) + (p.has_gradient() ? " exact" : " differenced"));
    const RecordingProblem problem(p);
    const Vector start = vec2(-1.2, 1.0);
    const Result r = run(problem, with_budget(c.budget), {start});
    expect_consistent(p, r);
    EXPECT_EQ(r.status, Status::kMaxEvaluations) << r.message;
    EXPECT_LE(r.evaluations, c.budget);
    EXPECT_GE(r.evaluations, c.budget - (p.has_gradient() ? 0 : 2));  // n + 1 = 3 did not fit
    // At most one evaluation after the solve (Result::cost, when the final point's cost is not
    // among the last ones evaluated), which Result::evaluations does not count.
    EXPECT_GE(problem.evaluations(), r.evaluations);
    EXPECT_LE(problem.evaluations(), r.evaluations + 1);
    EXPECT_LE(r.cost, p.cost(start));
    if (c.progress) {
      EXPECT_LT(r.cost, 0.1);
    }
  }
}

TEST(IpoptSolver, TargetStopsEarlyWithTargetReached) {
  const Rosenbrock problem(2);
  const Result full = run(problem, {}, {vec2(-1.2, 1.0)});
  const Result r = run(problem, with_budget(0, 0, 0.0, 1e-2), {vec2(-1.2, 1.0)});
  expect_consistent(problem, r);
  EXPECT_EQ(r.status, Status::kTargetReached) << r.message;
  EXPECT_LE(r.cost, 1e-2);
  EXPECT_LT(r.evaluations, full.evaluations);
}

TEST(IpoptSolver, TargetNeedsAFeasiblePoint) {
  // On the disk a target above f* is reached only by a feasible point.
  const DiskLinear problem;
  const Result r = run(problem, with_budget(0, 0, 0.0, -1.3));
  expect_consistent(problem, r);
  EXPECT_EQ(r.status, Status::kTargetReached) << r.message;
  EXPECT_LE(r.cost, -1.3);
  EXPECT_LE(problem.max_violation(r.x), 1e-6);
}

TEST(IpoptSolver, TimeBudgetIsWallTimeCheckedEachIteration) {
  // 2 ms of sleep per evaluation uses almost no CPU time: only a wall-clock check stops it.
  // Checked each iteration, the budget lets at most one more iteration's evaluations start
  // once it is spent (an iteration with its line search takes a handful), however slow the
  // machine: the test counts those, not seconds.
  const SlowRosenbrock problem;
  const auto deadline = SlowRosenbrock::Clock::now() + std::chrono::milliseconds(50);
  const Result r = run(problem, with_budget(0, 0, 0.05), {vec2(-1.2, 1.0)});
  EXPECT_EQ(r.status, Status::kMaxTime) << r.message;
  EXPECT_GE(r.seconds, 0.05);
  EXPECT_LE(problem.started_after(deadline), 10) << r.evaluations << " evaluations in all";
  expect_consistent(problem, r);
}

// ---- failures
// ------------------------------------------------------------------------------------

TEST(IpoptSolver, ThrowingProblemGivesFailedWithItsMessage) {
  for (const std::int64_t good_calls : {0, 1, 7}) {
    SCOPED_TRACE(good_calls);
    const ThrowingProblem problem("cost exploded", good_calls);
    Result r;
    EXPECT_NO_THROW(r = run(problem));
    EXPECT_EQ(r.status, Status::kFailed);
    EXPECT_NE(r.message.find("cost exploded"), std::string::npos) << r.message;
    EXPECT_EQ(r.x.size(), 2);
  }
}

TEST(IpoptSolver, NanRegionIsAvoided) {
  // (NaN everywhere is the contract's, backend_contract_test.cpp.)
  {
    // NaN for x0 > 1; started just below it, the minimum at 0 is reached.
    const NanProblem problem(1.0);
    Result r;
    EXPECT_NO_THROW(r = run(problem, {}, {vec2(0.99, 3.0)}));
    expect_consistent(problem, r);
    EXPECT_EQ(r.status, Status::kConverged) << r.message;
    EXPECT_LT(r.x.norm(), 1e-6);
  }
}

// ---- output, options file, reuse ----------------------------------------------------------------

TEST(IpoptSolver, NothingIsPrintedOnStdout) {
  testing::internal::CaptureStdout();
  {
    const Rosenbrock rosenbrock(2);
    const DiskLinear disk;
    const LineQuadratic line;
    const NoFeasiblePoint infeasible;
    const ThrowingProblem throwing("boom", 3);
    const NanProblem nan(-10.0);
    IpoptSolver solver(IpoptSettings{});
    for (const Problem* p :
         std::vector<const Problem*>{&rosenbrock, &disk, &line, &infeasible, &throwing, &nan}) {
      solver.solve(*p, {});
    }
    run(rosenbrock, with_budget(0, 2));
  }
  const std::string printed = testing::internal::GetCapturedStdout();
  EXPECT_EQ(printed, "");
}

TEST(IpoptSolver, PrintLevelSendsIpoptsIterationTableToStderrOnly) {
  const Rosenbrock problem(2);
  IpoptSettings settings;
  settings.print_level = 5;
  testing::internal::CaptureStdout();
  testing::internal::CaptureStderr();
  const Result r = run(problem, settings, {vec2(-1.2, 1.0)});
  const std::string on_stderr = testing::internal::GetCapturedStderr();
  const std::string on_stdout = testing::internal::GetCapturedStdout();
  EXPECT_EQ(r.status, Status::kConverged) << r.message;
  EXPECT_EQ(on_stdout, "");
  // Ipopt's own table header and its closing line, as its documentation shows them.
  EXPECT_NE(on_stderr.find("iter    objective    inf_pr   inf_du"), std::string::npos) << on_stderr;
  EXPECT_NE(on_stderr.find("EXIT: Optimal Solution Found."), std::string::npos) << on_stderr;
  // The same solve as a silent one: printing changes nothing.
  const Result silent = run(problem, {}, {vec2(-1.2, 1.0)});
  EXPECT_EQ(r.x, silent.x);
  EXPECT_EQ(r.evaluations, silent.evaluations);
}

/// f(x) = sum_i c_i (x_i - 1)^2 with curvatures c_i from 1 to 10^4: a convex quadratic whose
/// minimiser (1, ..., 1) is known and whose condition number a short L-BFGS history cannot
/// capture.
class IllConditionedQuadratic final : public Problem {
 public:
  explicit IllConditionedQuadratic(int n)
      : Problem(Vector::Constant(n, -10.0), Vector::Constant(n, 10.0)), curvature_(n) {
    for (int i = 0; i < n; ++i) curvature_[i] = std::pow(1e4, static_cast<double>(i) / (n - 1));
  }
  double cost(const ConstVectorRef& x) const override {
    return (curvature_.array() * (x.array() - 1.0).square()).sum();
  }
  bool has_gradient() const override { return true; }
  double cost_and_gradient(const ConstVectorRef& x, VectorRef g) const override {
    g = 2.0 * curvature_.array() * (x.array() - 1.0);
    return cost(x);
  }

 private:
  Vector curvature_;
};

TEST(IpoptSolver, LongerHistoryAndBothAugmentedSolversReachTheKnownMinimiser) {
  const IllConditionedQuadratic problem(16);
  std::vector<std::int64_t> iterations;
  for (const auto& [history, aug] : {std::pair{std::int64_t{2}, "sherman-morrison"},
                                     {std::int64_t{2}, "extended"},
                                     {std::int64_t{50}, "sherman-morrison"},
                                     {std::int64_t{50}, "extended"}}) {
    IpoptSettings settings;
    settings.limited_memory_max_history = history;
    settings.limited_memory_aug_solver = aug;
    settings.budget.max_evaluations = 20000;
    const Result r = run(problem, settings, {Vector::Zero(16)});
    EXPECT_EQ(r.status, Status::kConverged) << history << " " << aug << ": " << r.message;
    EXPECT_LT((r.x.array() - 1.0).abs().maxCoeff(), 1e-4) << history << " " << aug;
    iterations.push_back(r.iterations);
  }
  // The option reaches Ipopt: 50 pairs need fewer iterations than 2 on this problem, with
  // either way of solving the quasi-Newton system.
  EXPECT_LT(iterations[2], iterations[0]);
  EXPECT_LT(iterations[3], iterations[1]);
}

TEST(IpoptSolver, AnOptionsFileInTheWorkingDirectoryIsIgnored) {
  const Rosenbrock problem(2);
  const Result reference = run(problem, {}, {vec2(-1.2, 1.0)});

  const std::filesystem::path old_cwd = std::filesystem::current_path();
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("ipopt_opt_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "ipopt.opt") << "max_iter 1\nprint_level 12\nsb no\ntol 1e-2\n";
  std::filesystem::current_path(dir);
  testing::internal::CaptureStdout();
  Result r;
  {
    IpoptSolver solver(IpoptSettings{});  // Initialize() runs here, in the constructor
    r = solver.solve(problem, {{vec2(-1.2, 1.0)}, 0});
  }
  const std::string printed = testing::internal::GetCapturedStdout();
  std::filesystem::current_path(old_cwd);
  std::filesystem::remove_all(dir);

  EXPECT_EQ(printed, "");
  EXPECT_EQ(r.status, Status::kConverged) << r.message;
  EXPECT_EQ(r.iterations, reference.iterations);
  EXPECT_EQ(r.x, reference.x);
}

TEST(IpoptSolver, FiftySolvesOnOneObjectEqualFreshObjects) {
  // Mixed sizes and constraint counts on one object; each result must be bit-identical to a
  // fresh object's. The seed is not used (Ipopt is deterministic), so it may differ too.
  const Rosenbrock rosenbrock(2);
  const DiskLinear disk;
  const LineQuadratic line;
  const BoundedQuadratic quadratic;
  const std::vector<const Problem*> problems{&rosenbrock, &disk, &line, &quadratic};
  std::vector<Result> fresh;
  for (const Problem* p : problems) fresh.push_back(run(*p));

  IpoptSolver solver(IpoptSettings{});
  double rosenbrock_seconds = 0.0;
  int rosenbrock_solves = 0;
  for (int k = 0; k < 50; ++k) {
    const std::size_t which = static_cast<std::size_t>(k) % problems.size();
    SolveRequest request;
    request.seed = static_cast<std::uint64_t>(k);
    const Result r = solver.solve(*problems[which], request);
    const Result& expected = fresh[which];
    ASSERT_EQ(r.status, expected.status) << "solve " << k << ": " << r.message;
    ASSERT_EQ(r.x, expected.x) << "solve " << k;
    ASSERT_EQ(r.cost, expected.cost);
    ASSERT_EQ(r.evaluations, expected.evaluations);
    ASSERT_EQ(r.iterations, expected.iterations);
    if (which == 0) {
      rosenbrock_seconds += r.seconds;
      ++rosenbrock_solves;
    }
  }
  RecordProperty("rosenbrock_solve_microseconds",
                 std::to_string(1e6 * rosenbrock_seconds / rosenbrock_solves));
}

TEST(IpoptSolver, WarmStartMultipliersReusesThePreviousSolve) {
  // The closed loop re-solves from the previous plan; with the previous multipliers too the
  // re-solve at the optimum takes fewer iterations than a cold one, and reaches the same point.
  const DiskLinear problem;
  IpoptSettings warm_settings;
  warm_settings.warm_start_multipliers = true;
  IpoptSolver warm(warm_settings);
  IpoptSolver cold(IpoptSettings{});
  const Result first = warm.solve(problem, {});
  ASSERT_EQ(first.status, Status::kConverged) << first.message;
  const SolveRequest again{{first.x}, 0};
  const Result warm_again = warm.solve(problem, again);
  const Result cold_again = cold.solve(problem, again);
  EXPECT_EQ(warm_again.status, Status::kConverged) << warm_again.message;
  EXPECT_EQ(cold_again.status, Status::kConverged) << cold_again.message;
  EXPECT_LT((warm_again.x - problem.solution()).norm(), 1e-6);
  EXPECT_LT(warm_again.iterations, cold_again.iterations);
  // A problem of another size starts cold (and converges).
  const Rosenbrock other(2);
  const Result other_result = warm.solve(other, {});
  EXPECT_EQ(other_result.status, Status::kConverged) << other_result.message;
}

TEST(IpoptSolver, SolversInTwoThreadsMatchSequentialResults) {
  // One object per thread (as the closed loop does per agent); the process-wide lock around
  // Ipopt (MUMPS is not thread-safe) must make this safe and change no result.
  const Rosenbrock rosenbrock(2);
  const DiskLinear disk;
  const Result rosenbrock_alone = run(rosenbrock);
  const Result disk_alone = run(disk);
  std::vector<Result> a(20), b(20);
  std::thread first([&] {
    IpoptSolver solver(IpoptSettings{});
    for (auto& r : a) r = solver.solve(rosenbrock, {});
  });
  std::thread second([&] {
    IpoptSolver solver(IpoptSettings{});
    for (auto& r : b) r = solver.solve(disk, {});
  });
  first.join();
  second.join();
  for (const Result& r : a) {
    EXPECT_EQ(r.x, rosenbrock_alone.x);
    EXPECT_EQ(r.evaluations, rosenbrock_alone.evaluations);
  }
  for (const Result& r : b) {
    EXPECT_EQ(r.x, disk_alone.x);
    EXPECT_EQ(r.evaluations, disk_alone.evaluations);
  }
}

// ---- settings
// ------------------------------------------------------------------------------------

TEST(IpoptSettingsTest, DefaultsAreValidAndResolvedInTheJson) {
  const IpoptSettings s;
  EXPECT_EQ(s.validation_error(), "");
  const nlohmann::json j = s.to_json();
  EXPECT_EQ(j.at("backend"), "ipopt");
  EXPECT_EQ(j.at("hessian"), "limited-memory");
  EXPECT_EQ(j.at("tol"), 1e-8);
  EXPECT_EQ(j.at("acceptable_tol"), 1e-6);
  EXPECT_EQ(j.at("constr_viol_tol"), 1e-8);
  EXPECT_EQ(j.at("feasibility_tolerance"), 1e-6);
  EXPECT_EQ(j.at("mu_strategy"), "adaptive");
  EXPECT_EQ(j.at("linear_solver"), "mumps");
  EXPECT_EQ(j.at("warm_start_multipliers"), false);
  EXPECT_EQ(j.at("limited_memory_max_history"), 50);
  EXPECT_EQ(j.at("limited_memory_aug_solver"), "extended");
  EXPECT_EQ(j.at("dual_inf_tol"), 1.0);
  EXPECT_EQ(j.at("obj_scaling_factor"), 1.0);
  EXPECT_EQ(j.at("nlp_scaling_method"), "gradient-based");
  EXPECT_EQ(j.at("bound_push"), 1e-2);
  EXPECT_EQ(j.at("bound_frac"), 1e-2);
  EXPECT_EQ(j.at("mu_init"), 0.1);
  EXPECT_EQ(j.at("print_level"), 0);
  EXPECT_EQ(j.at("budget").at("evaluations"), 4000);
  // The registry builds it, and settings() is the resolved JSON.
  const auto solver = make_solver({{"backend", "ipopt"}}, "solver");
  EXPECT_EQ(solver->name(), "ipopt");
  EXPECT_EQ(solver->settings(), j);
}

TEST(IpoptSettingsTest, JsonRoundTripKeepsEverySetting) {
  IpoptSettings s;
  s.tol = 1e-9;
  s.acceptable_tol = 1e-5;
  s.constr_viol_tol = 1e-7;
  s.feasibility_tolerance = 1e-4;
  s.mu_strategy = "monotone";
  s.warm_start_multipliers = true;
  s.limited_memory_max_history = 7;
  s.limited_memory_aug_solver = "sherman-morrison";
  s.dual_inf_tol = 0.5;
  s.obj_scaling_factor = 2.5;
  s.nlp_scaling_method = "none";
  s.bound_push = 1e-8;
  s.bound_frac = 1e-7;
  s.mu_init = 1e-3;
  s.print_level = 3;
  s.budget.max_evaluations = 123;
  s.budget.max_iterations = 45;
  s.budget.max_seconds = 6.5;
  s.budget.target_cost = -2.0;
  const IpoptSettings back = IpoptSettings::from_json(s.to_json(), "solver");
  EXPECT_EQ(back.to_json(), s.to_json());
  EXPECT_EQ(back.tol, 1e-9);
  EXPECT_EQ(back.mu_strategy, "monotone");
  EXPECT_TRUE(back.warm_start_multipliers);
  EXPECT_EQ(back.limited_memory_max_history, 7);
  EXPECT_EQ(back.limited_memory_aug_solver, "sherman-morrison");
  EXPECT_EQ(back.dual_inf_tol, 0.5);
  EXPECT_EQ(back.obj_scaling_factor, 2.5);
  EXPECT_EQ(back.nlp_scaling_method, "none");
  EXPECT_EQ(back.bound_push, 1e-8);
  EXPECT_EQ(back.bound_frac, 1e-7);
  EXPECT_EQ(back.mu_init, 1e-3);
  EXPECT_EQ(back.print_level, 3);
  EXPECT_EQ(back.budget.max_evaluations, 123);
  EXPECT_EQ(back.budget.max_iterations, 45);
  EXPECT_EQ(back.budget.max_seconds, 6.5);
  EXPECT_EQ(back.budget.target_cost, -2.0);
  // The defaults round-trip too (no target: left out of the JSON).
  EXPECT_EQ(IpoptSettings::from_json(IpoptSettings{}.to_json(), "solver").to_json(),
            IpoptSettings{}.to_json());
  // A monotone solver still works.
  const Result r = run(Rosenbrock(2), IpoptSettings::from_json({{"mu_strategy", "monotone"}}, ""));
  EXPECT_EQ(r.status, Status::kConverged) << r.message;
}

TEST(IpoptSettingsTest, BadSpecsNameTheirField) {
  const auto error = [](const nlohmann::json& spec) -> std::string {
    try {
      IpoptSettings::from_json(spec, "solver");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return "(no error)";
  };
  const auto starts_with = [](const std::string& text, const std::string& prefix) {
    return text.rfind(prefix, 0) == 0;
  };
  const std::string typo = error({{"tolr", 1e-6}});
  EXPECT_TRUE(starts_with(typo, "solver.tolr")) << typo;
  EXPECT_NE(typo.find("did you mean \"tol\""), std::string::npos) << typo;
  EXPECT_TRUE(starts_with(error({{"max_iter", 10}}), "solver.max_iter"));
  const std::string exact = error({{"hessian", "exact"}});
  EXPECT_TRUE(starts_with(exact, "solver.hessian")) << exact;
  EXPECT_NE(exact.find("second derivatives"), std::string::npos) << exact;
  EXPECT_TRUE(starts_with(error({{"hessian", "bfgs"}}), "solver.hessian"));
  EXPECT_TRUE(starts_with(error({{"tol", -1e-8}}), "solver.tol"));
  EXPECT_TRUE(starts_with(error({{"tol", 0}}), "solver.tol"));
  EXPECT_TRUE(starts_with(error({{"tol", "small"}}), "solver.tol"));
  EXPECT_TRUE(starts_with(error({{"acceptable_tol", -1}}), "solver.acceptable_tol"));
  EXPECT_TRUE(starts_with(error({{"constr_viol_tol", 0}}), "solver.constr_viol_tol"));
  EXPECT_TRUE(starts_with(error({{"feasibility_tolerance", -1}}), "solver.feasibility_tolerance"));
  // The field's old name is unknown; the reader points to the new one.
  EXPECT_EQ(error({{"feasibility_tol", 1e-6}}),
            "solver.feasibility_tol: unknown field; did you mean \"feasibility_tolerance\"?");
  EXPECT_TRUE(starts_with(error({{"warm_start_multipliers", 1}}), "solver.warm_start_multipliers"));
  const std::string mu = error({{"mu_strategy", "adaptiv"}});
  EXPECT_TRUE(starts_with(mu, "solver.mu_strategy")) << mu;
  EXPECT_NE(mu.find("did you mean \"adaptive\""), std::string::npos) << mu;
  EXPECT_TRUE(starts_with(error({{"linear_solver", "ma27"}}), "solver.linear_solver"));
  EXPECT_TRUE(
      starts_with(error({{"limited_memory_max_history", 0}}), "solver.limited_memory_max_history"));
  EXPECT_TRUE(starts_with(error({{"limited_memory_max_history", 1.5}}),
                          "solver.limited_memory_max_history"));
  EXPECT_TRUE(starts_with(error({{"limited_memory_aug_solver", "woodbury"}}),
                          "solver.limited_memory_aug_solver"));
  EXPECT_TRUE(starts_with(error({{"dual_inf_tol", 0}}), "solver.dual_inf_tol"));
  EXPECT_TRUE(starts_with(error({{"obj_scaling_factor", -1}}), "solver.obj_scaling_factor"));
  const std::string scaling = error({{"nlp_scaling_method", "equilibration-based"}});
  EXPECT_TRUE(starts_with(scaling, "solver.nlp_scaling_method")) << scaling;
  EXPECT_TRUE(starts_with(error({{"bound_push", 0}}), "solver.bound_push"));
  EXPECT_TRUE(starts_with(error({{"bound_frac", 0.6}}), "solver.bound_frac"));
  EXPECT_TRUE(starts_with(error({{"mu_init", 0}}), "solver.mu_init"));
  EXPECT_TRUE(starts_with(error({{"print_level", 13}}), "solver.print_level"));
  EXPECT_TRUE(starts_with(error({{"print_level", -1}}), "solver.print_level"));
  EXPECT_TRUE(starts_with(error({{"budget", {{"evaluations", -1}}}}), "solver.budget.evaluations"));
  EXPECT_TRUE(starts_with(error({{"budget", {{"seconds", -1}}}}), "solver.budget.seconds"));
  EXPECT_TRUE(starts_with(error({{"budget", {{"evals", 10}}}}), "solver.budget.evals"));
  EXPECT_TRUE(starts_with(error({{"backend", "pso"}}), "solver.backend"));
  EXPECT_TRUE(starts_with(error(nlohmann::json::array()), "solver"));
  EXPECT_EQ(error({{"backend", "ipopt"}, {"tol", 1e-6}}), "(no error)");

  IpoptSettings s;
  s.tol = std::nan("");
  EXPECT_NE(s.validation_error().find("tol"), std::string::npos);
  EXPECT_THROW(IpoptSolver{s}, std::invalid_argument);
  s = IpoptSettings{};
  s.hessian = "exact";
  EXPECT_THROW(IpoptSolver{s}, std::invalid_argument);
}

}  // namespace
}  // namespace etdmpc::solvers
