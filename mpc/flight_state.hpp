#pragma once
// The state of a flight between two update instants, as the closed loop owns it and its
// controller reads and updates it: the measured states, the plan each agent holds, the cost
// history the triggers look at, and what every agent knows of the others (18)-(20).
#include <vector>

#include "mpc/information.hpp"
#include "mpc/plan.hpp"
#include "problems/scenario.hpp"
#include "problems/unicycle.hpp"

namespace etdmpc::mpc {

struct FlightState {
  explicit FlightState(const problems::Scenario& flown);

  const problems::Scenario& scenario;
  int instant = 0;  ///< c: the next update instant to decide, t_c = c * delta
  std::vector<problems::UnicycleState<double>> states;  ///< true (measured) states at t_c
  std::vector<Plan> plans;                              ///< the plan each agent holds
  /// The control each agent applied over the last period (zero before t_0).
  std::vector<problems::UnicycleControl<double>> applied;
  std::vector<std::vector<double>> costs;  ///< [agent][c']: J_i recorded at each past instant
  InformationExchange information;         ///< what each agent knows of the others

  double t() const { return instant * scenario.timing.update_period; }
  int num_agents() const { return scenario.num_agents(); }
};

}  // namespace etdmpc::mpc
