#pragma once
// The Ipopt backend: a local interior-point method (Ipopt 3.11, MUMPS) on a solvers::Problem.
//
// JSON spec (every field optional; defaults shown):
//   {"backend": "ipopt",
//    "hessian": "limited-memory",      // the only choice: L-BFGS (Ipopt's hessian_approximation)
//    "tol": 1e-8,                      // Ipopt's tol (> 0)
//    "acceptable_tol": 1e-6,           // Ipopt's acceptable_tol (> 0)
//    "constr_viol_tol": 1e-8,          // Ipopt's constr_viol_tol (> 0)
//    "feasibility_tolerance": 1e-6,    // our kInfeasible test on max_violation(x) (>= 0;
//                                      // default solvers::kFeasibilityTolerance)
//    "mu_strategy": "adaptive",        // "adaptive" or "monotone"
//    "linear_solver": "mumps",         // the only one this Ipopt build has
//    "warm_start_multipliers": false,  // reuse the previous solve's multipliers (see below)
//    "limited_memory_max_history": 50, // L-BFGS pairs kept, 1..1000 (Ipopt's default: 6)
//    "limited_memory_aug_solver": "extended",  // or "sherman-morrison" (Ipopt's default)
//    "dual_inf_tol": 1,                // Ipopt's dual_inf_tol (> 0, absolute, unscaled)
//    "obj_scaling_factor": 1,          // Ipopt's obj_scaling_factor (> 0)
//    "nlp_scaling_method": "gradient-based",  // or "none"
//    "bound_push": 0.01, "bound_frac": 0.01,  // Ipopt's start pushes into the box, (0, 0.5]
//    "mu_init": 0.1,                   // Ipopt's first barrier parameter (> 0)
//    "print_level": 0,                 // 0..12; > 0: Ipopt's output (5: its iteration table)
//                                      // on stderr, never stdout
//    "budget": {"evaluations": 4000, "seconds": 0, "iterations": 0, "target": none}}
// Unknown fields, wrong types and impossible values throw InputError naming the field
// (e.g. "solver.tol"). "hessian": "exact" is refused: the Problem interface has no second
// derivatives.
//
// How the problem is given to Ipopt:
//  - bounds as Ipopt's variable bounds; c(x) <= 0 as g in [-inf, 0], d(x) = 0 as g in [0, 0];
//  - the gradient and the Jacobians come from solvers/derivatives.hpp (the problem's exact ones
//    when it has them, forward differences otherwise); the Jacobian is dense (every entry a
//    nonzero), which is fine for a few hundred variables;
//  - bound_relax_factor 0 and honor_original_bounds yes: every point Ipopt evaluates and
//    returns is inside the bounds (Result::x is clipped anyway); acceptable_constr_viol_tol is
//    feasibility_tolerance, so an "acceptable" point is never one we would call infeasible.
//
// Where our defaults differ from Ipopt's, and why (docs/backends.md has the measurements):
//  - limited_memory_max_history 50, not 6: the problems here are small (16 variables) and
//    ill-conditioned; with 6 pairs Ipopt's line search stalls on the steady-formation FHOCPs
//    (hundreds of iterations, then Restoration_Failed), with 50 a solve keeps every pair it makes
//    (20-40 iterations) and converges;
//  - limited_memory_aug_solver "extended": the quasi-Newton update goes into the one factorised
//    system instead of 2 extra solves per pair; the iterates are the same and, with MUMPS's fixed
//    cost per call, each iteration is 2-3 times cheaper;
//  - mu_strategy "adaptive", not "monotone": on the library 89 % of solves succeed against 86 %.
// The other exposed options keep Ipopt's defaults: its options for scaling (obj_scaling_factor,
// nlp_scaling_method), the absolute dual_inf_tol, and those of the starting point and barrier
// (bound_push, bound_frac, mu_init); none of them helped here (docs/backends.md).
//
// Where Ipopt (or the brief) is silent, our choices:
//  - start: SolveRequest::starts[0] clipped into the bounds, else the box centre;
//  - options are set once, in the constructor; sb yes and no console journal at all, so nothing
//    is ever printed on stdout (Ipopt's error lines are captured into Result::message; with
//    print_level > 0 a journal at that level writes to stderr);
//    IpoptApplication::Initialize("") skips reading an ipopt.opt from the working directory;
//  - evaluations: the callbacks evaluate the problem through an EvaluationGuard
//    (solvers/evaluation_guard.hpp): each call of Problem::cost() or
//    Problem::cost_and_gradient() counts 1, and nothing else does (constraint evaluations are
//    not cost evaluations). Points are cached, so Ipopt asking f and grad f at the same x costs 1
//    for a problem with an exact gradient (cost_and_gradient() at the first request) and 1 + n
//    for one without (f, then n forward steps of derivatives.hpp's difference_step reusing that
//    f). Result::cost is the cost the returned point was evaluated at (Ipopt's final point is
//    almost always among the last 8 evaluated); only otherwise is it computed once more after the
//    solve, not counted;
//  - budget: the guard refuses an evaluation that would exceed budget.evaluations, and every
//    evaluation once the time is spent or a feasible point (violation <= feasibility_tolerance)
//    reached f <= budget.target (the callback returns false, Ipopt backtracks); between
//    iterations the solve stops on a stop so recorded, when the next iteration's minimum cost
//    (1, or n + 1 without a gradient) would not fit, or when budget.seconds is spent. Those are
//    wall seconds: they are not passed as Ipopt's max_cpu_time, which 3.11 measures as the CPU
//    time of the whole process (getrusage), inflated by any other busy thread.
//    budget.iterations is Ipopt's max_iter (0: Ipopt's default 3000);
//  - Result::iterations: Ipopt's iteration counter at the last iteration (0 = start point);
//  - Result::x (solvers/solve_result.hpp): Ipopt's final point when Ipopt converged by itself
//    and the point is usable (feasible within feasibility_tolerance, finite cost): a converged
//    KKT point is never swapped for a point that is better only inside the tolerances.
//    Otherwise (budget stops, failures, an unusable final point) the better of the final point
//    and the best feasible point the guard saw, with "; x is the best feasible point evaluated"
//    when it is the latter;
//  - status: Solve_Succeeded and Solved_To_Acceptable_Level => kConverged;
//    Search_Direction_Becomes_Too_Small and Feasible_Point_Found => kConverged when the point is
//    feasible (Ipopt can make no more progress from it), else kInfeasible by the rule below
//    (not kFailed: the contract defines kInfeasible by the final point's violation);
//    Maximum_Iterations_Exceeded =>
//    kMaxIterations; Maximum_CpuTime_Exceeded => kMaxTime; User_Requested_Stop => whichever of
//    our checks stopped it; Infeasible_Problem_Detected => kInfeasible; every other status
//    (Diverging_Iterates, Restoration_Failed, Error_In_Step_Computation,
//    Not_Enough_Degrees_Of_Freedom, Invalid_Problem_Definition, Invalid_Option,
//    Invalid_Number_Detected, Unrecoverable_Exception, NonIpopt_Exception_Thrown,
//    Insufficient_Memory, Internal_Error) => kFailed. Then any usable status whose point
//    violates the constraints by more than feasibility_tolerance becomes kInfeasible, and one with
//    a non-finite cost kFailed. The message names Ipopt's status ("Ipopt: Solve_Succeeded (Optimal
//    Solution Found); 22 iterations, 30 evaluations");
//  - an exception thrown by the problem inside a callback is caught there (the callback returns
//    false, and no callback calls the problem again), the solve stops at the next iteration,
//    and the result is kFailed with the exception's message; a non-finite cost or gradient is
//    reported to Ipopt as an evaluation error (it backtracks);
//  - warm_start_multipliers: when true and the previous solve on this object had the same
//    numbers of variables and constraints and ended with usable multipliers, this solve starts
//    from them (warm_start_init_point yes); otherwise it starts cold;
//  - thread safety: Ipopt 3.11's MUMPS interface is not thread-safe (MUMPS keeps global state),
//    so every solve() holds one process-wide mutex while Ipopt runs: IpoptSolver objects in
//    different threads solve one at a time (without the lock two threads abort inside
//    dmumps_load.F; IpoptSolver.SolversInTwoThreadsMatchSequentialResults checks it);
//  - the seed is not used: Ipopt is deterministic (same problem and start => same Result).
#include <cstdint>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "solvers/solver.hpp"

