// Tests of the constrained PSO (paper Section II.C, (8)-(14)) and of the shared test problems.
// Budgets and tolerances are stated at each test; the solution-quality ones were measured over
// seeds 1..5 (and more) with margin, and are fixed-seed facts, not statistical claims.
#include "solvers/pso/pso_solver.hpp"

#include <atomic>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "common/input_error.hpp"
#include "solvers/random.hpp"
#include "tests/solvers/test_problems.hpp"

// ---- allocation counting ---------------------------------------------------------------------
// Eigen allocates through malloc (not operator new), so the no-allocation test counts malloc
// itself: on glibc, an executable may interpose malloc and forward to __libc_malloc. Counting is
// off except inside the measured section. Not under a sanitizer that owns malloc.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define ETDMPC_SANITIZED_MALLOC 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || \
    __has_feature(memory_sanitizer)
#define ETDMPC_SANITIZED_MALLOC 1
#endif
#endif
#if defined(__GLIBC__) && !defined(ETDMPC_SANITIZED_MALLOC)
#define ETDMPC_COUNT_MALLOC 1
namespace {
std::atomic<bool> g_count_mallocs{false};
std::atomic<std::int64_t> g_mallocs{0};
}  // namespace
extern "C" void* __libc_malloc(std::size_t size) noexcept;
extern "C" void* malloc(std::size_t size) noexcept {
  if (g_count_mallocs.load(std::memory_order_relaxed)) {
    g_mallocs.fetch_add(1, std::memory_order_relaxed);
  }
  return __libc_malloc(size);
}
#endif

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

constexpr double kInf = std::numeric_limits<double>::infinity();

PsoSettings swarm(int particles, int iterations) {
  PsoSettings s;
  s.particles = particles;
  s.iterations = iterations;
  return s;
}

Result run(const Problem& problem, const PsoSettings& settings, std::uint64_t seed,
           std::vector<Vector> starts = {}) {
  PsoSolver solver(settings);
  SolveRequest request;
  request.seed = seed;
  request.starts = std::move(starts);
  return solver.solve(problem, request);
}

bool inside_bounds(const Problem& problem, const Vector& x) {
  return (x.array() >= problem.lower().array()).all() &&
         (x.array() <= problem.upper().array()).all();
}

// ---- the shared test problems ----------------------------------------------------------------

TEST(PsoTestProblems, GradientsAndJacobiansMatchCentralDifferences) {
  // Central differences with h = 1e-6 have error O(h^2 f''') + O(eps f / h) ~ 1e-9 here;
  // 1e-5 relative is far above that and far below any wrong term (which is O(1)).
  auto problems = test_problems::standard_problems();
  problems.push_back(std::make_unique<DiskLinear>(1.0, 1e-3));
  Xoshiro256pp rng(7);
  for (const auto& problem : problems) {
    SCOPED_TRACE(problem->name());
    ASSERT_TRUE(problem->has_gradient());
    const int n = problem->dimension();
    for (int trial = 0; trial < 5; ++trial) {
      Vector x(n);
      for (int i = 0; i < n; ++i) x[i] = rng.uniform(problem->lower()[i], problem->upper()[i]);
      Vector gradient(n);
      const double f = problem->cost_and_gradient(x, gradient);
      EXPECT_DOUBLE_EQ(f, problem->cost(x));
      const double h = 1e-6;
      for (int i = 0; i < n; ++i) {
        Vector a = x, b = x;
        a[i] += h;
        b[i] -= h;
        const double numeric = (problem->cost(a) - problem->cost(b)) / (2 * h);
        EXPECT_NEAR(gradient[i], numeric, 1e-5 * (1.0 + std::abs(numeric))) << "i = " << i;
      }
      if (problem->num_inequalities() > 0) {
        ASSERT_TRUE(problem->has_inequality_jacobian());
        const int p = problem->num_inequalities();
        Eigen::MatrixXd jacobian(p, n);
        problem->inequality_jacobian(x, jacobian);
        for (int i = 0; i < n; ++i) {
          Vector a = x, b = x, ca(p), cb(p);
          a[i] += h;
          b[i] -= h;
          problem->inequalities(a, ca);
          problem->inequalities(b, cb);
          const Vector numeric = (ca - cb) / (2 * h);
          for (int r = 0; r < p; ++r) {
            EXPECT_NEAR(jacobian(r, i), numeric[r], 1e-5 * (1.0 + std::abs(numeric[r])));
          }
        }
      }
    }
  }
}

