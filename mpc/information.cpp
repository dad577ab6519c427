#include "mpc/information.hpp"

#include <algorithm>
#include <cstdint>
#include <limits>
#include <queue>
#include <stdexcept>
#include <string>

#include "common/input_error.hpp"
#include "mpc/flight_size.hpp"
#include "mpc/topology_repair.hpp"
#include "problems/local_fhocp.hpp"
#include "problems/prediction.hpp"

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

InformationExchange::InformationExchange(const problems::Scenario& scenario, bool per_receiver,
                                         std::uint64_t seed)
    : delta_(scenario.timing.update_period),
      intervals_(scenario.timing.intervals()),
      substeps_(scenario.timing.quadrature_substeps),
      zero_plan_{0.0, problems::zero_plan(scenario.timing.intervals())},
      per_receiver_(per_receiver || !scenario.network.ideal() || !scenario.faults.empty() ||
                    scenario.fault_detection.enabled),
      n_(static_cast<std::size_t>(scenario.num_agents())),
      instants_(scenario.timing.instants()),
      network_(scenario.network) {
  // A long chain (a 10000-UAV ring has diameter 5000) would need tens of GB of relayed estimates
  // and snapshots: say so up front rather than fail with bad_alloc hours into a flight. The same
  // estimate refuses the scenario in `validate` (closed_loop_options).
  check_flight_size(scenario);
  hops_ = hop_counts(scenario);
  for (const auto& agent : scenario.agents) {
    initial_states_.push_back(agent.initial_state);
    links_ += static_cast<std::int64_t>(agent.neighbors.size());
    degree_.push_back(static_cast<int>(agent.neighbors.size()));
  }
  for (const auto& row : hops_) {
    for (int h : row) {
      if (h < 0) throw std::invalid_argument("InformationExchange: topology is not connected");
      max_hops_ = std::max(max_hops_, h);
    }
  }
  const int n = static_cast<int>(hops_.size());
  const auto size_entry = [&](KnownAgent& k) {  // sized in place (no temporaries to move)
    k.estimate.controls.setZero(2 * intervals_);
    k.track.assign(static_cast<std::size_t>(intervals_ * substeps_ + 1), Eigen::Vector2d::Zero());
  };
  for (const auto& agent : scenario.agents) neighbors_.push_back(agent.neighbors);
  partners_ = neighbors_;
  if (per_receiver_) {
    if (scenario.fault_detection.enabled) {
      detect_after_ = std::max(1, scenario.fault_detection.after_periods);
      bridges_ = bridge_candidates(neighbors_);
      // Nothing can arrive before the delay has passed: the clocks start then.
      last_heard_.assign(n_ * n_, network_.delay_periods);
      declared_.assign(n_ * n_, kNoDeclaration);
      last_sent_declaration_.assign(n_ * n_, kNoDeclaration);
      lost_view_.assign(n_ * n_, 0);
    }
    link_model_.emplace(network_, seed, neighbors_, delta_, bridges_);
    entries_.resize(n_);
    for (std::size_t g = 0; g < n_; ++g) {  // the t_0 knowledge (Algorithm 1, line 4)
      Entry& e = entries_[g][kInitialKnowledge];
      e.rolled = initial_states_[g];
      e.plan = zero_plan_;
      size_entry(e.known);
    }
    origin_.assign(n_ * n_, kInitialKnowledge);
    known_of_.assign(n_ * n_, nullptr);
    last_sent_.assign(n_ * n_, kInitialKnowledge);
    last_sent_plan_.assign(n_, std::numeric_limits<double>::quiet_NaN());
    last_own_send_.assign(n_, 0);
    if (network_.change_tolerance > 0.0) {
      sent_state_ = initial_states_;
      sent_plan_.assign(n_, zero_plan_);
      held_scratch_.setZero(2 * intervals_);
      sent_track_.assign(static_cast<std::size_t>(intervals_ * substeps_ + 1),
                         Eigen::Vector2d::Zero());
      own_track_ = sent_track_;
    }
    return;
  }
  // What one message of j carries at instant c: everyone within c hops of it (bytes_).
  known_within_.assign(n_, std::vector<std::int64_t>(static_cast<std::size_t>(max_hops_ + 1), 0));
  for (int j = 0; j < n; ++j) {
    for (int g = 0; g < n; ++g) ++known_within_[j][hops_[j][g]];
    for (int h = 1; h <= max_hops_; ++h) known_within_[j][h] += known_within_[j][h - 1];
  }
  // prepare()'s storage, allocated once: an entry for each (age, agent) some agent asks for.
  needed_.assign(static_cast<std::size_t>(max_hops_ + 1), std::vector<char>(n, 0));
  for (int i = 0; i < n; ++i) {
    for (int g = 0; g < n; ++g) {
      if (g != i) needed_[hops_[i][g]][g] = 1;
    }
  }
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

void InformationExchange::publish(int instant,
                                  const std::vector<problems::UnicycleState<double>>& states,
                                  const std::vector<Plan>& plans, std::span<const char> sending) {
  if (per_receiver_) {
    publish_per_receiver(instant, states, plans, sending);
    return;
  }
  if (!history_.empty() && instant != history_.back().instant + 1) {
    throw std::logic_error("InformationExchange: instants must be published in order");
  }
  if (instant + 1 < instants_) {  // the last instant's transmission reaches nobody in time
    messages_ += links_;
    for (std::size_t j = 0; j < n_; ++j) {
      // Everyone j has heard of (within `instant` hops), less the receiver (a neighbour).
      const std::int64_t entries =
          known_within_[j][std::min(instant, max_hops_)] - (instant >= 1 ? 1 : 0);
      bytes_ += static_cast<std::int64_t>(degree_[j]) *
                message_bytes(static_cast<int>(entries), intervals_);
    }
  }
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
  if (per_receiver_) {
    throw std::logic_error("InformationExchange::estimate: the ideal exchange only; use known()");
  }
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
  if (per_receiver_) {
    prepare_per_receiver(instant, pool);
    return;
  }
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

void InformationExchange::fill(KnownAgent& k, const problems::UnicycleState<double>& state,
                               const Plan& plan, int instant) const {
  k.estimate.state = state;
  shift_and_hold(plan, instant * delta_, delta_, k.estimate.controls);
  problems::node_positions(state, k.estimate.controls.data(), intervals_, delta_, substeps_,
                           k.track.data());
}

void InformationExchange::prepare_agent(int g, int instant) {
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
    fill(by_age_[a][g], s->rolled[g], s->plans[g], instant);
  }
  if (instant < max_hops_) {  // someone is still max_hops_ > instant hops away: t_0 knowledge
    for (int p = before_any_rolled_to_; p < instant; ++p) {
      before_any_rolled_[g] = roll_one_period(before_any_rolled_[g], zero_plan_, 0.0, p);
    }
    fill(before_any_[g], before_any_rolled_[g], zero_plan_, instant);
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

int InformationExchange::information_age(int i, int g) const {
  if (per_receiver_) return prepared_ - std::max(0, origin_[static_cast<std::size_t>(i) * n_ + g]);
  return std::min(hops_[i][g], prepared_);
}

NetworkCounts InformationExchange::counts() const {
  if (per_receiver_) return counts_;
  return {messages_, messages_, 0, 0, bytes_};
}

int InformationExchange::new_packet() {
  if (!free_packets_.empty()) {
    const int p = free_packets_.back();
    free_packets_.pop_back();
    packets_[p].entries.clear();
    return p;
  }
  packets_.emplace_back();
  return static_cast<int>(packets_.size()) - 1;
}

void InformationExchange::publish_per_receiver(
    int instant, const std::vector<problems::UnicycleState<double>>& states,
    const std::vector<Plan>& plans, std::span<const char> sending) {
  if (instant != published_ + 1) {
    throw std::logic_error("InformationExchange: instants must be published in order");
  }
  published_ = instant;
  link_model_->advance(instant);
  for (std::size_t g = 0; g < n_; ++g) {  // everyone's own newest information: as of now
    Entry& e = new_entry(static_cast<int>(g), instant);
    e.rolled = states[g];
    e.plan.start_time = plans[g].start_time;
    e.plan.controls = plans[g].controls;  // the same size: no allocation for a recycled entry
    e.known_at = instant;
    e.rolled_to = instant;
    origin_[g * n_ + g] = instant;
  }
  if (instant + 1 >= instants_) return;  // the last transmission reaches nobody in time
  const bool on_change = network_.transmit == problems::Transmit::kOnChange;
  for (std::size_t j = 0; j < n_; ++j) {
    if (!sending.empty() && !sending[j]) continue;
    const int p = new_packet();
    auto& entries = packets_[p].entries;
    // Its own plan: always, or on-change when it differs from the one last sent or the
    // heartbeat is due. Relayed information: all it knows, or on-change what is newer than it
    // last sent. The t_0 knowledge is no news: everyone has it.
    const bool changed = plans[j].start_time != last_sent_plan_[j] &&
                         (network_.change_tolerance == 0.0 ||
                          departs_from_sent(static_cast<int>(j), instant, states[j], plans[j]));
    const bool own =
        !on_change || changed || instant - last_own_send_[j] >= network_.heartbeat_periods;
    if (own) {
      entries.emplace_back(static_cast<int>(j), instant);
      last_sent_plan_[j] = plans[j].start_time;
      last_own_send_[j] = instant;
      if (network_.change_tolerance > 0.0) {
        sent_state_[j] = states[j];
        sent_plan_[j].start_time = plans[j].start_time;
        sent_plan_[j].controls = plans[j].controls;
      }
    }
    // Under "with-own" relaying, news of others waits for the UAV's own next transmission.
    const bool relay_now = own || network_.relay == problems::Relay::kImmediate;
    for (std::size_t g = 0; g < n_ && relay_now; ++g) {
      const int o = origin_[j * n_ + g];
      if (g == j || o == kInitialKnowledge || (on_change && o <= last_sent_[j * n_ + g])) continue;
      entries.emplace_back(static_cast<int>(g), o);
      last_sent_[j * n_ + g] = o;
    }
    // Its declarations go with everything it sends; on-change, a new one is news.
    auto& declarations = packets_[p].declarations;
    declarations.clear();
    for (std::size_t g = 0; g < n_ && detect_after_ > 0; ++g) {
      if (!lost_view_[j * n_ + g]) continue;
      const int o = declared_[j * n_ + g];
      if (on_change && entries.empty() && o <= last_sent_declaration_[j * n_ + g]) continue;
      declarations.emplace_back(static_cast<int>(g), o);
    }
    if (on_change && !declarations.empty() && entries.empty()) {
      // Sending for the news: every declaration it holds goes (as with its own plan).
      declarations.clear();
      for (std::size_t g = 0; g < n_; ++g) {
        if (lost_view_[j * n_ + g])
          declarations.emplace_back(static_cast<int>(g), declared_[j * n_ + g]);
      }
    }
    for (const auto& [g, o] : declarations) last_sent_declaration_[j * n_ + g] = o;
    if (entries.empty() && declarations.empty()) {
      free_packets_.push_back(p);
      continue;
    }
    // To its neighbours, then (with detection) to the UAVs its repaired topology adds.
    const std::size_t own_links = static_cast<std::size_t>(degree_[j]);
    const std::size_t links = detect_after_ > 0 ? partners_[j].size() + own_links : own_links;
    for (std::size_t k = 0; k < links; ++k) {
      int link = 0;
      if (k < own_links) {
        link = link_model_->link(static_cast<int>(j), static_cast<int>(k));
      } else {
        const int b = partners_[j][k - own_links];
        const auto& bridges = bridges_[j];
        const auto at = std::lower_bound(bridges.begin(), bridges.end(), b);
        if (at == bridges.end() || *at != b) continue;  // a neighbour of its own: sent above
        link =
            link_model_->bridge_link(static_cast<int>(j), static_cast<int>(at - bridges.begin()));
      }
      const int receiver = link_model_->receiver(link);
      // What the receiver would be told of itself is left out; a message with nothing else in
      // it is not sent.
      const auto about_receiver = std::count_if(entries.begin(), entries.end(),
                                                [&](const auto& e) { return e.first == receiver; });
      const int carried = static_cast<int>(entries.size() - about_receiver);
      const auto declared_receiver =
          std::count_if(declarations.begin(), declarations.end(),
                        [&](const auto& e) { return e.first == receiver; });
      const int declared = static_cast<int>(declarations.size() - declared_receiver);
      if (carried == 0 && declared == 0) continue;
      const MessageFate fate = link_model_->fate(link, instant);
      ++counts_.sent;
      counts_.bytes += message_bytes(carried, intervals_) + declaration_bytes(declared);
      if (fate.lost) {
        ++counts_.lost;
        continue;
      }
      in_flight_.push_back({instant + 1 + fate.delay_periods, static_cast<int>(j), receiver, p});
      ++packets_[p].pending;
    }
    if (packets_[p].pending == 0) free_packets_.push_back(p);
  }
}

bool InformationExchange::departs_from_sent(int j, int instant,
                                            const problems::UnicycleState<double>& state,
                                            const Plan& plan) {
  // What the neighbours predict of j: its last sent state rolled forward along its last sent
  // plan, as prepare() rolls it, then shifted and held; against what j will fly now.
  problems::UnicycleState<double> predicted = sent_state_[j];
  const int sent_at = last_own_send_[j];
  for (int from = sent_at; from < instant; ++from) {
    predicted = roll_one_period(predicted, sent_plan_[j], sent_at * delta_, from - sent_at);
  }
  const double t = instant * delta_;
  shift_and_hold(sent_plan_[j], t, delta_, held_scratch_);
  problems::node_positions(predicted, held_scratch_.data(), intervals_, delta_, substeps_,
                           sent_track_.data());
  shift_and_hold(plan, t, delta_, held_scratch_);
  problems::node_positions(state, held_scratch_.data(), intervals_, delta_, substeps_,
                           own_track_.data());
  for (std::size_t n = 0; n < own_track_.size(); ++n) {
    if ((own_track_[n] - sent_track_[n]).norm() > network_.change_tolerance) return true;
  }
  return false;
}

void InformationExchange::deliver(int instant) {
  due_.clear();
  due_index_.clear();
  for (std::size_t m = 0; m < in_flight_.size(); ++m) {
    const Message& msg = in_flight_[m];
    if (msg.deliver_at != instant) continue;
    const int known = origin_[static_cast<std::size_t>(msg.receiver) * n_ + msg.sender];
    // Never heard of: staler than anything heard at t_0.
    due_.push_back(
        {msg.sender, msg.receiver, known == kInitialKnowledge ? instant + 1 : instant - known});
    due_index_.push_back(m);
  }
  if (due_.empty()) return;
  const std::vector<char> in = admitted(network_, due_);
  for (std::size_t k = 0; k < due_.size(); ++k) {
    const Message& msg = in_flight_[due_index_[k]];
    Packet& packet = packets_[msg.packet];
    if (in[k]) {
      ++counts_.delivered;
      const std::size_t row = static_cast<std::size_t>(msg.receiver) * n_;
      for (const auto& [g, o] : packet.entries) {
        if (g != msg.receiver && o > origin_[row + g]) origin_[row + g] = o;
      }
      if (detect_after_ > 0) {
        last_heard_[row + msg.sender] = instant;
        for (const auto& [g, o] : packet.declarations) {
          if (g != msg.receiver) declared_[row + g] = std::max(declared_[row + g], o);
        }
      }
    } else {
      ++counts_.dropped;
    }
    if (--packet.pending == 0) free_packets_.push_back(msg.packet);
  }
  std::erase_if(in_flight_, [&](const Message& m) { return m.deliver_at == instant; });
}

void InformationExchange::collect_garbage() {
  for (auto& by_origin : entries_) {
    for (auto& [origin, e] : by_origin) e.needed = e.referenced = false;
  }
  for (std::size_t i = 0; i < n_; ++i) {
    for (std::size_t g = 0; g < n_; ++g) {
      Entry& e = entries_[g].at(origin_[i * n_ + g]);
      e.referenced = true;
      e.needed = e.needed || i != g;
    }
  }
  for (const Message& m : in_flight_) {
    for (const auto& [g, o] : packets_[m.packet].entries) entries_[g].at(o).referenced = true;
  }
  // Unreferenced entries are kept for reuse (their storage is the same size for every agent).
  for (auto& by_origin : entries_) {
    for (auto it = by_origin.begin(); it != by_origin.end();) {
      const auto next = std::next(it);
      if (!it->second.referenced) spare_entries_.push_back(by_origin.extract(it));
      it = next;
    }
  }
}

InformationExchange::Entry& InformationExchange::new_entry(int g, int origin) {
  if (spare_entries_.empty()) {
    Entry& e = entries_[g][origin];
    e.known.estimate.controls.setZero(2 * intervals_);
    e.known.track.assign(static_cast<std::size_t>(intervals_ * substeps_ + 1),
                         Eigen::Vector2d::Zero());
    return e;
  }
  auto node = std::move(spare_entries_.back());
  spare_entries_.pop_back();
  node.key() = origin;
  return entries_[g].insert(std::move(node)).position->second;
}

void InformationExchange::prepare_per_receiver(int instant, ThreadPool* pool) {
  if (instant != prepared_ + 1 || published_ != instant - 1) {
    throw std::logic_error(
        "InformationExchange: prepare instants in order, after publishing the one before");
  }
  deliver(instant);
  if (detect_after_ > 0) detect(instant);
  collect_garbage();
  // Each estimate some receiver holds, rolled on to t_c one period per instant exactly as the
  // ideal exchange rolls its snapshots, then shifted and held.
  const auto prepare_agent_entries = [&](int g) {
    for (auto& [origin, e] : entries_[g]) {
      if (!e.needed) continue;
      for (int from = e.rolled_to; from < instant; ++from) {
        e.rolled = roll_one_period(e.rolled, e.plan, e.known_at * delta_, from - e.known_at);
      }
      e.rolled_to = instant;
      fill(e.known, e.rolled, e.plan, instant);
    }
  };
  const int n = static_cast<int>(n_);
  if (pool != nullptr) {
    pool->for_each(n, prepare_agent_entries);
  } else {
    for (int g = 0; g < n; ++g) prepare_agent_entries(g);
  }
  for (std::size_t i = 0; i < n_; ++i) {
    for (std::size_t g = 0; g < n_; ++g) {
      if (i != g) known_of_[i * n_ + g] = &entries_[g].at(origin_[i * n_ + g]).known;
    }
  }
  prepared_ = instant;
}

}  // namespace etdmpc::mpc

namespace etdmpc::mpc {

void InformationExchange::detect(int instant) {
  for (std::size_t i = 0; i < n_; ++i) {
    const std::size_t row = i * n_;
    // Not heard from directly for the window: lost, as of the newest i knows of it.
    const auto check = [&](int j) {
      if (instant - last_heard_[row + j] >= detect_after_) {
        declared_[row + j] = std::max(declared_[row + j], origin_[row + j]);
      }
    };
    for (int j : neighbors_[i]) check(j);
    for (int j : partners_[i]) check(j);  // own neighbours checked twice: no matter
    // Held as lost while the declaration is no older than the newest heard of it.
    std::vector<char> lost(n_, 0);
    for (std::size_t g = 0; g < n_; ++g) {
      lost[g] =
          g != i && declared_[row + g] != kNoDeclaration && declared_[row + g] >= origin_[row + g];
      lost_view_[row + g] = lost[g];
    }
    std::vector<int> partners = repaired_neighbors(neighbors_, static_cast<int>(i), lost);
    for (int b : partners) {  // a new link: its clock starts now
      const auto& own = neighbors_[i];
      const auto& before = partners_[i];
      if (std::find(own.begin(), own.end(), b) == own.end() &&
          std::find(before.begin(), before.end(), b) == before.end()) {
        last_heard_[row + b] = instant;
      }
    }
    partners_[i] = std::move(partners);
  }
}

}  // namespace etdmpc::mpc
