#pragma once
// Small NLPs with known optima, for the tests of every backend (PSO, NLopt, Ipopt), plus a few
// pathological problems (throwing, NaN, infeasible) and a recording wrapper.
// They are plain solvers::Problem subclasses: nothing here knows which backend runs them.
// Gradients and the inequality Jacobian are analytic (has_gradient() / has_inequality_jacobian()
// are true) so that gradient-based backends can use them; PsoTestProblems checks them against
// finite differences.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "solvers/problem.hpp"

namespace etdmpc::solvers::test_problems {

/// A problem whose minimiser and minimum are known in closed form.
class TestProblem : public Problem {
 public:
  /// The minimiser; for inequality-constrained problems it is feasible in floating point (the
  /// analytic point moved towards the feasible side by a few ulps).
  const Vector& solution() const { return solution_; }
  /// f(solution()), up to rounding.
  double optimal_cost() const { return optimal_cost_; }
  std::string name() const override { return name_; }

 protected:
  TestProblem(std::string name, Vector lower, Vector upper, int num_inequalities = 0,
              int num_equalities = 0);
  void set_solution(Vector solution, double optimal_cost);

 private:
  std::string name_;
  Vector solution_;
  double optimal_cost_ = 0.0;
};

/// f = sum x_i^2 on [-bound, bound]^n; minimum 0 at 0. Overrides cost_batch (column norms).
class Sphere final : public TestProblem {
 public:
  explicit Sphere(int n = 5, double bound = 5.0);
  double cost(const ConstVectorRef& x) const override;
  bool has_gradient() const override { return true; }
  double cost_and_gradient(const ConstVectorRef& x, VectorRef gradient) const override;
  void cost_batch(const ConstMatrixRef& points, VectorRef costs) const override;
};

/// f = sum_{i<n-1} 100 (x_{i+1} - x_i^2)^2 + (1 - x_i)^2 on [-bound, bound]^n; minimum 0 at
/// (1, ..., 1). For n = 2 it is the only stationary point; for n = 4 there is also a local
/// minimum near (-1, 1, 1, 1), f ~ 3.70, a trap for local backends.
class Rosenbrock final : public TestProblem {
 public:
  explicit Rosenbrock(int n = 2, double bound = 2.0);
  double cost(const ConstVectorRef& x) const override;
  bool has_gradient() const override { return true; }
  double cost_and_gradient(const ConstVectorRef& x, VectorRef gradient) const override;
};

/// f = sum (x_i - c_i)^2 on [lower, upper]; minimiser clip(c, lower, upper). The default has
/// c = (2, -3, 0.5) on [-1, 1]^3: two coordinates of the optimum (1, -1, 0.5) sit on a bound,
/// f* = 1 + 4 = 5.
class BoundedQuadratic final : public TestProblem {
 public:
  BoundedQuadratic();
  BoundedQuadratic(Vector center, Vector lower, Vector upper);
  const Vector& center() const { return center_; }
  double cost(const ConstVectorRef& x) const override;
  bool has_gradient() const override { return true; }
  double cost_and_gradient(const ConstVectorRef& x, VectorRef gradient) const override;

 private:
  Vector center_;
};

/// min x0 + x1 s.t. c(x) = (x0 - a)^2 + (x1 - a)^2 - r^2 <= 0 on [-2, 2]^2; minimiser
/// (a - r/sqrt2, a - r/sqrt2), f* = 2a - sqrt2 r. The default (a = 0, r = 1) is the unit disk:
/// x* = (-1/sqrt2, -1/sqrt2), f* = -sqrt2. The unconstrained minimum (-2, -2) is infeasible, so
/// a solver that let infeasible points win would be caught. A small r (e.g. 1e-3 at a = 1) makes
/// the feasible set tiny.
class DiskLinear final : public TestProblem {
 public:
  explicit DiskLinear(double center = 0.0, double radius = 1.0);
  double cost(const ConstVectorRef& x) const override;
  bool has_gradient() const override { return true; }
  double cost_and_gradient(const ConstVectorRef& x, VectorRef gradient) const override;
  void inequalities(const ConstVectorRef& x, VectorRef c) const override;
  bool has_inequality_jacobian() const override { return true; }
  void inequality_jacobian(const ConstVectorRef& x, MatrixRef jacobian) const override;

