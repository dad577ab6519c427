#include "mpc/closed_loop.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "common/input_error.hpp"
#include "common/json_reader.hpp"
#include "mpc/information.hpp"
#include "mpc/plan.hpp"
#include "mpc/thread_pool.hpp"
#include "problems/central_fhocp.hpp"
#include "problems/fhocp_builder.hpp"
#include "problems/local_fhocp.hpp"
#include "problems/no_fly_zone.hpp"
#include "solvers/random.hpp"
#include "solvers/registry.hpp"

namespace etdmpc::mpc {
namespace {

using problems::UnicycleState;
using Clock = std::chrono::steady_clock;

constexpr std::pair<ControllerKind, const char*> kControllerNames[] = {
    {ControllerKind::kCentralized, "centralized"},
    {ControllerKind::kDistributed, "distributed"},
    {ControllerKind::kEvent, "event"},
};

/// The state of the loop between instants.
struct LoopState {
  std::vector<UnicycleState<double>> states;  ///< true states at t_c
  std::vector<Plan> plans;                    ///< the plan each agent holds
  std::vector<std::vector<double>> costs;     ///< J_i at each past instant
};

void record_solve(StepRecord& step, const solvers::Result& result) {
  step.status = solvers::to_string(result.status);
  step.message = result.message;
  step.evaluations = result.evaluations;
  step.solver_seconds = result.seconds;
}

/// One agent's decision at instant c under the distributed or event controller.
class AgentStepper {
 public:
  AgentStepper(const problems::Scenario& scenario, const ClosedLoopOptions& options,
               const InformationExchange& info, LoopState& loop)
      : scenario_(scenario), options_(options), info_(info), loop_(loop) {}

  StepRecord step(int i, int c, solvers::Solver& solver) const {
    const double delta = scenario_.timing.update_period;
    const double t = c * delta;
    StepRecord rec;
    rec.t = t;
    rec.state = loop_.states[i];
    // What i knows of the others: prepared once per instant for all agents (information.hpp).
    const problems::LocalFhocp problem(problems::local_fhocp_data(
        scenario_, i, t, loop_.states[i],
        [&](int j) -> const std::vector<Eigen::Vector2d>& { return info_.known(i, j).track; }));
    const Eigen::VectorXd held = shift_and_hold(loop_.plans[i], t, delta);
    const double predicted = problem.cost(held);

    TriggerDecision decision;
    if (c == 0) {
      decision = {true, "initial", {"initial"}};  // Algorithm 2, line 4
    } else if (options_.controller == ControllerKind::kDistributed) {
      decision = {true, "always", {"always"}};
    } else {
      decision = options_.trigger.decide(context(i, c, held, predicted));
    }
    rec.fired = decision.fired;
    rec.trigger = decision.first;
    rec.cost = predicted;
    if (decision.solve) {
      solvers::SolveRequest request;
      request.starts = {held};  // warm start: the shifted previous plan
      request.seed = solvers::stream_seed(options_.seed, static_cast<std::uint64_t>(i),
                                          static_cast<std::uint64_t>(c));
      const solvers::Result result = solver.solve(problem, request);
      if (options_.on_local_solve) {
        options_.on_local_solve({i, c, t, rec.trigger, problem, request, result});
      }
      rec.solved = true;
      record_solve(rec, result);
      if (solvers::is_usable(result.status) && result.x.size() == problem.dimension()) {
        loop_.plans[i] = {t, result.x};
        rec.cost = result.cost;
      }  // else: keep flying the shifted plan; the record says why
    }
    loop_.costs[i].push_back(rec.cost);
    rec.control = problems::clip(loop_.plans[i].control_at(t, delta), scenario_.limits);
    return rec;
  }

