#pragma once
// The closed loop: the plant (exact dynamics (1), controls clipped to the limits) flown from
// t_c = 0 in steps of delta up to the scenario's duration, under one of three controllers:
//   centralized  Problem 1 for all agents at every instant;
//   distributed  Algorithm 1: every agent solves its Problem 2 at every instant;
//   event        Algorithm 2: an agent solves at t_0 and then only when its trigger policy fires,
//                otherwise it flies the plan it holds (shifted, (19)).
// Within an instant the agents are independent: they may be solved on several threads, with
// results identical for any thread count (each solve's random stream is keyed by seed, agent and
// instant). Solvers are warm-started with the shifted plan; a failed solve is recorded and the
// agent keeps its shifted plan.
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mpc/trigger.hpp"
#include "problems/local_fhocp.hpp"
#include "problems/scenario.hpp"
#include "solvers/solver.hpp"

namespace etdmpc::mpc {

enum class ControllerKind { kCentralized, kDistributed, kEvent };
std::string to_string(ControllerKind kind);
/// Throws InputError at `path` (with a suggestion) for an unknown name.
ControllerKind controller_from_string(const std::string& name, const std::string& path);

/// One local solve, as the loop saw it (for capture into an FHOCP library).
struct LocalSolveEvent {
  int agent = 0;    ///< index into Scenario::agents
  int instant = 0;  ///< c, t_c = c * delta
  double t = 0.0;
  const std::string& trigger;  ///< the condition that decided ("initial", "always", "E4", ...)
  const problems::LocalFhocp& problem;
  const solvers::SolveRequest& request;
  const solvers::Result& result;
};

/// Makes one solver per agent (and one for the centralised problem).
using SolverFactory = std::function<std::unique_ptr<solvers::Solver>()>;

struct ClosedLoopOptions {
  ControllerKind controller = ControllerKind::kEvent;
  TriggerPolicy trigger;      ///< used by the event controller only
  SolverFactory make_solver;  ///< required
  std::uint64_t seed = 1;
  int threads = 1;  ///< agents solved in parallel within an instant
  /// Called after each instant with (instant, instants): progress reporting.
  std::function<void(int, int)> on_instant;
  /// Called after every local solve (distributed and event controllers), on the solving thread:
  /// must be safe to call concurrently for different agents.
  std::function<void(const LocalSolveEvent&)> on_local_solve;
};

/// One agent at one update instant.
struct StepRecord {
  double t = 0.0;
  problems::UnicycleState<double> state;      ///< at t
  problems::UnicycleControl<double> control;  ///< applied on [t, t + delta)
  bool solved = false;
  std::vector<std::string> fired;  ///< conditions that fired ("initial" at t_0, "always" ...)
  std::string trigger;             ///< the condition that decided (first fired), or ""
  double cost = 0.0;               ///< the solved cost, or the held plan's predicted cost
  std::string status;              ///< solver status when solved, else ""
  std::string message;
  std::int64_t evaluations = 0;
  double solver_seconds = 0.0;
};

struct ClosedLoopResult {
  std::vector<std::vector<StepRecord>> steps;  ///< [agent][instant]
  std::vector<double> min_zone_clearance;      ///< per agent, over every sub-step (inf: no zone)
  std::int64_t messages = 0;
  double wall_seconds = 0.0;
  nlohmann::json solver_settings;
};

/// The options a scenario asks for: its controller, trigger policy, solver (one per agent, made by
/// solvers::make_solver) and seed. Throws InputError naming the bad field.
ClosedLoopOptions closed_loop_options(const problems::Scenario& scenario);

/// Runs the loop. Throws InputError only for a bad configuration (checked before flying).
ClosedLoopResult run_closed_loop(const problems::Scenario& scenario,
                                 const ClosedLoopOptions& options);

}  // namespace etdmpc::mpc
