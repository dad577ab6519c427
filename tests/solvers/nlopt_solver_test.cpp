// Tests of the NLopt backend. Tolerances are stated at each test; they were measured with the
// default settings (ftol_rel 1e-12, xtol_rel 1e-10, 4000 evaluations) and hold with margin.
#include "solvers/nlopt/nlopt_solver.hpp"

#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <thread>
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
using test_problems::WithoutGradient;
using Vector = Eigen::VectorXd;

constexpr double kInf = std::numeric_limits<double>::infinity();

NloptSettings with(const std::string& algorithm) {
  NloptSettings s;
  s.algorithm = algorithm;
  return s;
}

Result run(const Problem& problem, const NloptSettings& settings, std::uint64_t seed = 1,
           std::vector<Vector> starts = {}) {
  NloptSolver solver(settings);
  SolveRequest request;
  request.seed = seed;
  request.starts = std::move(starts);
  return solver.solve(problem, request);
}

bool inside_bounds(const Problem& problem, const Vector& x) {
  return (x.array() >= problem.lower().array()).all() &&
         (x.array() <= problem.upper().array()).all();
}

bool starts_with(const std::string& text, const std::string& prefix) {
  return text.rfind(prefix, 0) == 0;
}

/// The sphere, one millisecond per evaluation: for the time budget.
class SlowSphere final : public Problem {
 public:
  SlowSphere() : Problem(Vector::Constant(3, -5.0), Vector::Constant(3, 5.0)) {}
  double cost(const ConstVectorRef& x) const override {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    return x.squaredNorm();
  }
};

/// min x0 + 2 x1 s.t. x0^2 + x1^2 <= 1 and x0 - x1 = 0 on [-2, 2]^2: x* = -(1, 1)/sqrt2,
/// f* = -3/sqrt2. Both kinds of constraint: LD_MMA has the inequality natively, not the
/// equality.
class DiskDiagonal final : public Problem {
 public:
  DiskDiagonal() : Problem(Vector::Constant(2, -2.0), Vector::Constant(2, 2.0), 1, 1) {}
  double cost(const ConstVectorRef& x) const override { return x[0] + 2.0 * x[1]; }
  bool has_gradient() const override { return true; }
  double cost_and_gradient(const ConstVectorRef& x, VectorRef gradient) const override {
    gradient << 1.0, 2.0;
    return cost(x);
  }
  void inequalities(const ConstVectorRef& x, VectorRef c) const override {
    c[0] = x.squaredNorm() - 1.0;
  }
  bool has_inequality_jacobian() const override { return true; }
  void inequality_jacobian(const ConstVectorRef& x, MatrixRef jacobian) const override {
    jacobian = 2.0 * x.transpose();
  }
  void equalities(const ConstVectorRef& x, VectorRef d) const override { d[0] = x[0] - x[1]; }
};

/// The unit disk whose constraint throws once x0 < -0.5 (the optimum is at x0 = -0.707).
class ThrowingConstraint final : public Problem {
 public:
  ThrowingConstraint() : Problem(Vector::Constant(2, -2.0), Vector::Constant(2, 2.0), 1, 0) {}
  double cost(const ConstVectorRef& x) const override { return x[0] + x[1]; }
  bool has_gradient() const override { return true; }
  double cost_and_gradient(const ConstVectorRef& x, VectorRef gradient) const override {
    gradient.setOnes();
    return cost(x);
  }
  void inequalities(const ConstVectorRef& x, VectorRef c) const override {
    if (x[0] < -0.5) throw std::runtime_error("constraint exploded");
    c[0] = x.squaredNorm() - 1.0;
  }
};

// ---- known optima ------------------------------------------------------------------------------

TEST(NloptSolver, LocalAlgorithmsReachTheBoundedQuadraticOptimum) {
  // Two coordinates of x* = (1, -1, 0.5) sit on a bound; tolerance 1e-8 in x (max norm).
  const BoundedQuadratic problem;
  for (const char* algorithm : {"LD_LBFGS", "LN_BOBYQA", "LD_SLSQP", "LN_COBYLA"}) {
    SCOPED_TRACE(algorithm);
    const Result r = run(problem, with(algorithm));
    EXPECT_EQ(r.status, Status::kConverged) << r.message;
    EXPECT_LT((r.x - problem.solution()).lpNorm<Eigen::Infinity>(), 1e-8) << r.x.transpose();
    EXPECT_NEAR(r.cost, problem.optimal_cost(), 1e-8);
    EXPECT_EQ(r.cost, problem.cost(r.x));
    EXPECT_TRUE(inside_bounds(problem, r.x));
    // BOBYQA ends ROUNDOFF_LIMITED here (usable, message "roundoff_limited: LN_BOBYQA ...").
    EXPECT_NE(r.message.find(std::string(algorithm) + " "), std::string::npos) << r.message;
    EXPECT_GT(r.evaluations, 0);
    EXPECT_LT(r.evaluations, 4000);
  }
}