TEST(PsoTestProblems, SolutionsAreFeasibleAndAttainTheOptimalCost) {
  auto problems = test_problems::standard_problems();
  problems.push_back(std::make_unique<DiskLinear>(1.0, 1e-3));
  for (const auto& problem : problems) {
    SCOPED_TRACE(problem->name());
    const Vector& x = problem->solution();
    ASSERT_EQ(x.size(), problem->dimension());
    EXPECT_TRUE(inside_bounds(*problem, x));
    // Inequalities hold exactly (solution() was moved inside by ulps); equalities to rounding.
    if (problem->num_inequalities() > 0) {
      Vector c(problem->num_inequalities());
      problem->inequalities(x, c);
      EXPECT_LE(c.maxCoeff(), 0.0);
    }
    EXPECT_LE(problem->max_violation(x), 1e-15);
    EXPECT_NEAR(problem->cost(x), problem->optimal_cost(), 1e-12);
  }
  // The bound-optimum quadratic really has its optimum on the bounds (two of three coordinates).
  const BoundedQuadratic quadratic;
  EXPECT_EQ(quadratic.solution(), (Vector(3) << 1.0, -1.0, 0.5).finished());
  EXPECT_DOUBLE_EQ(quadratic.optimal_cost(), 5.0);
  // The sphere overrides cost_batch; it must agree with cost() column by column.
  const Sphere sphere(3);
  Eigen::MatrixXd points = Eigen::MatrixXd::Random(3, 4);
  Vector costs(4);
  sphere.cost_batch(points, costs);
  for (int k = 0; k < 4; ++k) EXPECT_DOUBLE_EQ(costs[k], sphere.cost(points.col(k)));
}

// ---- solution quality ------------------------------------------------------------------------

TEST(PsoSolver, SphereFiveDimensionsReachesOneInAMillion) {
  // 40 x 300 (the size the paper-style defaults would use on a small problem, 3x NIT): the
  // measured worst f over seeds 1..20 was 1e-20, so 1e-6 leaves a wide margin for other
  // platforms' rounding while still failing for any broken update.
  const Sphere sphere(5);
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    SCOPED_TRACE(seed);
    const Result r = run(sphere, swarm(40, 300), seed);
    EXPECT_EQ(r.status, Status::kMaxIterations);
    EXPECT_LT(r.cost, 1e-6);
    EXPECT_LT(r.x.norm(), 1e-3);
    EXPECT_DOUBLE_EQ(r.cost, sphere.cost(r.x));
  }
}

TEST(PsoSolver, RosenbrockTwoDimensionsReachesOneInTenThousand) {
  // 40 x 300 on [-2, 2]^2: the curved valley is the hard part; measured worst over seeds 1..20:
  // f 3e-11, |x - 1| 1.1e-5. Tolerances 1e-4 on f (the brief's) and 0.05 on x.
  const Rosenbrock rosenbrock(2);
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    SCOPED_TRACE(seed);
    const Result r = run(rosenbrock, swarm(40, 300), seed);
    EXPECT_LT(r.cost, 1e-4);
    EXPECT_LT((r.x - rosenbrock.solution()).norm(), 0.05);
  }
}

TEST(PsoSolver, RosenbrockFourDimensionsReachesOneInAThousandWithALargerBudget) {
  // 4-D has a longer valley and a local minimum near (-1, 1, 1, 1) (f ~ 3.7). Measured over
  // seeds 1..20: 40 x 1000 left 11 of 20 above 1e-3 (some in the local minimum), 40 x 2000 one,
  // 40 x 3000 none (worst 4.3e-4; seeds 1..5 at most 1e-6). So 40 x 3000, tolerance 1e-3 on f.
  const Rosenbrock rosenbrock(4);
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    SCOPED_TRACE(seed);
    const Result r = run(rosenbrock, swarm(40, 3000), seed);
    EXPECT_LT(r.cost, 1e-3);
  }
}

TEST(PsoSolver, BoundedQuadraticFindsTheOptimumOnTheBounds) {
  // The absorbing walls of (11) put the particles exactly on the active bounds, so the two
  // bound coordinates come out exact; the free one is polished like the sphere (measured worst
  // |dx| over seeds 1..20 with 40 x 200: 2e-8). 1e-6 on x and f.
  const BoundedQuadratic quadratic;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    SCOPED_TRACE(seed);
    const Result r = run(quadratic, swarm(40, 200), seed);
    EXPECT_EQ(r.x[0], 1.0);
    EXPECT_EQ(r.x[1], -1.0);
    EXPECT_NEAR(r.x[2], 0.5, 1e-6);
    EXPECT_NEAR(r.cost, quadratic.optimal_cost(), 1e-6);
  }
}

TEST(PsoSolver, InequalityConstrainedOptimumToOneInAThousandAndFeasible) {
  // min x0 + x1 on the unit disk: the optimum is on the constraint boundary, approached only
  // from inside (outside is +inf). 40 x 300, tolerance 1e-3 on f (measured worst over seeds
  // 1..20: 4.8e-5).
  const DiskLinear disk;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    SCOPED_TRACE(seed);
    const Result r = run(disk, swarm(40, 300), seed);
    ASSERT_EQ(r.status, Status::kMaxIterations);
    EXPECT_NEAR(r.cost, disk.optimal_cost(), 1e-3);
    Vector c(1);
    disk.inequalities(r.x, c);
    EXPECT_LE(c[0], 0.0);  // strictly feasible: infeasible points never win
  }
}