namespace etdmpc::solvers {

struct IpoptSettings {
  std::string hessian = "limited-memory";
  double tol = 1e-8;
  double acceptable_tol = 1e-6;
  double constr_viol_tol = 1e-8;
  double feasibility_tolerance = kFeasibilityTolerance;
  std::string mu_strategy = "adaptive";
  std::string linear_solver = "mumps";
  bool warm_start_multipliers = false;
  /// Ipopt's limited_memory_max_history: the L-BFGS pairs kept (Ipopt's own default is 6).
  std::int64_t limited_memory_max_history = 50;
  /// Ipopt's limited_memory_aug_solver: "extended" (the update inside the factorised system,
  /// one factorisation per iteration) or "sherman-morrison" (Ipopt's default: 2 solves per pair).
  std::string limited_memory_aug_solver = "extended";
  /// Ipopt's dual_inf_tol: the absolute bound on the unscaled dual infeasibility (> 0).
  double dual_inf_tol = 1.0;
  /// Ipopt's obj_scaling_factor: f is multiplied by it before Ipopt's own scaling (> 0).
  double obj_scaling_factor = 1.0;
  /// Ipopt's nlp_scaling_method: "gradient-based" or "none".
  std::string nlp_scaling_method = "gradient-based";
  /// Ipopt's bound_push and bound_frac: how far into the box the start is moved, (0, 0.5].
  double bound_push = 1e-2;
  double bound_frac = 1e-2;
  /// Ipopt's mu_init: the first barrier parameter (> 0).
  double mu_init = 0.1;
  /// Ipopt's print_level 0..12; above 0 its iteration output goes to stderr.
  std::int64_t print_level = 0;
  /// JSON "budget" (solvers/solver_spec.hpp); the default is 4000 evaluations, like PSO's.
  Budget budget = default_budget();