TEST(NloptSolver, RosenbrockFromTheBoxCentre) {
  // From (0, 0): LD_LBFGS (exact gradient) to 1e-8 in x, LN_BOBYQA to 1e-6.
  const Rosenbrock problem(2);
  const Result lbfgs = run(problem, with("LD_LBFGS"));
  EXPECT_EQ(lbfgs.status, Status::kConverged) << lbfgs.message;
  EXPECT_LT((lbfgs.x - problem.solution()).lpNorm<Eigen::Infinity>(), 1e-8) << lbfgs.x.transpose();
  const Result bobyqa = run(problem, with("LN_BOBYQA"));
  EXPECT_EQ(bobyqa.status, Status::kConverged) << bobyqa.message;
  EXPECT_LT((bobyqa.x - problem.solution()).lpNorm<Eigen::Infinity>(), 1e-6)
      << bobyqa.x.transpose();
}

TEST(NloptSolver, DiskLinearNativelyAndThroughAuglag) {
  // x* = -(1, 1)/sqrt2 on the boundary of the unit disk; tolerance 1e-6 in x, feasible within
  // the default feasibility_tolerance 1e-6.
  const DiskLinear problem;
  for (const char* algorithm : {"LD_SLSQP", "LN_COBYLA", "LD_MMA", "LD_LBFGS"}) {
    SCOPED_TRACE(algorithm);
    NloptSolver solver(with(algorithm));
    const Result r = solver.solve(problem, {});
    EXPECT_EQ(r.status, Status::kConverged) << r.message;
    EXPECT_LT((r.x - problem.solution()).lpNorm<Eigen::Infinity>(), 1e-6) << r.x.transpose();
    EXPECT_LE(problem.max_violation(r.x), 1e-6);
    const bool wrapped = std::string(algorithm) == "LD_LBFGS";
    EXPECT_EQ(starts_with(r.message, "constraints via AUGLAG(LD_LBFGS): "), wrapped) << r.message;
    EXPECT_EQ(solver.settings()["constraint_handling"], "auto");
  }
}

TEST(NloptSolver, EqualityConstraints) {
  // x* = (0.5, 0.5): SLSQP and COBYLA natively, LD_LBFGS and LD_MMA (no equalities) via AUGLAG;
  // tolerance 1e-6 in x, |d| <= 1e-6.
  const LineQuadratic problem;
  for (const char* algorithm : {"LD_SLSQP", "LN_COBYLA", "LD_LBFGS", "LD_MMA"}) {
    SCOPED_TRACE(algorithm);
    const Result r = run(problem, with(algorithm));
    EXPECT_EQ(r.status, Status::kConverged) << r.message;
    EXPECT_LT((r.x - problem.solution()).lpNorm<Eigen::Infinity>(), 1e-6) << r.x.transpose();
    EXPECT_LE(problem.max_violation(r.x), 1e-6);
    const bool wrapped = std::string(algorithm) == "LD_LBFGS" || std::string(algorithm) == "LD_MMA";
    EXPECT_EQ(starts_with(r.message, "constraints via AUGLAG("), wrapped) << r.message;
  }
  // Inequalities native, equalities not: AUGLAG penalises both kinds.
  const DiskDiagonal both;
  const Result mma = run(both, with("LD_MMA"));
  EXPECT_EQ(mma.status, Status::kConverged) << mma.message;
  EXPECT_TRUE(starts_with(mma.message, "constraints via AUGLAG(LD_MMA): ")) << mma.message;
  EXPECT_LT((mma.x + Vector::Constant(2, 1.0 / std::sqrt(2.0))).lpNorm<Eigen::Infinity>(), 1e-6)
      << mma.x.transpose();
  EXPECT_LE(both.max_violation(mma.x), 1e-6);
}