TEST(PsoSolver, EqualityConstrainedOptimumThroughTheExactPenalty) {
  // min |x|^2 s.t. x0 + x1 = 1 through the penalty (14). The multiplier is 1, so any zeta > 1
  // is an exact penalty: J' has the constrained minimiser (0.5, 0.5) itself. With zeta = 2 and
  // 40 x 300 the measured errors over seeds 1..50 were |dx| <= 3.1e-3, |df| <= 1.8e-5,
  // |d| <= 1e-5; we ask |dx| < 1e-2, |df| < 1e-4, |d| < 1e-4. The penalty does not enforce
  // |d| <= kFeasibilityTolerance, the verdict does: above it (seed 4: |d| = 9.6e-6) the
  // answer is the same point, reported kInfeasible.
  const LineQuadratic line;
  PsoSettings settings = swarm(40, 300);
  settings.equality_penalty = 2.0;
  int infeasible = 0;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    SCOPED_TRACE(seed);
    const Result r = run(line, settings, seed);
    const bool feasible = line.max_violation(r.x) <= kFeasibilityTolerance;
    ASSERT_EQ(r.status, feasible ? Status::kMaxIterations : Status::kInfeasible) << r.message;
    infeasible += !feasible;
    EXPECT_LT((r.x - line.solution()).cwiseAbs().maxCoeff(), 1e-2);
    EXPECT_NEAR(r.cost, line.optimal_cost(), 1e-4);
    EXPECT_LT(line.max_violation(r.x), 1e-4);
    // Result::cost is J itself (not J'), and the message reports J'.
    EXPECT_DOUBLE_EQ(r.cost, line.cost(r.x));
    EXPECT_NE(r.message.find("J'"), std::string::npos) << r.message;
  }
  EXPECT_EQ(infeasible, 1);
  // The default zeta = 1e3 enforces the constraint just as well (|d| < 1e-4 on these seeds),
  // but makes the valley so sharp that the swarm stalls on the line, often far from (0.5, 0.5)
  // (measured |dx| up to ~1 after 40 x 300): a large zeta is a poor choice for PSO. Only the
  // constraint is asserted here.
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    SCOPED_TRACE(seed);
    const Result r = run(line, swarm(40, 300), seed);
    EXPECT_LT(line.max_violation(r.x), 1e-4);
  }
}

// ---- constraints -----------------------------------------------------------------------------

TEST(PsoSolver, InfeasibleParticlesNeverWinTheResultIsTheBestFeasibleEvaluated) {
  // Every point the swarm evaluated is recorded. If infeasible particles get J = +inf, the
  // result is exactly the feasible recorded point of least cost, although many infeasible
  // recorded points have a lower cost (the unconstrained minimum (-2, -2) is outside the disk).
  const DiskLinear disk;
  const RecordingProblem recorder(disk);
  const Result r = run(recorder, swarm(20, 50), 3);
  ASSERT_EQ(r.status, Status::kMaxIterations);
  double best_feasible = kInf;
  Vector best_point;
  int cheaper_infeasible = 0;
  Vector c(1);
  for (std::size_t k = 0; k < recorder.points().size(); ++k) {
    disk.inequalities(recorder.points()[k], c);
    if (c[0] <= 0.0 && recorder.costs()[k] < best_feasible) {
      best_feasible = recorder.costs()[k];
      best_point = recorder.points()[k];
    }
    if (c[0] > 0.0 && recorder.costs()[k] < disk.optimal_cost()) ++cheaper_infeasible;
  }
  EXPECT_GT(cheaper_infeasible, 0);
  EXPECT_EQ(r.cost, best_feasible);
  EXPECT_EQ(r.x, best_point);
}

TEST(PsoSolver, NoFeasiblePointGivesInfeasibleAtTheLeastViolatingPosition) {
  // c(x) = 1 + |x|^2 > 0 everywhere: status kInfeasible, cost J(x), and x the least-violating
  // point seen. Among +inf fitnesses the swarm ranks by violation, so it homes in on the origin
  // (violation 1); 1 + 1e-3 is loose against that.
  const NoFeasiblePoint problem;
  const Result r = run(problem, swarm(20, 100), 5);
  EXPECT_EQ(r.status, Status::kInfeasible);
  EXPECT_FALSE(is_usable(r.status));
  ASSERT_EQ(r.x.size(), 2);
  EXPECT_EQ(r.cost, problem.cost(r.x));  // J there, like every backend's kInfeasible
  EXPECT_LT(problem.max_violation(r.x), 1.0 + 1e-3);
  EXPECT_NE(r.message.find("no point satisfying the inequality constraints"), std::string::npos)
      << r.message;
  EXPECT_EQ(r.evaluations, 20 * 100);
}

TEST(PsoSolver, InfeasibleParticlesLoseTheirVelocity) {
  // End of II.C: an infeasible particle's velocity is set to zero, so its next move (12) is
  // only c1 r1 (pbest - x) + c2 r2 (gbest - x). Where every point is infeasible the inertia term
  // w v is therefore always w * 0: the whole run must be bit-identical for any w. (On a feasible
  // problem w changes the run; see ConstantScheduleEqualsInertiaEndEqualToInertia.)
  const NoFeasiblePoint problem;
  const RecordingProblem high(problem);
  const RecordingProblem low(problem);
  PsoSettings settings = swarm(10, 30);
  run(high, settings, 4);
  settings.inertia = 0.2;
  run(low, settings, 4);
  ASSERT_EQ(high.evaluations(), 300);
  EXPECT_EQ(high.points(), low.points());
  // The swarm did move (the test is not vacuous): iteration 2 differs from iteration 1.
  int moved = 0;
  for (std::size_t k = 0; k < 10; ++k) moved += high.points()[k] != high.points()[k + 10];
  EXPECT_GT(moved, 0);
}

