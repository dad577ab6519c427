#pragma once
// The NLopt backend: any NLopt 2.7 algorithm on a solvers::Problem, through NLopt's C API.
//
// JSON spec (every field optional; the defaults are shown):
//   {"backend": "nlopt",
//    "algorithm": "LD_LBFGS",        // any NLopt algorithm name (list below)
//    "local_algorithm": "LD_LBFGS",  // subsidiary optimiser of AUGLAG*, *MLSL* (an LN_/LD_ one)
//    "constraint_handling": "auto",  // "auto" | "native" | "auglag" (see below)
//    "ftol_rel": 1e-12, "ftol_abs": 0, "xtol_rel": 1e-10, "xtol_abs": 0,  // >= 0; 0 = off
//    "initial_step": 0,              // >= 0; 0 = NLopt's own (derivative-free algorithms);
//                                    // per variable at most its bound range
//    "population": 0,                // >= 0; 0 = NLopt's own (ISRES, CRS2, MLSL, ESCH)
//    "feasibility_tolerance": 1e-6,  // > 0 (see below)
//    "project_start": true,          // an infeasible start is moved onto the linearised
//                                    // constraints first, SLSQP's off the bounds (below)
//    "objective_scaling": "auto",    // "gradient-based" | "none"; auto: gradient-based for
//                                    // LD_SLSQP only (below)
//    "budget": {"evaluations": 4000, "seconds": 0, "target": none, "iterations": 0}}
// Unknown fields, wrong types and impossible values throw InputError naming the field, e.g.
// "solver.algorithm: unknown NLopt algorithm "LD_LBFS"; did you mean "LD_LBFGS"?".
//
// Algorithm names are NLopt's own (nlopt_algorithm_to_string), e.g. GN_DIRECT, GN_DIRECT_L,
// GN_DIRECT_L_RAND, GN_ORIG_DIRECT, GN_ORIG_DIRECT_L, GN_CRS2_LM, GN_ISRES, GN_ESCH, GN_AGS,
// GD_STOGO, GN_MLSL(_LDS), GD_MLSL(_LDS), G_MLSL(_LDS), LN_COBYLA, LN_BOBYQA, LN_NEWUOA(_BOUND),
// LN_PRAXIS, LN_NELDERMEAD, LN_SBPLX, LD_LBFGS, LD_MMA, LD_CCSAQ, LD_SLSQP, LD_VAR1, LD_VAR2,
// LD_TNEWTON(_PRECOND)(_RESTART), AUGLAG, AUGLAG_EQ, LN_AUGLAG(_EQ), LD_AUGLAG(_EQ). Matching is
// exact (upper case); an "NLOPT_" prefix is accepted and dropped (settings() writes the name
// without it). GN_AGS, GD_STOGO and GD_STOGO_RAND live in NLopt's C++ part: when the linked
// library lacks them (Debian's plain libnlopt does) the spec is refused with an InputError.
//
// Choices where NLopt is silent or where our interface differs:
//  - Start: SolveRequest::starts[0] clipped into the bounds, else the centre of the box (NLopt's
//    global algorithms ignore it or use it as one sample). Bounds are always set. With
//    project_start (the default), a start that violates the constraints by more than
//    feasibility_tolerance is first moved onto their linearisation (project_start() in
//    solvers/start_projection.hpp: constraint values and Jacobians only, no cost evaluation), and
//    Result::message ends with "; start projected (violation 1.75 -> 0, 1 step)". For LD_SLSQP
//    the start is also put 1e-6 of each variable's range inside the box: NLopt's SLSQP does not
//    move from a start with a coordinate exactly on a bound (it ends after one call with
//    FTOL_REACHED, XTOL_REACHED or ROUNDOFF_LIMITED at the start, calling that converged), and a
//    closed loop's shifted plan often has saturated controls. Without project_start LD_SLSQP
//    also stops after one call at an infeasible start (ROUNDOFF_LIMITED, infeasible).
//  - objective_scaling "gradient-based": NLopt minimises s f with s = min(1, 100 /
//    max_i |df/dx_i(start)|), Ipopt's gradient-based rule (nlp_scaling_max_gradient 100); the
//    gradient at the start costs one evaluation, ftol_abs and the target are scaled with it, and
//    Result::message ends with "; objective scaled by 0.000543". LD_SLSQP's first quasi-Newton
//    step takes the identity for the Hessian, so on the FHOCPs (costs near 1e6, gradients near
//    1e5) it asks for a step of 1e5 and its line search ends at the start after one call,
//    reported as FTOL_REACHED; scaled, it converges. "auto" applies it to LD_SLSQP only: the
//    other algorithms are invariant to the scale of f or were measured unaffected.
//  - Gradients: an algorithm that asks for one (LD_*, GD_*, or a subsidiary that does) gets it
//    from solvers/derivatives.hpp: exact when problem.has_gradient() (1 evaluation), forward
//    differences otherwise (n + 1 evaluations). Constraint Jacobians likewise (inequalities exact
//    when the problem has them; equalities always by differences). Constraint evaluations are
//    not cost evaluations and are not counted.
//  - Constraints: native where the algorithm has them. Inequalities: LN_COBYLA, LD_SLSQP,
//    GN_ISRES, LD_MMA, LD_CCSAQ, GN_ORIG_DIRECT(_L), GN_AGS and the AUGLAG family; equalities:
//    LN_COBYLA, LD_SLSQP, GN_ISRES and the AUGLAG family. "auto": native when the algorithm
//    supports every kind the problem has; otherwise the algorithm becomes the subsidiary of
//    AUGLAG, which penalises every constraint, and Result::message starts with "constraints via
//    AUGLAG(<algorithm>): " (AUGLAG_EQ, leaving the inequalities to an algorithm that has them,
//    was far slower in our measurements: LD_MMA on a disk + line problem took 180 evaluations
//    through AUGLAG and more than 4000 through AUGLAG_EQ). "native":
//    an algorithm lacking a kind the problem has gives Status::kFailed (nothing is evaluated).
//    "auglag": every constrained problem goes through AUGLAG (the AUGLAG family itself is never
//    wrapped twice). A problem without constraints is never wrapped.
//  - feasibility_tolerance (default solvers::kFeasibilityTolerance) is one number for three
//    things: NLopt's constraint tolerance (every constraint gets it), the feasibility test of
//    the guard's best point, and the final verdict: a max violation above it is kInfeasible.
//  - Best point: the callbacks evaluate the problem through an EvaluationGuard
//    (solvers/evaluation_guard.hpp), which keeps the lowest-cost feasible point evaluated
//    (difference-gradient steps included; constraints evaluated only when a cost improves).
//    NLopt's returned point is authoritative when NLopt ended by itself (a positive
//    nlopt_result or a usable roundoff end): finish_result (solvers/solve_result.hpp) keeps it
//    (clipped) when its cost is finite and it is feasible; otherwise (we stopped it, it failed,
//    its point is infeasible) the better of it and the guard's point; the start when nothing
//    was evaluated. NLopt's point comes first because the guard, ranking by cost among points
//    within feasibility_tolerance, prefers a slightly infeasible point of lower cost (COBYLA on
//    LineQuadratic: 3e-5 from x* with |d| = 8.5e-7, where NLopt's own answer is 3e-8 from x*).
//  - Budget: "evaluations" is enforced by the guard (the callback stops NLopt before a call
//    that would exceed it, so Result::evaluations <= budget exactly) and also given to
//    nlopt_set_maxeval; "seconds" goes to nlopt_set_maxtime and is checked before every call
//    too; "target" goes to nlopt_set_stopval, and the guard records it at the first feasible
//    point that reaches it (the callback then stops NLopt). NLopt has no iteration concept: an
//    iteration is one objective call (Result::iterations = calls; "iterations" caps them
//    through nlopt_set_maxeval and the callback). When both the evaluation and the iteration
//    cap are hit, the status is kMaxEvaluations.
//  - Global algorithms (GN_*, GD_*, G_MLSL*) need a budget: a spec where evaluations, seconds,
//    iterations and target are all unlimited is refused (InputError on "budget"). So is a local
//    one with every tolerance 0 and no budget (it might never stop).
//  - The subsidiary (local_algorithm, or the wrapped algorithm) gets the same ftol/xtol, and
//    initial_step when set. AUGLAG, AUGLAG_EQ and G_MLSL(_LDS) need it; the older LN_AUGLAG*,
//    LD_AUGLAG*, GN_MLSL*, GD_MLSL* take it too (we always set it, so NLopt's default COBYLA/MMA
//    subsidiary is never used).
//  - Seeds: nlopt_srand is called before every solve with the 64-bit seed folded to the 32 bits
//    NLopt's Mersenne Twister uses (seed ^ seed >> 32), so the stochastic algorithms (ISRES,
//    CRS2, MLSL, ESCH, DIRECT_L_RAND, STOGO_RAND) give bit-identical results for a seed. NLopt
//    keeps its RNG state in thread-local storage (Debian's libnlopt has a TLS segment), so
//    concurrent solves on different threads do not disturb each other; with an NLopt built
//    without thread-local support they would (one NloptSolver per thread does not help then).
//  - Non-finite values: a NaN/inf cost, or a cost whose gradient has a NaN/inf, is passed to
//    NLopt as +HUGE_VAL (gradient zero) so that comparisons stay ordered; the guard ignores
//    non-finite costs. A non-finite cost at the very first call of a local algorithm stops the
//    solve with kFailed ("non-finite cost at the start"); NaN constraint values become +HUGE_VAL
//    (violated).
//  - Exceptions thrown by the problem inside a callback are caught there (they must not cross
//    NLopt's C frames), the solve is force-stopped, and the result is kFailed with the
//    exception's message; x is the best point seen before (for the record).
//
// nlopt_result -> Status:
//   SUCCESS, FTOL_REACHED, XTOL_REACHED -> kConverged
//   STOPVAL_REACHED                     -> kTargetReached
//   MAXEVAL_REACHED                     -> kMaxEvaluations (kMaxIterations if the cap that bit
//                                          was budget.iterations)
//   MAXTIME_REACHED                     -> kMaxTime
//   ROUNDOFF_LIMITED                    -> kConverged, message "roundoff_limited: ..." (NLopt:
//                                          "the result is usually useful")
//   FORCED_STOP                         -> what stopped it, as the guard recorded it: our
//                                          evaluation/iteration/time budget, the target, an
//                                          exception (kFailed), a non-finite start (kFailed)
//   FAILURE, INVALID_ARGS, OUT_OF_MEMORY -> kFailed with NLopt's error message, except:
//   FAILURE from Luksan's codes (LD_LBFGS, LD_VAR1/2, LD_TNEWTON*, also as the wrapped or
//   subsidiary algorithm) with no error message, when we did not stop NLopt
//                                       -> kConverged, message "roundoff_limited: ... FAILURE:
//                                          Luksan's line search found no further descent ...",
//                                          then judged like every usable end (below): AUGLAG's
//                                          LD_LBFGS on a problem without feasible points ends
//                                          this way, and is kInfeasible, not kFailed
//      (NLopt maps all of Luksan's negative exit codes to FAILURE, among them -10, "no descent
//      after a restart", which is how LD_LBFGS ends at the optimum with forward-difference
//      gradients: on Sphere(3) and Rosenbrock(2) it stops there with x within 1e-5.)
// A stop the guard recorded (budget, target, an exception, a non-finite start) replaces what NLopt
// returned. Then, for a usable status, a final point violating the constraints by more than
// feasibility_tolerance -> kInfeasible, and a non-finite final cost -> kFailed.
// Result::message: [wrap prefix]["roundoff_limited: "]"<ALGORITHM> <RESULT>[: detail]; <k>
// objective calls, <e> evaluations", e.g. "LD_LBFGS SUCCESS; 23 objective calls, 23
// evaluations", where ALGORITHM is the outer one (AUGLAG when wrapped) and RESULT NLopt's
// nlopt_result_to_string; then "; x is the best feasible point evaluated" when the guard's
// point replaced NLopt's, and "; the final point violates ..." for kInfeasible.
#include <cstdint>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "solvers/solver.hpp"