TEST(NloptSolver, ConstraintHandlingModes) {
  const DiskLinear disk;
  // "native" with an algorithm that has no constraints: refused before any evaluation.
  NloptSettings native = with("LD_LBFGS");
  native.constraint_handling = ConstraintHandling::kNative;
  const Result refused = run(disk, native);
  EXPECT_EQ(refused.status, Status::kFailed);
  EXPECT_NE(refused.message.find("natively"), std::string::npos) << refused.message;
  EXPECT_EQ(refused.evaluations, 0);
  // "native" where it is native: runs as usual.
  native.algorithm = "LD_SLSQP";
  EXPECT_EQ(run(disk, native).status, Status::kConverged);
  // "auglag": always wrapped, even for an algorithm with native constraints.
  NloptSettings auglag = with("LD_SLSQP");
  auglag.constraint_handling = ConstraintHandling::kAuglag;
  const Result wrapped = run(disk, auglag);
  EXPECT_TRUE(starts_with(wrapped.message, "constraints via AUGLAG(LD_SLSQP): "))
      << wrapped.message;
  EXPECT_EQ(wrapped.status, Status::kConverged) << wrapped.message;
  EXPECT_LT((wrapped.x - disk.solution()).lpNorm<Eigen::Infinity>(), 1e-6);
  // Never for an unconstrained problem.
  const Result plain = run(Sphere(3), auglag);
  EXPECT_TRUE(starts_with(plain.message, "LD_SLSQP ")) << plain.message;
  // The AUGLAG family is not wrapped again; its subsidiary is local_algorithm.
  NloptSettings explicit_auglag = with("AUGLAG");
  explicit_auglag.local_algorithm = "LN_BOBYQA";
  const Result direct = run(disk, explicit_auglag);
  EXPECT_TRUE(starts_with(direct.message, "AUGLAG ")) << direct.message;
  EXPECT_LT((direct.x - disk.solution()).lpNorm<Eigen::Infinity>(), 1e-5) << direct.message;
}

TEST(NloptSolver, InfeasibleProblemGivesInfeasible) {
  // No point satisfies c <= 0; the least violation is 1 at the origin.
  const Result r = run(NoFeasiblePoint(), with("LN_COBYLA"));
  EXPECT_EQ(r.status, Status::kInfeasible) << r.message;
  EXPECT_NE(r.message.find("violates the constraints"), std::string::npos) << r.message;
  // AUGLAG's LD_LBFGS ends with Luksan's generic FAILURE there: judged by its point, which is
  // infeasible, not a failure of the solver.
  const Result lbfgs = run(NoFeasiblePoint(), with("LD_LBFGS"));
  EXPECT_EQ(lbfgs.status, Status::kInfeasible) << lbfgs.message;
  EXPECT_NE(lbfgs.message.find("roundoff_limited: AUGLAG FAILURE"), std::string::npos)
      << lbfgs.message;
}

// ---- global algorithms, seeds -----------------------------------------------------------------

TEST(NloptSolver, StochasticGlobalAlgorithmsAreSeedDeterministic) {
  // 3000 evaluations on BoundedQuadratic (f* = 5): GN_ISRES within 0.25 of f* (measured: at most
  // 0.155 over seeds 1..40), GN_CRS2_LM within 1e-6 (measured: 1.5e-10). Same seed =>
  // bit-identical; another seed differs.
  const BoundedQuadratic problem;
  for (const auto& [algorithm, tolerance] :
       {std::pair<const char*, double>{"GN_ISRES", 0.25}, {"GN_CRS2_LM", 1e-6}}) {
    SCOPED_TRACE(algorithm);
    NloptSettings s = with(algorithm);
    s.budget.max_evaluations = 3000;
    NloptSolver solver(s);
    SolveRequest request;
    request.seed = 42;
    const Result a = solver.solve(problem, request);
    const Result b = solver.solve(problem, request);
    request.seed = 43;
    const Result c = solver.solve(problem, request);
    EXPECT_TRUE(is_usable(a.status)) << a.message;
    EXPECT_LT(a.cost - problem.optimal_cost(), tolerance) << a.message;
    EXPECT_LE(a.evaluations, 3000);
    EXPECT_EQ(a.x, b.x);
    EXPECT_EQ(a.cost, b.cost);
    EXPECT_EQ(a.evaluations, b.evaluations);
    EXPECT_EQ(a.message, b.message);
    EXPECT_NE(a.x, c.x);
  }
}

TEST(NloptSolver, GlobalAlgorithmsWithConstraints) {
  // ISRES handles the disk natively, CRS2 goes through AUGLAG; 4000 evaluations. ISRES within
  // 0.1 of f* (measured: at most 0.038 over seeds 1..40), CRS2 within 1e-4 (measured 2.6e-6).
  const DiskLinear disk;
  const Result isres = run(disk, with("GN_ISRES"), 7);
  EXPECT_TRUE(is_usable(isres.status)) << isres.message;
  EXPECT_LT(isres.cost - disk.optimal_cost(), 0.1) << isres.message;
  EXPECT_LE(disk.max_violation(isres.x), 1e-6);
  const Result crs = run(disk, with("GN_CRS2_LM"), 7);
  EXPECT_TRUE(starts_with(crs.message, "constraints via AUGLAG(GN_CRS2_LM): ")) << crs.message;
  EXPECT_TRUE(is_usable(crs.status)) << crs.message;
  EXPECT_LT(crs.cost - disk.optimal_cost(), 1e-4) << crs.message;
  EXPECT_LE(disk.max_violation(crs.x), 1e-6);
}

// ---- budgets ----------------------------------------------------------------------------------

