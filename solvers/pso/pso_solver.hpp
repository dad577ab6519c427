#pragma once
// The paper's constrained global-best particle swarm optimiser, Section II.C, (8)-(14):
//  - velocity update (12) with inertia w and cognitive/social weights c1, c2, r1, r2 ~ U(0,1)
//    drawn per particle and dimension;
//  - position update (13) (with the new velocity, as in the standard algorithm);
//  - position and velocity limits (11): la <= x <= lb, |v| <= |lb - la|;
//  - a particle violating an inequality constraint gets fitness +inf and zero velocity;
//  - equality constraints d(x) = 0 enter through the penalty (14): J' = J + zeta * sum |d_p(x)|.
// Deterministic for a seed. The swarm is evaluated through Problem::cost_batch.
#include <cstdint>
#include <memory>
#include <string>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "solvers/solver.hpp"

namespace etdmpc::solvers {

struct PsoSettings {
  int particles = 40;           ///< swarm size M
  int iterations = 100;         ///< NIT; each iteration evaluates the whole swarm once
  double inertia = 0.7298;      ///< w (Clerc's constriction value)
  double inertia_end = -1.0;    ///< if >= 0: w decreases linearly from `inertia` to this
  double cognitive = 1.49618;   ///< c1
  double social = 1.49618;      ///< c2
  double equality_penalty = 1e3;  ///< zeta in (14), one weight for every equality constraint
  Budget budget;                ///< extra limits (evaluations, seconds, target); NIT still applies

  /// Empty when valid; otherwise a message naming the bad field and what is expected.
  std::string validation_error() const;
  static PsoSettings from_json(const nlohmann::json& spec, const std::string& path);
  nlohmann::json to_json() const;
};

class PsoSolver final : public Solver {
 public:
  /// Throws std::invalid_argument when settings.validation_error() is not empty.
  explicit PsoSolver(PsoSettings settings);

  Result solve(const Problem& problem, const SolveRequest& request) override;
  std::string name() const override { return "pso"; }
  nlohmann::json settings() const override { return settings_.to_json(); }
  const PsoSettings& pso_settings() const { return settings_; }

 private:
  /// Swarm workspace (structure of arrays, one column per particle), reused across solves of
  /// the same dimension so that a solve allocates nothing after the first.
  struct Swarm {
    Eigen::MatrixXd position, velocity, best_position, violations, equalities;
    Eigen::VectorXd fitness, best_fitness, raw_cost;
  };
  PsoSettings settings_;
  Swarm swarm_;
};

/// Registry factory: reads {"backend":"pso", "particles":..., "iterations":..., "inertia":...,
/// "inertia_end":..., "cognitive":..., "social":..., "equality_penalty":...,
/// "budget":{"evaluations":..., "seconds":..., "target":...}}.
std::unique_ptr<Solver> make_pso_solver(const nlohmann::json& spec, const std::string& path);

}  // namespace etdmpc::solvers