TEST(PsoSolver, WarmStartInsideATinyFeasibleSetIsKept) {
  // A disk of radius 1e-3 in [-2, 2]^2: a uniform particle lands in it with probability ~2e-7.
  // A start at its (floating-point feasible) optimum makes the solve feasible, with a cost no
  // worse than the start's: the start is pbest of particle 0 and no infeasible point replaces it.
  const DiskLinear tiny(1.0, 1e-3);
  const Vector start = tiny.solution();
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    SCOPED_TRACE(seed);
    const Result r = run(tiny, swarm(40, 100), seed, {start});
    ASSERT_EQ(r.status, Status::kMaxIterations) << r.message;
    EXPECT_LE(r.cost, tiny.cost(start));
    Vector c(1);
    tiny.inequalities(r.x, c);
    EXPECT_LE(c[0], 0.0);
  }
}

// ---- determinism, counting, budgets ----------------------------------------------------------

TEST(PsoSolver, SameSeedIsBitIdenticalDifferentSeedDiffers) {
  const Rosenbrock rosenbrock(4);
  const PsoSettings settings = swarm(30, 60);
  const Result a = run(rosenbrock, settings, 42);
  const Result b = run(rosenbrock, settings, 42);
  const Result c = run(rosenbrock, settings, 43);
  EXPECT_EQ(a.x, b.x);  // Eigen's == is exact, element by element
  EXPECT_EQ(a.cost, b.cost);
  EXPECT_EQ(a.evaluations, b.evaluations);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_NE(a.x, c.x);
  // A reused solver object (warm workspace) gives the same answer as a fresh one.
  PsoSolver solver(settings);
  SolveRequest request;
  request.seed = 42;
  solver.solve(Sphere(4, 2.0), request);  // same dimension, different problem
  const Result d = solver.solve(rosenbrock, request);
  EXPECT_EQ(d.x, a.x);
  EXPECT_EQ(d.cost, a.cost);
}

TEST(PsoSolver, ExactlyParticlesTimesIterationsEvaluationsThroughCostBatch) {
  // Iteration 1 evaluates the initial swarm, each later one the moved swarm: M * NIT in all,
  // one cost_batch call of M columns per iteration, never cost() one by one.
  const Sphere sphere(3);
  const RecordingProblem recorder(sphere);
  const Result r = run(recorder, swarm(7, 13), 1);
  EXPECT_EQ(r.status, Status::kMaxIterations);
  EXPECT_EQ(r.evaluations, 7 * 13);
  EXPECT_EQ(r.iterations, 13);
  EXPECT_EQ(recorder.evaluations(), 7 * 13);
  EXPECT_EQ(recorder.batch_sizes(), std::vector<std::int64_t>(13, 7));
  EXPECT_EQ(recorder.single_calls(), 0);
  EXPECT_EQ(r.message, "7 particles x 13 iterations");
  EXPECT_GE(r.seconds, 0.0);
  // One particle, one iteration: the smallest legal swarm evaluates exactly once.
  RecordingProblem single(sphere);
  const Result one = run(single, swarm(1, 1), 1);
  EXPECT_EQ(one.evaluations, 1);
  EXPECT_EQ(single.evaluations(), 1);
  EXPECT_EQ(one.x, single.points()[0]);
}

TEST(PsoSolver, EvaluationBudgetStopsBeforeAnIterationThatWouldExceedIt) {
  const Sphere sphere;
  PsoSettings settings = swarm(40, 100);
  settings.budget.max_evaluations = 1010;  // 25 iterations = 1000; a 26th would make 1040
  RecordingProblem recorder(sphere);
  const Result r = run(recorder, settings, 1);
  EXPECT_EQ(r.status, Status::kMaxEvaluations);
  EXPECT_TRUE(is_usable(r.status));
  EXPECT_EQ(r.evaluations, 1000);
  EXPECT_EQ(r.iterations, 25);
  EXPECT_EQ(recorder.evaluations(), 1000);
  // A budget of exactly NIT swarms ends normally, on NIT.
  settings.budget.max_evaluations = 4000;
  EXPECT_EQ(run(sphere, settings, 1).status, Status::kMaxIterations);
}

TEST(PsoSolver, IterationCapFromTheBudget) {
  PsoSettings settings = swarm(10, 100);
  settings.budget.max_iterations = 7;
  const Result r = run(Sphere(), settings, 1);
  EXPECT_EQ(r.status, Status::kMaxIterations);
  EXPECT_EQ(r.iterations, 7);
  EXPECT_EQ(r.evaluations, 70);
}

