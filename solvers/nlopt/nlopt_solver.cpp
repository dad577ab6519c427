#include "solvers/nlopt/nlopt_solver.hpp"

#include <algorithm>
#include <cctype>
#include <climits>
#include <cmath>
#include <exception>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <nlopt.h>

#include "common/did_you_mean.hpp"
#include "common/json_reader.hpp"
#include "solvers/derivatives.hpp"
#include "solvers/solve_result.hpp"
#include "solvers/solver_spec.hpp"
#include "solvers/start_projection.hpp"

namespace etdmpc::solvers {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// What NLopt is told for a non-finite or refused value: a large finite "bad" cost keeps every
// comparison inside NLopt ordered (NaN compares false both ways).
constexpr double kBadValue = HUGE_VAL;
/// How far inside the box LD_SLSQP's start is put, as a fraction of each variable's range: a
/// coordinate exactly on a bound makes NLopt's SLSQP stop after one call without moving
/// (FTOL/XTOL_REACHED or ROUNDOFF_LIMITED), where 1e-9 is already enough to let it converge.
constexpr double kSlsqpStartInterior = 1e-6;
/// objective_scaling "gradient-based": the largest gradient entry NLopt sees at the start (the
/// default of Ipopt's nlp_scaling_max_gradient).
constexpr double kScaledMaxGradient = 100.0;
const std::vector<std::string> kObjectiveScalings{"auto", "gradient-based", "none"};

/// "auto" is "gradient-based" for LD_SLSQP, whose first step takes the identity for the
/// Hessian (so a gradient of 1e5 asks for a step of 1e5, and its line search gives up at the
/// start), and "none" for every other algorithm.
bool scales_objective(const NloptSettings& s) {
  if (s.objective_scaling == "gradient-based") return true;
  return s.objective_scaling == "auto" && s.algorithm == "LD_SLSQP";
}

using RowMajorMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// ---- the algorithm table ---------------------------------------------------------------------

std::string_view algorithm_name(nlopt_algorithm a) { return nlopt_algorithm_to_string(a); }

const std::vector<std::string>& algorithm_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> all;
    for (int i = 0; i < NLOPT_NUM_ALGORITHMS; ++i) {
      all.emplace_back(nlopt_algorithm_to_string(static_cast<nlopt_algorithm>(i)));
    }
    return all;
  }();
  return names;
}

/// The canonical name without "NLOPT_" (accepted as a prefix, dropped).
std::string_view without_prefix(std::string_view name) {
  constexpr std::string_view kPrefix = "NLOPT_";
  if (name.substr(0, kPrefix.size()) == kPrefix) name.remove_prefix(kPrefix.size());
  return name;
}

std::optional<nlopt_algorithm> find_algorithm(std::string_view name) {
  const std::string_view bare = without_prefix(name);
  const auto& names = algorithm_names();
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == bare) return static_cast<nlopt_algorithm>(i);
  }
  return std::nullopt;
}

bool starts_with(std::string_view text, std::string_view prefix) {
  return text.substr(0, prefix.size()) == prefix;
}

bool is_global(nlopt_algorithm a) { return starts_with(algorithm_name(a), "G"); }
bool is_local(nlopt_algorithm a) {
  return starts_with(algorithm_name(a), "LN_") || starts_with(algorithm_name(a), "LD_");
}

bool is_augmented_lagrangian(nlopt_algorithm a) {
  switch (a) {
    case NLOPT_AUGLAG:
    case NLOPT_AUGLAG_EQ:
    case NLOPT_LN_AUGLAG:
    case NLOPT_LN_AUGLAG_EQ:
    case NLOPT_LD_AUGLAG:
    case NLOPT_LD_AUGLAG_EQ:
      return true;
    default:
      return false;
  }
}

/// Luksan's quasi-Newton and truncated-Newton codes. NLopt maps every negative termination code
/// of theirs to the generic NLOPT_FAILURE, among them -10 ("no descent direction after a
/// restart"), which is how they end at the optimum when the gradient is inexact (forward
/// differences): see nlopt/src/algs/luksan/plis.c.
bool is_luksan(nlopt_algorithm a) {
  switch (a) {
    case NLOPT_LD_LBFGS:
    case NLOPT_LD_VAR1:
    case NLOPT_LD_VAR2:
    case NLOPT_LD_TNEWTON:
    case NLOPT_LD_TNEWTON_RESTART:
    case NLOPT_LD_TNEWTON_PRECOND:
    case NLOPT_LD_TNEWTON_PRECOND_RESTART:
      return true;
    default:
      return false;
  }
}

