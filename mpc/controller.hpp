#pragma once
// The controllers, as small strategies the closed loop asks once per update instant to decide
// (and solve) for every agent:
//   centralized  Problem 1 for all agents at every instant (centralized_controller.hpp);
//   event        Algorithm 2: each agent solves its Problem 2 at t_0 and then whenever its
//                trigger policy fires, and otherwise flies the plan it holds
//                (agent_controller.hpp);
//   distributed  Algorithm 1, the time-triggered scheme: an alias of "event" with the trigger
//                policy {"policy": "always"} (every agent solves at every instant). Records keep
//                the name that was asked for.
// Controller names are read here and nowhere else.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mpc/flight_state.hpp"
#include "mpc/step_record.hpp"
#include "problems/local_fhocp.hpp"
#include "solvers/solver.hpp"

namespace etdmpc::mpc {

enum class ControllerKind { kCentralized, kDistributed, kEvent };
std::string to_string(ControllerKind kind);
/// The accepted names, in documentation order.
std::vector<std::string> controller_names();
/// Throws InputError at `path` (with a suggestion) for an unknown name.
ControllerKind controller_from_string(const std::string& name, const std::string& path);

/// Makes one solver per agent (and one for the centralised problem).
using SolverFactory = std::function<std::unique_ptr<solvers::Solver>()>;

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
using LocalSolveCallback = std::function<void(const LocalSolveEvent&)>;

class Controller {
 public:
  virtual ~Controller() = default;
  /// Gets ready to decide at flight.instant (called once per instant, in order, before
  /// decide(); the per-agent controller works out what everyone knows then).
  virtual void prepare(FlightState& flight) = 0;
  /// Decides, and solves where it must, for every agent at flight.instant: fills out[i] (all but
  /// the applied control, which the loop takes from the held plan) and updates the plans held
  /// and the cost history.
  virtual void decide(FlightState& flight, std::vector<StepRecord>& out) = 0;
  /// The resolved settings of the solver it uses, for records.
  virtual nlohmann::json solver_settings() const = 0;
};

}  // namespace etdmpc::mpc
