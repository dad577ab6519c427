#pragma once
// First derivatives for gradient-based backends: the problem's exact ones when it has them,
// otherwise forward differences that never step outside the bounds. Backends call these
// instead of Problem::cost_and_gradient so that every problem can be given to every backend;
// the returned evaluation counts keep the budgets honest (a difference gradient costs n + 1
// cost evaluations, an exact one costs 1).
#include <cstdint>

#include <Eigen/Core>

#include "solvers/problem.hpp"

namespace etdmpc::solvers {

struct CostAndGradient {
  double cost = 0.0;
  std::int64_t evaluations = 0;  ///< cost evaluations spent (1 if exact, n + 1 otherwise)
};

/// f(x) and its gradient into `gradient` (size n). Allocates nothing.
CostAndGradient cost_and_gradient(const Problem& problem, const Problem::ConstVectorRef& x,
                                  Problem::VectorRef gradient);

/// The Jacobian of c (num_inequalities x n) into `jacobian`: exact when the problem has it,
/// otherwise forward differences. `c_at_x` must hold c(x); `scratch` is num_inequalities long.
void inequality_jacobian(const Problem& problem, const Problem::ConstVectorRef& x,
                         const Problem::ConstVectorRef& c_at_x, Problem::MatrixRef jacobian,
                         Problem::VectorRef scratch);

/// The Jacobian of d (num_equalities x n) by forward differences (the interface has no exact
/// one). `d_at_x` must hold d(x); `scratch` is num_equalities long.
void equality_jacobian(const Problem& problem, const Problem::ConstVectorRef& x,
                       const Problem::ConstVectorRef& d_at_x, Problem::MatrixRef jacobian,
                       Problem::VectorRef scratch);

/// The forward-difference step for coordinate value xi in [lower, upper]: sqrt(eps) max(1, |xi|),
/// negated when a forward step would leave the box.
double difference_step(double xi, double lower, double upper);

}  // namespace etdmpc::solvers
