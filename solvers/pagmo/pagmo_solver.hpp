#pragma once
// pagmo2 (2.18, Debian libpagmo-dev) peers of the paper's PSO: pagmo's population-based
// single-objective algorithms behind the Solver interface. pagmo's headers (Boost) stay in the
// .cpp. JSON spec (every field optional except "backend"; defaults are pagmo's own except
// where marked OURS):
//
//   {"backend": "pagmo", "algorithm": "pso",      // see the table below; default "pso"
//    "population": 40,                            // OURS (pagmo has none): P individuals
//    "generations": 0,                            // 0: from budget.evaluations (below)
//    ...the algorithm's own settings...,
//    "unconstrain": "death penalty",              // how constraints reach pagmo (below)
//    "weights": [w...],                           // only for "weighted"
//    "feasibility_tolerance": 1e-6,               // pagmo's set_c_tol (pagmo: 0), and ours
//    "budget": {"evaluations": 4000, "iterations": 0, "seconds": 0, "target": f}}
//
// Algorithms (minimum population = pagmo's own check; "variant" etc. are pagmo's parameters):
//   "pso"        Particle Swarm Optimization (P >= 1; lbest also needs neighbourhood_size >= 2
//                and neighbourhood_size / 2 <= P, outside which pagmo indexes its ring out of
//                range): "variant" 5 (1..6), "neighbourhood" "lbest" ("gbest" | "lbest" |
//                "von-neumann" | "adaptive-random" = pagmo's neighb_type 1..4),
//                "neighbourhood_size" 4 (neighb_param), "inertia" 0.7298 (omega), "cognitive" 2.05
//                (eta1), "social" 2.05 (eta2), "max_velocity" 0.5 (max_vel, a fraction of ub - lb),
//                "memory" false
//   "pso_gen"    generational PSO (the whole swarm moves, then is evaluated): as "pso"
//   "de"         Differential Evolution (P >= 5): "variant" 2 (1..10), "F" 0.8, "CR" 0.9,
//                "ftol" 1e-6, "xtol" 1e-6
//   "sade"       self-adaptive DE, jDE/iDE (P >= 7): "variant" 2 (1..18), "variant_adptv" 1
//                (1 jDE, 2 iDE), "ftol" 1e-6, "xtol" 1e-6, "memory" false
//   "de1220"     pDE, DE with self-adapted variant (P >= 7): "allowed_variants"
//                [2,3,7,10,13,14,15,16] (1..18), "variant_adptv" 1, "ftol", "xtol", "memory"
//   "cmaes"      CMA-ES (P >= 5): "cc", "cs", "c1", "cmu" -1 (-1: pagmo's automatic value,
//                else [0, 1]), "sigma0" 0.5, "ftol" 1e-6, "xtol" 1e-6, "memory" false,
//                "force_bounds" true (OURS; pagmo: false, which samples outside the bounds)
//   "xnes"       exponential NES (P >= 5): "eta_mu", "eta_sigma", "eta_b", "sigma0" -1 (-1:
//                automatic, else (0, 1]), "ftol", "xtol", "memory", "force_bounds" true (OURS)
//   "gwo"        Grey Wolf Optimizer (P >= 3): no settings
//   "bee_colony" Artificial Bee Colony (P >= 2): "limit" 20 (trials before a scout)
// cmaes and xnes are refused (InputError) in builds whose Eigen does not trust malloc's
// alignment, e.g. AddressSanitizer: see pagmo_algorithm_available().
// Every setting of the chosen algorithm is in settings(); a field that belongs to another
// algorithm is an InputError that says so.
//
// PSO variants (pagmo's pso.cpp). Velocity v, position x, pbest p, neighbourhood best g,
// random numbers r in [0, 1):
//   1  inertia weight, v = w v + eta1 r1 (p - x) + eta2 r2 (g - x), r1, r2 drawn per dimension
//      ("the original algorithm of the first PaGMO paper")
//   2  as 1 with one random vector for both terms (r2 = r1)
//   3  as 1 with one r1 and one r2 per particle, the same in every dimension
//   4  as 3 with r2 = r1
//   5  constriction (Clerc & Kennedy 2002), v = w (v + eta1 r1 (p - x) + eta2 r2 (g - x)), r
//      per dimension: pagmo's default, "the canonical PSO of today"
//   6  FIPS (Mendes 2004): v = w (v + mean over the neighbours k of r (eta1 + eta2) (p_k - x))
// Every variant: initial velocities uniform in +-max_velocity (ub - lb); |v_d| is clamped to
// max_velocity (ub_d - lb_d); a position past a bound is put on it and that velocity
// component zeroed (like our PSO's absorbing wall). "pso" moves and evaluates one particle at a
// time (gbest updated at once); "pso_gen" moves the whole swarm, then evaluates it.
// Defaults kept from pagmo: variant 5 with a ring (lbest) of 4 neighbours, which is NOT the
// paper's algorithm. The closest peer of the paper's global-best inertia-weight PSO (our "pso"
// backend, (12)-(13) with w = 0.7298, c1 = c2 = 1.49618, |v| <= |lb - la|, synchronous) is
//   {"algorithm": "pso_gen", "variant": 1, "neighbourhood": "gbest", "inertia": 0.7298,
//    "cognitive": 1.49618, "social": 1.49618, "max_velocity": 1}
// ("pso" with the same settings differs only in updating gbest particle by particle). What
// still differs: random (not zero) initial velocities, and constraints (below) by pagmo's death
// penalty instead of +inf with a violation tie-break and zeroed velocity.
//
// Budget. pagmo counts fitness evaluations; the initial population costs P, a generation P
// (2P for bee_colony: employed + onlooker bees), so G generations cost P + P G (P + 2P G)
// exactly (tested for every algorithm). With "generations" 0 (the default), G is the most the
// evaluation budget allows, G = (E - P) / P, and the normal end is kMaxEvaluations (default
// E = 4000: 40 + 40 x 99 = 4000). Explicit "generations" G: the default evaluation budget is
// then 0 (none), the normal end is kMaxIterations, and an explicit budget.evaluations must
// allow P + P G (else InputError). budget.iterations caps G (kMaxIterations when it binds).
// budget.evaluations must be 0 or >= P. At least one of generations, budget.evaluations,
// budget.iterations, budget.seconds must be set (pagmo needs a generation count).
// Time and target: the problem pagmo evaluates is wrapped in an EvaluationGuard
// (solvers/evaluation_guard.hpp) that counts and keeps the best feasible point seen; after the
// evaluation that reaches budget.target or spends budget.seconds it throws its StopToken out of
// evolve, and the best feasible point seen is the result (kTargetReached / kMaxTime; with none,
// the first point evaluated): exact to the evaluation, and one evolve call otherwise. As a safety
// net it also stops before an evaluation beyond budget.evaluations (kMaxEvaluations). (Not
// pagmo's "memory" chunking, evolve(gen = 1) repeated: in pagmo 2.18 pso/pso_gen keep only the
// velocities between calls, so chunks would restart every particle at its pbest and change the
// run.) The target is compared with the cost J of a feasible point (within
// feasibility_tolerance), as for every backend; under the death penalty that is the fitness
// pagmo minimises.
// kConverged: the algorithm's own ftol/xtol test (de, sade, de1220, cmaes, xnes) ended the run
// before its G generations (seen as fewer evaluations than P + P G).
// Result::iterations = generations completed; Result::evaluations = evaluations made.
//
// "memory" (pagmo: "not reset between successive calls to evolve"): each solve is one evolve
// call, so memory = true keeps the algorithm's adapted state (pso velocities, sade/de1220 F and
// CR, cmaes/xnes mean, step size and covariance) from one solve to the next on the same
// PagmoSolver (reset when the dimension changes or a solve fails): a solve then depends on the
// solves before it, not only on its seed. memory = false (default): every solve starts afresh.
//
// Constraints: pagmo's algorithms here are unconstrained, so a problem with constraints is
// wrapped in pagmo::unconstrain with "unconstrain" = "death penalty" (default: an infeasible
// point gets fitness DBL_MAX, as the paper's PSO gives +inf), "kuri", "weighted" (fitness +
// sum w_i (violation_i - tol)), "ignore_c" or "ignore_o" (minimise the violation only).
// "weights": one per constraint in pagmo's order, the equalities d first, then the
// inequalities c; a single weight applies to every constraint; a wrong count is kFailed at the
// solve. pagmo's constraint vector is [f, d_1..d_e, c_1..c_m] (c <= 0), feasible within
// "feasibility_tolerance". An equality is almost never met by a random point, so with the death
// penalty it is usually kInfeasible: use "weighted" (an exact penalty when w exceeds the
// multiplier) for equalities; its penalty vanishes within the tolerance, so its optimum lies on
// |d| = tol and the champion lands on either side (CMA-ES on LineQuadratic: outside on 9 of 20
// seeds, by at most 2 %). The result (solvers/solve_result.hpp) is the champion when it is
// feasible within feasibility_tolerance (pagmo's ranking stands); otherwise the best feasible
// point evaluated, with "; x is the best feasible point evaluated" (so such a run, or one under
// "ignore_c", is usable); kInfeasible only when no point evaluated was feasible (the death
// penalty's champion is then infeasible too). Result::cost is the problem's J at the result.
// An unconstrained problem is not wrapped.
//
// Where pagmo is silent, our choices:
//  - the initial population is drawn uniformly in the bounds from SolveRequest::seed (our
//    xoshiro stream, every individual drawn even if a start replaces it), then
//    SolveRequest::starts (clipped into the bounds) replace the first individuals (extra
//    starts beyond P are ignored); a start of the wrong size or not finite is kFailed;
//  - the algorithm's seed is a SplitMix hash of SolveRequest::seed: same seed => identical
//    result on the same platform (pagmo draws through std:: distributions, whose output is
//    implementation-defined, so not across standard libraries);
//  - the problem is evaluated at x clipped into the bounds (cmaes/xnes without force_bounds
//    sample outside them); Result::x is the clipped champion;
//  - a NaN cost or constraint value is +inf (worst; a NaN constraint counts as violated); if
//    the best point's cost is not finite the result is kFailed;
//  - everything runs serially in the calling thread (no archipelago, no batch evaluator).
// solve() never throws: a throwing problem or a pagmo error is kFailed with its message.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "solvers/solver.hpp"

