#pragma once
// Delay compensation by commitment (docs/network.md, "Riding out late messages"). Under a delay of
// d periods, what a neighbour knows of UAV j at t_c is j's state and plan as of t_{c-1-d}, rolled
// forward along that plan. If j re-solves in between and flies its new plan at once, the
// neighbour's estimate is wrong from the first re-solve on, by as much as the two plans part over
// d + 1 periods; with every UAV re-solving against such estimates the formation oscillates (at 2
// periods on the paper's Examples 1-2, time-triggered and event-triggered alike).
//
// Commitment, a standard remedy: a UAV that re-solves at t_k keeps the first F intervals of the
// plan it holds (the controls its neighbours may still be flying it by) and optimises only what
// comes after, [t_k + F delta, t_k + Tp). With F = d every plan a UAV held over the last d + 1
// periods agrees with the one it flies on each period, so a neighbour's estimate of its state at
// t_c is exact (on the model's plant, with every message arriving), at the price of reacting d
// periods later. Relayed information, h (d + 1) periods old at h hops, stays inexact. Measured on
// Examples 1-2 it makes the formations worse, not better (docs/network.md): the lag costs more
// than the exact neighbour estimates gain. It is offered for study (network.commit_periods, off
// by default); the delay compensation that holds them is delay_compensation.hpp's.
#include <Eigen/Core>

#include "problems/scenario.hpp"
#include "solvers/problem.hpp"

namespace etdmpc::mpc {

/// F, the intervals a re-solve keeps of the held plan: network.commit_periods (0: none, the
/// paper's scheme; closed_loop_options checks F < K).
inline int committed_periods(const problems::Scenario& scenario) {
  return scenario.network.commit_periods;
}

/// `full` with its first `prefix.size()` variables fixed to `prefix`: the same cost, gradient
/// (of the free variables), constraints and bounds over the variables that are left. The prefix's
/// constraint rows stay (constant: the held plan's, feasible when it was made).
class CommittedPrefixProblem final : public solvers::Problem {
 public:
  /// Throws std::invalid_argument unless 0 < prefix.size() < full.dimension().
  CommittedPrefixProblem(const solvers::Problem& full, Eigen::VectorXd prefix);

  /// The full problem's variables: the prefix, then `free`.
  Eigen::VectorXd expand(const ConstVectorRef& free) const;

  double cost(const ConstVectorRef& x) const override;
  void cost_batch(const ConstMatrixRef& points, VectorRef costs) const override;
  bool has_gradient() const override { return full_.has_gradient(); }
  double cost_and_gradient(const ConstVectorRef& x, VectorRef gradient) const override;
  void inequalities(const ConstVectorRef& x, VectorRef c) const override;
  bool has_inequality_jacobian() const override { return full_.has_inequality_jacobian(); }
  void inequality_jacobian(const ConstVectorRef& x, MatrixRef jacobian) const override;
  void equalities(const ConstVectorRef& x, VectorRef d) const override;
  std::string name() const override { return full_.name() + "-committed"; }

 private:
  const solvers::Problem& full_;
  Eigen::VectorXd prefix_;
};

}  // namespace etdmpc::mpc
