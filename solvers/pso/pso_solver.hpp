#pragma once
// The paper's constrained global-best particle swarm optimiser, Section II.C, (8)-(14):
//  - velocity update (12) with inertia w and cognitive/social weights c1, c2, r1, r2 ~ U(0,1)
//    drawn per particle and dimension;
//  - position update (13) (with the new velocity, as in the standard algorithm);
//  - position and velocity limits (11): la <= x <= lb, |v| <= |lb - la|;
//  - a particle violating an inequality constraint gets fitness +inf and zero velocity;
//  - equality constraints d(x) = 0 enter through the penalty (14): J' = J + zeta * sum |d_p(x)|.
// Deterministic for a seed. The swarm is evaluated through Problem::cost_batch.
//
// Where the paper is silent, our choices (see pso_solver.cpp for the reasons):
//  - initial positions uniform in the bounds, initial velocities zero; SolveRequest::starts
//    replace the first particles' positions (clipped into the bounds; starts beyond M ignored);
//  - iteration 1 evaluates the initial swarm, each later iteration moves then evaluates, so
//    NIT iterations cost exactly M * NIT evaluations;
//  - a position clipped by (11) also loses that velocity component (absorbing wall,
//    bound_handling "stop", the default; "reflect", "random" and "damped" are the alternatives
//    the PSO literature compares, see BoundHandling), and max_velocity scales the limit on |v|;
//  - among particles that are all infeasible (fitness +inf), pbest/gbest prefer the smaller
//    total inequality violation; with no feasible point at all the result is kInfeasible at the
//    least-violating position seen;
//  - Result::cost is the problem's J at the best point; the swarm ranks by J' of (14);
//    Budget::target_cost is compared with J';
//  - non-finite costs (NaN) rank as +inf.
//
// What every backend shares (solvers/evaluation_guard.hpp, solvers/solve_result.hpp): the swarm
// is evaluated through an EvaluationGuard, which counts, answers the evaluation and time budgets
// between iterations and times the solve; PSO keeps its own best (gbest), so the guard keeps
// none and looks at the constraints only when a trace is requested. gbest is the answer, judged
// by finish_result with solvers::kFeasibilityTolerance (PSO has no setting for it: its search
// stays strict): an equality violated by more than that (the penalty (14) does not enforce it)
// makes the result kInfeasible at the same x, a non-finite J kFailed; a kInfeasible result's
// cost is J(x).
#include <cstdint>
#include <memory>
#include <string>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "solvers/evaluation_guard.hpp"
#include "solvers/solver.hpp"

namespace etdmpc::solvers {

class Xoshiro256pp;

/// What a particle that leaves the box (11) does, from the PSO literature (Helwig, Branke and
/// Mostaghim, IEEE TEVC 2013), per coordinate that left it:
enum class BoundHandling {
  kStop,     ///< put on the bound, that velocity component zeroed (the paper's (11); default)
  kReflect,  ///< mirrored into the box at the bound, that velocity component reversed
  kRandom,   ///< that coordinate re-drawn uniformly in [la, lb], the velocity kept
  kDamped,   ///< mirrored as kReflect, the velocity component reversed and scaled by U(0, 1)
};
/// "stop" / "reflect" / "random" / "damped".
std::string to_string(BoundHandling handling);

struct PsoSettings {
  int particles = 40;       ///< swarm size M
  int iterations = 100;     ///< NIT; each iteration evaluates the whole swarm once
  double inertia = 0.7298;  ///< w (Clerc's constriction value)
  /// If >= 0: w goes linearly from `inertia` at the first velocity update to this at the last
  /// (update NIT - 1, NIT capped by budget.max_iterations); if < 0 (the default): w is constant.
  double inertia_end = -1.0;
  double cognitive = 1.49618;     ///< c1
  double social = 1.49618;        ///< c2
  double equality_penalty = 1e3;  ///< zeta in (14), one weight for every equality constraint
  BoundHandling bound_handling = BoundHandling::kStop;
  /// |v_i| <= max_velocity * (lb_i - la_i): 1 is (11); smaller values clamp velocities as pagmo's
  /// PSO does (its default 0.5).
  double max_velocity = 1.0;
  /// Extra limits; NIT still applies. JSON "budget": {"evaluations": max_evaluations (0 or
  /// >= particles), "seconds": max_seconds, "target": target_cost, "iterations": max_iterations
  /// (caps NIT when > 0)}. Absent or 0 means no limit of that kind.
  Budget budget;