TEST(NloptSolver, EvaluationBudgetIsExact) {
  const Rosenbrock rosenbrock(2);
  RecordingProblem recorder(rosenbrock);
  NloptSettings s = with("LN_NELDERMEAD");
  s.budget.max_evaluations = 50;
  const Result r = run(recorder, s);
  EXPECT_EQ(r.status, Status::kMaxEvaluations) << r.message;
  EXPECT_EQ(r.evaluations, 50);
  EXPECT_EQ(recorder.evaluations(), 50 + 1);  // + the uncounted recomputation of Result::cost
  EXPECT_LT(r.cost, rosenbrock.cost(Vector::Zero(2)));  // better than the start
  EXPECT_EQ(r.cost, rosenbrock.cost(r.x));
  // Forward differences cost n + 1 = 3 per call: 16 calls fit in 50, the 17th would not.
  const WithoutGradient hidden(rosenbrock);
  RecordingProblem hidden_recorder(hidden);
  s.algorithm = "LD_LBFGS";
  const Result fd = run(hidden_recorder, s);
  EXPECT_EQ(fd.status, Status::kMaxEvaluations) << fd.message;
  EXPECT_EQ(fd.evaluations, 48);
  EXPECT_EQ(fd.iterations, 16);
  EXPECT_EQ(hidden_recorder.evaluations(), 48 + 1);
  EXPECT_NE(fd.message.find("evaluation budget 50 spent"), std::string::npos) << fd.message;
  // Through AUGLAG too: the subsidiary is stopped as well.
  NloptSettings wrapped = with("LD_LBFGS");
  wrapped.budget.max_evaluations = 30;
  const DiskLinear disk;
  const WithoutGradient hidden_disk(disk);
  RecordingProblem disk_recorder(hidden_disk);
  const Result w = run(disk_recorder, wrapped);
  EXPECT_EQ(w.status, Status::kMaxEvaluations) << w.message;
  EXPECT_LE(w.evaluations, 30);
  EXPECT_GT(w.evaluations, 30 - 3);  // stopped only when the next gradient (3) did not fit
  EXPECT_EQ(disk_recorder.evaluations(), w.evaluations + 1);
}

TEST(NloptSolver, IterationBudgetCountsObjectiveCalls) {
  NloptSettings s = with("LD_LBFGS");
  s.budget.max_iterations = 5;
  const Rosenbrock problem(2);
  const Result r = run(problem, s);
  EXPECT_EQ(r.status, Status::kMaxIterations) << r.message;
  EXPECT_EQ(r.iterations, 5);
  EXPECT_EQ(r.evaluations, 5);  // exact gradient: one evaluation per call
  EXPECT_LT(r.cost, problem.cost(Vector::Zero(2)));
}

TEST(NloptSolver, TimeBudget) {
  // 1 ms per evaluation, 30 ms allowed; SBPLX would need thousands of evaluations.
  NloptSettings s = with("LN_SBPLX");
  s.budget.max_evaluations = 0;
  s.budget.max_seconds = 0.03;
  // Each evaluation sleeps >= 1 ms, so at most about 31 fit in the budget on any machine, however
  // slow (how many do fit, and so the progress made, depends on the machine: not asserted).
  const SlowSphere problem;
  const Result r = run(problem, s, 1, {Vector::Constant(3, 4.0)});
  EXPECT_EQ(r.status, Status::kMaxTime) << r.message;
  EXPECT_GE(r.evaluations, 1);
  EXPECT_LT(r.evaluations, 40);
  EXPECT_LE(r.cost, 48.0);  // never worse than the start
  EXPECT_GE(r.seconds, 0.03);
}

TEST(NloptSolver, TargetStopsTheSolve) {
  NloptSettings s = with("LD_LBFGS");
  s.budget.target_cost = 1e-3;
  const Rosenbrock problem(2);
  const Result r = run(problem, s);
  EXPECT_EQ(r.status, Status::kTargetReached) << r.message;
  EXPECT_LE(r.cost, 1e-3);
  const Result full = run(problem, with("LD_LBFGS"));
  EXPECT_LT(r.evaluations, full.evaluations);
  // On a constrained problem the target counts only feasible points.
  NloptSettings c = with("LD_SLSQP");
  c.budget.target_cost = -1.0;
  const DiskLinear disk;
  const Result t = run(disk, c);
  EXPECT_EQ(t.status, Status::kTargetReached) << t.message;
  EXPECT_LE(t.cost, -1.0);
  EXPECT_LE(disk.max_violation(t.x), 1e-6);
}

// ---- evaluation counting, gradients -------------------------------------------------------------