TEST(PsoSolver, TargetStopsAtTheFirstIterationThatReachesIt) {
  // The first iteration whose best is <= 1e-2 ends the solve: every earlier swarm was above it.
  const Sphere sphere;
  PsoSettings settings = swarm(20, 500);
  settings.budget.target_cost = 1e-2;
  RecordingProblem recorder(sphere);
  const Result r = run(recorder, settings, 2);
  ASSERT_EQ(r.status, Status::kTargetReached);
  EXPECT_LE(r.cost, 1e-2);
  EXPECT_LT(r.iterations, 500);
  ASSERT_EQ(recorder.evaluations(), r.iterations * 20);
  double best_before_last = kInf;
  for (std::int64_t k = 0; k < (r.iterations - 1) * 20; ++k) {
    best_before_last = std::min(best_before_last, recorder.costs()[static_cast<std::size_t>(k)]);
  }
  EXPECT_GT(best_before_last, 1e-2);
}

TEST(PsoSolver, TimeBudgetIsCheckedBetweenIterations) {
  // A 1 ns budget is spent by the first swarm evaluation; the check after it stops the solve.
  PsoSettings settings = swarm(10, 1000);
  settings.budget.max_seconds = 1e-9;
  const Result r = run(Sphere(), settings, 1);
  EXPECT_EQ(r.status, Status::kMaxTime);
  EXPECT_EQ(r.iterations, 1);
  EXPECT_EQ(r.evaluations, 10);
  EXPECT_TRUE(std::isfinite(r.cost));
}

TEST(PsoSolver, ConstantScheduleEqualsInertiaEndEqualToInertia) {
  // inertia_end = inertia must reproduce the constant-w run bit for bit (the linear schedule
  // w + (w - w) t is exactly w); a different end value must change the run.
  const Rosenbrock rosenbrock(2);
  PsoSettings constant = swarm(20, 50);
  PsoSettings same_end = constant;
  same_end.inertia_end = constant.inertia;
  PsoSettings decreasing = constant;
  decreasing.inertia = 0.9;
  decreasing.inertia_end = 0.4;
  PsoSettings decreasing_constant = constant;
  decreasing_constant.inertia = 0.9;
  const Result a = run(rosenbrock, constant, 9);
  const Result b = run(rosenbrock, same_end, 9);
  EXPECT_EQ(a.x, b.x);
  const Result c = run(rosenbrock, decreasing, 9);
  const Result d = run(rosenbrock, decreasing_constant, 9);
  EXPECT_NE(c.x, d.x);
  // The first update uses `inertia`: a 3-iteration 0.9 -> 0.4 run evaluates the same first two
  // swarms as a constant-0.9 run, and a different third one (its update uses 0.4).
  decreasing.iterations = 3;
  decreasing_constant.iterations = 3;
  const RecordingProblem schedule(rosenbrock);
  const RecordingProblem fixed(rosenbrock);
  run(schedule, decreasing, 9);
  run(fixed, decreasing_constant, 9);
  ASSERT_EQ(schedule.evaluations(), 60);
  ASSERT_EQ(fixed.evaluations(), 60);
  for (std::size_t k = 0; k < 40; ++k) EXPECT_EQ(schedule.points()[k], fixed.points()[k]);
  int differ = 0;
  for (std::size_t k = 40; k < 60; ++k) differ += schedule.points()[k] != fixed.points()[k];
  EXPECT_GT(differ, 0);
  // Two iterations: one update, with `inertia` (no division by NIT - 2 = 0).
  decreasing.iterations = 2;
  decreasing_constant.iterations = 2;
  EXPECT_EQ(run(rosenbrock, decreasing, 9).x, run(rosenbrock, decreasing_constant, 9).x);
  // The schedule converges on the sphere too (0.9 -> 0.4 is the classic Shi-Eberhart range).
  PsoSettings classic = swarm(40, 300);
  classic.inertia = 0.9;
  classic.inertia_end = 0.4;
  EXPECT_LT(run(Sphere(), classic, 1).cost, 1e-6);
}

// ---- starts ----------------------------------------------------------------------------------

TEST(PsoSolver, StartsReplaceTheFirstParticlesClippedAndExtrasAreIgnored) {
  const Sphere sphere(3, 1.0);
  RecordingProblem recorder(sphere);
  const std::vector<Vector> starts{Vector::Constant(3, 0.25),
                                   (Vector(3) << 3.0, -0.5, -7.0).finished(),
                                   Vector::Constant(3, 0.5)};
  // M = 2: the third start does not fit and is ignored.
  const Result r = run(recorder, swarm(2, 5), 1, starts);
  ASSERT_EQ(r.status, Status::kMaxIterations) << r.message;
  EXPECT_EQ(r.evaluations, 10);
  EXPECT_EQ(recorder.points()[0], starts[0]);
  EXPECT_EQ(recorder.points()[1], (Vector(3) << 1.0, -0.5, -1.0).finished());
  // The particles not replaced by starts are the same as without starts (stream independent of
  // the number of starts).
  RecordingProblem plain(sphere);
  run(plain, swarm(2, 1), 1);
  RecordingProblem one_start(sphere);
  run(one_start, swarm(2, 1), 1, {starts[0]});
  EXPECT_EQ(one_start.points()[1], plain.points()[1]);
  EXPECT_NE(one_start.points()[0], plain.points()[0]);
}

