// The evaluation guard and finish_result, on their own: counting, budgets, the best feasible
// point, the trace, the stop token, and how a backend's proposal becomes the Result. Every
// expected number here follows from the problem's definition or from the calls made.
#include "solvers/evaluation_guard.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "solvers/solve_result.hpp"
#include "tests/solvers/test_problems.hpp"

namespace etdmpc::solvers {
namespace {

using test_problems::DiskLinear;
using test_problems::RecordingProblem;
using test_problems::Sphere;
using test_problems::ThrowingProblem;
using Vector = Eigen::VectorXd;

constexpr double kInf = std::numeric_limits<double>::infinity();

Vector vec2(double a, double b) { return (Vector(2) << a, b).finished(); }

/// DiskLinear that counts its constraint evaluations.
class CountingDisk final : public Problem {
 public:
  CountingDisk() : Problem(Vector::Constant(2, -2.0), Vector::Constant(2, 2.0), 1, 0) {}
  double cost(const ConstVectorRef& x) const override { return disk_.cost(x); }
  void inequalities(const ConstVectorRef& x, VectorRef c) const override {
    ++constraint_calls;
    disk_.inequalities(x, c);
  }
  mutable int constraint_calls = 0;

 private:
  DiskLinear disk_;
};

TEST(EvaluationGuard, CountsEveryCostCallAndEveryBatchColumn) {
  const Sphere sphere(2);
  EvaluationGuard guard;
  guard.arm(sphere, Budget{}, kFeasibilityTolerance, false);
  EXPECT_EQ(guard.dimension(), 2);
  EXPECT_EQ(guard.lower(), sphere.lower());
  EXPECT_EQ(guard.cost(vec2(1.0, 2.0)), 5.0);
  Vector gradient(2);
  EXPECT_EQ(guard.cost_and_gradient(vec2(1.0, 0.0), gradient), 1.0);
  EXPECT_EQ(gradient, vec2(2.0, 0.0));
  Eigen::MatrixXd points(2, 3);
  points << 0.0, 1.0, 2.0, 0.0, 1.0, 2.0;
  Vector costs(3);
  guard.cost_batch(points, costs);
  EXPECT_EQ(costs, (Vector(3) << 0.0, 2.0, 8.0).finished());
  EXPECT_EQ(guard.evaluations(), 5);
  // A call that throws is not counted.
  const ThrowingProblem throwing("boom");
  guard.arm(throwing, Budget{}, kFeasibilityTolerance, false);
  EXPECT_THROW(guard.cost(vec2(0.0, 0.0)), std::runtime_error);
  EXPECT_EQ(guard.evaluations(), 0);
}

TEST(EvaluationGuard, AdmitsWithinTheBudgetAndRecordsTheFirstStop) {
  const Sphere sphere(2);
  EvaluationGuard guard;
  Budget budget;
  budget.max_evaluations = 3;
  guard.arm(sphere, budget, kFeasibilityTolerance, false);
  EXPECT_TRUE(guard.admits(3));
  guard.cost(vec2(1.0, 1.0));
  EXPECT_TRUE(guard.admits(2));
  EXPECT_FALSE(guard.stopped());
  EXPECT_FALSE(guard.admits(3));  // 1 + 3 > 3
  ASSERT_TRUE(guard.stopped());
  EXPECT_EQ(guard.stop_reason(), Status::kMaxEvaluations);
  EXPECT_EQ(guard.stop_message(), "evaluation budget 3 spent");
  EXPECT_FALSE(guard.admits(1));  // once stopped, nothing more
  guard.stop(Status::kMaxIterations, "later");
  EXPECT_EQ(guard.stop_reason(), Status::kMaxEvaluations);  // the first reason stays
  guard.fail("exploded");                                   // but a failure replaces it
  EXPECT_EQ(guard.stop_reason(), Status::kFailed);
  EXPECT_EQ(guard.stop_message(), "exploded");
  guard.fail("second");
  EXPECT_EQ(guard.stop_message(), "exploded");
  // Re-arming clears everything.
  guard.arm(sphere, budget, kFeasibilityTolerance, false);
  EXPECT_FALSE(guard.stopped());
  EXPECT_EQ(guard.evaluations(), 0);
  // A time budget of 1 ns is spent as soon as it is asked.
  budget.max_evaluations = 0;
  budget.max_seconds = 1e-9;
  guard.arm(sphere, budget, kFeasibilityTolerance, false);
  EXPECT_FALSE(guard.admits(1));
  EXPECT_EQ(guard.stop_reason(), Status::kMaxTime);
  EXPECT_EQ(guard.stop_message(), "time budget 1e-09 s spent");
}

TEST(EvaluationGuard, KeepsTheBestFeasiblePointCheckingConstraintsOnlyOnImprovement) {
  // min x0 + x1 on the unit disk. The points in order: feasible (f = 0), infeasible and cheaper
  // (f = -2.5, outside), feasible and cheaper (f = -1), feasible and dearer (f = 0.5): the best
  // is the third, and the constraints were evaluated for the first three only.
  const CountingDisk disk;
  EvaluationGuard guard;
  guard.arm(disk, Budget{}, kFeasibilityTolerance, /*record_trace=*/true);
  for (const Vector& x : {vec2(0.0, 0.0), vec2(-1.5, -1.0), vec2(-0.5, -0.5), vec2(0.25, 0.25)}) {
    guard.cost(x);
  }
  EXPECT_EQ(disk.constraint_calls, 3);
  ASSERT_TRUE(guard.has_best());
  EXPECT_EQ(guard.best_x(), vec2(-0.5, -0.5));
  EXPECT_EQ(guard.best_cost(), -1.0);
  // The trace: every improvement, with the evaluation count at it.
  ASSERT_EQ(guard.trace().size(), 2u);
  EXPECT_EQ(guard.trace()[0].evaluations, 1);
  EXPECT_EQ(guard.trace()[0].cost, 0.0);
  EXPECT_EQ(guard.trace()[1].evaluations, 3);
  EXPECT_EQ(guard.trace()[1].cost, -1.0);
  EXPECT_GE(guard.trace()[1].seconds, guard.trace()[0].seconds);
  // Within the tolerance counts as feasible: c = 1e-7 on the boundary's outside.
  guard.arm(disk, Budget{}, 1e-6, false);
  const double r = std::sqrt(1.0 + 1e-7);
  guard.cost(vec2(-r, 0.0));
  EXPECT_TRUE(guard.has_best());
  guard.arm(disk, Budget{}, 1e-8, false);
  guard.cost(vec2(-r, 0.0));
  EXPECT_FALSE(guard.has_best());
  EXPECT_TRUE(guard.trace().empty());  // no trace unless asked
}

TEST(EvaluationGuard, WithoutKeepBestItTracksOnlyForATrace) {
  const CountingDisk disk;
  EvaluationGuard guard(GuardOptions{false, false, false});
  guard.arm(disk, Budget{}, kFeasibilityTolerance, false);
  guard.cost(vec2(0.0, 0.0));
  EXPECT_EQ(disk.constraint_calls, 0);  // costs nothing
  EXPECT_FALSE(guard.has_best());
  guard.arm(disk, Budget{}, kFeasibilityTolerance, true);
  guard.cost(vec2(0.0, 0.0));
  EXPECT_EQ(disk.constraint_calls, 1);
  EXPECT_EQ(guard.trace().size(), 1u);
  EXPECT_FALSE(guard.has_best());  // not offered to finish_result
}

TEST(EvaluationGuard, TargetOnAFeasibleCostAndTheStopToken) {
  const DiskLinear disk;
  Budget budget;
  budget.target_cost = -1.0;
  EvaluationGuard guard;
  guard.arm(disk, budget, kFeasibilityTolerance, false);
  guard.cost(vec2(-1.5, -1.5));  // f = -3 <= target, but outside the disk
  EXPECT_FALSE(guard.stopped());
  guard.cost(vec2(-0.6, -0.6));  // f = -1.2, feasible
  EXPECT_EQ(guard.stop_reason(), Status::kTargetReached);
  EXPECT_EQ(guard.stop_message(), "target -1 reached");
  // With throw_on_stop: thrown after the evaluation that reached the target, and before one
  // that would exceed the evaluation budget.
  EvaluationGuard throwing(GuardOptions{true, true, true});
  throwing.arm(disk, budget, kFeasibilityTolerance, false);
  EXPECT_NO_THROW(throwing.cost(vec2(0.0, 0.0)));
  EXPECT_THROW(throwing.cost(vec2(-0.6, -0.6)), EvaluationGuard::StopToken);
  EXPECT_EQ(throwing.evaluations(), 2);
  budget = Budget{};
  budget.max_evaluations = 2;
  throwing.arm(disk, budget, kFeasibilityTolerance, false);
  throwing.cost(vec2(0.0, 0.0));
  throwing.cost(vec2(0.0, 0.0));
  EXPECT_THROW(throwing.cost(vec2(0.0, 0.0)), EvaluationGuard::StopToken);
  EXPECT_EQ(throwing.evaluations(), 2);
  EXPECT_EQ(throwing.stop_reason(), Status::kMaxEvaluations);
}

// ---- finish_result ---------------------------------------------------------------------------

/// A guard that has seen the disk at `points`.
void see(EvaluationGuard& guard, const Problem& problem, const std::vector<Vector>& points,
         const Budget& budget = {}) {
  guard.arm(problem, budget, kFeasibilityTolerance, false);
  for (const Vector& x : points) guard.cost(x);
}

TEST(FinishResult, AnAuthoritativeUsablePointStandsOtherwiseTheBetterOne) {
  const DiskLinear disk;
  EvaluationGuard guard;
  see(guard, disk, {vec2(-0.6, -0.6), vec2(-0.5, 0.0)});  // best: f = -1.2
  Proposal p;
  p.status = Status::kConverged;
  p.message = "lib";
  p.x = vec2(-0.5, 0.0);  // feasible, f = -0.5
  p.authoritative = true;
  p.iterations = 7;
  Result r = finish_result(guard, p);
  EXPECT_EQ(r.status, Status::kConverged);
  EXPECT_EQ(r.x, vec2(-0.5, 0.0));
  EXPECT_EQ(r.cost, -0.5);
  EXPECT_EQ(r.message, "lib");
  EXPECT_EQ(r.evaluations, 2);
  EXPECT_EQ(r.iterations, 7);
  // Not authoritative: the better point, and the message says so.
  p.authoritative = false;
  r = finish_result(guard, p);
  EXPECT_EQ(r.x, vec2(-0.6, -0.6));
  EXPECT_EQ(r.cost, -1.2);
  EXPECT_EQ(r.message, "lib; x is the best feasible point evaluated");
  // An authoritative point that is not usable (outside the disk) gives way too.
  p.authoritative = true;
  p.x = vec2(-1.5, -1.5);
  r = finish_result(guard, p);
  EXPECT_EQ(r.x, vec2(-0.6, -0.6));
  EXPECT_EQ(r.status, Status::kConverged);
}

TEST(FinishResult, TheVerdictAndTheGuardsStop) {
  const DiskLinear disk;
  EvaluationGuard guard;
  Budget budget;
  budget.max_evaluations = 1;
  see(guard, disk, {vec2(-1.5, -1.5)}, budget);  // nothing feasible seen
  EXPECT_FALSE(guard.admits(1));                 // the budget is spent: kMaxEvaluations
  Proposal p;
  p.status = Status::kFailed;  // what the library said after we stopped it
  p.message = "lib";
  p.x = vec2(-3.0, -1.5);  // clipped to (-2, -1.5): c = 5.25
  Result r = finish_result(guard, p);
  EXPECT_EQ(r.x, vec2(-2.0, -1.5));
  EXPECT_EQ(r.status, Status::kInfeasible);
  EXPECT_EQ(r.cost, -3.5);
  EXPECT_EQ(r.message,
            "lib; the final point violates the constraints by 5.25 > feasibility_tolerance 1e-06");
  // A usable status with a non-finite cost is a failure, with cost +inf.
  const test_problems::NanProblem nan(-10.0);
  see(guard, nan, {vec2(0.0, 0.0)});
  p.status = Status::kConverged;
  p.x = vec2(0.0, 0.0);
  r = finish_result(guard, p);
  EXPECT_EQ(r.status, Status::kFailed);
  EXPECT_EQ(r.cost, kInf);
  EXPECT_NE(r.message.find("no finite cost"), std::string::npos) << r.message;
  // A failure recorded by the guard (an exception) wins over a usable ending.
  const Sphere sphere(2);
  see(guard, sphere, {vec2(1.0, 1.0)});
  guard.fail("exploded");
  p.x = vec2(0.0, 0.0);
  r = finish_result(guard, p);
  EXPECT_EQ(r.status, Status::kFailed);
  EXPECT_EQ(r.x, vec2(1.0, 1.0));  // the best point seen, for the record
  EXPECT_EQ(r.cost, kInf);
  // No point at all.
  see(guard, sphere, {});
  p.x.resize(0);
  r = finish_result(guard, p);
  EXPECT_EQ(r.status, Status::kFailed);
  EXPECT_NE(r.message.find("no point"), std::string::npos) << r.message;
}

TEST(FinishResult, AKnownCostIsNotRecomputedAndAnUnknownOneOnce) {
  const Sphere sphere(2);
  const RecordingProblem recorder(sphere);
  EvaluationGuard guard(GuardOptions{false, false, false});
  see(guard, recorder, {vec2(1.0, 0.0)});
  Proposal p;
  p.status = Status::kMaxIterations;
  p.x = vec2(1.0, 0.0);
  p.cost = 1.0;
  p.authoritative = true;
  EXPECT_EQ(finish_result(guard, p).cost, 1.0);
  EXPECT_EQ(recorder.evaluations(), 1);
  p.cost.reset();
  const Result r = finish_result(guard, p);
  EXPECT_EQ(r.cost, 1.0);
  EXPECT_EQ(recorder.evaluations(), 2);  // once, on the problem itself
  EXPECT_EQ(r.evaluations, 1);           // and not counted
}

}  // namespace
}  // namespace etdmpc::solvers