TEST(NloptSolver, ExactGradientsCountOnePerCall) {
  const Sphere sphere(4);
  RecordingProblem recorder(sphere);
  const Result r = run(recorder, with("LD_LBFGS"), 1, {Vector::Constant(4, 3.0)});
  EXPECT_EQ(r.status, Status::kConverged) << r.message;
  EXPECT_EQ(r.evaluations + 1, recorder.evaluations());  // + the recomputation of Result::cost
  EXPECT_EQ(r.evaluations, r.iterations);
  EXPECT_LT(r.x.lpNorm<Eigen::Infinity>(), 1e-8);
}

TEST(NloptSolver, FiniteDifferenceGradientsConvergeAndCountNPlusOne) {
  // Sphere(3) without its gradient: LD_LBFGS asks a gradient at every call, n + 1 = 4 each.
  // It ends with Luksan's FAILURE (no descent left with an inexact gradient), which is usable.
  const Sphere sphere(3);
  const WithoutGradient hidden(sphere);
  RecordingProblem recorder(hidden);
  const Result r = run(recorder, with("LD_LBFGS"), 1, {Vector::Constant(3, 3.0)});
  EXPECT_EQ(r.status, Status::kConverged) << r.message;
  EXPECT_TRUE(starts_with(r.message, "roundoff_limited: LD_LBFGS FAILURE")) << r.message;
  EXPECT_LT(r.x.lpNorm<Eigen::Infinity>(), 1e-6);
  EXPECT_EQ(r.evaluations + 1, recorder.evaluations());
  EXPECT_EQ(r.evaluations, 4 * r.iterations);
  // Derivative-free: one per call.
  RecordingProblem free_recorder(hidden);
  const Result free = run(free_recorder, with("LN_BOBYQA"));
  EXPECT_EQ(free.evaluations + 1, free_recorder.evaluations());
  EXPECT_EQ(free.evaluations, free.iterations);
}

// ---- starts, bounds ---------------------------------------------------------------------------

TEST(NloptSolver, StartsAreClippedAndUsed) {
  const BoundedQuadratic problem;
  RecordingProblem recorder(problem);
  const Result r = run(recorder, with("LN_COBYLA"), 1, {Vector::Constant(3, 10.0)});
  ASSERT_GT(recorder.evaluations(), 0);
  EXPECT_EQ(recorder.points().front(), Vector::Constant(3, 1.0));  // clipped into [-1, 1]
  for (const Vector& x : recorder.points()) ASSERT_TRUE(inside_bounds(problem, x));
  EXPECT_EQ(r.status, Status::kConverged);
  // Without starts: the box centre.
  RecordingProblem centre(problem);
  run(centre, with("LN_BOBYQA"));
  EXPECT_EQ(centre.points().front(), Vector::Zero(3));
}

TEST(NloptSolver, StochasticSolvesOnSeveralThreadsAreReproducible) {
  // NLopt's RNG state is thread-local (Debian's libnlopt): concurrent GN_CRS2_LM solves, one
  // solver per thread, give the same results as the same solves one after the other.
  const Rosenbrock problem(2);
  NloptSettings s = with("GN_CRS2_LM");
  s.budget.max_evaluations = 1500;
  const auto solve_all = [&](std::uint64_t first_seed) {
    NloptSolver solver(s);
    std::vector<Vector> xs;
    for (std::uint64_t seed = first_seed; seed < first_seed + 20; ++seed) {
      SolveRequest request;
      request.seed = seed;
      xs.push_back(solver.solve(problem, request).x);
    }
    return xs;
  };
  const std::vector<Vector> a = solve_all(1);
  const std::vector<Vector> b = solve_all(100);
  std::vector<Vector> a_threaded, b_threaded;
  std::thread ta([&] { a_threaded = solve_all(1); });
  std::thread tb([&] { b_threaded = solve_all(100); });
  ta.join();
  tb.join();
  EXPECT_EQ(a, a_threaded);
  EXPECT_EQ(b, b_threaded);
  EXPECT_NE(a, b);
}

// ---- failures ---------------------------------------------------------------------------------

TEST(NloptSolver, ThrowingProblemGivesFailedWithItsMessage) {
  const ThrowingProblem immediately("cost exploded");
  Result r;
  EXPECT_NO_THROW(r = run(immediately, with("LN_BOBYQA")));
  EXPECT_EQ(r.status, Status::kFailed);
  EXPECT_NE(r.message.find("cost exploded"), std::string::npos) << r.message;
  EXPECT_EQ(r.evaluations, 0);
  // After 5 good calls; a derivative-free algorithm: one evaluation each.
  const ThrowingProblem later("late failure", 5);
  EXPECT_NO_THROW(r = run(later, with("LN_BOBYQA")));
  EXPECT_EQ(r.status, Status::kFailed);
  EXPECT_NE(r.message.find("late failure"), std::string::npos) << r.message;
  EXPECT_EQ(r.evaluations, 5);
  // Inside a finite-difference gradient.
  const ThrowingProblem in_gradient("gradient exploded", 1);
  EXPECT_NO_THROW(r = run(in_gradient, with("LD_LBFGS")));
  EXPECT_EQ(r.status, Status::kFailed);
  EXPECT_NE(r.message.find("gradient exploded"), std::string::npos) << r.message;
}

