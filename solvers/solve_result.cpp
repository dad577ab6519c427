#include "solvers/solve_result.hpp"

#include <cmath>
#include <limits>
#include <utility>

#include "solvers/setting_error.hpp"

namespace etdmpc::solvers {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// f(x) on the problem itself, not counted; +inf if it throws (the record needs a number).
double uncounted_cost(const Problem& problem, const Eigen::VectorXd& x) {
  try {
    return problem.cost(x);
  } catch (...) {
    return kInf;
  }
}

/// The guard's violation at x; +inf if the constraints throw.
double violation_at(const EvaluationGuard& guard, const Eigen::VectorXd& x) {
  try {
    return guard.violation(x);
  } catch (...) {
    return kInf;
  }
}

}  // namespace

Result finish_result(EvaluationGuard& guard, Proposal proposal) {
  const Problem& problem = guard.inner();
  const double tolerance = guard.feasibility_tolerance();
  Result result;
  Status status = guard.stop_reason().value_or(proposal.status);
  result.message = std::move(proposal.message);

  // The library's point, clipped: a point outside the bounds is no answer to the problem.
  Eigen::VectorXd& library = proposal.x;
  const bool has_library = library.size() == problem.dimension() && library.allFinite();
  if (has_library) library = library.cwiseMax(problem.lower()).cwiseMin(problem.upper());
  std::optional<double> library_cost = proposal.cost;
  std::optional<double> library_violation;
  const auto library_usable = [&] {
    if (!library_cost) library_cost = uncounted_cost(problem, library);
    if (!library_violation) library_violation = violation_at(guard, library);
    return std::isfinite(*library_cost) && *library_violation <= tolerance;
  };

  bool use_library = has_library;
  if (has_library && guard.has_best() && library != guard.best_x()) {
    // A failed solve's x is only for the record: the best feasible point seen, without
    // evaluating a problem that may just have thrown.
    use_library = status != Status::kFailed && library_usable() &&
                  (proposal.authoritative || !(guard.best_cost() < *library_cost));
  }
  if (use_library) {
    result.x = std::move(library);
  } else if (guard.has_best()) {
    result.x = guard.best_x();
    if (has_library) result.message += "; x is the best feasible point evaluated";
  }

  if (result.x.size() == 0) {
    if (is_usable(status)) {
      status = Status::kFailed;
      result.message += "; no point was evaluated";
    }
  } else if (status != Status::kFailed) {
    // The cost as evaluated during the solve when it is known (the guard's best, or the
    // backend's value at its point), else computed once more.
    if (use_library) {
      if (!library_cost) library_cost = uncounted_cost(problem, result.x);
      result.cost = *library_cost;
    } else {
      result.cost = guard.best_cost();
    }
    if (is_usable(status)) {
      const double violation =
          use_library && library_violation ? *library_violation : violation_at(guard, result.x);
      if (!(violation <= tolerance)) {
        status = Status::kInfeasible;
        result.message += "; the final point violates the constraints by " +
                          number_text(violation) + " > feasibility_tolerance " +
                          number_text(tolerance);
      } else if (!std::isfinite(result.cost)) {
        status = Status::kFailed;
        result.message += "; no finite cost was found: the cost at x is non-finite";
      }
    }
  }
  if (status == Status::kFailed || std::isnan(result.cost)) result.cost = kInf;
  result.status = status;
  result.evaluations = guard.evaluations();
  result.iterations = proposal.iterations;
  result.seconds = guard.seconds();
  result.trace = guard.take_trace();
  return result;
}

}  // namespace etdmpc::solvers
