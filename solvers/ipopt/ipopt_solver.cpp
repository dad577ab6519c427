#include "solvers/ipopt/ipopt_solver.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <exception>
#include <iostream>
#include <limits>
#include <mutex>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <utility>
#include <vector>

#include <IpIpoptApplication.hpp>
#include <IpJournalist.hpp>
#include <IpTNLP.hpp>

#include "common/did_you_mean.hpp"
#include "common/json_reader.hpp"
#include "solvers/derivatives.hpp"
#include "solvers/evaluation_guard.hpp"
#include "solvers/solve_result.hpp"
#include "solvers/solver_spec.hpp"

namespace etdmpc::solvers {
namespace {

using Ipopt::Index;
using Ipopt::Number;

/// Beyond Ipopt's nlp_lower_bound_inf / nlp_upper_bound_inf (-1e19 / 1e19): "no bound".
constexpr double kIpoptNoBound = 2e19;
/// Ipopt's own max_iter default, used when budget.iterations is 0.
constexpr std::int64_t kDefaultMaxIterations = 3000;
/// Ipopt's error lines kept in Result::message at most (they can be long option dumps).
constexpr std::size_t kMaxLogInMessage = 400;

const std::vector<std::string> kHessians{"limited-memory", "exact"};
const std::vector<std::string> kMuStrategies{"adaptive", "monotone"};
// "equilibration-based" needs HSL's MC19, which this build lacks; "user-scaling" needs scaling
// callbacks the Problem interface does not have.
const std::vector<std::string> kScalingMethods{"gradient-based", "none"};
const std::vector<std::string> kAugSolvers{"extended", "sherman-morrison"};
/// Ipopt's print levels (J_NONE .. J_ALL).
constexpr std::int64_t kMaxPrintLevel = 12;
// Debian's Ipopt 3.11 has MUMPS compiled in; the HSL solvers would need a libhsl.so that is not
// installed, and a failed load prints to stdout, so only "mumps" is accepted.
const std::vector<std::string> kLinearSolvers{"mumps"};

/// Ipopt 3.11's MUMPS interface is not thread-safe (MUMPS and its MPI stub keep global state):
/// one Ipopt run at a time in this process.
std::mutex& ipopt_run_mutex() {
  static std::mutex mutex;
  return mutex;
}

bool contains(const std::vector<std::string>& names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

std::optional<SettingError> positive_error(const char* field, double value) {
  if (std::isfinite(value) && value > 0.0) return std::nullopt;
  return SettingError{field, "expected a finite number > 0, got " + number_text(value)};
}

std::optional<SettingError> first_invalid(const IpoptSettings& s) {
  if (s.hessian == "exact") {
    return SettingError{"hessian",
                        "\"exact\" is not available: the Problem interface has no second "
                        "derivatives (no Hessian of the Lagrangian); use \"limited-memory\""};
  }
  if (s.hessian != "limited-memory") {
    return SettingError{"hessian", unknown_name("Hessian", s.hessian, {"limited-memory"})};
  }
  if (auto e = positive_error("tol", s.tol)) return e;
  if (auto e = positive_error("acceptable_tol", s.acceptable_tol)) return e;
  if (auto e = positive_error("constr_viol_tol", s.constr_viol_tol)) return e;
  if (!std::isfinite(s.feasibility_tolerance) || s.feasibility_tolerance < 0.0) {
    return SettingError{"feasibility_tolerance", "expected a finite number >= 0, got " +
                                                     number_text(s.feasibility_tolerance)};
  }
  if (auto e = positive_error("dual_inf_tol", s.dual_inf_tol)) return e;
  if (auto e = positive_error("obj_scaling_factor", s.obj_scaling_factor)) return e;
  if (auto e = positive_error("mu_init", s.mu_init)) return e;
  for (const auto& [field, value] :
       {std::pair{"bound_push", s.bound_push}, std::pair{"bound_frac", s.bound_frac}}) {
    if (!(value > 0.0 && value <= 0.5)) {
      return SettingError{field, "expected a number in (0, 0.5], got " + number_text(value)};
    }
  }
  if (s.limited_memory_max_history < 1 || s.limited_memory_max_history > 1000) {
    return SettingError{"limited_memory_max_history",
                        "expected a whole number in [1, 1000], got " +
                            std::to_string(s.limited_memory_max_history)};
  }
  if (s.print_level < 0 || s.print_level > kMaxPrintLevel) {
    return SettingError{"print_level",
                        "expected a whole number in [0, 12] (0: silent; 5: "
                        "Ipopt's iteration table), got " +
                            std::to_string(s.print_level)};
  }
  if (!contains(kAugSolvers, s.limited_memory_aug_solver)) {
    return SettingError{
        "limited_memory_aug_solver",
        unknown_name("limited_memory_aug_solver", s.limited_memory_aug_solver, kAugSolvers)};
  }
  if (!contains(kScalingMethods, s.nlp_scaling_method)) {
    return SettingError{"nlp_scaling_method",
                        unknown_name("nlp_scaling_method", s.nlp_scaling_method, kScalingMethods)};
  }
  if (!contains(kMuStrategies, s.mu_strategy)) {
    return SettingError{"mu_strategy", unknown_name("mu_strategy", s.mu_strategy, kMuStrategies)};
  }
  if (!contains(kLinearSolvers, s.linear_solver)) {
    return SettingError{"linear_solver",
                        unknown_name("linear solver", s.linear_solver, kLinearSolvers) +
                            "; this Ipopt build has MUMPS only"};
  }
  const Budget& b = s.budget;
  if (auto e = b.first_invalid()) return e;
  if (b.max_iterations > std::numeric_limits<Index>::max()) {
    return SettingError{"budget.iterations",
                        "expected a whole number in [0, 2^31 - 1] (0: Ipopt's default 3000), got " +
                            std::to_string(b.max_iterations)};
  }
  return std::nullopt;
}

// ---- names of Ipopt's outcomes ------------------------------------------------------------------

struct Outcome {
  const char* name;         ///< the ApplicationReturnStatus enumerator's name
  const char* description;  ///< Ipopt's own EXIT line, without "EXIT: "
  Status status;            ///< our status before the feasibility and budget checks
};

Outcome outcome_of(Ipopt::ApplicationReturnStatus status) {
  using S = Ipopt::ApplicationReturnStatus;
  switch (status) {
    case S::Solve_Succeeded:
      return {"Solve_Succeeded", "Optimal Solution Found", Status::kConverged};
    case S::Solved_To_Acceptable_Level:
      return {"Solved_To_Acceptable_Level",
              "Solved To Acceptable Level (acceptable_tol, not tol, was met)", Status::kConverged};
    case S::Infeasible_Problem_Detected:
      return {"Infeasible_Problem_Detected",
              "Converged to a point of local infeasibility. Problem may be infeasible",
              Status::kInfeasible};
    case S::Search_Direction_Becomes_Too_Small:
      return {"Search_Direction_Becomes_Too_Small", "Search Direction is becoming Too Small",
              Status::kConverged};
    case S::Diverging_Iterates:
      return {"Diverging_Iterates", "Iterates diverging; problem might be unbounded",
              Status::kFailed};
    case S::User_Requested_Stop:
      return {"User_Requested_Stop", "Stopping optimization at current point as requested",
              Status::kFailed};  // replaced by the reason our callback recorded
    case S::Feasible_Point_Found:
      return {"Feasible_Point_Found", "Feasible point for square problem found",
              Status::kConverged};
    case S::Maximum_Iterations_Exceeded:
      return {"Maximum_Iterations_Exceeded", "Maximum Number of Iterations Exceeded",
              Status::kMaxIterations};
    case S::Restoration_Failed:
      return {"Restoration_Failed", "Restoration Failed", Status::kFailed};
    case S::Error_In_Step_Computation:
      return {"Error_In_Step_Computation", "Error in step computation", Status::kFailed};
    case S::Maximum_CpuTime_Exceeded:
      return {"Maximum_CpuTime_Exceeded", "Maximum CPU time exceeded", Status::kMaxTime};
    case S::Not_Enough_Degrees_Of_Freedom:
      return {"Not_Enough_Degrees_Of_Freedom", "Problem has too few degrees of freedom",
              Status::kFailed};
    case S::Invalid_Problem_Definition:
      return {"Invalid_Problem_Definition",
              "Problem has inconsistent variable bounds or "
              "constraint sides",
              Status::kFailed};
    case S::Invalid_Option:
      return {"Invalid_Option", "Invalid option", Status::kFailed};
    case S::Invalid_Number_Detected:
      return {"Invalid_Number_Detected", "Invalid number in NLP function or derivative detected",
              Status::kFailed};
    case S::Unrecoverable_Exception:
      return {"Unrecoverable_Exception", "Unrecoverable exception", Status::kFailed};
    case S::NonIpopt_Exception_Thrown:
      return {"NonIpopt_Exception_Thrown", "Some uncaught non-Ipopt exception", Status::kFailed};
    case S::Insufficient_Memory:
      return {"Insufficient_Memory", "Not enough memory", Status::kFailed};
    case S::Internal_Error:
      return {"Internal_Error", "Internal error", Status::kFailed};
  }
  return {"Unknown_ApplicationReturnStatus", "unknown status", Status::kFailed};
}

// ---- the TNLP adapter ---------------------------------------------------------------------------

/// Ipopt's multipliers at the end of a solve, for a warm start of the next one.
struct Multipliers {
  Eigen::VectorXd z_lower, z_upper, lambda;
};

/// solvers::Problem as Ipopt's TNLP, for one solve, through the guard (which counts, checks the
/// budget and keeps the best feasible point). Owns the per-solve caches. Every callback catches
/// the problem's exceptions (Ipopt must not see them) and returns false.
class ProblemNlp final : public Ipopt::TNLP {
 public:
  ProblemNlp(EvaluationGuard& guard, Eigen::VectorXd start, const Multipliers* warm_start)
      : guard_(guard),
        start_(std::move(start)),
        warm_start_(warm_start),
        n_(guard.dimension()),
        p_(guard.num_inequalities()),
        q_(guard.num_equalities()),
        min_iteration_cost_(guard.has_gradient() ? 1 : 1 + guard.dimension()) {
    cost_x_.resize(n_);
    gradient_.resize(n_);
    step_x_.resize(n_);
    constraint_x_.resize(n_);
    c_.resize(p_);
    d_.resize(q_);
    jacobian_c_.resize(p_, n_);
    jacobian_d_.resize(q_, n_);
    scratch_c_.resize(p_);
    scratch_d_.resize(q_);
  }

  // -- what solve() reads afterwards --
  std::int64_t iterations() const { return iterations_; }
  bool finalized() const { return finalized_; }
  const Eigen::VectorXd& final_x() const { return final_x_; }
  const Multipliers& final_multipliers() const { return final_multipliers_; }
  /// f(x) if x is one of the last points evaluated (so the record needs no recomputation).
  std::optional<double> seen_cost(const Eigen::VectorXd& x) const {
    for (const auto& [point, cost] : recent_) {
      if (point.size() == x.size() && point == x) return cost;
    }
    return std::nullopt;
  }

  // -- Ipopt::TNLP --
  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = n_;
    m = p_ + q_;
    nnz_jac_g = m * n;  // dense
    nnz_h_lag = 0;      // limited-memory: no Hessian structure
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index, Number* x_l, Number* x_u, Index, Number* g_l, Number* g_u) override {
    std::copy_n(guard_.lower().data(), n_, x_l);
    std::copy_n(guard_.upper().data(), n_, x_u);
    for (Index r = 0; r < p_; ++r) {  // c(x) <= 0
      g_l[r] = -kIpoptNoBound;
      g_u[r] = 0.0;
    }
    for (Index r = p_; r < p_ + q_; ++r) {  // d(x) = 0
      g_l[r] = 0.0;
      g_u[r] = 0.0;
    }
    return true;
  }

  bool get_starting_point(Index, bool init_x, Number* x, bool init_z, Number* z_l, Number* z_u,
                          Index, bool init_lambda, Number* lambda) override {
    if (init_x) std::copy_n(start_.data(), n_, x);
    if ((init_z || init_lambda) && warm_start_ == nullptr) return false;
    if (init_z) {
      std::copy_n(warm_start_->z_lower.data(), n_, z_l);
      std::copy_n(warm_start_->z_upper.data(), n_, z_u);
    }
    if (init_lambda) std::copy_n(warm_start_->lambda.data(), p_ + q_, lambda);
    return true;
  }

  bool eval_f(Index, const Number* x, bool, Number& obj_value) override {
    return guarded([&] {
      if (!cost_at(x)) return false;
      obj_value = cost_;
      return std::isfinite(cost_);
    });
  }

  bool eval_grad_f(Index, const Number* x, bool, Number* grad_f) override {
    return guarded([&] {
      if (!cost_at(x) || !std::isfinite(cost_)) return false;
      if (!gradient_valid_ && !difference_gradient()) return false;
      std::copy_n(gradient_.data(), n_, grad_f);
      return gradient_.allFinite();
    });
  }

  bool eval_g(Index, const Number* x, bool, Index, Number* g) override {
    return guarded([&] {
      constraints_at(x);
      std::copy_n(c_.data(), p_, g);
      std::copy_n(d_.data(), q_, g + p_);
      return c_.allFinite() && d_.allFinite();
    });
  }

  bool eval_jac_g(Index, const Number* x, bool, Index, Index, Index* i_row, Index* j_col,
                  Number* values) override {
    if (values == nullptr) {  // structure only: dense, row by row
      Index k = 0;
      for (Index r = 0; r < p_ + q_; ++r) {
        for (Index j = 0; j < n_; ++j, ++k) {
          i_row[k] = r;
          j_col[k] = j;
        }
      }
      return true;
    }
    return guarded([&] {
      constraints_at(x);
      const Eigen::Map<const Eigen::VectorXd> xv(x, n_);
      if (p_ > 0) inequality_jacobian(guard_, xv, c_, jacobian_c_, scratch_c_);
      if (q_ > 0) equality_jacobian(guard_, xv, d_, jacobian_d_, scratch_d_);
      Index k = 0;
      for (Index r = 0; r < p_; ++r) {
        for (Index j = 0; j < n_; ++j) values[k++] = jacobian_c_(r, j);
      }
      for (Index r = 0; r < q_; ++r) {
        for (Index j = 0; j < n_; ++j) values[k++] = jacobian_d_(r, j);
      }
      return jacobian_c_.allFinite() && jacobian_d_.allFinite();
    });
  }

  bool intermediate_callback(Ipopt::AlgorithmMode, Index iter, Number, Number, Number, Number,
                             Number, Number, Number, Number, Index, const Ipopt::IpoptData*,
                             Ipopt::IpoptCalculatedQuantities*) override {
    iterations_ = iter;
    // Our budget checks, once per iteration: a stop recorded (a refused evaluation, the target,
    // an exception), the next iteration's minimum cost (1, or n + 1 without a gradient), time.
    return guard_.admits(min_iteration_cost_);
  }

  void finalize_solution(Ipopt::SolverReturn, Index, const Number* x, const Number* z_l,
                         const Number* z_u, Index m, const Number*, const Number* lambda, Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    if (x == nullptr) return;
    final_x_ = Eigen::Map<const Eigen::VectorXd>(x, n_);
    if (z_l != nullptr && z_u != nullptr && (m == 0 || lambda != nullptr)) {
      final_multipliers_.z_lower = Eigen::Map<const Eigen::VectorXd>(z_l, n_);
      final_multipliers_.z_upper = Eigen::Map<const Eigen::VectorXd>(z_u, n_);
      final_multipliers_.lambda = Eigen::VectorXd::Zero(m);
      if (m > 0) final_multipliers_.lambda = Eigen::Map<const Eigen::VectorXd>(lambda, m);
    }
    finalized_ = true;
  }

 private:
  /// Runs a callback body; an exception becomes `false` and is remembered (the first one).
  /// After one, no callback calls the problem again: the solve is over.
  template <typename Body>
  bool guarded(Body&& body) {
    if (guard_.failed()) return false;
    try {
      return body();
    } catch (const std::exception& e) {
      guard_.fail(e.what());
    } catch (...) {
      guard_.fail("unknown exception");
    }
    return false;
  }

  static bool same_point(const Eigen::VectorXd& cached, bool valid, const Number* x) {
    return valid && std::equal(cached.data(), cached.data() + cached.size(), x);
  }

  /// Makes cost_ hold f(x) (and gradient_ the exact gradient when the problem has one),
  /// evaluating only when x is not the cached point. False when the guard refuses (budget,
  /// target, time): Ipopt then backtracks, and the next intermediate_callback stops it.
  bool cost_at(const Number* x) {
    if (same_point(cost_x_, cost_valid_, x)) return true;
    if (!guard_.admits(1)) return false;
    cost_valid_ = false;
    gradient_valid_ = false;
    cost_x_ = Eigen::Map<const Eigen::VectorXd>(x, n_);
    if (guard_.has_gradient()) {
      // Ipopt asks for grad f at (nearly) every point where it asks for f: computing both in
      // one call makes the pair cost one evaluation.
      cost_ = cost_and_gradient(guard_, cost_x_, gradient_).cost;
      gradient_valid_ = true;
    } else {
      cost_ = guard_.cost(cost_x_);
    }
    cost_valid_ = true;
    recent_[recent_next_] = {cost_x_, cost_};
    recent_next_ = (recent_next_ + 1) % recent_.size();
    return true;
  }

  /// Forward differences at cost_x_ reusing cost_ (so the gradient costs n more evaluations,
  /// n + 1 with the cost), with derivatives.hpp's steps (never outside the bounds).
  bool difference_gradient() {
    if (!guard_.admits(n_)) return false;
    step_x_ = cost_x_;
    for (Index i = 0; i < n_; ++i) {
      const double h = difference_step(cost_x_[i], guard_.lower()[i], guard_.upper()[i]);
      step_x_[i] = cost_x_[i] + h;
      const double f = guard_.cost(step_x_);
      gradient_[i] = (f - cost_) / (step_x_[i] - cost_x_[i]);
      step_x_[i] = cost_x_[i];
    }
    gradient_valid_ = true;
    return true;
  }

  /// Makes c_ and d_ hold c(x) and d(x), evaluating only when x is not the cached point.
  void constraints_at(const Number* x) {
    if (p_ + q_ == 0 || same_point(constraint_x_, constraints_valid_, x)) return;
    constraints_valid_ = false;
    constraint_x_ = Eigen::Map<const Eigen::VectorXd>(x, n_);
    guard_.inequalities(constraint_x_, c_);
    guard_.equalities(constraint_x_, d_);
    constraints_valid_ = true;
  }

  EvaluationGuard& guard_;
  const Eigen::VectorXd start_;
  const Multipliers* warm_start_;
  const Index n_, p_, q_;
  const std::int64_t min_iteration_cost_;

  std::int64_t iterations_ = 0;

  // The last point whose cost (and gradient) was computed.
  Eigen::VectorXd cost_x_;
  double cost_ = 0.0;
  Eigen::VectorXd gradient_;
  bool cost_valid_ = false;
  bool gradient_valid_ = false;
  Eigen::VectorXd step_x_;  // forward-difference buffer

  // The last point whose constraints were computed, and the Jacobian workspace.
  Eigen::VectorXd constraint_x_;
  Eigen::VectorXd c_, d_;
  bool constraints_valid_ = false;
  Eigen::MatrixXd jacobian_c_, jacobian_d_;
  Eigen::VectorXd scratch_c_, scratch_d_;

  // The last few points evaluated and their costs: Ipopt's final point is almost always one.
  std::array<std::pair<Eigen::VectorXd, double>, 8> recent_;
  std::size_t recent_next_ = 0;

  bool finalized_ = false;
  Eigen::VectorXd final_x_;
  Multipliers final_multipliers_;
};

}  // namespace

// ---- settings -----------------------------------------------------------------------------------

std::string IpoptSettings::validation_error() const { return error_text(first_invalid(*this)); }

IpoptSettings IpoptSettings::from_json(const nlohmann::json& spec, const std::string& path) {
  JsonObjectReader reader(spec, path);
  check_backend_field(reader, "ipopt");
  IpoptSettings s;
  s.hessian = reader.string_or("hessian", s.hessian);
  s.tol = reader.number_or("tol", s.tol);
  s.acceptable_tol = reader.number_or("acceptable_tol", s.acceptable_tol);
  s.constr_viol_tol = reader.number_or("constr_viol_tol", s.constr_viol_tol);
  s.feasibility_tolerance = reader.number_or("feasibility_tolerance", s.feasibility_tolerance);
  s.mu_strategy = reader.string_or("mu_strategy", s.mu_strategy);
  s.linear_solver = reader.string_or("linear_solver", s.linear_solver);
  s.warm_start_multipliers = reader.boolean_or("warm_start_multipliers", s.warm_start_multipliers);
  s.limited_memory_max_history =
      reader.integer_or("limited_memory_max_history", s.limited_memory_max_history);
  s.limited_memory_aug_solver =
      reader.string_or("limited_memory_aug_solver", s.limited_memory_aug_solver);
  s.dual_inf_tol = reader.number_or("dual_inf_tol", s.dual_inf_tol);
  s.obj_scaling_factor = reader.number_or("obj_scaling_factor", s.obj_scaling_factor);
  s.nlp_scaling_method = reader.string_or("nlp_scaling_method", s.nlp_scaling_method);
  s.bound_push = reader.number_or("bound_push", s.bound_push);
  s.bound_frac = reader.number_or("bound_frac", s.bound_frac);
  s.mu_init = reader.number_or("mu_init", s.mu_init);
  s.print_level = reader.integer_or("print_level", s.print_level);
  s.budget = read_budget(reader, s.budget);
  reader.finish();
  throw_if_invalid(first_invalid(s), path);
  return s;
}

nlohmann::json IpoptSettings::to_json() const {
  return {{"backend", "ipopt"},
          {"hessian", hessian},
          {"tol", tol},
          {"acceptable_tol", acceptable_tol},
          {"constr_viol_tol", constr_viol_tol},
          {"feasibility_tolerance", feasibility_tolerance},
          {"mu_strategy", mu_strategy},
          {"linear_solver", linear_solver},
          {"warm_start_multipliers", warm_start_multipliers},
          {"limited_memory_max_history", limited_memory_max_history},
          {"limited_memory_aug_solver", limited_memory_aug_solver},
          {"dual_inf_tol", dual_inf_tol},
          {"obj_scaling_factor", obj_scaling_factor},
          {"nlp_scaling_method", nlp_scaling_method},
          {"bound_push", bound_push},
          {"bound_frac", bound_frac},
          {"mu_init", mu_init},
          {"print_level", print_level},
          {"budget", budget_to_json(budget)}};
}

// ---- the solver ---------------------------------------------------------------------------------

struct IpoptSolver::Impl {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app;
  /// Ipopt's error-level output (the only journal: nothing goes to the console).
  std::ostringstream log;
  /// The previous solve's final multipliers, when it ended usable.
  std::optional<Multipliers> previous;
  /// The problem as Ipopt's callbacks see it: counted, within the budget, best point kept.
  EvaluationGuard guard;