TEST(NloptSolver, ThrowingConstraintsGiveFailedWithTheirMessage) {
  const ThrowingConstraint problem;
  for (const char* algorithm : {"LD_SLSQP", "LN_COBYLA", "LD_LBFGS"}) {
    SCOPED_TRACE(algorithm);
    Result r;
    EXPECT_NO_THROW(r = run(problem, with(algorithm)));
    EXPECT_EQ(r.status, Status::kFailed);
    EXPECT_NE(r.message.find("constraint exploded"), std::string::npos) << r.message;
  }
}

TEST(NloptSolver, NanCosts) {
  // NaN for x0 > 1: from (-4, 3) the gradient methods step into the NaN region and back off;
  // the result is the origin (tolerance 1e-6 in x) and never NaN.
  const NanProblem partly(1.0);
  for (const char* algorithm : {"LD_LBFGS", "LN_BOBYQA", "LN_NELDERMEAD"}) {
    SCOPED_TRACE(algorithm);
    Result r;
    EXPECT_NO_THROW(r = run(partly, with(algorithm), 1, {(Vector(2) << -4.0, 3.0).finished()}));
    EXPECT_TRUE(is_usable(r.status)) << r.message;
    EXPECT_LT(r.x.lpNorm<Eigen::Infinity>(), 1e-6) << r.message;
    EXPECT_FALSE(std::isnan(r.cost));
  }
  // NaN everywhere: a local algorithm stops at the start, a global one finds nothing finite.
  const NanProblem everywhere(-10.0);
  const Result local = run(everywhere, with("LD_LBFGS"));
  EXPECT_EQ(local.status, Status::kFailed);
  EXPECT_NE(local.message.find("non-finite cost"), std::string::npos) << local.message;
  NloptSettings global = with("GN_CRS2_LM");
  global.budget.max_evaluations = 200;
  const Result g = run(everywhere, global);
  EXPECT_EQ(g.status, Status::kFailed);
  EXPECT_EQ(g.cost, kInf);
  EXPECT_NE(g.message.find("no finite cost"), std::string::npos) << g.message;
}

// ---- settings -----------------------------------------------------------------------------------

/// f = 1e6 sum_i (x_i - 0.3)^2 on [0, 1]^4, with x_1 + x_2 <= 1: the minimiser (0.3, ...) is
/// interior, the gradient at a corner is near 1e6, like the FHOCPs' (costs near 1e6).
class SteepQuadratic final : public Problem {
 public:
  SteepQuadratic() : Problem(Vector::Zero(4), Vector::Ones(4), 1, 0) {}
  double cost(const ConstVectorRef& x) const override {
    return 1e6 * (x.array() - 0.3).square().sum();
  }
  bool has_gradient() const override { return true; }
  double cost_and_gradient(const ConstVectorRef& x, VectorRef g) const override {
    g = 2e6 * (x.array() - 0.3);
    return cost(x);
  }
  void inequalities(const ConstVectorRef& x, VectorRef c) const override { c[0] = x[0] + x[1] - 1; }
  bool has_inequality_jacobian() const override { return true; }
  void inequality_jacobian(const ConstVectorRef&, MatrixRef j) const override { j << 1, 1, 0, 0; }
};

TEST(NloptSolver, SlsqpFromACornerOrAnInfeasibleStartConvergesWithTheDefaults) {
  const SteepQuadratic problem;
  const Vector optimum = Vector::Constant(4, 0.3);
  // (1, 1, 1, 1): every coordinate on a bound, and x1 + x2 <= 1 violated by 1.
  for (const Vector& start : {Vector(Vector::Ones(4)), Vector(Vector::Zero(4))}) {
    const Result r = run(problem, with("LD_SLSQP"), 1, {start});
    EXPECT_EQ(r.status, Status::kConverged) << r.message;
    EXPECT_LT((r.x - optimum).cwiseAbs().maxCoeff(), 1e-6) << r.message;
    EXPECT_NE(r.message.find("objective scaled by"), std::string::npos) << r.message;
  }
  const Result corner = run(problem, with("LD_SLSQP"), 1, {Vector::Ones(4)});
  EXPECT_NE(corner.message.find("start projected (violation 1 -> 0"), std::string::npos)
      << corner.message;
  // Scaling changes what NLopt sees, not what it returns: costs and counts are the problem's.
  EXPECT_EQ(corner.cost, problem.cost(corner.x));
}