namespace etdmpc::solvers {

enum class ConstraintHandling { kAuto, kNative, kAuglag };

struct NloptSettings {
  std::string algorithm = "LD_LBFGS";        ///< NLopt name without "NLOPT_"
  std::string local_algorithm = "LD_LBFGS";  ///< subsidiary of AUGLAG* / *MLSL* (LN_* or LD_*)
  ConstraintHandling constraint_handling = ConstraintHandling::kAuto;
  /// Stopping tolerances (0 = off). The defaults make LD_LBFGS converge tightly on smooth
  /// problems (x to ~1e-8 on Rosenbrock); looser values save evaluations in the closed loop.
  double ftol_rel = 1e-12;
  double ftol_abs = 0.0;
  double xtol_rel = 1e-10;
  double xtol_abs = 0.0;                                 ///< one value for every coordinate
  double initial_step = 0.0;                             ///< 0: NLopt's own choice
  int population = 0;                                    ///< 0: NLopt's own choice
  double feasibility_tolerance = kFeasibilityTolerance;  ///< see the header comment
  bool project_start = true;  ///< an infeasible start moved onto the linearised constraints
  /// "auto" (gradient-based for LD_SLSQP, none otherwise), "gradient-based" or "none".
  std::string objective_scaling = "auto";
  Budget budget = default_budget();