 private:
  TriggerContext context(int i, int c, const Eigen::VectorXd& held, double predicted) const {
    const auto& me = scenario_.agents[i];
    TriggerContext ctx;
    ctx.instant = c;
    ctx.delta = scenario_.timing.update_period;
    ctx.t = c * ctx.delta;
    ctx.horizon = scenario_.timing.prediction_horizon;
    ctx.last_solve_time = loop_.plans[i].start_time;
    ctx.state = loop_.states[i];
    ctx.planned_control = {held[0], held[1]};
    ctx.limits = scenario_.limits;
    Eigen::Vector2d sum(ctx.state.px, ctx.state.py);
    for (int g = 0; g < scenario_.num_agents(); ++g) {
      if (g == i) continue;
      const auto& s = info_.known(i, g).estimate.state;
      sum += Eigen::Vector2d(s.px, s.py);
    }
    ctx.estimated_centroid = sum / scenario_.num_agents();
    for (std::size_t k = 0; k < me.neighbors.size(); ++k) {
      const auto& s = info_.known(i, me.neighbors[k]).estimate.state;
      ctx.neighbor_positions.emplace_back(s.px, s.py);
      ctx.neighbor_offsets.push_back(me.offsets[k]);
    }
    ctx.reference = scenario_.reference.position(ctx.t);
    ctx.zones = scenario_.zones;
    ctx.predicted_cost = predicted;
    ctx.cost_history = loop_.costs[i];
    return ctx;
  }