  static Budget default_budget() {
    Budget b;
    b.max_evaluations = 4000;
    return b;
  }
  /// Empty when valid; otherwise a message naming the bad field and what is expected.
  std::string validation_error() const;
  static IpoptSettings from_json(const nlohmann::json& spec, const std::string& path);
  /// Fully resolved, "backend" first.
  nlohmann::json to_json() const;
};

/// One IpoptApplication per object, created and configured in the constructor and reused by
/// every solve(); one object is used by one thread at a time.
class IpoptSolver final : public Solver {
 public:
  /// Throws std::invalid_argument when settings.validation_error() is not empty or Ipopt
  /// refuses an option.
  explicit IpoptSolver(IpoptSettings settings);
  ~IpoptSolver() override;
  IpoptSolver(const IpoptSolver&) = delete;
  IpoptSolver& operator=(const IpoptSolver&) = delete;

  Result solve(const Problem& problem, const SolveRequest& request) override;
  std::string name() const override { return "ipopt"; }
  nlohmann::json settings() const override { return settings_.to_json(); }
  const IpoptSettings& ipopt_settings() const { return settings_; }

 private:
  struct Impl;  // the Ipopt objects, kept out of this header
  IpoptSettings settings_;
  std::unique_ptr<Impl> impl_;
};

/// Registry factory for {"backend":"ipopt", ...}; see the spec above.
std::unique_ptr<Solver> make_ipopt_solver(const nlohmann::json& spec, const std::string& path);

}  // namespace etdmpc::solvers
