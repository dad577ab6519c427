#include "mpc/agent_controller.hpp"

#include <algorithm>
#include <stdexcept>

#include "mpc/committed_plan.hpp"
#include "problems/fhocp_builder.hpp"
#include "problems/prediction.hpp"
#include "solvers/random.hpp"

namespace etdmpc::mpc {

AgentController::AgentController(TriggerPolicy policy, const SolverFactory& make_solver, int agents,
                                 std::uint64_t seed, ThreadPool* pool,
                                 LocalSolveCallback on_local_solve)
    : policy_(std::move(policy)),
      seed_(seed),
      pool_(pool),
      on_local_solve_(std::move(on_local_solve)) {
  for (int i = 0; i < agents; ++i) solvers_.push_back(make_solver());
  memory_.assign(static_cast<std::size_t>(agents), policy_.initial_memory());
}

void AgentController::prepare(FlightState& flight) {
  // What everyone knows at t_c, worked out once for all agents (information.hpp).
  flight.information.prepare(flight.instant, pool_);
}

void AgentController::decide(FlightState& flight, std::vector<StepRecord>& out) {
  const int n = flight.num_agents();
  const auto for_each_agent = [&](const auto& body) {
    if (pool_ != nullptr) {
      pool_->for_each(n, body);
    } else {
      for (int i = 0; i < n; ++i) body(i);
    }
  };
  // Everyone solves at t_0 (Algorithm 2, line 4): the cap applies from t_1 on.
  if (!policy_.cap().active() || flight.instant == 0) {
    for_each_agent([&](int i) {
      const Pending pending = evaluate(flight, i);
      out[i] = conclude(flight, i, pending, pending.decision.solve);
    });
    return;
  }
  // Under a cap: decide everyone, choose who solves (on one thread, in a fixed order), solve.
  pending_.resize(static_cast<std::size_t>(n));
  requests_.resize(static_cast<std::size_t>(n));
  for_each_agent([&](int i) {
    pending_[i] = evaluate(flight, i);
    requests_[i] = pending_[i].request;
  });
  if (members_.empty()) {  // the topology is fixed: once per flight
    std::vector<std::vector<int>> neighbors;
    for (const auto& a : flight.scenario.agents) neighbors.push_back(a.neighbors);
    members_ = closed_neighbourhood_members(neighbors);
  }
  const std::vector<bool> chosen = choose_solvers(policy_.cap(), requests_, members_);
  for_each_agent([&](int i) { out[i] = conclude(flight, i, pending_[i], chosen[i]); });
}

problems::LocalFhocp AgentController::local_problem(const FlightState& flight, int i,
                                                    const Eigen::VectorXd& held) const {
  const problems::Scenario& scenario = flight.scenario;
  problems::OwnPlan own;
  own.previous_control = flight.applied[i];
  own.keep_others_sum = static_cast<bool>(on_local_solve_);  // a captured problem is complete
  std::vector<Eigen::Vector2d> held_track;
  if (problems::needs_held_track(scenario)) {
    held_track = problems::node_positions(
        flight.states[i], held.data(), scenario.timing.intervals(), scenario.timing.update_period,
        scenario.timing.quadrature_substeps);
    own.held_track = &held_track;
  }
  const InformationExchange& info = flight.information;
  problems::FormationView view;
  if (info.detects()) {  // the formation as i sees it, without the UAVs it holds as lost
    view.lost = info.lost_view(i);
    view.neighbors = &info.formation_neighbors(i);
    view.age.resize(static_cast<std::size_t>(scenario.num_agents()), 0.0);
    for (int g = 0; g < scenario.num_agents(); ++g) {
      if (g != i) view.age[g] = info.information_age(i, g) * scenario.timing.update_period;
    }
  }
  return problems::LocalFhocp(problems::local_fhocp_data(
      scenario, i, flight.t(), flight.states[i],
      [&](int j) -> const std::vector<Eigen::Vector2d>& { return info.known(i, j).track; }, own,
      view));
}

TriggerContext AgentController::trigger_context(const FlightState& flight, int i,
                                                const Eigen::VectorXd& held,
                                                double predicted) const {
  const problems::Scenario& scenario = flight.scenario;
  const auto& me = scenario.agents[i];
  const InformationExchange& info = flight.information;
  TriggerContext ctx;
  ctx.instant = flight.instant;
  ctx.delta = scenario.timing.update_period;
  ctx.t = flight.instant * ctx.delta;
  ctx.horizon = scenario.timing.prediction_horizon;
  ctx.last_solve_time = flight.plans[i].start_time;
  ctx.state = flight.states[i];
  ctx.planned_control = {held[0], held[1]};
  ctx.limits = scenario.limits;
  Eigen::Vector2d sum(ctx.state.px, ctx.state.py);
  // With failure detection, the formation as i sees it: the UAVs it holds as lost left out.
  const auto lost = [&](int g) { return info.considers_lost(i, g); };
  int remaining = scenario.num_agents();
  for (int g = 0; g < scenario.num_agents(); ++g) remaining -= lost(g) ? 1 : 0;
  for (int g = 0; g < scenario.num_agents(); ++g) {
    if (g == i || lost(g)) continue;
    const auto& s = info.known(i, g).estimate.state;
    sum += Eigen::Vector2d(s.px, s.py);
    // What i knows of g was sent hops(i, g) periods ago on an ideal network (as long ago as it
    // last arrived on another), or at t_0 if nothing has arrived yet.
    const double age = info.information_age(i, g) * ctx.delta;
    ctx.oldest_information_age = std::max(ctx.oldest_information_age, age);
  }
  ctx.estimated_centroid = sum / remaining;
  const std::vector<int>& neighbors = info.formation_neighbors(i);
  // p_ij^d at t: the topology's offset, or on a link a repair added the slots' difference.
  const auto offset = [&](int j, double t) -> Eigen::Vector2d {
    const auto k = std::find(me.neighbors.begin(), me.neighbors.end(), j) - me.neighbors.begin();
    if (k < static_cast<std::ptrdiff_t>(me.neighbors.size())) {
      return scenario.planned_offset(i, static_cast<std::size_t>(k), t);
    }
    return scenario.planned_slot_difference(i, j, t);
  };
  for (const int j : neighbors) {
    const auto& s = info.known(i, j).estimate.state;
    ctx.neighbor_positions.emplace_back(s.px, s.py);
    ctx.neighbor_offsets.push_back(offset(j, ctx.t));
  }
  // p_O^d, moved by the passage plan (and to the remaining UAVs' slots when some are lost).
  ctx.reference = info.detects() ? problems::remaining_center(scenario, ctx.t, info.lost_view(i))
                                 : scenario.formation_center(ctx.t);
  ctx.zones = scenario.zones;
  ctx.predicted_cost = predicted;
  ctx.cost_history = flight.costs[i];
  if (!policy_.reads_horizon()) return ctx;
  // The coming horizon, for the predictive conditions: i's held plan from its measured state, the
  // neighbours' predicted tracks as i knows them, and the offsets at each node.
  const problems::Timing& timing = scenario.timing;
  ctx.substeps = timing.quadrature_substeps;
  ctx.own_track = problems::node_positions(ctx.state, held.data(), timing.intervals(),
                                           timing.update_period, timing.quadrature_substeps);
  for (const int j : neighbors) {
    ctx.neighbor_tracks.push_back(info.known(i, j).track);
    std::vector<Eigen::Vector2d> offsets(ctx.own_track.size());
    for (std::size_t n = 0; n < offsets.size(); ++n) {
      offsets[n] = offset(j, ctx.t + static_cast<double>(n) * timing.substep());
    }
    ctx.offsets_ahead.push_back(std::move(offsets));
  }
  if (!policy_.reads_centroid_horizon()) return ctx;
  // The centre the known plans fly, summed in the order of estimated_centroid (own, then g).
  ctx.centroid_ahead = ctx.own_track;
  for (int g = 0; g < scenario.num_agents(); ++g) {
    if (g == i || lost(g)) continue;
    const std::vector<Eigen::Vector2d>& track = info.known(i, g).track;
    for (std::size_t n = 0; n < ctx.centroid_ahead.size(); ++n) ctx.centroid_ahead[n] += track[n];
  }
  for (Eigen::Vector2d& c : ctx.centroid_ahead) c /= remaining;
  ctx.reference_ahead = problems::reference_nodes(scenario, ctx.t);
  if (info.detects()) {
    for (std::size_t n = 0; n < ctx.reference_ahead.size(); ++n) {
      ctx.reference_ahead[n] = problems::remaining_center(
          scenario, ctx.t + static_cast<double>(n) * timing.substep(), info.lost_view(i));
    }
  }
  return ctx;
}

AgentController::Pending AgentController::evaluate(const FlightState& flight, int i) {
  const int c = flight.instant;
  const double delta = flight.scenario.timing.update_period;
  const double t = flight.t();
  Pending p;
  p.held = shift_and_hold(flight.plans[i], t, delta);  // (19)
  p.problem.emplace(local_problem(flight, i, p.held));
  p.predicted = p.problem->cost(p.held);
  // Algorithm 2, line 4: everyone solves at t_0; then the policy decides (always, for
  // Algorithm 1).
  p.decision = {true, "initial", {"initial"}};
  if (flight.status[i] != AgentStatus::kFlying) {  // a failed agent no longer decides or solves
    p.decision = {};
    return p;
  }
  if (c > 0) {
    if (policy_.always()) {
      p.decision = policy_.decide(TriggerContext{});  // needs no context: skip building one
    } else {
      const TriggerContext ctx = trigger_context(flight, i, p.held, p.predicted);
      p.decision = policy_.decide(ctx, memory_[i]);
      if (policy_.cap().active()) {
        p.request = {p.decision.solve, relative_position_error(ctx), t - ctx.last_solve_time};
      }
    }
  }
  return p;
}

StepRecord AgentController::conclude(FlightState& flight, int i, const Pending& pending,
                                     bool solve) {
  const int c = flight.instant;
  const double t = flight.t();
  StepRecord rec;
  rec.t = t;
  rec.state = flight.states[i];
  rec.fired = pending.decision.fired;
  rec.cost = pending.predicted;
  rec.deferred = pending.decision.solve && !solve;
  if (solve) {
    rec.trigger = pending.decision.first;
    const problems::LocalFhocp& problem = *pending.problem;
    solvers::SolveRequest request;
    request.starts = {pending.held};  // warm start: the shifted previous plan
    request.seed =
        solvers::stream_seed(seed_, static_cast<std::uint64_t>(i), static_cast<std::uint64_t>(c));
    // Under a delay, the first intervals of the held plan are what the neighbours may still fly
    // this UAV by: keep them, optimise the rest (committed_plan.hpp).
    const int committed = committed_periods(flight.scenario);
    solvers::Result result;
    if (committed == 0) {
      result = solvers_[i]->solve(problem, request);
    } else {
      const Eigen::Index fixed = 2 * committed;
      const CommittedPrefixProblem rest(problem, pending.held.head(fixed));
      solvers::SolveRequest request_rest = request;
      request_rest.starts = {pending.held.tail(pending.held.size() - fixed)};
      result = solvers_[i]->solve(rest, request_rest);
      if (result.x.size() == rest.dimension()) result.x = rest.expand(result.x);
    }
    if (on_local_solve_) on_local_solve_({i, c, t, rec.trigger, problem, request, result});
    record_solve(rec, result);
    if (solvers::is_usable(result.status) && result.x.size() == problem.dimension()) {
      flight.plans[i] = {t, result.x};
      rec.cost = result.cost;
    }  // else: keep flying the shifted plan; the record says why
  }
  flight.costs[i].push_back(rec.cost);
  return rec;
}

}  // namespace etdmpc::mpc