TEST(NloptSolver, ObjectiveScalingIsOnlyForSlsqpUnlessAsked) {
  const SteepQuadratic problem;
  const Result lbfgs = run(problem, with("LD_LBFGS"), 1, {Vector::Ones(4)});
  EXPECT_EQ(lbfgs.message.find("objective scaled"), std::string::npos) << lbfgs.message;
  NloptSettings asked = with("LD_MMA");
  asked.objective_scaling = "gradient-based";
  const Result mma = run(problem, asked, 1, {Vector::Zero(4)});
  // 100 / max|grad f(0)| = 100 / 6e5.
  EXPECT_NE(mma.message.find("objective scaled by 0.000166667"), std::string::npos) << mma.message;
  EXPECT_LT((mma.x - Vector::Constant(4, 0.3)).cwiseAbs().maxCoeff(), 1e-4) << mma.message;
  NloptSettings off = with("LD_SLSQP");
  off.objective_scaling = "none";
  off.project_start = false;
  const Result raw = run(problem, off, 1, {Vector::Zero(4)});
  EXPECT_EQ(raw.message.find("objective scaled"), std::string::npos) << raw.message;
  EXPECT_EQ(raw.message.find("start projected"), std::string::npos) << raw.message;
}

TEST(NloptSettingsTest, DefaultsAndRoundTrip) {
  const NloptSettings d;
  EXPECT_EQ(d.validation_error(), "");
  EXPECT_EQ(d.algorithm, "LD_LBFGS");
  EXPECT_EQ(d.budget.max_evaluations, 4000);
  const nlohmann::json defaults =
      NloptSettings::from_json({{"backend", "nlopt"}}, "solver").to_json();
  EXPECT_EQ(defaults, d.to_json());
  EXPECT_EQ(defaults["ftol_rel"], 1e-12);
  EXPECT_EQ(defaults["xtol_rel"], 1e-10);
  EXPECT_EQ(defaults["constraint_handling"], "auto");
  EXPECT_EQ(defaults["project_start"], true);
  EXPECT_EQ(defaults["objective_scaling"], "auto");
  EXPECT_EQ(defaults["backend"], "nlopt");
  EXPECT_FALSE(defaults["budget"].contains("target"));

  const nlohmann::json spec = {
      {"backend", "nlopt"},
      {"algorithm", "GN_ISRES"},
      {"local_algorithm", "LN_SBPLX"},
      {"constraint_handling", "auglag"},
      {"ftol_rel", 1e-6},
      {"ftol_abs", 1e-9},
      {"xtol_rel", 1e-5},
      {"xtol_abs", 1e-7},
      {"initial_step", 0.25},
      {"population", 30},
      {"feasibility_tolerance", 1e-5},
      {"project_start", false},
      {"objective_scaling", "gradient-based"},
      {"budget", {{"evaluations", 500}, {"seconds", 0.5}, {"target", -2.0}, {"iterations", 70}}}};
  const NloptSettings s = NloptSettings::from_json(spec, "solver");
  EXPECT_EQ(s.algorithm, "GN_ISRES");
  EXPECT_EQ(s.local_algorithm, "LN_SBPLX");
  EXPECT_EQ(s.constraint_handling, ConstraintHandling::kAuglag);
  EXPECT_EQ(s.initial_step, 0.25);
  EXPECT_EQ(s.population, 30);
  EXPECT_EQ(s.budget.target_cost, -2.0);
  EXPECT_EQ(s.budget.max_iterations, 70);
  EXPECT_FALSE(s.project_start);
  EXPECT_EQ(s.objective_scaling, "gradient-based");
  EXPECT_EQ(s.to_json(), spec);
  EXPECT_EQ(NloptSettings::from_json(s.to_json(), "solver").to_json(), spec);
  // The "NLOPT_" prefix is accepted and dropped.
  const NloptSettings prefixed =
      NloptSettings::from_json({{"algorithm", "NLOPT_LN_COBYLA"}}, "solver");
  EXPECT_EQ(prefixed.algorithm, "LN_COBYLA");
  // Through the registry: settings() is the resolved JSON.
  const auto solver = make_solver({{"backend", "nlopt"}, {"algorithm", "LN_BOBYQA"}}, "solver");
  EXPECT_EQ(solver->name(), "nlopt");
  EXPECT_EQ(solver->settings()["algorithm"], "LN_BOBYQA");
  EXPECT_EQ(solver->settings()["budget"]["evaluations"], 4000);
}

TEST(NloptSettingsTest, ObjectiveScalingMustBeKnown) {
  try {
    NloptSettings::from_json({{"objective_scaling", "gradient"}}, "solver");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_TRUE(starts_with(e.what(), "solver.objective_scaling")) << e.what();
    EXPECT_NE(std::string(e.what()).find("gradient-based"), std::string::npos) << e.what();
  }
  EXPECT_THROW(NloptSettings::from_json({{"project_start", "yes"}}, "solver"), InputError);
}