namespace etdmpc::solvers {

struct PagmoSettings {
  std::string algorithm = "pso";
  int population = 40;
  std::int64_t generations = 0;  ///< 0: derived from budget.evaluations

  // pso, pso_gen (variant also de, sade)
  int variant = 5;
  std::string neighbourhood = "lbest";
  int neighbourhood_size = 4;
  double inertia = 0.7298;
  double cognitive = 2.05;
  double social = 2.05;
  double max_velocity = 0.5;
  // de
  double differential_weight = 0.8;  ///< JSON "F"
  double crossover = 0.9;            ///< JSON "CR"
  // sade, de1220
  int variant_adptv = 1;
  std::vector<int> allowed_variants{2, 3, 7, 10, 13, 14, 15, 16};
  // de, sade, de1220, cmaes, xnes
  double ftol = 1e-6;
  double xtol = 1e-6;
  // pso, pso_gen, sade, de1220, cmaes, xnes
  bool memory = false;
  // cmaes (sigma0 also xnes, where its default is -1)
  double cc = -1.0, cs = -1.0, c1 = -1.0, cmu = -1.0;
  double sigma0 = 0.5;
  // xnes
  double eta_mu = -1.0, eta_sigma = -1.0, eta_b = -1.0;
  // cmaes, xnes
  bool force_bounds = true;
  // bee_colony
  int limit = 20;

