#include "mpc/flight_state.hpp"

namespace etdmpc::mpc {

FlightState::FlightState(const problems::Scenario& flown, bool per_receiver_information,
                         std::uint64_t seed)
    : scenario(flown),
      plans(static_cast<std::size_t>(flown.num_agents()),
            Plan{0.0, problems::zero_plan(flown.timing.intervals())}),  // Algorithm 1, line 4
      applied(static_cast<std::size_t>(flown.num_agents()), {0.0, 0.0}),
      costs(static_cast<std::size_t>(flown.num_agents())),
      status(static_cast<std::size_t>(flown.num_agents()), AgentStatus::kFlying),
      information(flown, per_receiver_information, seed) {
  states.reserve(static_cast<std::size_t>(flown.num_agents()));
  for (const auto& agent : flown.agents) states.push_back(agent.initial_state);
}

}  // namespace etdmpc::mpc