  std::string take_log() {
    std::string text = log.str();
    log.str("");
    log.clear();
    while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.pop_back();
    if (text.size() > kMaxLogInMessage) {
      text.resize(kMaxLogInMessage);
      text += "...";
    }
    return text;
  }
};

IpoptSolver::IpoptSolver(IpoptSettings settings)
    : settings_(std::move(settings)), impl_(std::make_unique<Impl>()) {
  if (const std::string error = settings_.validation_error(); !error.empty()) {
    throw std::invalid_argument("IpoptSettings: " + error);
  }
  // No console journal: Ipopt prints nothing, whatever its print levels. Error-level lines go
  // to impl_->log instead, for Result::message.
  impl_->app = new Ipopt::IpoptApplication(/*create_console_out=*/false);
  auto* capture = new Ipopt::StreamJournal("etdmpc-errors", Ipopt::J_ERROR);
  capture->SetOutputStream(&impl_->log);
  impl_->app->Jnlst()->AddJournal(Ipopt::SmartPtr<Ipopt::Journal>(capture));
  if (settings_.print_level > 0) {  // asked for: Ipopt's own output, on stderr
    auto* console = new Ipopt::StreamJournal(
        "etdmpc-stderr", static_cast<Ipopt::EJournalLevel>(settings_.print_level));
    console->SetOutputStream(&std::cerr);
    impl_->app->Jnlst()->AddJournal(Ipopt::SmartPtr<Ipopt::Journal>(console));
  }

  Ipopt::OptionsList& options = *impl_->app->Options();
  const Budget& budget = settings_.budget;
  const Index max_iter =
      static_cast<Index>(budget.max_iterations > 0 ? budget.max_iterations : kDefaultMaxIterations);
  bool ok = true;
  ok &= options.SetIntegerValue("print_level", 0);
  ok &= options.SetStringValue("sb", "yes");
  ok &= options.SetStringValue("hessian_approximation", settings_.hessian);
  ok &= options.SetNumericValue("tol", settings_.tol);
  ok &= options.SetNumericValue("acceptable_tol", settings_.acceptable_tol);
  ok &= options.SetNumericValue("constr_viol_tol", settings_.constr_viol_tol);
  // An "acceptable" point must not be one our feasibility test calls infeasible (Ipopt's
  // default acceptable_constr_viol_tol is 1e-2).
  ok &=
      options.SetNumericValue("acceptable_constr_viol_tol",
                              std::max(settings_.feasibility_tolerance, settings_.constr_viol_tol));
  ok &= options.SetStringValue("mu_strategy", settings_.mu_strategy);
  ok &= options.SetIntegerValue("limited_memory_max_history",
                                static_cast<Index>(settings_.limited_memory_max_history));
  ok &= options.SetStringValue("limited_memory_aug_solver", settings_.limited_memory_aug_solver);
  ok &= options.SetNumericValue("dual_inf_tol", settings_.dual_inf_tol);
  ok &= options.SetNumericValue("obj_scaling_factor", settings_.obj_scaling_factor);
  ok &= options.SetStringValue("nlp_scaling_method", settings_.nlp_scaling_method);
  ok &= options.SetNumericValue("bound_push", settings_.bound_push);
  ok &= options.SetNumericValue("bound_frac", settings_.bound_frac);
  ok &= options.SetNumericValue("mu_init", settings_.mu_init);
  ok &= options.SetStringValue("linear_solver", settings_.linear_solver);
  ok &= options.SetIntegerValue("max_iter", max_iter);
  // budget.seconds is NOT passed as max_cpu_time: 3.11 measures the CPU time of the whole
  // process, which other threads inflate; intermediate_callback checks wall time instead.
  // Iterates never leave the bounds (the problem may be undefined outside), and the returned
  // point is projected onto them.
  ok &= options.SetNumericValue("bound_relax_factor", 0.0);
  ok &= options.SetStringValue("honor_original_bounds", "yes");
  ok &= options.SetStringValue("warm_start_init_point", "no");
  // "" skips the options file: Initialize() would read ./ipopt.opt.
  if (!ok || impl_->app->Initialize("") != Ipopt::Solve_Succeeded) {
    throw std::invalid_argument("IpoptSolver: Ipopt refused its options: " + impl_->take_log());
  }
  impl_->take_log();
}

IpoptSolver::~IpoptSolver() = default;

Result IpoptSolver::solve(const Problem& problem, const SolveRequest& request) {
  EvaluationGuard& guard = impl_->guard;
  guard.arm(problem, settings_.budget, settings_.feasibility_tolerance, request.record_trace);
  Proposal proposal;
  Eigen::VectorXd final_x;  // Ipopt's final point, clipped, when it gave one
  std::optional<Multipliers> final_multipliers;
  try {
    const Eigen::Index n = problem.dimension();
    if (const std::string bad = start_error(request, n, 1); !bad.empty()) {
      proposal.message = "ipopt: " + bad;
      return finish_result(guard, std::move(proposal));
    }
    const Eigen::VectorXd start = local_start(problem, request);

    const Index m = problem.num_inequalities() + problem.num_equalities();
    const Multipliers* warm = nullptr;
    if (settings_.warm_start_multipliers && impl_->previous &&
        impl_->previous->z_lower.size() == n && impl_->previous->lambda.size() == m) {
      warm = &*impl_->previous;
    }
    impl_->app->Options()->SetStringValue("warm_start_init_point", warm ? "yes" : "no");

    auto* nlp = new ProblemNlp(guard, start, warm);
    const Ipopt::SmartPtr<Ipopt::TNLP> owner(nlp);  // keeps nlp alive until the end
    Ipopt::ApplicationReturnStatus ipopt_status;
    {
      const std::lock_guard<std::mutex> lock(ipopt_run_mutex());
      ipopt_status = impl_->app->OptimizeTNLP(owner);
    }
    const Outcome outcome = outcome_of(ipopt_status);
    const std::string ipopt_log = impl_->take_log();
    proposal.iterations = nlp->iterations();

    // Our own stops replace Ipopt's status in finish_result: a refused evaluation may surface
    // as a line-search or restoration failure.
    std::string why;
    if (guard.stopped() && !guard.failed()) {
      why = guard.stop_message();
      if (guard.stop_reason() == Status::kMaxEvaluations) {
        why += " (" + std::to_string(guard.evaluations()) + " used)";
      }
    } else if (ipopt_status == Ipopt::User_Requested_Stop && !guard.failed()) {
      why = "stopped without a recorded reason";
    }
    // Messages in Ipopt's words first.
    std::string& message = proposal.message;
    message = "Ipopt: ";
    message += outcome.name;
    message += " (";
    message += outcome.description;
    message += ')';
    if (guard.failed())
      message = "ipopt: the problem threw: " + guard.stop_message() + "; " + message;
    if (!why.empty()) message += "; " + why;
    message += "; " + std::to_string(proposal.iterations) + " iterations, " +
               std::to_string(guard.evaluations()) + " evaluations";
    if (!ipopt_log.empty()) message += "; Ipopt said: " + ipopt_log;

    // Ipopt's final point stands when it converged by itself: a KKT point is never swapped for
    // a point that is better only inside the tolerances. Otherwise finish_result takes the
    // better of it and the best feasible point evaluated. Its cost is usually known: Ipopt's
    // final point is almost always among the last points evaluated.
    proposal.status = outcome.status;
    proposal.authoritative = !guard.stopped() && outcome.status == Status::kConverged;
    if (nlp->finalized() && nlp->final_x().allFinite()) {
      final_x = nlp->final_x().cwiseMax(problem.lower()).cwiseMin(problem.upper());
      proposal.x = final_x;
      proposal.cost = nlp->seen_cost(final_x);
      if (nlp->final_multipliers().z_lower.size() == n) {
        final_multipliers = nlp->final_multipliers();
      }
    } else {
      proposal.x = start;
    }
  } catch (const std::exception& e) {
    guard.fail(e.what());
    proposal.message = std::string("ipopt: ") + e.what();
  } catch (...) {
    guard.fail("unknown exception");
    proposal.message = "ipopt: unknown exception";
  }
  Result result = finish_result(guard, std::move(proposal));
  // The multipliers of a usable answer that is Ipopt's own point, for the next warm start.
  const bool own_point = final_x.size() > 0 && result.x == final_x;
  impl_->previous.reset();
  if (is_usable(result.status) && own_point && final_multipliers) {
    impl_->previous = std::move(final_multipliers);
  }
  return result;
}

std::unique_ptr<Solver> make_ipopt_solver(const nlohmann::json& spec, const std::string& path) {
  return std::make_unique<IpoptSolver>(IpoptSettings::from_json(spec, path));
}

}  // namespace etdmpc::solvers