  /// Empty when valid; otherwise a message naming the bad field and what is expected.
  std::string validation_error() const;
  static PsoSettings from_json(const nlohmann::json& spec, const std::string& path);
  nlohmann::json to_json() const;
};

/// solve() reuses a workspace held in the object: one PsoSolver per thread (the closed loop makes
/// one per agent); two concurrent solve() calls on the same object race.
class PsoSolver final : public Solver {
 public:
  /// Throws std::invalid_argument when settings.validation_error() is not empty.
  explicit PsoSolver(PsoSettings settings);

  Result solve(const Problem& problem, const SolveRequest& request) override;
  std::string name() const override { return "pso"; }
  nlohmann::json settings() const override { return settings_.to_json(); }
  /// Scales NIT (so M * NIT evaluations), and the budget's limits as every backend does.
  nlohmann::json settings_with_budget_scaled(double factor) const override;
  const PsoSettings& pso_settings() const { return settings_; }

 private:
  /// Swarm workspace (structure of arrays, one column per particle), reused across solves of
  /// the same dimension and swarm size so that a solve allocates nothing after the first except
  /// its Result.
  struct Swarm {
    Eigen::MatrixXd position;       ///< x^(j)(m), n x M
    Eigen::MatrixXd velocity;       ///< v^(j)(m), n x M
    Eigen::MatrixXd best_position;  ///< pbest(m), n x M
    Eigen::VectorXd raw_cost;       ///< J(x^(j)(m)) as returned by Problem::cost_batch
    Eigen::VectorXd fitness;        ///< J' of (14), or +inf for an inequality violation
    Eigen::VectorXd violation;      ///< sum of max(0, c_i(x)) (+inf if some c_i is NaN)
    Eigen::VectorXd best_fitness, best_cost, best_violation;  ///< the same at pbest(m)
    /// The random factors of (12), n x M; only the bound handlings other than kStop keep them.
    Eigen::MatrixXd r1, r2;
    /// la, lb and the velocity limit max_velocity (lb - la) of (11), n x M.
    Eigen::MatrixXd lower_box, upper_box, span_box;
    Eigen::VectorXd inequality;  ///< scratch c(x), num_inequalities()
    Eigen::VectorXd equality;    ///< scratch d(x), num_equalities()
  };
  /// Sizes the workspace (a no-op when the sizes did not change).
  void prepare(const Problem& problem);
  /// Evaluates the whole swarm at its current positions: fitness, violation, and zero velocity
  /// for inequality-violating particles.
  void evaluate(const Problem& problem);
  /// One move of the swarm, (12) then (11) and (13), with w the iteration's inertia: with the
  /// absorbing wall (kStop) in one pass that draws r1 and r2 as it goes (r1 and r2 unused) ...
  void move_with_stop(double w, double c1, double c2, Eigen::Index global, Xoshiro256pp& rng);
  /// ... and with the other bound handlings, which draw after the move.
  void move_then_leave_the_walls(double w, double c1, double c2, Eigen::Index global,
                                 Xoshiro256pp& rng);
  /// Bound handling other than kStop, for every coordinate that left the box after a move.
  void leave_the_walls(Xoshiro256pp& rng);

  PsoSettings settings_;
  Swarm swarm_;
  EvaluationGuard guard_;  ///< counts, the evaluation and time budgets, the clock, the verdict
};

/// Registry factory: reads {"backend":"pso", "particles":..., "iterations":..., "inertia":...,
/// "inertia_end":..., "cognitive":..., "social":..., "equality_penalty":..., "bound_handling":
/// "stop" | "reflect" | "random" | "damped", "max_velocity":...,
/// "budget":{"evaluations":..., "seconds":..., "target":..., "iterations":...}}. Unknown fields and
/// bad values throw InputError naming the field's path, e.g. "solver.particles".
std::unique_ptr<Solver> make_pso_solver(const nlohmann::json& spec, const std::string& path);

}  // namespace etdmpc::solvers
