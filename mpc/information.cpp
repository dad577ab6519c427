#include "mpc/information.hpp"

#include <algorithm>
#include <cstdint>
#include <queue>
#include <stdexcept>
#include <string>

#include "common/input_error.hpp"
#include "problems/local_fhocp.hpp"
#include "problems/prediction.hpp"

namespace etdmpc::mpc {
namespace {
constexpr std::int64_t kMemoryLimit = std::int64_t{8} << 30;  ///< bytes; see check_memory
}  // namespace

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
      substeps_(scenario.timing.quadrature_substeps),
      zero_plan_{0.0, problems::zero_plan(scenario.timing.intervals())} {
  const std::int64_t agents = scenario.num_agents();
  if (agents * agents * static_cast<std::int64_t>(sizeof(int)) > kMemoryLimit) {
    throw InputError("agents", std::to_string(agents) +
                                   " UAVs: the hop counts of every pair alone need more than the "
                                   "8 GiB this program allows itself; use fewer UAVs");
  }
  hops_ = hop_counts(scenario);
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
  // prepare()'s storage, allocated once: an entry for each (age, agent) some agent asks for.
  const int n = static_cast<int>(hops_.size());
  const auto size_entry = [&](KnownAgent& k) {  // sized in place (no temporaries to move)
    k.estimate.controls.setZero(2 * intervals_);
    k.track.assign(static_cast<std::size_t>(intervals_ * substeps_ + 1), Eigen::Vector2d::Zero());
  };
  needed_.assign(static_cast<std::size_t>(max_hops_ + 1), std::vector<char>(n, 0));
  for (int i = 0; i < n; ++i) {
    for (int g = 0; g < n; ++g) {
      if (g != i) needed_[hops_[i][g]][g] = 1;
    }
  }
  check_memory(scenario);
  by_age_.resize(static_cast<std::size_t>(max_hops_ + 1));
  for (int a = 1; a <= max_hops_; ++a) {
    by_age_[a].resize(static_cast<std::size_t>(n));
    for (int g = 0; g < n; ++g) {
      if (needed_[a][g]) size_entry(by_age_[a][g]);
    }
  }
  before_any_.resize(static_cast<std::size_t>(n));
  for (auto& k : before_any_) size_entry(k);
  before_any_rolled_ = initial_states_;
}

void InformationExchange::check_memory(const problems::Scenario& scenario) const {
  // A long chain (a 10000-UAV ring has diameter 5000) would need tens of GB of relayed estimates
  // and snapshots: say so up front rather than fail with bad_alloc hours into a flight.
  std::int64_t entries = 0;
  for (const auto& row : needed_) {
    for (char needed : row) entries += needed;
  }
  const auto doubles = static_cast<std::int64_t>(2 * intervals_ + 2 * (intervals_ * substeps_ + 1));
  const std::int64_t n = scenario.num_agents();
  const std::int64_t bytes =
      entries * (doubles * 8 + 96) + max_hops_ * n * (2 * intervals_ * 8 + 112);
  if (bytes > kMemoryLimit) {
    throw InputError(
        "agents", "this topology's diameter is " + std::to_string(max_hops_) + " hops for " +
                      std::to_string(n) + " UAVs: relaying information over it (20) needs about " +
                      std::to_string(bytes >> 30) +
                      " GiB (over the 8 GiB this program allows itself); use a topology with a "
                      "smaller diameter, e.g. knn:4 on a grid formation");
  }
}

void InformationExchange::publish(int instant,
                                  const std::vector<problems::UnicycleState<double>>& states,
                                  const std::vector<Plan>& plans) {
  if (!history_.empty() && instant != history_.back().instant + 1) {
    throw std::logic_error("InformationExchange: instants must be published in order");
  }
  if (!history_.empty()) messages_ += links_;  // the previous instant's transmissions arrived
  history_.push_back({instant, states, plans, states, instant});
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
  for (int p = 0; p < periods; ++p) state = roll_one_period(state, plan, known_at, p);
  return {state, shift_and_hold(plan, t, delta_)};
}

problems::UnicycleState<double> InformationExchange::roll_one_period(
    const problems::UnicycleState<double>& state, const Plan& plan, double known_at,
    int period) const {
  return problems::propagate(state, plan.control_at(known_at + period * delta_, delta_), delta_);
}

void InformationExchange::prepare(int instant, ThreadPool* pool) {
  if (instant != prepared_ + 1 ||
      (history_.empty() ? instant != 0 : history_.back().instant != instant - 1)) {
    throw std::logic_error(
        "InformationExchange: prepare instants in order, after publishing the one before");
  }
  const int n = static_cast<int>(initial_states_.size());
  if (pool != nullptr) {
    pool->for_each(n, [&](int g) { prepare_agent(g, instant); });
  } else {
    for (int g = 0; g < n; ++g) prepare_agent(g, instant);
  }
  for (auto& s : history_) s.rolled_to = instant;
  before_any_rolled_to_ = instant;
  prepared_ = instant;
}

void InformationExchange::prepare_agent(int g, int instant) {
  const double t = instant * delta_;
  const auto fill = [&](KnownAgent& k, const problems::UnicycleState<double>& state,
                        const Plan& plan) {
    k.estimate.state = state;
    shift_and_hold(plan, t, delta_, k.estimate.controls);
    problems::node_positions(state, k.estimate.controls.data(), intervals_, delta_, substeps_,
                             k.track.data());
  };
  // Roll every kept snapshot's state of g on to t_c, one period per instant, exactly as
  // estimate() rolls it from scratch.
  for (Snapshot& s : history_) {
    const double known_at = s.instant * delta_;
    for (int instant_from = s.rolled_to; instant_from < instant; ++instant_from) {
      s.rolled[g] = roll_one_period(s.rolled[g], s.plans[g], known_at, instant_from - s.instant);
    }
  }
  for (int a = 1; a <= max_hops_; ++a) {
    if (!needed_[a][g] || instant - a < 0) continue;
    const Snapshot* s = snapshot(instant - a);
    if (s == nullptr) throw std::logic_error("InformationExchange: snapshot not kept");
    fill(by_age_[a][g], s->rolled[g], s->plans[g]);
  }
  if (instant < max_hops_) {  // someone is still max_hops_ > instant hops away: t_0 knowledge
    for (int p = before_any_rolled_to_; p < instant; ++p) {
      before_any_rolled_[g] = roll_one_period(before_any_rolled_[g], zero_plan_, 0.0, p);
    }
    fill(before_any_[g], before_any_rolled_[g], zero_plan_);
  }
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
