#pragma once
// Independent, literal evaluations of the paper's costs for the FHOCP tests: every node state
// comes from propagate() afresh (not the rollout's recurrences), and the running costs are
// written exactly as (16) and (21) print them.
#include <random>
#include <vector>

#include <Eigen/Core>

#include "problems/unicycle.hpp"
#include "solvers/problem.hpp"

namespace etdmpc::problems::testing {

/// Node states 0..K*s of a plan, each propagated from its interval's start.
inline std::vector<UnicycleState<double>> literal_nodes(const UnicycleState<double>& z0,
                                                        const Eigen::VectorXd& controls,
                                                        int intervals, double delta, int substeps) {
  std::vector<UnicycleState<double>> nodes{z0};
  UnicycleState<double> start = z0;
  const double h = delta / substeps;
  for (int k = 0; k < intervals; ++k) {
    const UnicycleControl<double> u{controls[2 * k], controls[2 * k + 1]};
    for (int j = 1; j <= substeps; ++j) nodes.push_back(propagate(start, u, j * h));
    start = propagate(start, u, delta);
  }
  return nodes;
}

inline Eigen::Vector2d position(const UnicycleState<double>& z) { return {z.px, z.py}; }

/// K interleaved controls (a, omega), each uniform within +-its limit.
inline Eigen::VectorXd random_plan(int intervals, const UnicycleLimits& limits,
                                   std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::VectorXd x(2 * intervals);
  for (int k = 0; k < intervals; ++k) {
    x[2 * k] = u(rng) * limits.a_max;
    x[2 * k + 1] = u(rng) * limits.omega_max;
  }
  return x;
}

/// Central differences of the cost with a step relative to each coordinate's range.
inline Eigen::VectorXd central_difference_gradient(const solvers::Problem& p,
                                                   const Eigen::VectorXd& x) {
  Eigen::VectorXd g(x.size());
  for (int i = 0; i < x.size(); ++i) {
    const double h = 1e-6 * (p.upper()[i] - p.lower()[i]);
    Eigen::VectorXd xp = x, xm = x;
    xp[i] += h;
    xm[i] -= h;
    g[i] = (p.cost(xp) - p.cost(xm)) / (2 * h);
  }
  return g;
}

/// A point uniform within the problem's bounds.
inline Eigen::VectorXd random_point(const solvers::Problem& p, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Eigen::VectorXd x(p.dimension());
  for (int i = 0; i < x.size(); ++i) x[i] = p.lower()[i] + u(rng) * (p.upper()[i] - p.lower()[i]);
  return x;
}

/// Central differences of the inequality constraints, steps as central_difference_gradient's.
inline Eigen::MatrixXd central_difference_jacobian(const solvers::Problem& p,
                                                   const Eigen::VectorXd& x) {
  Eigen::MatrixXd j(p.num_inequalities(), x.size());
  Eigen::VectorXd cp(p.num_inequalities()), cm(p.num_inequalities());
  for (int i = 0; i < x.size(); ++i) {
    const double h = 1e-6 * (p.upper()[i] - p.lower()[i]);
    Eigen::VectorXd xp = x, xm = x;
    xp[i] += h;
    xm[i] -= h;
    p.inequalities(xp, cp);
    p.inequalities(xm, cm);
    j.col(i) = (cp - cm) / (2 * h);
  }
  return j;
}

/// Trapezoid weight of node n of `nodes` with step h.
inline double trapezoid(int n, int nodes, double h) {
  return (n == 0 || n == nodes - 1) ? h / 2 : h;
}

}  // namespace etdmpc::problems::testing