 private:
  double center_;
  double radius_;
};

/// min x0^2 + x1^2 s.t. d(x) = x0 + x1 - 1 = 0 on [-2, 2]^2; minimiser (0.5, 0.5), f* = 0.5.
/// The Lagrange multiplier is 1, so an exact penalty zeta |d| with zeta > 1 has the same
/// minimiser. (The Problem interface has no equality Jacobian; d is linear with gradient (1, 1).)
class LineQuadratic final : public TestProblem {
 public:
  LineQuadratic();
  double cost(const ConstVectorRef& x) const override;
  bool has_gradient() const override { return true; }
  double cost_and_gradient(const ConstVectorRef& x, VectorRef gradient) const override;
  void equalities(const ConstVectorRef& x, VectorRef d) const override;
};

/// Every problem above with its default parameters, plus Rosenbrock n = 4, for loops over a
/// backend: sphere-5, rosenbrock-2, rosenbrock-4, bounded-quadratic, disk-linear, line-quadratic.
std::vector<std::unique_ptr<TestProblem>> standard_problems();

// ---- pathological problems -------------------------------------------------------------------

/// f = sum x^2 on [-1, 1]^2 with c(x) = 1 + x0^2 + x1^2 <= 0, which no point satisfies. The least
/// violation, 1, is at the origin.
class NoFeasiblePoint final : public Problem {
 public:
  NoFeasiblePoint();
  double cost(const ConstVectorRef& x) const override;
  void inequalities(const ConstVectorRef& x, VectorRef c) const override;
  std::string name() const override { return "no-feasible-point"; }
};

/// cost() throws std::runtime_error(message) (after `good_calls` calls that return sum x^2;
/// the counter is mutable: not thread-safe, for tests only).
class ThrowingProblem final : public Problem {
 public:
  explicit ThrowingProblem(std::string message, std::int64_t good_calls = 0, int n = 2);
  double cost(const ConstVectorRef& x) const override;
  std::string name() const override { return "throwing"; }

 private:
  std::string message_;
  std::int64_t good_calls_;
  mutable std::int64_t calls_ = 0;
};

/// f = sum x^2 on [-5, 5]^n, but NaN wherever x0 > nan_above (everywhere when nan_above < -5).
/// With the default nan_above = 1 the minimum is still 0 at the origin.
class NanProblem final : public Problem {
 public:
  explicit NanProblem(double nan_above = 1.0, int n = 2);
  double cost(const ConstVectorRef& x) const override;
  std::string name() const override { return "nan"; }

 private:
  double nan_above_;
};

// ---- wrappers -------------------------------------------------------------------------------

/// Forwards cost and constraints to `inner` (which must outlive it) but claims no gradient and no
/// Jacobian, so that gradient-based backends must take differences (solvers/derivatives.hpp).
class WithoutGradient final : public Problem {
 public:
  explicit WithoutGradient(const Problem& inner)
      : Problem(inner.lower(), inner.upper(), inner.num_inequalities(), inner.num_equalities()),
        inner_(inner) {}
  double cost(const ConstVectorRef& x) const override { return inner_.cost(x); }
  void inequalities(const ConstVectorRef& x, VectorRef c) const override {
    inner_.inequalities(x, c);
  }
  void equalities(const ConstVectorRef& x, VectorRef d) const override { inner_.equalities(x, d); }
  std::string name() const override {
    std::string text = "without-gradient(";  // appended: GCC 12's false -Wrestrict (PR105329)
    text += inner_.name();
    text += ")";
    return text;
  }

 private:
  const Problem& inner_;
};

// ---- recording wrapper -----------------------------------------------------------------------

/// Forwards everything to `inner` (which must outlive it) and records every point whose cost was
/// asked for, through cost(), cost_and_gradient() or cost_batch(), with the cost returned.
/// Mutable state in const methods: not thread-safe, for tests only.
class RecordingProblem final : public Problem {
 public:
  explicit RecordingProblem(const Problem& inner);

  double cost(const ConstVectorRef& x) const override;
  bool has_gradient() const override { return inner_.has_gradient(); }
  double cost_and_gradient(const ConstVectorRef& x, VectorRef gradient) const override;
  void inequalities(const ConstVectorRef& x, VectorRef c) const override;
  bool has_inequality_jacobian() const override { return inner_.has_inequality_jacobian(); }
  void inequality_jacobian(const ConstVectorRef& x, MatrixRef jacobian) const override;
  void equalities(const ConstVectorRef& x, VectorRef d) const override;
  void cost_batch(const ConstMatrixRef& points, VectorRef costs) const override;
  std::string name() const override { return "recording(" + inner_.name() + ")"; }

  /// Every point evaluated, in order (a batch's columns in column order), and its cost.
  const std::vector<Vector>& points() const { return points_; }
  const std::vector<double>& costs() const { return costs_; }
  std::int64_t evaluations() const { return static_cast<std::int64_t>(points_.size()); }
  /// Calls of cost_batch(), and the number of columns in each.
  const std::vector<std::int64_t>& batch_sizes() const { return batch_sizes_; }
  /// Calls of cost() and cost_and_gradient() made directly (not from within cost_batch()).
  std::int64_t single_calls() const { return single_calls_; }
  void clear();

 private:
  const Problem& inner_;
  mutable std::vector<Vector> points_;
  mutable std::vector<double> costs_;
  mutable std::vector<std::int64_t> batch_sizes_;
  mutable std::int64_t single_calls_ = 0;
};

}  // namespace etdmpc::solvers::test_problems
