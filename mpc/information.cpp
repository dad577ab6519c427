#include "mpc/information.hpp"

#include <algorithm>
#include <queue>
#include <stdexcept>

#include "problems/local_fhocp.hpp"

namespace etdmpc::mpc {

std::vector<std::vector<int>> hop_counts(const problems::Scenario& scenario) {
  const int n = scenario.num_agents();
  std::vector<std::vector<int>> hops(static_cast<std::size_t>(n), std::vector<int>(n, -1));
  for (int source = 0; source < n; ++source) {
    std::queue<int> frontier;
    hops[source][source] = 0;
    frontier.push(source);
    while (!frontier.empty()) {
      const int a = frontier.front();
      frontier.pop();
      for (int b : scenario.agents[a].neighbors) {
        if (hops[source][b] < 0) {
          hops[source][b] = hops[source][a] + 1;
          frontier.push(b);
        }
      }
    }
  }
  return hops;
}

InformationExchange::InformationExchange(const problems::Scenario& scenario)
    : delta_(scenario.timing.update_period),
      intervals_(scenario.timing.intervals()),
      hops_(hop_counts(scenario)) {
  for (const auto& agent : scenario.agents) {
    initial_states_.push_back(agent.initial_state);
    links_ += static_cast<std::int64_t>(agent.neighbors.size());
  }
  for (const auto& row : hops_) {
    for (int h : row) {
      if (h < 0) throw std::invalid_argument("InformationExchange: topology is not connected");
      max_hops_ = std::max(max_hops_, h);
    }
  }
}

void InformationExchange::publish(int instant,
                                  const std::vector<problems::UnicycleState<double>>& states,
                                  const std::vector<Plan>& plans) {
  if (!history_.empty() && instant != history_.back().instant + 1) {
    throw std::logic_error("InformationExchange: instants must be published in order");
  }
  if (!history_.empty()) messages_ += links_;  // the previous instant's transmissions arrived
  history_.push_back({instant, states, plans});
  while (static_cast<int>(history_.size()) > max_hops_) history_.pop_front();
}

const InformationExchange::Snapshot* InformationExchange::snapshot(int instant) const {
  if (history_.empty() || instant < history_.front().instant || instant > history_.back().instant) {
    return nullptr;
  }
  return &history_[static_cast<std::size_t>(instant - history_.front().instant)];
}

problems::AgentEstimate InformationExchange::estimate(int i, int g, int instant) const {
  const int age = hops_[i][g];
  const int source = instant - age;
  const double t = instant * delta_;
  Plan plan;
  problems::UnicycleState<double> state;
  double known_at;
  if (source < 0) {  // nothing transmitted yet: t_0 knowledge, zero controls
    plan = {0.0, problems::zero_plan(intervals_)};
    state = initial_states_[g];
    known_at = 0.0;
  } else {
    const Snapshot* s = snapshot(source);
    if (s == nullptr) throw std::logic_error("InformationExchange: snapshot not kept");
    plan = s->plans[g];
    state = s->states[g];
    known_at = source * delta_;
  }
  // Roll the known state forward to t_c along the plan: (19)/(20) applied period by period.
  const int periods = static_cast<int>(std::lround((t - known_at) / delta_));
  for (int p = 0; p < periods; ++p) {
    state = problems::propagate(state, plan.control_at(known_at + p * delta_, delta_), delta_);
  }
  return {state, shift_and_hold(plan, t, delta_)};
}

std::vector<problems::AgentEstimate> InformationExchange::estimates_for(
    int i, int instant, const problems::UnicycleState<double>& own_state) const {
  std::vector<problems::AgentEstimate> estimates(initial_states_.size());
  for (int g = 0; g < static_cast<int>(estimates.size()); ++g) {
    if (g == i) {
      estimates[g] = {own_state, problems::zero_plan(intervals_)};
    } else {
      estimates[g] = estimate(i, g, instant);
    }
  }
  return estimates;
}

}  // namespace etdmpc::mpc
