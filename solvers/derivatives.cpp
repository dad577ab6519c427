#include "solvers/derivatives.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace etdmpc::solvers {
namespace {

// x is read-only, so differences perturb a per-thread copy one coordinate at a time (restored
// exactly after each); the copy's storage is kept, so nothing is allocated after the first call.
Eigen::VectorXd& perturbation_buffer(const Problem::ConstVectorRef& x) {
  thread_local Eigen::VectorXd buffer;
  if (buffer.size() != x.size()) buffer.resize(x.size());
  buffer = x;
  return buffer;
}

template <typename Evaluate>
void forward_difference_jacobian(const Problem& problem, const Problem::ConstVectorRef& x,
                                 const Problem::ConstVectorRef& at_x, Problem::MatrixRef jacobian,
                                 Problem::VectorRef scratch, Evaluate&& evaluate) {
  Eigen::VectorXd& xp = perturbation_buffer(x);
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    const double h = difference_step(x[i], problem.lower()[i], problem.upper()[i]);
    xp[i] = x[i] + h;
    const double actual = xp[i] - x[i];  // the step as represented
    evaluate(xp, scratch);
    jacobian.col(i) = (scratch - at_x) / actual;
    xp[i] = x[i];
  }
}

}  // namespace

double difference_step(double xi, double lower, double upper) {
  const double h = std::sqrt(std::numeric_limits<double>::epsilon()) * std::max(1.0, std::abs(xi));
  return (xi + h > upper && xi - h >= lower) ? -h : h;
}

CostAndGradient cost_and_gradient(const Problem& problem, const Problem::ConstVectorRef& x,
                                  Problem::VectorRef gradient) {
  if (problem.has_gradient()) return {problem.cost_and_gradient(x, gradient), 1};
  const double f = problem.cost(x);
  Eigen::VectorXd& xp = perturbation_buffer(x);
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    const double h = difference_step(x[i], problem.lower()[i], problem.upper()[i]);
    xp[i] = x[i] + h;
    gradient[i] = (problem.cost(xp) - f) / (xp[i] - x[i]);
    xp[i] = x[i];
  }
  return {f, 1 + x.size()};
}

void inequality_jacobian(const Problem& problem, const Problem::ConstVectorRef& x,
                         const Problem::ConstVectorRef& c_at_x, Problem::MatrixRef jacobian,
                         Problem::VectorRef scratch) {
  if (problem.has_inequality_jacobian()) {
    problem.inequality_jacobian(x, jacobian);
    return;
  }
  forward_difference_jacobian(
      problem, x, c_at_x, jacobian, scratch,
      [&](const Eigen::VectorXd& xp, Problem::VectorRef out) { problem.inequalities(xp, out); });
}

void equality_jacobian(const Problem& problem, const Problem::ConstVectorRef& x,
                       const Problem::ConstVectorRef& d_at_x, Problem::MatrixRef jacobian,
                       Problem::VectorRef scratch) {
  forward_difference_jacobian(
      problem, x, d_at_x, jacobian, scratch,
      [&](const Eigen::VectorXd& xp, Problem::VectorRef out) { problem.equalities(xp, out); });
}

}  // namespace etdmpc::solvers
