#pragma once
// The Problem every backend wraps around the one it is given, so that the jobs all backends share
// are written once:
//  - counting, exactly as Result::evaluations is documented: one evaluation per cost(), per
//    cost_and_gradient() and per column of cost_batch(), counted when the call returns (a call
//    that throws is not counted);
//  - the budget: admits(k) answers whether k more evaluations fit Budget::max_evaluations, whether
//    Budget::max_seconds is not yet spent and whether no stop was recorded; the first stop reason
//    (a Status and its message, in the words of Budget::spent_text) is kept, and finish_result
//    lets it override the library's own ending;
//  - for libraries that cannot be told to stop (pagmo's evolve), optionally (throw_on_stop) a
//    StopToken thrown out of cost(), cost_and_gradient() and cost_batch(): before an evaluation
//    that would exceed the evaluation budget, and after the one that reached the target or spent
//    the time (so the count is exact and the time is checked as often as possible);
//  - the best feasible point: the lowest finite cost at a point inside the bounds whose max
//    violation max(0, c_i, |d_j|) is within the feasibility tolerance (NaN counts as violated).
//    The constraints are evaluated only when the cost improves, so it costs one comparison per
//    evaluation otherwise. A best cost <= Budget::target_cost records kTargetReached;
//  - the clock of the solve, and on request (SolveRequest::record_trace) the trace of every
//    improvement of that best, for etdmpc compare's runtime to target.
// A backend keeps one as a member and re-arms it per solve: once sized for a problem's shape it
// allocates nothing, except the trace when one is requested and a stop message when a limit is
// reached. State changes behind the const Problem methods (mutable): one solve at a time, on one
// thread, like every Solver.
#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "solvers/budget.hpp"
#include "solvers/problem.hpp"
#include "solvers/solver.hpp"

namespace etdmpc::solvers {

/// What a backend needs from its guard (fixed per backend).
struct GuardOptions {
  /// Keep the best feasible point and offer it to finish_result. Off for a backend that keeps
  /// its own best (PSO's gbest): it then costs nothing unless a trace is requested, and the
  /// result does not depend on whether one was.
  bool keep_best = true;
  /// Record kTargetReached when the best feasible cost reaches Budget::target_cost. Off for a
  /// backend that tests the target on its own merit (PSO's penalised J' of (14)).
  bool check_target = true;
  /// Throw StopToken out of the cost methods once a limit is reached (see above).
  bool throw_on_stop = false;
};

class EvaluationGuard final : public Problem {
 public:
  /// Thrown with GuardOptions::throw_on_stop. Deliberately not a std::exception, so that no
  /// library's handler on the way takes it for an error; the backend catches it.
  struct StopToken {};

  explicit EvaluationGuard(GuardOptions options = {});

  /// Starts a solve of `inner` (which must outlive it): takes its shape, clears the counts, the
  /// best point, the stop and the trace, and starts the clock.
  void arm(const Problem& inner, const Budget& budget, double feasibility_tolerance,
           bool record_trace);

  const Problem& inner() const { return *inner_; }
  const GuardOptions& options() const { return options_; }
  const Budget& budget() const { return budget_; }
  double feasibility_tolerance() const { return tolerance_; }

  // ---- the budget
  /// Whether `evaluations` more evaluations may run: no stop recorded, within the evaluation
  /// budget, time left. Records kMaxEvaluations or kMaxTime when it says no for that reason.
  bool admits(std::int64_t evaluations);
  /// Records why the solve stops, unless a reason was recorded already (the first one counts).
  void stop(Status reason, std::string message);
  /// Records a failure (an exception from the problem, a non-finite start): it replaces an
  /// earlier stop that was not a failure, since the result cannot be better than failed.
  void fail(std::string message);
  bool stopped() const { return stop_.has_value(); }
  bool failed() const { return stop_ == Status::kFailed; }
  const std::optional<Status>& stop_reason() const { return stop_; }
  const std::string& stop_message() const { return stop_message_; }

  // ---- what was seen
  std::int64_t evaluations() const { return evaluations_; }
  /// Seconds since arm().
  double seconds() const;
  /// The best feasible point (only with GuardOptions::keep_best).
  bool has_best() const { return has_best_ && options_.keep_best; }
  const Vector& best_x() const { return best_x_; }
  double best_cost() const { return best_cost_; }
  /// max(0, c_i(x), |d_j(x)|) with the guard's scratch (no allocation); NaN counts as +inf.
  double violation(const ConstVectorRef& x) const;
  const std::vector<TracePoint>& trace() const { return trace_; }
  /// Moves the trace out (for Result::trace).
  std::vector<TracePoint> take_trace() { return std::move(trace_); }

  // ---- Problem: everything forwarded to inner(); the cost methods counted and watched
  double cost(const ConstVectorRef& x) const override;
  bool has_gradient() const override { return inner_->has_gradient(); }
  double cost_and_gradient(const ConstVectorRef& x, VectorRef gradient) const override;
  void inequalities(const ConstVectorRef& x, VectorRef c) const override;
  bool has_inequality_jacobian() const override { return inner_->has_inequality_jacobian(); }
  void inequality_jacobian(const ConstVectorRef& x, MatrixRef jacobian) const override;
  void equalities(const ConstVectorRef& x, VectorRef d) const override;
  void cost_batch(const ConstMatrixRef& points, VectorRef costs) const override;
  std::string name() const override { return inner_->name(); }

 private:
  bool admits_now(std::int64_t evaluations, bool check_time) const;
  void record_stop(Status reason, std::string message) const;
  /// Before an evaluation of `count` points: with throw_on_stop, throws if they may not run.
  void before(std::int64_t count) const;
  /// After one: with throw_on_stop, throws once a stop is recorded or the time is spent.
  void after() const;
  /// Counts one evaluation at x with cost f and updates the best point and the trace.
  void observe(const ConstVectorRef& x, double f) const;

  GuardOptions options_;
  const Problem* inner_ = nullptr;
  Budget budget_;
  double tolerance_ = kFeasibilityTolerance;
  bool record_trace_ = false;
  bool tracking_ = false;  ///< whether observe() looks for improvements at all
  std::chrono::steady_clock::time_point start_;

  mutable std::int64_t evaluations_ = 0;
  mutable std::optional<Status> stop_;
  mutable std::string stop_message_;
  mutable bool has_best_ = false;
  mutable double best_cost_ = 0.0;
  mutable Vector best_x_;
  mutable std::vector<TracePoint> trace_;
  mutable Vector c_, d_;  ///< constraint scratch
};

}  // namespace etdmpc::solvers