/// Algorithms that run a subsidiary optimiser (we always give them local_algorithm).
bool takes_subsidiary(nlopt_algorithm a) {
  switch (a) {
    case NLOPT_G_MLSL:
    case NLOPT_G_MLSL_LDS:
    case NLOPT_GN_MLSL:
    case NLOPT_GN_MLSL_LDS:
    case NLOPT_GD_MLSL:
    case NLOPT_GD_MLSL_LDS:
      return true;
    default:
      return is_augmented_lagrangian(a);
  }
}

bool supports_inequalities(nlopt_algorithm a) {
  switch (a) {
    case NLOPT_LN_COBYLA:
    case NLOPT_LD_SLSQP:
    case NLOPT_GN_ISRES:
    case NLOPT_LD_MMA:
    case NLOPT_LD_CCSAQ:
    case NLOPT_GN_ORIG_DIRECT:
    case NLOPT_GN_ORIG_DIRECT_L:
    case NLOPT_GN_AGS:
      return true;
    default:
      return is_augmented_lagrangian(a);
  }
}

bool supports_equalities(nlopt_algorithm a) {
  switch (a) {
    case NLOPT_LN_COBYLA:
    case NLOPT_LD_SLSQP:
    case NLOPT_GN_ISRES:
      return true;
    default:
      return is_augmented_lagrangian(a);
  }
}

double probe_objective(unsigned, const double* x, double*, void*) { return x[0] * x[0]; }

/// Whether the linked NLopt has the algorithm. Only the ones in NLopt's optional C++ part can be
/// missing; for them NLopt fails with INVALID_ARGS before evaluating anything. Probed once.
bool available(nlopt_algorithm a) {
  if (a != NLOPT_GN_AGS && a != NLOPT_GD_STOGO && a != NLOPT_GD_STOGO_RAND) return true;
  const auto probe = [](nlopt_algorithm algorithm) {
    nlopt_opt opt = nlopt_create(algorithm, 1);
    if (opt == nullptr) return false;
    nlopt_set_lower_bounds1(opt, -1.0);
    nlopt_set_upper_bounds1(opt, 1.0);
    nlopt_set_min_objective(opt, &probe_objective, nullptr);
    nlopt_set_maxeval(opt, 3);
    double x = 0.5;
    double f = 0.0;
    const nlopt_result r = nlopt_optimize(opt, &x, &f);
    nlopt_destroy(opt);
    return r != NLOPT_INVALID_ARGS;
  };
  static const bool ags = probe(NLOPT_GN_AGS);
  static const bool stogo = probe(NLOPT_GD_STOGO);
  static const bool stogo_rand = probe(NLOPT_GD_STOGO_RAND);
  return a == NLOPT_GN_AGS ? ags : (a == NLOPT_GD_STOGO ? stogo : stogo_rand);
}