TEST(PsoSolver, WarmStartAtTheOptimumIsNeverLost) {
  // pbest only improves, so the result is at least as good as every start.
  const Rosenbrock rosenbrock(4);
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const Result r = run(rosenbrock, swarm(10, 5), seed, {rosenbrock.solution()});
    EXPECT_LE(r.cost, 0.0);
    EXPECT_EQ(r.x, rosenbrock.solution());
  }
  const BoundedQuadratic quadratic;
  const Vector start = (Vector(3) << 0.9, -0.8, 0.4).finished();
  const Result r = run(quadratic, swarm(5, 3), 1, {start});
  EXPECT_LE(r.cost, quadratic.cost(start));
}

TEST(PsoSolver, BadStartsFailWithAMessage) {
  const Sphere sphere(3);
  const Result wrong_size = run(sphere, swarm(5, 5), 1, {Vector::Zero(3), Vector::Zero(2)});
  EXPECT_EQ(wrong_size.status, Status::kFailed);
  EXPECT_NE(wrong_size.message.find("start 1 has 2 values"), std::string::npos)
      << wrong_size.message;
  EXPECT_EQ(wrong_size.evaluations, 0);
  Vector nan_start = Vector::Zero(3);
  nan_start[1] = std::numeric_limits<double>::quiet_NaN();
  const Result nan = run(sphere, swarm(5, 5), 1, {nan_start});
  EXPECT_EQ(nan.status, Status::kFailed);
  EXPECT_NE(nan.message.find("non-finite"), std::string::npos) << nan.message;
}

// ---- bounds ----------------------------------------------------------------------------------

TEST(PsoSolver, EveryEvaluatedPointIsInsideTheBounds) {
  // The bound-optimum quadratic drives particles into the walls; asymmetric bounds and a large
  // social weight make overshoot likely, so clipping (11) is exercised every iteration.
  const BoundedQuadratic quadratic((Vector(3) << 10.0, -10.0, 0.1).finished(),
                                   (Vector(3) << -1.0, -3.0, 0.0).finished(),
                                   (Vector(3) << 2.0, 0.5, 0.2).finished());
  RecordingProblem recorder(quadratic);
  PsoSettings settings = swarm(30, 80);
  settings.social = 2.5;
  const Result r = run(recorder, settings, 11);
  ASSERT_EQ(recorder.evaluations(), 30 * 80);
  int on_bound = 0;
  for (const Vector& x : recorder.points()) {
    ASSERT_TRUE(inside_bounds(quadratic, x)) << x.transpose();
    if (x[0] == 2.0) ++on_bound;
  }
  EXPECT_GT(on_bound, 0);  // the walls were really hit
  EXPECT_EQ(r.x[0], 2.0);
  EXPECT_EQ(r.x[1], -3.0);
  // Degenerate bounds (lower == upper) are a fixed variable: it never moves.
  const BoundedQuadratic fixed((Vector(2) << 1.0, 1.0).finished(),
                               (Vector(2) << 0.3, -1.0).finished(),
                               (Vector(2) << 0.3, 1.0).finished());
  RecordingProblem fixed_recorder(fixed);
  run(fixed_recorder, swarm(5, 10), 1);
  for (const Vector& x : fixed_recorder.points()) EXPECT_EQ(x[0], 0.3);
}

// ---- failures --------------------------------------------------------------------------------

TEST(PsoSolver, ThrowingCostGivesFailedWithTheMessage) {
  const ThrowingProblem immediately("cost exploded");
  Result r;
  EXPECT_NO_THROW(r = run(immediately, swarm(5, 5), 1));
  EXPECT_EQ(r.status, Status::kFailed);
  EXPECT_NE(r.message.find("cost exploded"), std::string::npos) << r.message;
  EXPECT_EQ(r.evaluations, 0);
  // Failing in iteration 3: the two completed iterations are counted.
  const ThrowingProblem later("late failure", 10);
  EXPECT_NO_THROW(r = run(later, swarm(5, 5), 1));
  EXPECT_EQ(r.status, Status::kFailed);
  EXPECT_NE(r.message.find("late failure"), std::string::npos);
  EXPECT_EQ(r.evaluations, 10);
  EXPECT_EQ(r.iterations, 2);
}

TEST(PsoSolver, NanCostsRankAsWorst) {
  // NaN for x0 > 1 on [-5, 5]^2 (40 % of the box): the swarm must still converge to the origin,
  // and never return a NaN cost. Tolerance as for the sphere, with 40 x 200.
  const NanProblem partly_nan(1.0);
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    SCOPED_TRACE(seed);
    const Result r = run(partly_nan, swarm(40, 200), seed);
    EXPECT_EQ(r.status, Status::kMaxIterations);
    EXPECT_LT(r.cost, 1e-6);
  }
  // A NaN start is replaced as pbest by the first finite point of that particle.
  const Result started = run(partly_nan, swarm(3, 50), 1, {Vector::Constant(2, 4.0)});
  EXPECT_FALSE(std::isnan(started.cost));
  // NaN everywhere: nothing finite was found, which is a failure, not a NaN answer.
  const Result all_nan = run(NanProblem(-10.0), swarm(5, 5), 1);
  EXPECT_EQ(all_nan.status, Status::kFailed);
  EXPECT_EQ(all_nan.cost, kInf);
  EXPECT_NE(all_nan.message.find("non-finite"), std::string::npos) << all_nan.message;
}