  /// {"evaluations": 4000}: the default PSO's 40 x 100, so comparisons are fair by default.
  static Budget default_budget();

  /// Empty when valid; otherwise "<field>: <what is wrong>".
  std::string validation_error() const;
  static NloptSettings from_json(const nlohmann::json& spec, const std::string& path);
  nlohmann::json to_json() const;
};

std::string to_string(ConstraintHandling handling);

/// One object per thread: solve() reuses the guard and scratch vectors held in the object.
class NloptSolver final : public Solver {
 public:
  /// Throws std::invalid_argument when settings.validation_error() is not empty.
  explicit NloptSolver(NloptSettings settings);
  ~NloptSolver() override;
  NloptSolver(const NloptSolver&) = delete;
  NloptSolver& operator=(const NloptSolver&) = delete;

  Result solve(const Problem& problem, const SolveRequest& request) override;
  std::string name() const override { return "nlopt"; }
  nlohmann::json settings() const override { return settings_.to_json(); }
  const NloptSettings& nlopt_settings() const { return settings_; }

  struct Workspace;  ///< scratch vectors and the callback state (defined in the .cpp)

 private:
  NloptSettings settings_;
  std::unique_ptr<Workspace> work_;
};

/// Registry factory for {"backend":"nlopt", ...} (spec above). Throws InputError naming the
/// field's path, e.g. "solver.algorithm".
std::unique_ptr<Solver> make_nlopt_solver(const nlohmann::json& spec, const std::string& path);

}  // namespace etdmpc::solvers
