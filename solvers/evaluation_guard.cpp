#include "solvers/evaluation_guard.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace etdmpc::solvers {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace

// The placeholder shape (one fixed variable) is replaced by arm() before any use.
EvaluationGuard::EvaluationGuard(GuardOptions options)
    : Problem(Vector::Zero(1), Vector::Zero(1)), options_(options) {}

void EvaluationGuard::arm(const Problem& inner, const Budget& budget, double feasibility_tolerance,
                          bool record_trace) {
  inner_ = &inner;
  adopt_shape(inner);
  budget_ = budget;
  tolerance_ = feasibility_tolerance;
  record_trace_ = record_trace;
  // The target needs the best feasible cost, and so does the trace; without either, a backend
  // that keeps its own best pays nothing here.
  tracking_ = options_.keep_best || record_trace ||
              (options_.check_target && std::isfinite(budget.target_cost));
  // resize() keeps the storage when the size is unchanged: no allocation after the first solve
  // of a given shape.
  c_.resize(inner.num_inequalities());
  d_.resize(inner.num_equalities());
  if (options_.keep_best) best_x_.resize(inner.dimension());
  evaluations_ = 0;
  stop_.reset();
  stop_message_.clear();
  has_best_ = false;
  best_cost_ = kInf;
  trace_.clear();
  start_ = std::chrono::steady_clock::now();
}

double EvaluationGuard::seconds() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

bool EvaluationGuard::admits_now(std::int64_t evaluations, bool check_time) const {
  if (stop_) return false;
  if (budget_.max_evaluations > 0 && evaluations_ + evaluations > budget_.max_evaluations) {
    record_stop(Status::kMaxEvaluations, budget_.spent_text(Status::kMaxEvaluations));
    return false;
  }
  if (check_time && budget_.max_seconds > 0.0 && seconds() >= budget_.max_seconds) {
    record_stop(Status::kMaxTime, budget_.spent_text(Status::kMaxTime));
    return false;
  }
  return true;
}

bool EvaluationGuard::admits(std::int64_t evaluations) {
  return admits_now(evaluations, /*check_time=*/true);
}

void EvaluationGuard::record_stop(Status reason, std::string message) const {
  if (stop_) return;
  stop_ = reason;
  stop_message_ = std::move(message);
}

void EvaluationGuard::stop(Status reason, std::string message) {
  record_stop(reason, std::move(message));
}

void EvaluationGuard::fail(std::string message) {
  if (stop_ == Status::kFailed) return;
  stop_ = Status::kFailed;
  stop_message_ = std::move(message);
}

double EvaluationGuard::violation(const ConstVectorRef& x) const {
  double v = 0.0;
  if (c_.size() > 0) {
    inner_->inequalities(x, c_);
    for (const double ci : c_) v = std::isnan(ci) ? kInf : std::max(v, ci);
  }
  if (d_.size() > 0) {
    inner_->equalities(x, d_);
    for (const double di : d_) v = std::isnan(di) ? kInf : std::max(v, std::abs(di));
  }
  return v;
}

void EvaluationGuard::before(std::int64_t count) const {
  // Time is not checked here: it is checked after each evaluation, so that a solve whose time
  // was spent before its first evaluation still evaluates one point.
  if (options_.throw_on_stop && !admits_now(count, /*check_time=*/false)) throw StopToken{};
}

void EvaluationGuard::after() const {
  if (!options_.throw_on_stop) return;
  if (stop_ || !admits_now(0, /*check_time=*/true)) throw StopToken{};
}

void EvaluationGuard::observe(const ConstVectorRef& x, double f) const {
  ++evaluations_;
  if (!tracking_ || !std::isfinite(f) || !(f < best_cost_)) return;
  // Backends clip into the bounds before evaluating; a point outside them is not an answer.
  if ((x.array() < lower().array()).any() || (x.array() > upper().array()).any()) return;
  if (!(violation(x) <= tolerance_)) return;
  has_best_ = true;
  best_cost_ = f;
  if (options_.keep_best) best_x_ = x;
  if (record_trace_) trace_.push_back({evaluations_, seconds(), f});
  if (options_.check_target && f <= budget_.target_cost) {
    record_stop(Status::kTargetReached, budget_.spent_text(Status::kTargetReached));
  }
}

double EvaluationGuard::cost(const ConstVectorRef& x) const {
  before(1);
  const double f = inner_->cost(x);
  observe(x, f);
  after();
  return f;
}

double EvaluationGuard::cost_and_gradient(const ConstVectorRef& x, VectorRef gradient) const {
  before(1);
  const double f = inner_->cost_and_gradient(x, gradient);
  observe(x, f);
  after();
  return f;
}

void EvaluationGuard::cost_batch(const ConstMatrixRef& points, VectorRef costs) const {
  before(points.cols());
  inner_->cost_batch(points, costs);
  for (Eigen::Index k = 0; k < points.cols(); ++k) observe(points.col(k), costs[k]);
  after();
}

void EvaluationGuard::inequalities(const ConstVectorRef& x, VectorRef c) const {
  inner_->inequalities(x, c);
}

void EvaluationGuard::inequality_jacobian(const ConstVectorRef& x, MatrixRef jacobian) const {
  inner_->inequality_jacobian(x, jacobian);
}

void EvaluationGuard::equalities(const ConstVectorRef& x, VectorRef d) const {
  inner_->equalities(x, d);
}

}  // namespace etdmpc::solvers
