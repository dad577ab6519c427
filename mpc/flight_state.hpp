#pragma once
// The state of a flight between two update instants, as the closed loop owns it and its
// controller reads and updates it: the measured states, the plan each agent holds, the cost
// history the triggers look at, and what every agent knows of the others (18)-(20).
#include <cstdint>
#include <vector>

#include "mpc/information.hpp"
#include "mpc/plan.hpp"
#include "problems/scenario.hpp"
#include "problems/unicycle.hpp"

namespace etdmpc::mpc {

/// Whether an agent still takes part (the scenario's fault schedule, problems::Fault).
enum class AgentStatus {
  kFlying,
  kSilent,  ///< flies its last plan, sends nothing, no longer solves
  kLost,    ///< out of the formation: not flown, sends nothing
};

struct FlightState {
  /// `per_receiver_information`: use the per-receiver information exchange even on an ideal
  /// network (information.hpp); `seed`: the run's, which keys the network's random streams.
  FlightState(const problems::Scenario& flown, bool per_receiver_information, std::uint64_t seed);

  const problems::Scenario& scenario;
  int instant = 0;  ///< c: the next update instant to decide, t_c = c * delta
  /// Each agent's measurement of its own state at t_c: what its controller uses and sends (the
  /// true state unless the scenario has sensor noise; the closed loop keeps the truth).
  std::vector<problems::UnicycleState<double>> states;
  std::vector<Plan> plans;  ///< the plan each agent holds
  /// The control each agent applied over the last period (zero before t_0).
  std::vector<problems::UnicycleControl<double>> applied;
  std::vector<std::vector<double>> costs;  ///< [agent][c']: J_i recorded at each past instant
  std::vector<AgentStatus> status;         ///< at t_c
  InformationExchange information;         ///< what each agent knows of the others

  double t() const { return instant * scenario.timing.update_period; }
  int num_agents() const { return scenario.num_agents(); }
};

}  // namespace etdmpc::mpc
