#include "problems/fhocp_builder.hpp"

#include <algorithm>
#include <stdexcept>

#include "problems/prediction.hpp"

namespace etdmpc::problems {

std::vector<Eigen::Vector2d> reference_nodes(const Scenario& scenario, double t_c) {
  const Timing& timing = scenario.timing;
  const int nodes = timing.intervals() * timing.quadrature_substeps + 1;
  std::vector<Eigen::Vector2d> reference(static_cast<std::size_t>(nodes));
  for (int n = 0; n < nodes; ++n)
    reference[n] = scenario.formation_center(t_c + n * timing.substep());
  return reference;
}

namespace {

// [node]: the rotation of the offsets at each node, or nothing in the world frame.
std::vector<Eigen::Vector2d> offset_rotation_nodes(const Scenario& scenario, double t_c) {
  if (!scenario.offsets_turn()) return {};
  const Timing& timing = scenario.timing;
  const int nodes = timing.intervals() * timing.quadrature_substeps + 1;
  std::vector<Eigen::Vector2d> rotation(static_cast<std::size_t>(nodes));
  for (int n = 0; n < nodes; ++n)
    rotation[n] = scenario.offset_rotation(t_c + n * timing.substep());
  return rotation;
}

// [node]: the passage plan's slot_shift of `agent` at each node.
std::vector<Eigen::Vector2d> slot_shift_nodes(const Scenario& scenario, int agent, double t_c) {
  const Timing& timing = scenario.timing;
  const int nodes = timing.intervals() * timing.quadrature_substeps + 1;
  std::vector<Eigen::Vector2d> shift(static_cast<std::size_t>(nodes));
  for (int n = 0; n < nodes; ++n) shift[n] = scenario.slot_shift(agent, t_c + n * timing.substep());
  return shift;
}

// Whether the passage plan moves any slot at some node of the horizon from t_c.
bool plan_moves_slots(const Scenario& scenario, double t_c) {
  if (!scenario.plans_passages()) return false;
  const Timing& timing = scenario.timing;
  const int nodes = timing.intervals() * timing.quadrature_substeps + 1;
  for (int n = 0; n < nodes; ++n) {
    const double t = t_c + n * timing.substep();
    if (scenario.passage_plan->active(t)) return true;
  }
  return false;
}

}  // namespace

std::vector<AgentEstimate> initial_estimates(const Scenario& scenario) {
  std::vector<AgentEstimate> estimates;
  for (const AgentSpec& agent : scenario.agents) {
    estimates.push_back({agent.initial_state, zero_plan(scenario.timing.intervals())});
  }
  return estimates;
}

bool needs_held_track(const Scenario& scenario) {
  return scenario.centroid_term == CentroidTerm::kOwnShare || scenario.weights.consistency > 0.0 ||
         scenario.separation.enabled || scenario.fault_detection.enabled;
}

Eigen::Vector2d remaining_center(const Scenario& scenario, double t, std::span<const char> lost) {
  const Eigen::Vector2d planned = scenario.formation_center(t);
  if (std::none_of(lost.begin(), lost.end(), [](char l) { return l != 0; })) return planned;
  Eigen::Vector2d slots = Eigen::Vector2d::Zero(), shifts = Eigen::Vector2d::Zero();
  int left = 0;
  for (int g = 0; g < scenario.num_agents(); ++g) {
    if (lost[g]) continue;
    slots += scenario.slots[g];
    if (scenario.plans_passages()) shifts += scenario.slot_shift(g, t);
    ++left;
  }
  if (left == 0) return planned;
  return planned + scenario.offset_at(slots / left, t) + shifts / left;
}

LocalFhocpData local_fhocp_data(const Scenario& scenario, int agent, double t_c,
                                const std::vector<AgentEstimate>& estimates,
                                UnicycleControl<double> previous_control) {
  const int n_agents = scenario.num_agents();
  if (agent < 0 || agent >= n_agents || static_cast<int>(estimates.size()) != n_agents) {
    throw std::invalid_argument("local_fhocp_data: agent index or estimate count out of range");
  }
  const Timing& timing = scenario.timing;
  const int intervals = timing.intervals();
  std::vector<std::vector<Eigen::Vector2d>> tracks(static_cast<std::size_t>(n_agents));
  for (int j = 0; j < n_agents; ++j) {
    if (j == agent) continue;
    const AgentEstimate& e = estimates[j];
    if (e.controls.size() != 2 * intervals) {
      throw std::invalid_argument("local_fhocp_data: an estimate has the wrong number of controls");
    }
    tracks[j] = node_positions(e.state, e.controls.data(), intervals, timing.update_period,
                               timing.quadrature_substeps);
  }
  OwnPlan own;
  own.previous_control = previous_control;
  own.keep_others_sum = true;  // the convenience path (tools, tests): the data complete
  std::vector<Eigen::Vector2d> held;
  if (needs_held_track(scenario)) {
    const AgentEstimate& me = estimates[agent];
    if (me.controls.size() != 2 * intervals) {
      throw std::invalid_argument("local_fhocp_data: the agent's own plan has the wrong size");
    }
    held = node_positions(me.state, me.controls.data(), intervals, timing.update_period,
                          timing.quadrature_substeps);
    own.held_track = &held;
  }
  return local_fhocp_data(
      scenario, agent, t_c, estimates[agent].state,
      [&tracks](int j) -> const std::vector<Eigen::Vector2d>& { return tracks[j]; }, own);
}

LocalFhocpData local_fhocp_data(const Scenario& scenario, int agent, double t_c,
                                const UnicycleState<double>& own_state, const TrackOf& track_of,
                                const OwnPlan& own, const FormationView& view) {
  const int n_agents = scenario.num_agents();
  if (agent < 0 || agent >= n_agents) {
    throw std::invalid_argument("local_fhocp_data: agent index out of range");
  }
  const Timing& timing = scenario.timing;
  LocalFhocpData d;
  d.t_c = t_c;
  d.state = own_state;
  d.intervals = timing.intervals();
  d.delta = timing.update_period;
  d.substeps = timing.quadrature_substeps;
  d.limits = scenario.limits;
  d.weights = scenario.weights;
  d.num_agents = n_agents;
  d.zones = scenario.zones;
  d.zone_model = scenario.zone_model;
  d.zone_margin = scenario.zone_margin;
  d.zone_barrier = scenario.zone_barrier;
  d.separation = scenario.separation;
  d.centroid_term = scenario.centroid_term;
  d.zone_detour = scenario.zone_detour;
  if (d.centroid_term == CentroidTerm::kSlot) d.slot = scenario.slots[agent];
  d.previous_control = own.previous_control;
  d.reference = reference_nodes(scenario, t_c);
  d.offset_rotation = offset_rotation_nodes(scenario, t_c);
  const int nodes = d.num_nodes();
  if (d.needs_own_track() || scenario.separation.enabled) {
    if (own.held_track == nullptr || static_cast<int>(own.held_track->size()) != nodes) {
      throw std::invalid_argument("local_fhocp_data: the cost needs the agent's held track");
    }
    if (d.needs_own_track()) d.own_track = *own.held_track;
  }
  const bool some_lost =
      std::any_of(view.lost.begin(), view.lost.end(), [](char l) { return l != 0; });
  const auto is_lost = [&](int j) { return some_lost && view.lost[j] != 0; };
  if (scenario.separation.enabled) {
    // The UAVs whose tracks, as this agent knows them, come within min + buffer of its own held
    // plan (separation_barrier.hpp); each could fly at most `reach` over the horizon.
    const double horizon = timing.prediction_horizon;
    const double reach = (scenario.limits.v_max + scenario.limits.a_max * horizon) * horizon;
    for (const int j : conflicting_agents(agent, n_agents, *own.held_track, track_of,
                                          scenario.separation.min + scenario.separation.buffer,
                                          reach)) {
      if (!is_lost(j)) d.separation_tracks.push_back(track_of(j));
    }
  }
  if (some_lost) {
    if (own.held_track == nullptr || static_cast<int>(own.held_track->size()) != nodes) {
      throw std::invalid_argument(
          "local_fhocp_data: keeping clear of lost UAVs needs the held track");
    }
    // Each lost UAV is an obstacle: its known track, kept clear of by a distance that grows with
    // the track's age, once it comes within that distance + the buffer of the held plan.
    const FaultDetection& fd = scenario.fault_detection;
    d.separation_mins.assign(d.separation_tracks.size(), scenario.separation.min);
    for (int j = 0; j < n_agents; ++j) {
      if (j == agent || !is_lost(j)) continue;
      const double age = j < static_cast<int>(view.age.size()) ? view.age[j] : 0.0;
      const double keep = fd.keep_clear_m + fd.uncertainty_mps * (age + timing.prediction_horizon);
      const std::vector<Eigen::Vector2d>& track = track_of(j);
      const double near = keep + scenario.separation.buffer;
      for (std::size_t n = 0; n < track.size() && n < own.held_track->size(); ++n) {
        if ((track[n] - (*own.held_track)[n]).squaredNorm() < near * near) {
          d.separation_tracks.push_back(track);
          d.separation_mins.push_back(keep);
          break;
        }
      }
    }
    int left = 0;
    for (int j = 0; j < n_agents; ++j) left += is_lost(j) ? 0 : 1;
    d.num_agents = left;
    if (d.centroid_term != CentroidTerm::kSlot) {
      for (int n = 0; n < nodes; ++n) {
        d.reference[n] = remaining_center(scenario, t_c + n * timing.substep(), view.lost);
      }
    }
  }
  d.others_sum.assign(static_cast<std::size_t>(nodes), Eigen::Vector2d::Zero());
  // The centroid term's sum over all others, in index order (the order fixes the rounding).
  const bool sum_others = d.needs_others_sum() || own.keep_others_sum;
  for (int j = 0; j < n_agents && sum_others; ++j) {
    if (j == agent || is_lost(j)) continue;
    const std::vector<Eigen::Vector2d>& track = track_of(j);
    if (static_cast<int>(track.size()) != nodes) {
      throw std::invalid_argument("local_fhocp_data: a track has the wrong number of nodes");
    }
    for (int n = 0; n < nodes; ++n) d.others_sum[n] += track[n];
  }
  const AgentSpec& me = scenario.agents[agent];
  const std::vector<int>& neighbors = view.neighbors != nullptr ? *view.neighbors : me.neighbors;
  for (const int j : neighbors) {
    // A neighbour of the topology: its offset as given; one a repair linked: the slots' difference.
    const auto k = std::find(me.neighbors.begin(), me.neighbors.end(), j) - me.neighbors.begin();
    d.neighbor_offsets.push_back(k < static_cast<std::ptrdiff_t>(me.neighbors.size())
                                     ? me.offsets[k]
                                     : Eigen::Vector2d(scenario.slots[agent] - scenario.slots[j]));
    d.neighbor_positions.push_back(track_of(j));
  }
  // The passage plan's moved slots, only over horizons where it moves any (elsewhere the
  // problem is the plain formation's, bit for bit).
  if (plan_moves_slots(scenario, t_c)) {
    d.slot_shift = slot_shift_nodes(scenario, agent, t_c);
    for (int j : neighbors) d.neighbor_slot_shifts.push_back(slot_shift_nodes(scenario, j, t_c));
  }
  return d;
}

CentralFhocpData central_fhocp_data(const Scenario& scenario, double t_c,
                                    const std::vector<UnicycleState<double>>& states) {
  const Timing& timing = scenario.timing;
  CentralFhocpData d;
  d.t_c = t_c;
  d.states = states;
  d.intervals = timing.intervals();
  d.delta = timing.update_period;
  d.substeps = timing.quadrature_substeps;
  d.limits = scenario.limits;
  d.weights = scenario.weights;
  d.zones = scenario.zones;
  d.zone_model = scenario.zone_model;
  d.zone_margin = scenario.zone_margin;
  // Problem 1 flies the plain formation: its edges keep their offsets, so its centre keeps the
  // reference too (the passage plan moves per-agent slots, which Problem 1 does not have).
  const int nodes = d.intervals * d.substeps + 1;
  d.reference.resize(static_cast<std::size_t>(nodes));
  for (int n = 0; n < nodes; ++n) d.reference[n] = scenario.reference.position(t_c + n * timing.substep());
  d.offset_rotation = offset_rotation_nodes(scenario, t_c);
  for (const auto& [i, j] : scenario.edges()) {
    const AgentSpec& a = scenario.agents[i];
    for (std::size_t k = 0; k < a.neighbors.size(); ++k) {
      if (a.neighbors[k] == j) {
        d.edges.emplace_back(i, j);
        d.edge_offsets.push_back(a.offsets[k]);
      }
    }
  }
  return d;
}

}  // namespace etdmpc::problems
