#pragma once
// The solver-agnostic interface: a Solver minimises a Problem within a Budget and returns a
// Result. A numerical outcome (budget spent, no feasible point) is a Status, never an exception;
// nothing a backend throws escapes solve().
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "solvers/budget.hpp"
#include "solvers/problem.hpp"

namespace etdmpc::solvers {

enum class Status {
  kConverged,       ///< the backend's own convergence test passed
  kTargetReached,   ///< f <= Budget::target_cost
  kMaxIterations,   ///< iteration budget spent (PSO's normal end: NIT iterations)
  kMaxEvaluations,  ///< evaluation budget spent
  kMaxTime,         ///< time budget spent
  kInfeasible,      ///< no point satisfying the inequality constraints was found
  kFailed,          ///< the backend failed (numerical error, exception); see Result::message
};

std::string to_string(Status status);
/// Inverse of to_string; std::nullopt for an unknown name.
std::optional<Status> status_from_string(const std::string& name);
/// A usable answer: everything except kInfeasible and kFailed.
bool is_usable(Status status);

/// The largest constraint violation, max(0, c_i(x), |d_j(x)|), that counts as feasible: a usable
/// Result violates no constraint by more. Backends with a "feasibility_tolerance" setting default
/// to it; PSO (no such setting: its search treats any violated inequality as +inf) and the
/// studies (compare, sweep) use it as it is.
inline constexpr double kFeasibilityTolerance = 1e-6;

/// One improvement of the best feasible cost during a solve (SolveRequest::record_trace): the
/// runtime-to-target measurements of etdmpc compare (COCO style) are read from these.
struct TracePoint {
  std::int64_t evaluations = 0;  ///< evaluations so far, this one included
  double seconds = 0.0;          ///< since the solve began
  double cost = 0.0;             ///< the new best cost among feasible points
};

struct Result {
  Eigen::VectorXd x;                                      ///< best point found
  double cost = std::numeric_limits<double>::infinity();  ///< f(x)
  Status status = Status::kFailed;
  std::string message;  ///< the backend's own words, for records
  /// Cost evaluations: one per Problem::cost(), per cost_and_gradient() and per column of
  /// cost_batch() that returned (EvaluationGuard counts them). Recomputing Result::cost at the
  /// returned point, when the backend did not know it, is not counted.
  std::int64_t evaluations = 0;
  std::int64_t iterations = 0;
  double seconds = 0.0;  ///< wall-clock time inside solve()
  /// With SolveRequest::record_trace: every evaluation that improved the best cost among the
  /// feasible points seen (finite cost, inside the bounds, violation within the backend's
  /// feasibility tolerance), in order. Empty otherwise.
  std::vector<TracePoint> trace;
};

struct SolveRequest {
  /// Points to start from (e.g. the shifted previous plan). Local backends use the first;
  /// population backends put all of them in the initial population. May be empty.
  std::vector<Eigen::VectorXd> starts;
  /// Seed of this solve's random stream (the closed loop keys it by seed, agent and instant).
  std::uint64_t seed = 0;
  /// Fill Result::trace (it costs a constraint evaluation per improvement, and the vector).
  bool record_trace = false;
};

/// Why one of the first `count` starts cannot be used for a problem of `dimension` variables
/// ("start 1 has 2 values, the problem has 3 variables", "start 0 has a non-finite value"), or ""
/// when all can. Local backends check the start they use, population backends every start.
std::string start_error(const SolveRequest& request, Eigen::Index dimension,
                        std::size_t count = std::numeric_limits<std::size_t>::max());

/// Where a local backend starts: the first start clipped into the bounds, else the box centre.
Eigen::VectorXd local_start(const Problem& problem, const SolveRequest& request);

class Solver {
 public:
  virtual ~Solver() = default;
  /// Minimises `problem`. Never throws: failures come back as Status::kFailed with a message.
  virtual Result solve(const Problem& problem, const SolveRequest& request) = 0;
  /// The backend's name, e.g. "pso".
  virtual std::string name() const = 0;
  /// The fully resolved settings (every default filled in), for records.
  virtual nlohmann::json settings() const = 0;
  /// settings() with the evaluation budget multiplied by `factor` (>= 1), as a spec for
  /// make_solver: what a problem `factor` times larger gets (the centralized baseline). This
  /// default scales the shared budget's evaluation, iteration and time limits that are set;
  /// backends whose budget is their own (PSO's iterations, pagmo's generations) scale that too.
  virtual nlohmann::json settings_with_budget_scaled(double factor) const;
};

/// `count` * factor rounded, at least `count` (a budget never shrinks): for budget scaling.
std::int64_t scaled_count(std::int64_t count, double factor);

}  // namespace etdmpc::solvers
