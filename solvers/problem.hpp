#pragma once
// A bounded nonlinear program, as every backend sees it:
//   minimise f(x)  subject to  lower <= x <= upper,  c(x) <= 0,  d(x) = 0.
// Sizes are data (set once at construction); the only method a problem must provide is cost().
// solvers/ knows nothing about UAVs: problems/ adapts the formation FHOCPs to this interface.
#include <string>

#include <Eigen/Core>

namespace etdmpc::solvers {

class Problem {
 public:
  using Vector = Eigen::VectorXd;
  using ConstVectorRef = Eigen::Ref<const Eigen::VectorXd>;
  using VectorRef = Eigen::Ref<Eigen::VectorXd>;
  using ConstMatrixRef = Eigen::Ref<const Eigen::MatrixXd>;
  using MatrixRef = Eigen::Ref<Eigen::MatrixXd>;

  /// Throws std::invalid_argument if the bounds differ in size, are empty, are not finite or
  /// have lower > upper.
  Problem(Vector lower, Vector upper, int num_inequalities = 0, int num_equalities = 0);
  virtual ~Problem() = default;

  int dimension() const { return static_cast<int>(lower_.size()); }
  const Vector& lower() const { return lower_; }
  const Vector& upper() const { return upper_; }
  int num_inequalities() const { return num_inequalities_; }
  int num_equalities() const { return num_equalities_; }

  /// f(x). Must be thread-compatible: const, no shared mutable state.
  virtual double cost(const ConstVectorRef& x) const = 0;

  /// Whether cost_and_gradient() is exact (not finite differences).
  virtual bool has_gradient() const { return false; }
  /// f(x) and its gradient; the default throws std::logic_error (no gradient).
  virtual double cost_and_gradient(const ConstVectorRef& x, VectorRef gradient) const;

  /// c(x) <= 0, num_inequalities() values. The default has none.
  virtual void inequalities(const ConstVectorRef& x, VectorRef c) const;
  /// Jacobian of c, num_inequalities() x dimension(); the default throws std::logic_error.
  virtual bool has_inequality_jacobian() const { return false; }
  virtual void inequality_jacobian(const ConstVectorRef& x, MatrixRef jacobian) const;
  /// d(x) = 0, num_equalities() values. The default has none.
  virtual void equalities(const ConstVectorRef& x, VectorRef d) const;

  /// f for many candidates at once: column k of `points` gives costs[k]. The default loops
  /// over cost(); problems override it to evaluate several candidates per SIMD register.
  virtual void cost_batch(const ConstMatrixRef& points, VectorRef costs) const;

  /// A short name for records and benchmark labels.
  virtual std::string name() const { return "problem"; }

  /// Largest violation max(0, c_i(x), |d_j(x)|): 0 for a feasible point. Uses `scratch`-free
  /// evaluation; allocates, so not for hot loops.
  double max_violation(const ConstVectorRef& x) const;

 protected:
  /// Takes the bounds and constraint counts of `other`: for wrappers reused across problems
  /// (EvaluationGuard), without allocating when the dimension and the counts are unchanged.
  void adopt_shape(const Problem& other);

 private:
  Vector lower_;
  Vector upper_;
  int num_inequalities_;
  int num_equalities_;
};

}  // namespace etdmpc::solvers
