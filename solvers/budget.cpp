#include "solvers/budget.hpp"

#include <cmath>

#include "solvers/solver.hpp"

namespace etdmpc::solvers {

std::optional<SettingError> Budget::first_invalid() const {
  if (max_evaluations < 0) {
    return SettingError{"budget.evaluations", "expected a whole number >= 0 (0: unlimited), got " +
                                                  std::to_string(max_evaluations)};
  }
  if (max_iterations < 0) {
    return SettingError{"budget.iterations",
                        "expected a whole number >= 0 (0: the backend's default), got " +
                            std::to_string(max_iterations)};
  }
  if (!std::isfinite(max_seconds) || max_seconds < 0.0) {
    return SettingError{"budget.seconds", "expected a finite number >= 0 (0: unlimited), got " +
                                              number_text(max_seconds)};
  }
  // The target may be negative (costs may be); -inf is the "no target" default.
  if (std::isnan(target_cost) || target_cost == std::numeric_limits<double>::infinity()) {
    return SettingError{"budget.target",
                        "expected a finite number, got " + number_text(target_cost)};
  }
  return std::nullopt;
}

std::string Budget::validation_error() const { return error_text(first_invalid()); }

std::string Budget::spent_text(Status reason) const {
  switch (reason) {
    case Status::kMaxEvaluations:
      return "evaluation budget " + std::to_string(max_evaluations) + " spent";
    case Status::kMaxTime:
      return "time budget " + number_text(max_seconds) + " s spent";
    case Status::kTargetReached:
      return "target " + number_text(target_cost) + " reached";
    default:
      return "";
  }
}

}  // namespace etdmpc::solvers
