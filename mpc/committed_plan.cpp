#include "mpc/committed_plan.hpp"

#include <algorithm>
#include <stdexcept>
#include <utility>

namespace etdmpc::mpc {

namespace {

Eigen::VectorXd tail(const Eigen::VectorXd& v, Eigen::Index fixed) {
  return v.tail(v.size() - fixed);
}

}  // namespace

CommittedPrefixProblem::CommittedPrefixProblem(const solvers::Problem& full, Eigen::VectorXd prefix)
    : solvers::Problem(
          // The bounds of the free variables (the constructor checks the sizes below first).
          tail(full.lower(), std::min<Eigen::Index>(prefix.size(), full.dimension() - 1)),
          tail(full.upper(), std::min<Eigen::Index>(prefix.size(), full.dimension() - 1)),
          full.num_inequalities(), full.num_equalities()),
      full_(full),
      prefix_(std::move(prefix)) {
  if (prefix_.size() == 0 || prefix_.size() >= full_.dimension()) {
    throw std::invalid_argument(
        "CommittedPrefixProblem: the prefix must fix some variables and "
        "leave some free");
  }
}

Eigen::VectorXd CommittedPrefixProblem::expand(const ConstVectorRef& free) const {
  Eigen::VectorXd x(full_.dimension());
  x.head(prefix_.size()) = prefix_;
  x.tail(free.size()) = free;
  return x;
}

double CommittedPrefixProblem::cost(const ConstVectorRef& x) const { return full_.cost(expand(x)); }

void CommittedPrefixProblem::cost_batch(const ConstMatrixRef& points, VectorRef costs) const {
  Eigen::MatrixXd full_points(full_.dimension(), points.cols());
  full_points.topRows(prefix_.size()).colwise() = prefix_;
  full_points.bottomRows(points.rows()) = points;
  full_.cost_batch(full_points, costs);
}

double CommittedPrefixProblem::cost_and_gradient(const ConstVectorRef& x,
                                                 VectorRef gradient) const {
  Eigen::VectorXd full_gradient(full_.dimension());
  const double f = full_.cost_and_gradient(expand(x), full_gradient);
  gradient = full_gradient.tail(x.size());
  return f;
}

void CommittedPrefixProblem::inequalities(const ConstVectorRef& x, VectorRef c) const {
  full_.inequalities(expand(x), c);
}

void CommittedPrefixProblem::inequality_jacobian(const ConstVectorRef& x,
                                                 MatrixRef jacobian) const {
  Eigen::MatrixXd full_jacobian(full_.num_inequalities(), full_.dimension());
  full_.inequality_jacobian(expand(x), full_jacobian);
  jacobian = full_jacobian.rightCols(x.size());
}

void CommittedPrefixProblem::equalities(const ConstVectorRef& x, VectorRef d) const {
  full_.equalities(expand(x), d);
}

}  // namespace etdmpc::mpc