// ---- workspace -------------------------------------------------------------------------------

TEST(PsoSolver, SecondSolveAllocatesOnlyTheResult) {
#ifndef ETDMPC_COUNT_MALLOC
  GTEST_SKIP() << "malloc counting needs glibc and no AddressSanitizer";
#else
  // After a first solve of this size, a solve allocates only its Result (x and the message):
  // the count must not grow with the number of iterations, and stays a handful.
  const DiskLinear disk;  // constraints: the scratch vectors are exercised too
  const LineQuadratic line;
  const auto count = [](PsoSolver& solver, const Problem& problem) {
    SolveRequest request;
    request.seed = 1;
    g_mallocs = 0;
    g_count_mallocs = true;
    const Result r = solver.solve(problem, request);
    g_count_mallocs = false;
    EXPECT_TRUE(is_usable(r.status));
    return g_mallocs.load();
  };
  // 100 iterations, not fewer: the line problem's |d| is still above kFeasibilityTolerance
  // after 50 (1.5e-4), and the verdict would call that answer infeasible.
  PsoSolver short_run(swarm(16, 100));
  PsoSolver long_run(swarm(16, 200));
  count(short_run, disk);
  count(long_run, disk);
  const std::int64_t few = count(short_run, disk);
  const std::int64_t many = count(long_run, disk);
  EXPECT_EQ(few, many);
  EXPECT_GE(many, 1);  // Result::x is allocated: proves the counter sees Eigen's allocations
  EXPECT_LE(many, 6);
  count(short_run, line);
  count(long_run, line);
  EXPECT_EQ(count(short_run, line), count(long_run, line));
#endif
}

// ---- bound handling -------------------------------------------------------------------------

TEST(PsoSolver, EveryBoundHandlingKeepsTheSwarmInTheBoxAndReproduces) {
  // The bounded quadratic's optimum lies on the bounds, so particles hit them constantly.
  const BoundedQuadratic problem;
  for (const BoundHandling h : {BoundHandling::kStop, BoundHandling::kReflect,
                                BoundHandling::kRandom, BoundHandling::kDamped}) {
    SCOPED_TRACE(to_string(h));
    PsoSettings s = swarm(20, 60);
    s.bound_handling = h;
    const RecordingProblem recording(problem);
    const Result r = run(recording, s, 3);
    ASSERT_TRUE(is_usable(r.status));
    for (const Eigen::VectorXd& x : recording.points()) {
      EXPECT_TRUE((x.array() >= problem.lower().array()).all());
      EXPECT_TRUE((x.array() <= problem.upper().array()).all());
    }
    EXPECT_EQ(run(problem, s, 3).x, r.x);  // the same seed, the same swarm
  }
}

TEST(PsoSolver, StopPutsParticlesOnTheBoundsTheOthersKeepThemInside) {
  // The bounded quadratic's optimum lies on the bounds: particles cross them constantly. "stop"
  // puts a crossing coordinate exactly on the bound; "reflect", "damped" and "random" put it
  // strictly inside (a mirrored or re-drawn value lands on the bound with probability 0).
  const BoundedQuadratic problem;
  const auto on_a_bound = [&](BoundHandling h) {
    PsoSettings s = swarm(20, 60);
    s.bound_handling = h;
    const RecordingProblem recording(problem);
    run(recording, s, 4);
    int count = 0;
    for (const Eigen::VectorXd& x : recording.points()) {
      count +=
          ((x.array() == problem.lower().array()) || (x.array() == problem.upper().array())).any();
    }
    return count;
  };
  EXPECT_GT(on_a_bound(BoundHandling::kStop), 100);
  EXPECT_EQ(on_a_bound(BoundHandling::kReflect), 0);
  EXPECT_EQ(on_a_bound(BoundHandling::kDamped), 0);
  EXPECT_EQ(on_a_bound(BoundHandling::kRandom), 0);
}

TEST(PsoSolver, MaxVelocityOneIsThePapersLimitExactly) {
  const Rosenbrock problem;
  PsoSettings a = swarm(20, 50), b = a;
  b.max_velocity = 1.0;
  EXPECT_EQ(run(problem, a, 9).x, run(problem, b, 9).x);
  b.max_velocity = 0.2;
  EXPECT_NE(run(problem, a, 9).x, run(problem, b, 9).x);
}

// ---- settings --------------------------------------------------------------------------------