  std::string unconstrain = "death penalty";
  std::vector<double> weights;
  double feasibility_tolerance = kFeasibilityTolerance;
  Budget budget = [] {
    Budget b;
    b.max_evaluations = 4000;  // the default PSO's 40 x 100
    return b;
  }();

  /// The defaults for `algorithm` (pagmo's, with the exceptions above); no check of the name.
  static PagmoSettings defaults(const std::string& algorithm);
  /// Empty when valid; otherwise a message naming the bad field and what is expected.
  std::string validation_error() const;
  static PagmoSettings from_json(const nlohmann::json& spec, const std::string& path);
  /// The fields of this algorithm only, every default filled in.
  nlohmann::json to_json() const;
};

/// The algorithm names accepted by "algorithm".
std::vector<std::string> pagmo_algorithm_names();
/// Whether `name` can run in this build. cmaes and xnes cannot where Eigen does not trust
/// malloc's alignment (EIGEN_MALLOC_ALREADY_ALIGNED 0: AddressSanitizer builds, or AVX), since
/// libpagmo allocates their Eigen members with plain malloc and this build would free them
/// with its own aligned allocator; settings naming them are then an InputError.
bool pagmo_algorithm_available(const std::string& name);

/// Holds the pagmo algorithm between solves only when settings.memory is true; one object per
/// thread, like every Solver.
class PagmoSolver final : public Solver {
 public:
  /// Throws std::invalid_argument when settings.validation_error() is not empty.
  explicit PagmoSolver(PagmoSettings settings);
  ~PagmoSolver() override;
  PagmoSolver(const PagmoSolver&) = delete;
  PagmoSolver& operator=(const PagmoSolver&) = delete;

  Result solve(const Problem& problem, const SolveRequest& request) override;
  std::string name() const override { return "pagmo"; }
  nlohmann::json settings() const override { return settings_.to_json(); }
  /// Scales the generations, and the budget's limits as every backend does.
  nlohmann::json settings_with_budget_scaled(double factor) const override;
  const PagmoSettings& pagmo_settings() const { return settings_; }

 private:
  struct Workspace;  // the pagmo::algorithm kept between solves (settings.memory), the guard
  PagmoSettings settings_;
  std::unique_ptr<Workspace> work_;
};

/// Registry factory for {"backend":"pagmo", ...}; bad specs throw InputError naming the field.
std::unique_ptr<Solver> make_pagmo_solver(const nlohmann::json& spec, const std::string& path);

}  // namespace etdmpc::solvers