TEST(NloptSettingsTest, BadSpecsNameTheirField) {
  const auto error = [](const nlohmann::json& spec) -> std::string {
    try {
      NloptSettings::from_json(spec, "solver");
    } catch (const InputError& e) {
      return e.what();
    }
    return "(no error)";
  };
  const auto path = [](const nlohmann::json& spec) -> std::string {
    try {
      NloptSettings::from_json(spec, "solver");
    } catch (const InputError& e) {
      return e.path();
    }
    return "(no error)";
  };
  EXPECT_EQ(error({{"algorithm", "LD_LBFS"}}),
            "solver.algorithm: unknown NLopt algorithm \"LD_LBFS\"; did you mean \"LD_LBFGS\"?");
  EXPECT_NE(error({{"algorithm", "ln_bobyqa"}}).find("did you mean \"LN_BOBYQA\""),
            std::string::npos);
  EXPECT_EQ(path({{"algorithm", 3}}), "solver.algorithm");
  EXPECT_EQ(path({{"local_algorithm", "XX"}}), "solver.local_algorithm");
  EXPECT_EQ(path({{"local_algorithm", "GN_ISRES"}}), "solver.local_algorithm");
  EXPECT_EQ(path({{"local_algorithm", "AUGLAG"}}), "solver.local_algorithm");
  EXPECT_EQ(path({{"constraint_handling", "penalty"}}), "solver.constraint_handling");
  EXPECT_EQ(path({{"ftol_rel", -1e-3}}), "solver.ftol_rel");
  EXPECT_EQ(path({{"xtol_abs", "small"}}), "solver.xtol_abs");
  EXPECT_EQ(path({{"initial_step", -1}}), "solver.initial_step");
  EXPECT_EQ(path({{"population", -2}}), "solver.population");
  EXPECT_EQ(path({{"population", 1.5}}), "solver.population");
  EXPECT_EQ(path({{"feasibility_tolerance", 0}}), "solver.feasibility_tolerance");
  EXPECT_EQ(path({{"xtol", 1e-3}}), "solver.xtol");
  EXPECT_NE(error({{"ftol_rell", 1e-3}}).find("did you mean \"ftol_rel\""), std::string::npos);
  EXPECT_EQ(path({{"backend", "pso"}}), "solver.backend");
  EXPECT_EQ(path({{"budget", {{"evaluations", -1}}}}), "solver.budget.evaluations");
  EXPECT_EQ(path({{"budget", {{"seconds", -1}}}}), "solver.budget.seconds");
  // Global algorithms need a budget; any one kind is enough.
  EXPECT_EQ(path({{"algorithm", "GN_ISRES"}, {"budget", {{"evaluations", 0}}}}), "solver.budget");
  EXPECT_EQ(path({{"algorithm", "G_MLSL_LDS"}, {"budget", {{"evaluations", 0}}}}), "solver.budget");
  EXPECT_EQ(path({{"algorithm", "GN_ISRES"}, {"budget", {{"evaluations", 0}, {"seconds", 1}}}}),
            "(no error)");
  EXPECT_EQ(path({{"algorithm", "GN_ISRES"}, {"budget", {{"evaluations", 0}, {"target", 1}}}}),
            "(no error)");
  EXPECT_EQ(path({{"algorithm", "LD_LBFGS"}, {"budget", {{"evaluations", 0}}}}), "(no error)");
  // No tolerance and no budget: might never stop.
  EXPECT_EQ(path({{"ftol_rel", 0}, {"xtol_rel", 0}, {"budget", {{"evaluations", 0}}}}),
            "solver.budget");

  NloptSettings s;
  s.xtol_rel = -1.0;
  EXPECT_NE(s.validation_error().find("xtol_rel"), std::string::npos);
  EXPECT_THROW(NloptSolver{s}, std::invalid_argument);
  s = NloptSettings{};
  s.algorithm = "NOPE";
  EXPECT_NE(s.validation_error().find("algorithm"), std::string::npos);
  s = NloptSettings{};
  s.budget.target_cost = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(s.validation_error().find("budget.target"), std::string::npos);
}

TEST(NloptSettingsTest, AlgorithmsOfNloptsCppPartAreRefusedWhenMissing) {
  // GN_AGS lives in NLopt's optional C++ part: with it, it solves; without it, the spec names
  // the field and the library.
  nlohmann::json spec = {{"algorithm", "GN_AGS"}, {"budget", {{"evaluations", 300}}}};
  try {
    NloptSolver solver(NloptSettings::from_json(spec, "solver"));
    const Result r = solver.solve(Sphere(2), {});
    EXPECT_TRUE(is_usable(r.status)) << r.message;
  } catch (const InputError& e) {
    EXPECT_EQ(e.path(), "solver.algorithm");
    EXPECT_NE(std::string(e.what()).find("libnlopt_cxx"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace etdmpc::solvers
