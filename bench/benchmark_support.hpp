#pragma once
// Shared set-up of the Google Benchmark suites (bench_kernels, bench_solvers, bench_closed_loop;
// docs/benchmarks.md): files from the repository, and a loop's state rebuilt at one instant so
// that the kernels run on what the loop really sees there. Set-up only: nothing here is timed.
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mpc/closed_loop.hpp"
#include "mpc/information.hpp"
#include "mpc/plan.hpp"
#include "mpc/trigger.hpp"
#include "problems/fhocp_builder.hpp"
#include "problems/fhocp_file.hpp"
#include "problems/local_fhocp.hpp"
#include "problems/scenario.hpp"

namespace etdmpc::bench {

/// A path inside the source tree (ETDMPC_SOURCE_DIR is set by bench/CMakeLists.txt).
inline std::string source_path(const std::string& relative) {
  return std::string(ETDMPC_SOURCE_DIR) + "/" + relative;
}

/// One problem of the FHOCP library (data/fhocp/), read and built.
struct LibraryProblem {
  problems::FhocpFile file;
  problems::LocalFhocp problem;
};

/// data/fhocp/<name>.json, read once per process (benchmark functions run several times while
/// Google Benchmark picks an iteration count; parsing is not what is measured).
inline const LibraryProblem& library_problem(const std::string& name) {
  static std::map<std::string, std::unique_ptr<const LibraryProblem>> cache;
  auto& entry = cache[name];
  if (!entry) {
    problems::FhocpFile file =
        problems::read_fhocp_file(source_path("data/fhocp/" + name + ".json"));
    problems::LocalFhocp problem(file.data);
    entry =
        std::make_unique<const LibraryProblem>(LibraryProblem{std::move(file), std::move(problem)});
  }
  return *entry;
}

/// data/scenarios/<name>.json, with a variant applied when one is named.
inline problems::Scenario scenario(const std::string& name, const std::string& variant = "") {
  const problems::Scenario s =
      problems::read_scenario_file(source_path("data/scenarios/" + name + ".json"));
  return variant.empty() ? s : problems::scenario_variant(s, variant);
}

/// What the loop knows just before agents decide at `instant`: the information exchange with
/// instants 0..instant-1 published, every agent's held plan and measured state, the costs so far,
/// and whether the loop solved at `instant` (to check that the rebuilt decision matches).
struct LoopSnapshot {
  problems::Scenario scenario;
  int instant = 0;
  mpc::InformationExchange info;
  std::vector<mpc::Plan> plans;                         ///< held after deciding at instant - 1
  std::vector<problems::UnicycleState<double>> states;  ///< at t_instant
  std::vector<std::vector<double>> costs;               ///< [agent][0 .. instant-1]
  std::vector<bool> solved_in_loop;                     ///< [agent] at `instant`

  double t() const { return instant * scenario.timing.update_period; }
};

/// Flies `s` under its own options (one thread) up to and including `instant`, recording each
/// agent's plans as it solves, then replays the exchange up to instant - 1.
inline LoopSnapshot loop_snapshot(problems::Scenario s, int instant) {
  const double delta = s.timing.update_period;
  s.timing.duration = (instant + 1) * delta;
  const int n = s.num_agents();
  // Every usable plan each agent solved for, in order; the loop holds the latest one.
  std::vector<std::vector<mpc::Plan>> solved_plans(static_cast<std::size_t>(n));
  mpc::ClosedLoopOptions options = mpc::closed_loop_options(s);
  options.on_local_solve = [&](const mpc::LocalSolveEvent& e) {
    if (solvers::is_usable(e.result.status)) solved_plans[e.agent].push_back({e.t, e.result.x});
  };
  const mpc::ClosedLoopResult run = mpc::run_closed_loop(s, options);

  LoopSnapshot snap{s, instant, mpc::InformationExchange(s), {}, {}, {}, {}};
  auto plan_as_of = [&](int i, int c) {
    mpc::Plan held{0.0, problems::zero_plan(s.timing.intervals())};
    for (const mpc::Plan& p : solved_plans[i]) {
      if (p.start_time <= c * delta + 1e-9) held = p;
    }
    return held;
  };
  for (int c = 0; c < instant; ++c) {
    std::vector<problems::UnicycleState<double>> states;
    std::vector<mpc::Plan> plans;
    for (int i = 0; i < n; ++i) {
      states.push_back(run.steps[i][c].state);
      plans.push_back(plan_as_of(i, c));
    }
    snap.info.publish(c, states, plans);
  }
  for (int i = 0; i < n; ++i) {
    snap.plans.push_back(plan_as_of(i, instant - 1));
    snap.states.push_back(run.steps[i][instant].state);
    std::vector<double> history;
    for (int c = 0; c < instant; ++c) history.push_back(run.steps[i][c].cost);
    snap.costs.push_back(std::move(history));
    snap.solved_in_loop.push_back(run.steps[i][instant].solved);
  }
  return snap;
}

/// Agent i's FHOCP at the snapshot's instant, built from what it knows (as the loop builds it).
inline problems::LocalFhocp snapshot_problem(const LoopSnapshot& snap, int i) {
  const auto estimates = snap.info.estimates_for(i, snap.instant, snap.states[i]);
  return problems::LocalFhocp(problems::local_fhocp_data(snap.scenario, i, snap.t(), estimates));
}

/// Agent i's trigger context at the snapshot's instant, filled in as mpc/closed_loop.cpp does.
inline mpc::TriggerContext trigger_context(const LoopSnapshot& snap, int i) {
  const problems::Scenario& s = snap.scenario;
  const auto estimates = snap.info.estimates_for(i, snap.instant, snap.states[i]);
  const problems::LocalFhocp problem(problems::local_fhocp_data(s, i, snap.t(), estimates));
  const Eigen::VectorXd held = mpc::shift_and_hold(snap.plans[i], snap.t(), s.timing.update_period);
  mpc::TriggerContext ctx;
  ctx.instant = snap.instant;
  ctx.delta = s.timing.update_period;
  ctx.t = snap.t();
  ctx.horizon = s.timing.prediction_horizon;
  ctx.last_solve_time = snap.plans[i].start_time;
  ctx.state = snap.states[i];
  ctx.planned_control = {held[0], held[1]};
  ctx.limits = s.limits;
  Eigen::Vector2d sum(ctx.state.px, ctx.state.py);
  for (int g = 0; g < s.num_agents(); ++g) {
    if (g != i) sum += Eigen::Vector2d(estimates[g].state.px, estimates[g].state.py);
  }
  ctx.estimated_centroid = sum / s.num_agents();
  const auto& me = s.agents[i];
  for (std::size_t k = 0; k < me.neighbors.size(); ++k) {
    const auto& z = estimates[me.neighbors[k]].state;
    ctx.neighbor_positions.emplace_back(z.px, z.py);
    ctx.neighbor_offsets.push_back(me.offsets[k]);
  }
  ctx.reference = s.reference.position(ctx.t);
  ctx.zones = s.zones;
  ctx.predicted_cost = problem.cost(held);
  ctx.cost_history = snap.costs[i];
  return ctx;
}

}  // namespace etdmpc::bench