  const problems::Scenario& scenario_;
  const ClosedLoopOptions& options_;
  const InformationExchange& info_;
  LoopState& loop_;
};

/// Problem 1 for everyone at instant c; fills one record per agent.
void central_step(const problems::Scenario& scenario, const ClosedLoopOptions& options, int c,
                  solvers::Solver& solver, LoopState& loop, std::vector<StepRecord>& out) {
  const int n = scenario.num_agents();
  const int block = 2 * scenario.timing.intervals();
  const double delta = scenario.timing.update_period;
  const double t = c * delta;
  const problems::CentralFhocp problem(problems::central_fhocp_data(scenario, t, loop.states));
  Eigen::VectorXd held(problem.dimension());
  for (int i = 0; i < n; ++i)
    shift_and_hold(loop.plans[i], t, delta, held.segment(i * block, block));
  solvers::SolveRequest request;
  request.starts = {held};
  request.seed = solvers::stream_seed(options.seed, static_cast<std::uint64_t>(n),
                                      static_cast<std::uint64_t>(c));
  const solvers::Result result = solver.solve(problem, request);
  const bool usable = solvers::is_usable(result.status) && result.x.size() == problem.dimension();
  const double cost = usable ? result.cost : problem.cost(held);
  for (int i = 0; i < n; ++i) {
    if (usable) loop.plans[i] = {t, result.x.segment(i * block, block)};
    StepRecord& rec = out[i];
    rec.t = t;
    rec.state = loop.states[i];
    rec.solved = true;
    rec.fired = {c == 0 ? "initial" : "always"};
    rec.trigger = rec.fired.front();
    rec.cost = cost;
    record_solve(rec, result);
    if (i > 0) {  // one Problem 1 solve: its effort is counted once, on the first agent's step
      rec.evaluations = 0;
      rec.solver_seconds = 0.0;
    }
    rec.control = problems::clip(loop.plans[i].control_at(t, delta), scenario.limits);
  }
}

/// The plant: exact dynamics over one period, sampled at the sub-steps for zone clearance.
void fly(const problems::Scenario& scenario, const std::vector<StepRecord>& instant,
         LoopState& loop, std::vector<double>& clearance) {
  const int substeps = scenario.timing.quadrature_substeps;
  const double h = scenario.timing.substep();
  for (std::size_t i = 0; i < loop.states.size(); ++i) {
    auto& z = loop.states[i];
    for (int j = 0; j < substeps; ++j) {
      z = problems::propagate(z, instant[i].control, h);
      for (const auto& zone : scenario.zones) {
        clearance[i] = std::min(clearance[i], problems::zone_clearance({z.px, z.py}, zone));
      }
    }
  }
}

}  // namespace

std::string to_string(ControllerKind kind) {
  for (const auto& [k, name] : kControllerNames) {
    if (k == kind) return name;
  }
  return "unknown";
}

ControllerKind controller_from_string(const std::string& name, const std::string& path) {
  std::vector<std::string> names;
  for (const auto& [k, n] : kControllerNames) {
    if (name == n) return k;
    names.emplace_back(n);
  }
  const std::string near = nearest_name(name, names);
  throw InputError(path, "unknown controller \"" + name + "\"" +
                             (near.empty() ? "" : "; did you mean \"" + near + "\"?") +
                             " (known: centralized, distributed, event)");
}

ClosedLoopOptions closed_loop_options(const problems::Scenario& scenario) {
  ClosedLoopOptions options;
  options.controller = controller_from_string(scenario.controller, "controller");
  options.trigger = TriggerPolicy::from_json(scenario.trigger, "trigger");
  solvers::make_solver(scenario.solver, "solver");  // reject a bad spec before flying
  options.make_solver = [spec = scenario.solver] { return solvers::make_solver(spec, "solver"); };
  options.seed = scenario.seed;
  return options;
}

ClosedLoopResult run_closed_loop(const problems::Scenario& scenario,
                                 const ClosedLoopOptions& options) {
  if (!options.make_solver) throw std::invalid_argument("run_closed_loop: no solver factory");
  const auto wall_start = Clock::now();
  const int n = scenario.num_agents();
  const int instants = scenario.timing.instants();
  const int intervals = scenario.timing.intervals();

  LoopState loop;
  loop.states.reserve(static_cast<std::size_t>(n));
  for (const auto& agent : scenario.agents) loop.states.push_back(agent.initial_state);
  loop.plans.assign(static_cast<std::size_t>(n), Plan{0.0, problems::zero_plan(intervals)});
  loop.costs.assign(static_cast<std::size_t>(n), {});

  const bool central = options.controller == ControllerKind::kCentralized;
  std::vector<std::unique_ptr<solvers::Solver>> solvers_per_agent;
  for (int i = 0; i < (central ? 1 : n); ++i) solvers_per_agent.push_back(options.make_solver());

  ClosedLoopResult result;
  result.solver_settings = solvers_per_agent.front()->settings();
  result.steps.assign(static_cast<std::size_t>(n), {});
  for (auto& s : result.steps) s.reserve(static_cast<std::size_t>(instants));
  result.min_zone_clearance.assign(static_cast<std::size_t>(n),
                                   std::numeric_limits<double>::infinity());
  for (int i = 0; i < n; ++i) {
    for (const auto& zone : scenario.zones) {
      const auto& z = loop.states[i];
      result.min_zone_clearance[i] =
          std::min(result.min_zone_clearance[i], problems::zone_clearance({z.px, z.py}, zone));
    }
  }

  InformationExchange info(scenario);
  const AgentStepper stepper(scenario, options, info, loop);
  ThreadPool pool(central ? 1 : std::max(1, std::min(options.threads, n)));
  std::vector<StepRecord> instant(static_cast<std::size_t>(n));
  for (int c = 0; c < instants; ++c) {
    if (central) {
      central_step(scenario, options, c, *solvers_per_agent.front(), loop, instant);
    } else {
      info.prepare(c, &pool);
      pool.for_each(n, [&](int i) { instant[i] = stepper.step(i, c, *solvers_per_agent[i]); });
    }
    for (int i = 0; i < n; ++i) result.steps[i].push_back(instant[i]);
    info.publish(c, loop.states, loop.plans);
    fly(scenario, instant, loop, result.min_zone_clearance);
    if (options.on_instant) options.on_instant(c + 1, instants);
  }
  result.messages = central ? 0 : info.messages();
  result.wall_seconds = std::chrono::duration<double>(Clock::now() - wall_start).count();
  return result;
}

}  // namespace etdmpc::mpc
