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

struct Result {
  Eigen::VectorXd x;                                      ///< best point found
  double cost = std::numeric_limits<double>::infinity();  ///< f(x)
  Status status = Status::kFailed;
  std::string message;           ///< the backend's own words, for records
  std::int64_t evaluations = 0;  ///< cost evaluations
  std::int64_t iterations = 0;
  double seconds = 0.0;  ///< wall-clock time inside solve()
};

struct SolveRequest {
  /// Points to start from (e.g. the shifted previous plan). Local backends use the first;
  /// population backends put all of them in the initial population. May be empty.
  std::vector<Eigen::VectorXd> starts;
  /// Seed of this solve's random stream (the closed loop keys it by seed, agent and instant).
  std::uint64_t seed = 0;
};

class Solver {
 public:
  virtual ~Solver() = default;
  /// Minimises `problem`. Never throws: failures come back as Status::kFailed with a message.
  virtual Result solve(const Problem& problem, const SolveRequest& request) = 0;
  /// The backend's name, e.g. "pso".
  virtual std::string name() const = 0;
  /// The fully resolved settings (every default filled in), for records.
  virtual nlohmann::json settings() const = 0;
};

}  // namespace etdmpc::solvers
