#include "solvers/problem.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace etdmpc::solvers {

Problem::Problem(Vector lower, Vector upper, int num_inequalities, int num_equalities)
    : lower_(std::move(lower)),
      upper_(std::move(upper)),
      num_inequalities_(num_inequalities),
      num_equalities_(num_equalities) {
  if (lower_.size() == 0 || lower_.size() != upper_.size()) {
    throw std::invalid_argument("Problem: bounds must be non-empty and of equal size, got " +
                                std::to_string(lower_.size()) + " and " +
                                std::to_string(upper_.size()));
  }
  if (num_inequalities_ < 0 || num_equalities_ < 0) {
    throw std::invalid_argument("Problem: constraint counts must be >= 0");
  }
  for (Eigen::Index i = 0; i < lower_.size(); ++i) {
    if (!std::isfinite(lower_[i]) || !std::isfinite(upper_[i]) || lower_[i] > upper_[i]) {
      throw std::invalid_argument("Problem: bound " + std::to_string(i) +
                                  " must be finite with lower <= upper");
    }
  }
}

double Problem::cost_and_gradient(const ConstVectorRef&, VectorRef) const {
  throw std::logic_error("Problem '" + name() + "' has no gradient");
}

void Problem::inequalities(const ConstVectorRef&, VectorRef) const {}

void Problem::inequality_jacobian(const ConstVectorRef&, MatrixRef) const {
  throw std::logic_error("Problem '" + name() + "' has no inequality Jacobian");
}

void Problem::equalities(const ConstVectorRef&, VectorRef) const {}

void Problem::cost_batch(const ConstMatrixRef& points, VectorRef costs) const {
  for (Eigen::Index k = 0; k < points.cols(); ++k) costs[k] = cost(points.col(k));
}

void Problem::adopt_shape(const Problem& other) {
  // Eigen's assignment keeps the storage when the size is unchanged.
  lower_ = other.lower_;
  upper_ = other.upper_;
  num_inequalities_ = other.num_inequalities_;
  num_equalities_ = other.num_equalities_;
}

double Problem::max_violation(const ConstVectorRef& x) const {
  double violation = 0.0;
  if (num_inequalities_ > 0) {
    Vector c(num_inequalities_);
    inequalities(x, c);
    violation = std::max(violation, c.maxCoeff());
  }
  if (num_equalities_ > 0) {
    Vector d(num_equalities_);
    equalities(x, d);
    violation = std::max(violation, d.cwiseAbs().maxCoeff());
  }
  return violation;
}

}  // namespace etdmpc::solvers
