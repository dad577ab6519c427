#include "solvers/traced_problem.hpp"

#include <cmath>
#include <limits>

namespace etdmpc::solvers {

TracedProblem::TracedProblem(const Problem& inner, double feasibility_tolerance)
    : Problem(inner.lower(), inner.upper(), inner.num_inequalities(), inner.num_equalities()),
      inner_(inner),
      tolerance_(feasibility_tolerance),
      inequality_scratch_(inner.num_inequalities()),
      equality_scratch_(inner.num_equalities()) {
  start();
}

void TracedProblem::start() {
  trace_.clear();
  evaluations_ = 0;
  best_ = std::numeric_limits<double>::infinity();
  start_ = std::chrono::steady_clock::now();
}

void TracedProblem::observe(const ConstVectorRef& x, double cost) const {
  ++evaluations_;
  if (!(cost < best_)) return;  // also skips NaN
  if (num_inequalities() > 0) {
    inner_.inequalities(x, inequality_scratch_);
    if (!(inequality_scratch_.maxCoeff() <= tolerance_)) return;
  }
  if (num_equalities() > 0) {
    inner_.equalities(x, equality_scratch_);
    if (!(equality_scratch_.cwiseAbs().maxCoeff() <= tolerance_)) return;
  }
  best_ = cost;
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  trace_.push_back({evaluations_, seconds, cost});
}

double TracedProblem::cost(const ConstVectorRef& x) const {
  const double f = inner_.cost(x);
  observe(x, f);
  return f;
}

double TracedProblem::cost_and_gradient(const ConstVectorRef& x, VectorRef gradient) const {
  const double f = inner_.cost_and_gradient(x, gradient);
  observe(x, f);
  return f;
}

void TracedProblem::inequalities(const ConstVectorRef& x, VectorRef c) const {
  inner_.inequalities(x, c);
}

void TracedProblem::inequality_jacobian(const ConstVectorRef& x, MatrixRef jacobian) const {
  inner_.inequality_jacobian(x, jacobian);
}

void TracedProblem::equalities(const ConstVectorRef& x, VectorRef d) const {
  inner_.equalities(x, d);
}

void TracedProblem::cost_batch(const ConstMatrixRef& points, VectorRef costs) const {
  inner_.cost_batch(points, costs);
  for (Eigen::Index k = 0; k < points.cols(); ++k) observe(points.col(k), costs[k]);
}

}  // namespace etdmpc::solvers