TEST(PsoSettingsTest, DefaultsAreThePaperChoicesAndValid) {
  const PsoSettings s;
  EXPECT_EQ(s.validation_error(), "");
  EXPECT_EQ(s.particles, 40);
  EXPECT_EQ(s.iterations, 100);
  EXPECT_DOUBLE_EQ(s.inertia, 0.7298);
  EXPECT_DOUBLE_EQ(s.cognitive, 1.49618);
  EXPECT_DOUBLE_EQ(s.social, 1.49618);
  const Result r = run(Sphere(), s, 1);
  EXPECT_EQ(r.message, "40 particles x 100 iterations");
  EXPECT_EQ(r.evaluations, 4000);
}

TEST(PsoSettingsTest, JsonRoundTripKeepsEverySetting) {
  const nlohmann::json spec = {
      {"backend", "pso"},
      {"particles", 12},
      {"iterations", 34},
      {"inertia", 0.9},
      {"inertia_end", 0.4},
      {"cognitive", 1.2},
      {"social", 1.7},
      {"equality_penalty", 50.0},
      {"bound_handling", "damped"},
      {"max_velocity", 0.5},
      {"budget", {{"evaluations", 400}, {"seconds", 0.25}, {"target", -3.5}, {"iterations", 20}}}};
  const PsoSettings s = PsoSettings::from_json(spec, "solver");
  EXPECT_EQ(s.bound_handling, BoundHandling::kDamped);
  EXPECT_EQ(s.max_velocity, 0.5);
  EXPECT_EQ(s.particles, 12);
  EXPECT_EQ(s.iterations, 34);
  EXPECT_EQ(s.inertia, 0.9);
  EXPECT_EQ(s.inertia_end, 0.4);
  EXPECT_EQ(s.cognitive, 1.2);
  EXPECT_EQ(s.social, 1.7);
  EXPECT_EQ(s.equality_penalty, 50.0);
  EXPECT_EQ(s.budget.max_evaluations, 400);
  EXPECT_EQ(s.budget.max_seconds, 0.25);
  EXPECT_EQ(s.budget.target_cost, -3.5);
  EXPECT_EQ(s.budget.max_iterations, 20);
  EXPECT_EQ(s.to_json(), spec);
  EXPECT_EQ(PsoSettings::from_json(s.to_json(), "solver").to_json(), spec);
  // Defaults: the resolved settings name every field; absent target/cap stay absent.
  const nlohmann::json defaults = PsoSettings::from_json({{"backend", "pso"}}, "solver").to_json();
  EXPECT_EQ(defaults["particles"], 40);
  EXPECT_EQ(defaults["inertia_end"], -1.0);
  EXPECT_FALSE(defaults["budget"].contains("target"));
  EXPECT_EQ(PsoSettings::from_json(defaults, "solver").to_json(), defaults);
  EXPECT_EQ(PsoSettings::from_json(defaults, "solver").budget.target_cost, -kInf);
}

TEST(PsoSettingsTest, BadValuesNameTheirField) {
  const auto error_path = [](const nlohmann::json& spec) -> std::string {
    try {
      PsoSettings::from_json(spec, "solver");
    } catch (const InputError& e) {
      return e.path();
    }
    return "(no error)";
  };
  EXPECT_EQ(error_path({{"particles", 0}}), "solver.particles");
  EXPECT_EQ(error_path({{"particles", 2.5}}), "solver.particles");
  EXPECT_EQ(error_path({{"particles", "forty"}}), "solver.particles");
  EXPECT_EQ(error_path({{"iterations", -1}}), "solver.iterations");
  EXPECT_EQ(error_path({{"cognitive", -0.1}}), "solver.cognitive");
  EXPECT_EQ(error_path({{"social", -2}}), "solver.social");
  EXPECT_EQ(error_path({{"equality_penalty", -1}}), "solver.equality_penalty");
  EXPECT_EQ(error_path({{"budget", {{"evaluations", -5}}}}), "solver.budget.evaluations");
  EXPECT_EQ(error_path({{"budget", {{"evaluations", 39}}}}), "solver.budget.evaluations");
  EXPECT_EQ(error_path({{"budget", {{"seconds", -1}}}}), "solver.budget.seconds");
  EXPECT_EQ(error_path({{"budget", {{"evaluation", 100}}}}), "solver.budget.evaluation");
  EXPECT_EQ(error_path({{"budget", 3}}), "solver.budget");
  EXPECT_EQ(error_path({{"backend", "nlopt"}}), "solver.backend");
  EXPECT_EQ(error_path({{"particles", 40}}), "(no error)");
  EXPECT_EQ(error_path({{"budget", {{"evaluations", 40}}}}), "(no error)");

  PsoSettings s;
  s.cognitive = -1.0;
  EXPECT_NE(s.validation_error().find("cognitive"), std::string::npos);
  EXPECT_THROW(PsoSolver{s}, std::invalid_argument);
  s = PsoSettings{};
  s.inertia = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(s.validation_error().find("inertia"), std::string::npos);
  s = PsoSettings{};
  s.budget.target_cost = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(s.validation_error().find("budget.target"), std::string::npos);
  s = PsoSettings{};
  s.particles = 0;
  EXPECT_NE(s.validation_error().find("particles"), std::string::npos);
}

}  // namespace
}  // namespace etdmpc::solvers
