#pragma once
// Limits on one solve, and the checks every backend shares. A backend adds only its own (PSO: a
// budget of at least one swarm; pagmo: at least the initial population and whole generations;
// NLopt: global algorithms need a limit; Ipopt: the iteration cap fits its Index).
#include <cstdint>
#include <limits>
#include <optional>
#include <string>

#include "solvers/setting_error.hpp"

namespace etdmpc::solvers {

enum class Status;

/// A zero or absent limit means "no limit of this kind".
struct Budget {
  std::int64_t max_evaluations = 0;  ///< cost evaluations (0: unlimited)
  std::int64_t max_iterations = 0;   ///< backend iterations (0: backend default)
  double max_seconds = 0.0;          ///< wall-clock seconds (0: unlimited)
  double target_cost = -std::numeric_limits<double>::infinity();  ///< stop once f <= this

  /// The first field breaking a shared rule (evaluations and iterations >= 0, seconds finite
  /// and >= 0, target neither NaN nor +inf; -inf is "no target"), named "budget.evaluations",
  /// "budget.iterations", "budget.seconds" or "budget.target"; nullopt when valid.
  std::optional<SettingError> first_invalid() const;
  /// Empty when valid; otherwise "<field>: <what is wrong>".
  std::string validation_error() const;

  /// The words for the limit behind `reason` once it is reached: "evaluation budget 4000
  /// spent", "time budget 0.5 s spent", "target -1.2 reached"; "" for any other status.
  std::string spent_text(Status reason) const;
};

}  // namespace etdmpc::solvers
