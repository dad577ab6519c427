#pragma once
// A Problem wrapper that records, for runtime-to-target measurements (COCO style), every time a
// backend evaluates a feasible point better than all before: the evaluation count, the seconds
// since start(), and the cost. Evaluations count as in Result::evaluations: one per cost(), per
// cost_and_gradient() and per column of cost_batch(). Feasibility (max(0, c_i) and |d_j| within
// `feasibility_tolerance`) is checked only when the cost improves, so the overhead is a compare
// per evaluation. Mutable state behind const methods: one solve at a time, on one thread.
#include <chrono>
#include <cstdint>
#include <vector>

#include "solvers/problem.hpp"
#include "solvers/solver.hpp"

namespace etdmpc::solvers {

class TracedProblem final : public Problem {
 public:
  /// `inner` must outlive the wrapper.
  explicit TracedProblem(const Problem& inner, double feasibility_tolerance = 1e-6);

  /// Clears the trace and starts the clock.
  void start();
  /// Improvements of the best feasible cost, in order.
  const std::vector<TracePoint>& trace() const { return trace_; }
  std::int64_t evaluations() const { return evaluations_; }

  double cost(const ConstVectorRef& x) const override;
  bool has_gradient() const override { return inner_.has_gradient(); }
  double cost_and_gradient(const ConstVectorRef& x, VectorRef gradient) const override;
  void inequalities(const ConstVectorRef& x, VectorRef c) const override;
  bool has_inequality_jacobian() const override { return inner_.has_inequality_jacobian(); }
  void inequality_jacobian(const ConstVectorRef& x, MatrixRef jacobian) const override;
  void equalities(const ConstVectorRef& x, VectorRef d) const override;
  void cost_batch(const ConstMatrixRef& points, VectorRef costs) const override;
  std::string name() const override { return inner_.name(); }

 private:
  void observe(const ConstVectorRef& x, double cost) const;

  const Problem& inner_;
  double tolerance_;
  std::chrono::steady_clock::time_point start_;
  mutable std::vector<TracePoint> trace_;
  mutable std::int64_t evaluations_ = 0;
  mutable double best_ = 0.0;
  mutable Vector inequality_scratch_, equality_scratch_;
};

}  // namespace etdmpc::solvers
