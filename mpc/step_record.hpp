#pragma once
// What one agent did at one update instant: its state, the control it applied over the next
// period, whether (and why) it solved, and the solver's outcome. The closed loop keeps one per
// agent and instant; the run record writes them out (mpc/run_result.hpp).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "problems/unicycle.hpp"
#include "solvers/solver.hpp"

namespace etdmpc::mpc {

struct StepRecord {
  double t = 0.0;                             ///< t_c, s
  problems::UnicycleState<double> state;      ///< the true state at t_c (the plant's)
  problems::UnicycleControl<double> control;  ///< applied on [t_c, t_c + delta)
  /// The escape turn replaced the planned control (mpc/avoidance.hpp); the escape is then the
  /// plan the agent holds.
  bool avoiding = false;
  std::vector<std::string> fired;  ///< conditions that fired ("initial" at t_0, "always", "E4"...)
  std::string trigger;             ///< the condition that decided (first fired), or "" (held)
  /// Its conditions fired but a cap on solves per instant (TriggerCap) gave the solve to others:
  /// it flew its held plan.
  bool deferred = false;
  /// From a scheduled fault on: "silent" (flies its last plan, sends nothing) or "lost" (out of
  /// the formation; its state stays where it was lost); "" while it takes part.
  std::string fault;
  double cost = 0.0;  ///< the solved cost, or the held plan's predicted cost
  /// The solver's outcome when the agent solved at t_c; empty when it flew its held plan.
  std::optional<solvers::Status> solver_status;
  std::string message;           ///< the solver's message (when solved)
  std::int64_t evaluations = 0;  ///< cost evaluations of the solve (0 when held)
  double solver_seconds = 0.0;   ///< wall time of the solve (0 when held)

  bool solved() const { return solver_status.has_value(); }
  /// Solved and the answer was usable (flown); false when held or when the solve failed.
  bool solved_usably() const { return solver_status && solvers::is_usable(*solver_status); }
};

/// Copies the outcome of a solve into `step` (status, message, effort).
void record_solve(StepRecord& step, const solvers::Result& result);

}  // namespace etdmpc::mpc