/// Known names are canonical; an unknown one gives a message with a suggestion.
std::string unknown_algorithm_message(const std::string& name) {
  // Suggested from the upper-case name: "ln_bobyqa" finds "LN_BOBYQA". The full list (some 50
  // names) only when nothing is close.
  std::string upper(without_prefix(name));
  std::transform(upper.begin(), upper.end(), upper.begin(),
                 [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
  const std::string suggestion = did_you_mean(upper, algorithm_names());
  std::string message = "unknown NLopt algorithm \"" + name + "\"";
  return message +
         (suggestion.empty() ? " (known: " + name_list(algorithm_names()) + ")" : suggestion);
}

// ---- settings ---------------------------------------------------------------------------------

std::optional<SettingError> algorithm_error(const std::string& field, const std::string& name) {
  const auto a = find_algorithm(name);
  if (!a) return SettingError{field, unknown_algorithm_message(name)};
  if (!available(*a)) {
    std::string message(algorithm_name(*a));
    message +=
        " is not in the linked NLopt library (it needs NLopt's C++ part, libnlopt_cxx); "
        "choose another algorithm";
    return SettingError{field, message};
  }
  return std::nullopt;
}

std::optional<SettingError> tolerance_error(const std::string& field, double value) {
  if (std::isfinite(value) && value >= 0.0) return std::nullopt;
  return SettingError{field, "expected a finite number >= 0 (0: off), got " + number_text(value)};
}

bool has_budget(const Budget& b) {
  return b.max_evaluations > 0 || b.max_iterations > 0 || b.max_seconds > 0.0 ||
         std::isfinite(b.target_cost);
}

std::optional<SettingError> first_invalid(const NloptSettings& s) {
  if (auto e = algorithm_error("algorithm", s.algorithm)) return e;
  if (auto e = algorithm_error("local_algorithm", s.local_algorithm)) return e;
  const nlopt_algorithm algorithm = *find_algorithm(s.algorithm);
  const nlopt_algorithm local = *find_algorithm(s.local_algorithm);
  if (!is_local(local) || is_augmented_lagrangian(local)) {
    return SettingError{"local_algorithm",
                        "expected a local LN_* or LD_* algorithm that needs no subsidiary of its "
                        "own (e.g. \"LD_LBFGS\", \"LN_BOBYQA\"), got \"" +
                            s.local_algorithm + "\""};
  }
  for (const auto& [field, value] : {std::pair<const char*, double>{"ftol_rel", s.ftol_rel},
                                     {"ftol_abs", s.ftol_abs},
                                     {"xtol_rel", s.xtol_rel},
                                     {"xtol_abs", s.xtol_abs},
                                     {"initial_step", s.initial_step}}) {
    if (auto e = tolerance_error(field, value)) return e;
  }
  if (s.population < 0) {
    return SettingError{"population", "expected a whole number >= 0 (0: NLopt's default), got " +
                                          std::to_string(s.population)};
  }
  if (std::find(kObjectiveScalings.begin(), kObjectiveScalings.end(), s.objective_scaling) ==
      kObjectiveScalings.end()) {
    return SettingError{"objective_scaling",
                        unknown_name("objective_scaling", s.objective_scaling, kObjectiveScalings)};
  }
  if (!std::isfinite(s.feasibility_tolerance) || s.feasibility_tolerance <= 0.0) {
    return SettingError{"feasibility_tolerance", "expected a finite number > 0, got " +
                                                     number_text(s.feasibility_tolerance)};
  }
  const Budget& b = s.budget;
  if (auto e = b.first_invalid()) return e;
  if (is_global(algorithm) && !has_budget(b)) {
    return SettingError{"budget", s.algorithm +
                                      " is a global algorithm and never stops on its own: set "
                                      "budget.evaluations, budget.seconds, budget.iterations or "
                                      "budget.target"};
  }
  const bool no_tolerance =
      s.ftol_rel == 0.0 && s.ftol_abs == 0.0 && s.xtol_rel == 0.0 && s.xtol_abs == 0.0;
  if (no_tolerance && !has_budget(b)) {
    return SettingError{"budget",
                        "every tolerance is 0 and the budget is unlimited, so the solve might "
                        "never stop: set a tolerance or a budget"};
  }
  return std::nullopt;
}

std::optional<ConstraintHandling> constraint_handling_from_string(const std::string& name) {
  for (const auto h :
       {ConstraintHandling::kAuto, ConstraintHandling::kNative, ConstraintHandling::kAuglag}) {
    if (to_string(h) == name) return h;
  }
  return std::nullopt;
}

std::string canonical_algorithm(JsonObjectReader& reader, std::string_view key,
                                const std::string& fallback) {
  const std::string name = reader.string_or(key, fallback);
  const auto a = find_algorithm(name);
  if (!a) throw InputError(join_path(reader.path(), key), unknown_algorithm_message(name));
  return std::string(algorithm_name(*a));
}

// ---- NLopt handles -----------------------------------------------------------------------------

struct OptDeleter {
  void operator()(nlopt_opt opt) const { nlopt_destroy(opt); }
};
using OptHandle = std::unique_ptr<std::remove_pointer_t<nlopt_opt>, OptDeleter>;

OptHandle create(nlopt_algorithm algorithm, unsigned n) {
  OptHandle opt(nlopt_create(algorithm, n));
  if (!opt) throw std::bad_alloc();
  return opt;
}

/// Throws std::runtime_error with NLopt's words when a setter refuses.
void check(nlopt_result r, const nlopt_opt opt, const char* what) {
  if (r > 0) return;
  std::string message = what;
  message += " failed: ";
  message += nlopt_result_to_string(r);
  if (const char* detail = nlopt_get_errmsg(opt)) {
    message += ": ";
    message += detail;
  }
  throw std::runtime_error(message);
}

}  // namespace

// ---- the workspace and the callbacks ----------------------------------------------------------

struct NloptSolver::Workspace {
  /// What the callbacks evaluate: the problem, counted and watched (budget, best point, target).
  EvaluationGuard guard;
  // Set per solve.
  const NloptSettings* settings = nullptr;
  nlopt_opt outer = nullptr;  ///< force_stop goes here; NLopt passes it on to the subsidiary
  bool local_start = true;    ///< a non-finite first cost is fatal (local algorithms)
  std::int64_t gradient_cost = 1;
  std::int64_t calls = 0;        ///< objective calls: NLopt's notion of an iteration
  double objective_scale = 1.0;  ///< NLopt minimises objective_scale * f (objective_scaling)

  // Scratch, sized once per problem shape.
  Eigen::VectorXd x;         ///< the objective's point, clipped into the bounds
  Eigen::VectorXd gradient;  ///< n
  Eigen::VectorXd cx;        ///< the constraints' point, clipped
  Eigen::VectorXd c, c_scratch;
  Eigen::VectorXd d, d_scratch;
  Eigen::MatrixXd c_jacobian, d_jacobian;
  Eigen::VectorXd nlopt_x;  ///< the point NLopt works on
  std::vector<double> c_tolerance, d_tolerance;

  void prepare(const Problem& p) {
    const Eigen::Index n = p.dimension();
    const Eigen::Index m = p.num_inequalities();
    const Eigen::Index q = p.num_equalities();
    x.resize(n);
    gradient.resize(n);
    cx.resize(n);
    nlopt_x.resize(n);
    c.resize(m);
    c_scratch.resize(m);
    d.resize(q);
    d_scratch.resize(q);
    c_jacobian.resize(m, n);
    d_jacobian.resize(q, n);
    c_tolerance.assign(static_cast<std::size_t>(m), settings->feasibility_tolerance);
    d_tolerance.assign(static_cast<std::size_t>(q), settings->feasibility_tolerance);
  }

  /// Stops NLopt; the guard holds the reason.
  void halt() { nlopt_force_stop(outer); }
  void fail(std::string message) {
    guard.fail(std::move(message));
    halt();
  }

  /// Whether the next objective call (costing `evaluations`) may run; stops NLopt otherwise.
  /// Before the call, so that Result::evaluations never exceeds the budget.
  bool may_evaluate(std::int64_t evaluations) {
    const std::int64_t max_calls = settings->budget.max_iterations;
    if (guard.admits(evaluations)) {
      if (max_calls <= 0 || calls < max_calls) return true;
      guard.stop(Status::kMaxIterations,
                 "iteration (objective call) budget " + std::to_string(max_calls) + " spent");
    }
    halt();
    return false;
  }
};

namespace {

using Workspace = NloptSolver::Workspace;

void clip_into(const Problem& p, unsigned n, const double* in, Eigen::VectorXd& out) {
  out = Eigen::Map<const Eigen::VectorXd>(in, n).cwiseMax(p.lower()).cwiseMin(p.upper());
}

double objective(unsigned n, const double* x, double* grad, void* data) {
  Workspace& w = *static_cast<Workspace*>(data);
  try {
    if (w.may_evaluate(grad != nullptr ? w.gradient_cost : 1)) {
      const Problem& p = w.guard;  // counts the evaluations (n + 1 for a difference gradient)
      clip_into(p, n, x, w.x);
      const double f = grad != nullptr ? cost_and_gradient(p, w.x, w.gradient).cost : p.cost(w.x);
      ++w.calls;
      if (w.guard.stopped()) w.halt();  // the target, reached by this call
      if (!std::isfinite(f)) {
        if (w.calls == 1 && w.local_start) {
          w.fail("non-finite cost " + number_text(f) + " at the start");
        }
      } else if (grad == nullptr || w.gradient.allFinite()) {
        if (grad != nullptr) Eigen::Map<Eigen::VectorXd>(grad, n) = w.objective_scale * w.gradient;
        return w.objective_scale * f;
      }
    }
  } catch (const std::exception& e) {
    w.fail(e.what());
  } catch (...) {
    w.fail("unknown exception");
  }
  if (grad != nullptr) std::fill(grad, grad + n, 0.0);
  return kBadValue;
}

template <typename Values, typename Jacobian>
void constraint_callback(Workspace& w, unsigned m, double* result, unsigned n, const double* x,
                         double* grad, Values&& values, Jacobian&& jacobian) {
  Eigen::Map<Eigen::VectorXd> out(result, m);
  try {
    clip_into(w.guard, n, x, w.cx);
    values(w.cx, out);
    out = out.unaryExpr([](double v) { return std::isnan(v) ? kBadValue : v; });
    if (grad != nullptr) {
      Eigen::Map<RowMajorMatrix> g(grad, m, n);  // NLopt: grad[i * n + j] = d c_i / d x_j
      g = jacobian(w.cx, out);
      g = g.unaryExpr([](double v) { return std::isfinite(v) ? v : 0.0; });
    }
    return;
  } catch (const std::exception& e) {
    w.fail(e.what());
  } catch (...) {
    w.fail("unknown exception");
  }
  out.setConstant(kBadValue);
  if (grad != nullptr) std::fill(grad, grad + static_cast<std::size_t>(m) * n, 0.0);
}

void inequality_constraints(unsigned m, double* result, unsigned n, const double* x, double* grad,
                            void* data) {
  Workspace& w = *static_cast<Workspace*>(data);
  constraint_callback(
      w, m, result, n, x, grad,
      [&](const Eigen::VectorXd& point, Eigen::Map<Eigen::VectorXd>& out) {
        w.guard.inequalities(point, out);
      },
      [&](const Eigen::VectorXd& point, const Eigen::Map<Eigen::VectorXd>& at) -> Eigen::MatrixXd& {
        w.c = at;
        inequality_jacobian(w.guard, point, w.c, w.c_jacobian, w.c_scratch);
        return w.c_jacobian;
      });
}

void equality_constraints(unsigned m, double* result, unsigned n, const double* x, double* grad,
                          void* data) {
  Workspace& w = *static_cast<Workspace*>(data);
  constraint_callback(
      w, m, result, n, x, grad,
      [&](const Eigen::VectorXd& point, Eigen::Map<Eigen::VectorXd>& out) {
        w.guard.equalities(point, out);
      },
      [&](const Eigen::VectorXd& point, const Eigen::Map<Eigen::VectorXd>& at) -> Eigen::MatrixXd& {
        w.d = at;
        equality_jacobian(w.guard, point, w.d, w.d_jacobian, w.d_scratch);
        return w.d_jacobian;
      });
}

// ---- the plan of one solve ------------------------------------------------------------------

/// Which NLopt algorithm runs outside, and whether it wraps the requested one.
struct Plan {
  nlopt_algorithm outer = NLOPT_LD_LBFGS;
  std::optional<nlopt_algorithm> wrapped;  ///< the requested algorithm, inside AUGLAG
  std::string refusal;                     ///< non-empty: cannot run (constraint_handling native)
};

Plan plan_for(const NloptSettings& s, const Problem& p) {
  const nlopt_algorithm requested = *find_algorithm(s.algorithm);
  Plan plan;
  plan.outer = requested;
  const bool inequalities = p.num_inequalities() > 0;
  const bool equalities = p.num_equalities() > 0;
  if ((!inequalities && !equalities) || is_augmented_lagrangian(requested)) return plan;
  const bool native_inequalities = !inequalities || supports_inequalities(requested);
  const bool native_equalities = !equalities || supports_equalities(requested);
  const bool native = native_inequalities && native_equalities;
  switch (s.constraint_handling) {
    case ConstraintHandling::kNative:
      if (!native) {
        plan.refusal = s.algorithm + " cannot handle " +
                       (native_inequalities ? "equality" : "inequality") +
                       " constraints natively (constraint_handling \"native\"); use \"auto\"";
      }
      return plan;
    case ConstraintHandling::kAuto:
      if (native) return plan;
      // AUGLAG penalises every constraint, also when the algorithm has the inequalities natively
      // and lacks only the equalities: AUGLAG_EQ (inequalities left to the subsidiary) was far
      // slower in our measurements (LD_MMA on a disk + line problem: AUGLAG 180 evaluations,
      // AUGLAG_EQ more than 4000).
      plan.wrapped = requested;
      plan.outer = NLOPT_AUGLAG;
      return plan;
    case ConstraintHandling::kAuglag:
      plan.wrapped = requested;
      plan.outer = NLOPT_AUGLAG;
      return plan;
  }
  return plan;
}

/// `scale`: the objective's (ftol_abs is in the objective's units).
void set_tolerances(nlopt_opt opt, const NloptSettings& s, const Problem& p, double scale) {
  check(nlopt_set_ftol_rel(opt, s.ftol_rel), opt, "set_ftol_rel");
  check(nlopt_set_ftol_abs(opt, s.ftol_abs * scale), opt, "set_ftol_abs");
  check(nlopt_set_xtol_rel(opt, s.xtol_rel), opt, "set_xtol_rel");
  check(nlopt_set_xtol_abs1(opt, s.xtol_abs), opt, "set_xtol_abs");
  if (s.initial_step > 0.0) {
    // At most each variable's bound range: a longer first step leaves the box at once, and
    // steps near the largest double made COBYLA and NEWUOA loop forever inside NLopt, where no
    // evaluation (and so no budget check) ever comes.
    std::vector<double> steps(static_cast<std::size_t>(p.dimension()));
    for (Eigen::Index i = 0; i < p.dimension(); ++i) {
      const double range = p.upper()[i] - p.lower()[i];
      steps[static_cast<std::size_t>(i)] =
          std::min(s.initial_step, range > 0.0 ? range : std::min(s.initial_step, 1.0));
    }
    check(nlopt_set_initial_step(opt, steps.data()), opt, "set_initial_step");
  }
  if (s.population > 0) {
    check(nlopt_set_population(opt, static_cast<unsigned>(s.population)), opt, "set_population");
  }
}

void set_bounds(nlopt_opt opt, const Problem& p) {
  check(nlopt_set_lower_bounds(opt, p.lower().data()), opt, "set_lower_bounds");
  check(nlopt_set_upper_bounds(opt, p.upper().data()), opt, "set_upper_bounds");
}

/// An opt for `algorithm` with bounds, tolerances and (if it takes one) local_algorithm as its
/// subsidiary; no objective.
OptHandle configured(nlopt_algorithm algorithm, const NloptSettings& s, const Problem& p,
                     double scale) {
  const auto n = static_cast<unsigned>(p.dimension());
  OptHandle opt = create(algorithm, n);
  set_bounds(opt.get(), p);
  set_tolerances(opt.get(), s, p, scale);
  if (takes_subsidiary(algorithm)) {
    OptHandle local = configured(*find_algorithm(s.local_algorithm), s, p, scale);
    check(nlopt_set_local_optimizer(opt.get(), local.get()), opt.get(), "set_local_optimizer");
  }
  return opt;
}

int maxeval_for(const Budget& b) {
  std::int64_t cap = 0;
  for (const std::int64_t limit : {b.max_evaluations, b.max_iterations}) {
    if (limit > 0) cap = cap == 0 ? limit : std::min(cap, limit);
  }
  return static_cast<int>(std::min<std::int64_t>(cap, INT_MAX));
}

bool involves_luksan(const Plan& plan, const NloptSettings& s) {
  const bool subsidiary =
      takes_subsidiary(plan.outer) || (plan.wrapped && takes_subsidiary(*plan.wrapped));
  return is_luksan(plan.outer) || (plan.wrapped && is_luksan(*plan.wrapped)) ||
         (subsidiary && is_luksan(*find_algorithm(s.local_algorithm)));
}

/// Luksan's generic FAILURE at the end of a run that set no error message (a setup error would)
/// and that we did not stop: treated like ROUNDOFF_LIMITED, our choice (see the header). Whether
/// its point is usable is then the verdict's: an infeasible one is kInfeasible, a non-finite
/// cost kFailed. Any other FAILURE stays a failure.
bool is_luksan_limit(nlopt_result r, const Workspace& w, const Plan& plan, nlopt_opt opt) {
  return r == NLOPT_FAILURE && !w.guard.stopped() && nlopt_get_errmsg(opt) == nullptr &&
         involves_luksan(plan, *w.settings);
}

/// The status for what NLopt returned. Once we stopped NLopt, the guard's reason replaces it in
/// finish_result, whatever NLopt returns after (LD_LBFGS, say, may report FAILURE for the line
/// search that our refused call cut short).
Status status_for(nlopt_result r, const Workspace& w) {
  switch (r) {
    case NLOPT_SUCCESS:
    case NLOPT_FTOL_REACHED:
    case NLOPT_XTOL_REACHED:
    case NLOPT_ROUNDOFF_LIMITED:
      return Status::kConverged;
    case NLOPT_STOPVAL_REACHED:
      return Status::kTargetReached;
    case NLOPT_MAXEVAL_REACHED: {
      const Budget& b = w.settings->budget;
      const bool iterations_cap = b.max_iterations > 0 && w.calls >= b.max_iterations;
      const bool evaluations_cap =
          b.max_evaluations > 0 && w.guard.evaluations() >= b.max_evaluations;
      return iterations_cap && !evaluations_cap ? Status::kMaxIterations : Status::kMaxEvaluations;
    }
    case NLOPT_MAXTIME_REACHED:
      return Status::kMaxTime;
    default:  // FORCED_STOP (replaced by the guard's reason), FAILURE and the errors
      return Status::kFailed;
  }
}

/// What NLopt said, in its words, plus what our own stop meant.
std::string describe(nlopt_result r, const Workspace& w, nlopt_opt opt, bool luksan_limit) {
  std::string text;
  if (r == NLOPT_ROUNDOFF_LIMITED || luksan_limit) text += "roundoff_limited: ";
  text += algorithm_name(nlopt_get_algorithm(opt));
  text += " ";
  text += nlopt_result_to_string(r);
  std::string detail;
  if (w.guard.stopped()) {
    detail = w.guard.stop_message();
  } else if (r == NLOPT_ROUNDOFF_LIMITED) {
    detail = "NLopt: the result is usually useful";
  } else if (luksan_limit) {
    detail =
        "Luksan's line search found no further descent (usually the gradient's accuracy limits "
        "progress, e.g. forward differences); the best point is kept";
  } else if (r < 0) {
    if (const char* message = nlopt_get_errmsg(opt)) detail = message;
  }
  if (!detail.empty()) {
    text += ": ";
    text += detail;
  }
  text += "; " + std::to_string(w.calls) + " objective calls, " +
          std::to_string(w.guard.evaluations()) + " evaluations";
  return text;
}

}  // namespace

// ---- NloptSettings ------------------------------------------------------------------------------

std::string to_string(ConstraintHandling handling) {
  switch (handling) {
    case ConstraintHandling::kAuto:
      return "auto";
    case ConstraintHandling::kNative:
      return "native";
    case ConstraintHandling::kAuglag:
      return "auglag";
  }
  return "auto";
}

Budget NloptSettings::default_budget() {
  Budget b;
  b.max_evaluations = 4000;
  return b;
}

std::string NloptSettings::validation_error() const { return error_text(first_invalid(*this)); }

NloptSettings NloptSettings::from_json(const nlohmann::json& spec, const std::string& path) {
  JsonObjectReader reader(spec, path);
  check_backend_field(reader, "nlopt");
  NloptSettings s;
  s.algorithm = canonical_algorithm(reader, "algorithm", s.algorithm);
  s.local_algorithm = canonical_algorithm(reader, "local_algorithm", s.local_algorithm);
  const std::string handling =
      reader.string_or("constraint_handling", to_string(s.constraint_handling));
  if (const auto h = constraint_handling_from_string(handling)) {
    s.constraint_handling = *h;
  } else {
    throw InputError(join_path(path, "constraint_handling"),
                     "expected \"auto\", \"native\" or \"auglag\", got \"" + handling + "\"");
  }
  s.ftol_rel = reader.number_or("ftol_rel", s.ftol_rel);
  s.ftol_abs = reader.number_or("ftol_abs", s.ftol_abs);
  s.xtol_rel = reader.number_or("xtol_rel", s.xtol_rel);
  s.xtol_abs = reader.number_or("xtol_abs", s.xtol_abs);
  s.initial_step = reader.number_or("initial_step", s.initial_step);
  const std::int64_t population = reader.integer_or("population", s.population);
  if (population < 0 || population > INT_MAX) {
    throw InputError(
        join_path(path, "population"),
        "expected a whole number >= 0 (0: NLopt's default), got " + std::to_string(population));
  }
  s.population = static_cast<int>(population);
  s.feasibility_tolerance = reader.number_or("feasibility_tolerance", s.feasibility_tolerance);
  s.project_start = reader.boolean_or("project_start", s.project_start);
  s.objective_scaling = reader.string_or("objective_scaling", s.objective_scaling);
  s.budget = read_budget(reader, s.budget);
  reader.finish();
  throw_if_invalid(first_invalid(s), path);
  return s;
}

nlohmann::json NloptSettings::to_json() const {
  return {{"backend", "nlopt"},
          {"algorithm", algorithm},
          {"local_algorithm", local_algorithm},
          {"constraint_handling", to_string(constraint_handling)},
          {"ftol_rel", ftol_rel},
          {"ftol_abs", ftol_abs},
          {"xtol_rel", xtol_rel},
          {"xtol_abs", xtol_abs},
          {"initial_step", initial_step},
          {"population", population},
          {"feasibility_tolerance", feasibility_tolerance},
          {"project_start", project_start},
          {"objective_scaling", objective_scaling},
          {"budget", budget_to_json(budget)}};
}

// ---- NloptSolver --------------------------------------------------------------------------------

NloptSolver::NloptSolver(NloptSettings settings)
    : settings_(std::move(settings)), work_(std::make_unique<Workspace>()) {
  if (const std::string error = settings_.validation_error(); !error.empty()) {
    throw std::invalid_argument("NloptSettings: " + error);
  }
  // Canonical names (an "NLOPT_" prefix set in code is dropped, as from_json does).
  settings_.algorithm = std::string(algorithm_name(*find_algorithm(settings_.algorithm)));
  settings_.local_algorithm =
      std::string(algorithm_name(*find_algorithm(settings_.local_algorithm)));
}

NloptSolver::~NloptSolver() = default;

Result NloptSolver::solve(const Problem& problem, const SolveRequest& request) {
  Workspace& w = *work_;
  w.guard.arm(problem, settings_.budget, settings_.feasibility_tolerance, request.record_trace);
  w.settings = &settings_;
  w.calls = 0;
  Proposal proposal;
  std::string prefix;
  try {
    const Eigen::Index n = problem.dimension();
    if (const std::string bad = start_error(request, n, 1); !bad.empty()) {
      proposal.message = "nlopt: " + bad;
      return finish_result(w.guard, std::move(proposal));
    }
    w.prepare(problem);
    w.nlopt_x = local_start(problem, request);
    std::string projection_note;
    if (settings_.project_start) {
      const bool slsqp = settings_.algorithm == "LD_SLSQP";
      const StartProjection projected = project_start(
          problem, w.nlopt_x, settings_.feasibility_tolerance, slsqp ? kSlsqpStartInterior : 0.0);
      if (projected.moved) {
        w.nlopt_x = projected.x;
        projection_note =
            "; start projected (violation " + number_text(projected.violation_before) + " -> " +
            number_text(projected.violation_after) + ", " + std::to_string(projected.steps) +
            (projected.steps == 1 ? " step" : " steps") + (slsqp ? ", off the bounds)" : ")");
      }
    }
    proposal.x = w.nlopt_x;  // the start, until NLopt has evaluated something

    const Plan plan = plan_for(settings_, problem);
    if (!plan.refusal.empty()) {
      proposal.message = "nlopt: " + plan.refusal;
      return finish_result(w.guard, std::move(proposal));
    }
    // objective_scaling: NLopt minimises scale * f, scale = min(1, 100 / max|grad f(start)|)
    // (Ipopt's gradient-based rule); the gradient at the start costs one evaluation.
    w.objective_scale = 1.0;
    std::string scaling_note;
    if (scales_objective(settings_) && w.guard.admits(w.gradient_cost)) {
      cost_and_gradient(w.guard, w.nlopt_x, w.gradient);
      const double largest = w.gradient.cwiseAbs().maxCoeff();
      if (std::isfinite(largest) && largest > kScaledMaxGradient) {
        w.objective_scale = kScaledMaxGradient / largest;
        scaling_note = "; objective scaled by " + number_text(w.objective_scale);
      }
    }
    OptHandle opt = configured(plan.outer, settings_, problem, w.objective_scale);
    if (plan.wrapped) {
      OptHandle inner = configured(*plan.wrapped, settings_, problem, w.objective_scale);
      check(nlopt_set_local_optimizer(opt.get(), inner.get()), opt.get(), "set_local_optimizer");
      prefix = "constraints via ";
      prefix += algorithm_name(plan.outer);
      prefix += "(";
      prefix += algorithm_name(*plan.wrapped);
      prefix += "): ";
    }
    w.outer = opt.get();
    // A global algorithm's first point is a sample, which may be NaN where others are not.
    w.local_start = !is_global(plan.outer) && !(plan.wrapped && is_global(*plan.wrapped));
    w.gradient_cost = problem.has_gradient() ? 1 : 1 + n;
    check(nlopt_set_min_objective(opt.get(), &objective, &w), opt.get(), "set_min_objective");
    if (problem.num_inequalities() > 0) {
      check(nlopt_add_inequality_mconstraint(opt.get(),
                                             static_cast<unsigned>(problem.num_inequalities()),
                                             &inequality_constraints, &w, w.c_tolerance.data()),
            opt.get(), "add_inequality_mconstraint");
    }
    if (problem.num_equalities() > 0) {
      check(
          nlopt_add_equality_mconstraint(opt.get(), static_cast<unsigned>(problem.num_equalities()),
                                         &equality_constraints, &w, w.d_tolerance.data()),
          opt.get(), "add_equality_mconstraint");
    }
    const Budget& b = settings_.budget;
    check(nlopt_set_maxeval(opt.get(), maxeval_for(b)), opt.get(), "set_maxeval");
    check(nlopt_set_maxtime(opt.get(), b.max_seconds), opt.get(), "set_maxtime");
    if (std::isfinite(b.target_cost)) {
      check(nlopt_set_stopval(opt.get(), b.target_cost * w.objective_scale), opt.get(),
            "set_stopval");
    }
    // NLopt's Mersenne Twister takes 32 bits: fold the 64-bit seed so that every bit counts.
    nlopt_srand(static_cast<unsigned long>((request.seed ^ (request.seed >> 32)) & 0xffffffffULL));

    double nlopt_cost = kInf;
    const nlopt_result r = nlopt_optimize(opt.get(), w.nlopt_x.data(), &nlopt_cost);
    const bool luksan_limit = is_luksan_limit(r, w, plan, opt.get());
    proposal.status = luksan_limit ? Status::kConverged : status_for(r, w);
    proposal.message =
        prefix + describe(r, w, opt.get(), luksan_limit) + projection_note + scaling_note;
    // NLopt's own answer stands when it ended by itself: it ranks points by its own merit (the
    // guard would prefer a slightly infeasible point of lower cost, within the tolerance).
    proposal.authoritative =
        !w.guard.stopped() && (r > 0 || r == NLOPT_ROUNDOFF_LIMITED || luksan_limit);
    if (w.calls > 0) proposal.x = w.nlopt_x;
  } catch (const std::exception& e) {
    w.guard.fail(e.what());
    proposal.message = prefix + "nlopt: " + e.what();
  } catch (...) {
    w.guard.fail("unknown exception");
    proposal.message = prefix + "nlopt: unknown exception";
  }
  w.outer = nullptr;
  proposal.iterations = w.calls;
  return finish_result(w.guard, std::move(proposal));
}

std::unique_ptr<Solver> make_nlopt_solver(const nlohmann::json& spec, const std::string& path) {
  return std::make_unique<NloptSolver>(NloptSettings::from_json(spec, path));
}

}  // namespace etdmpc::solvers
