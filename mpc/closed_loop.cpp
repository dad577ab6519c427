#include "mpc/closed_loop.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

#include "common/input_error.hpp"
#include "common/json_reader.hpp"
#include "mpc/agent_controller.hpp"
#include "mpc/avoidance.hpp"
#include "mpc/centralized_controller.hpp"
#include "mpc/delay_compensation.hpp"
#include "mpc/flight_size.hpp"
#include "problems/no_fly_zone.hpp"
#include "solvers/registry.hpp"

namespace etdmpc::mpc {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

/// The plant: exact dynamics (1) over one period under each agent's applied control, pushed by
/// the wind (which moves the position only: exact over a sub-step of constant wind), sampled at
/// the sub-steps for zone clearance and the separation between UAVs. A lost agent no longer
/// flies. (Agents are independent within a sub-step: the order of the loops changes nothing.)
void fly_one_period(const problems::Scenario& scenario, const std::vector<StepRecord>& instant,
                    const std::vector<AgentStatus>& status, WindField& wind,
                    std::vector<problems::UnicycleState<double>>& states,
                    std::vector<double>& clearance, double t_c,
                    problems::SeparationMonitor& separation,
                    std::vector<Eigen::Vector2d>& positions, std::vector<char>& flying,
                    double& to_silent) {
  const int substeps = scenario.timing.quadrature_substeps;
  const double h = scenario.timing.substep();
  positions.resize(states.size());
  flying.resize(states.size());
  for (std::size_t i = 0; i < states.size(); ++i) flying[i] = status[i] != AgentStatus::kLost;
  for (int j = 0; j < substeps; ++j) {
    for (std::size_t i = 0; i < states.size(); ++i) {
      if (!flying[i]) continue;
      auto& z = states[i];
      z = problems::propagate(z, instant[i].control, h);
      if (wind.active()) {
        const Eigen::Vector2d w = wind.at(static_cast<int>(i));
        z.px += w.x() * h;
        z.py += w.y() * h;
        wind.advance(static_cast<int>(i));
      }
      for (const auto& zone : scenario.zones) {
        clearance[i] = std::min(clearance[i], problems::zone_clearance({z.px, z.py}, zone));
      }
      positions[i] = {z.px, z.py};
    }
    separation.observe(positions, flying, t_c + (j + 1) * h);
    for (std::size_t a = 0; a < states.size(); ++a) {
      if (status[a] != AgentStatus::kSilent) continue;
      for (std::size_t b = 0; b < states.size(); ++b) {
        if (status[b] != AgentStatus::kFlying) continue;
        to_silent = std::min(to_silent, (positions[a] - positions[b]).norm());
      }
    }
  }
}

/// The faults against the controller and the flight (rules across fields: each field alone reads).
void check_faults(const problems::Scenario& scenario, ControllerKind controller) {
  if (scenario.faults.empty()) return;
  if (controller == ControllerKind::kCentralized) {
    throw InputError("faults",
                     "the centralized controller solves for every UAV at once and has no failing "
                     "agents; use controller \"event\" or \"distributed\"");
  }
  // A flight in which nobody is left flying has no formation to judge: its errors over no UAV
  // would read 0 m and count as settled.
  const double end = scenario.timing.duration;
  std::size_t lost = 0, failing = 0;
  double last = 0.0;
  for (const problems::Fault& f : scenario.faults) {
    if (f.at_s < end) ++failing;
    if (f.kind == problems::FaultKind::kLost && f.at_s < end) {
      ++lost;
      last = std::max(last, f.at_s);
    }
  }
  // With detection, a silent UAV leaves the formation too: somebody must stay in it.
  if (scenario.fault_detection.enabled && failing == scenario.agents.size()) {
    throw InputError("faults",
                     "every UAV has a fault during the flight, so with fault_detection on no "
                     "formation is left to judge; keep at least one UAV free of faults");
  }
  if (lost == scenario.agents.size()) {
    std::ostringstream what;
    what << "every UAV is lost during the flight (the last at " << last
         << " s), so no formation is left to judge; keep at least one UAV out of the \"lost\" "
            "faults";
    throw InputError("faults", what.str());
  }
}

}  // namespace

void check_variants(const problems::Scenario& scenario) {
  for (std::size_t k = 0; k < scenario.variants.size(); ++k) {
    const std::string name = scenario.variants[k]["name"].get<std::string>();
    try {
      closed_loop_options(problems::scenario_variant(scenario, name));
    } catch (const InputError& e) {
      throw InputError(index_path("variants", k) + " (" + name + "): " + e.path(), e.reason());
    }
  }
}

ClosedLoopOptions closed_loop_options(const problems::Scenario& scenario) {
  check_flight_size(scenario);  // what the flight would allocate, before any of it is
  // With the escape turn on, every UAV must start where it can escape (avoidance.hpp): from
  // there on the loop keeps it so; from anywhere else no control can.
  if (scenario.safety.escape_turn) {
    for (std::size_t i = 0; i < scenario.agents.size(); ++i) {
      const Escapability e = escapability(scenario, scenario.agents[i].initial_state);
      if (!e.escapable) {
        std::ostringstream what;
        what.precision(4);
        what << "UAV " << scenario.agents[i].id << " starts where even its hardest turn ";
        if (e.clearance < 0) {
          what << "enters a no-fly zone, " << -e.clearance << " m deep";
        } else {
          what << "comes within " << e.clearance
               << " m of a zone, less than safety.margin_m = " << scenario.safety.margin << " m";
        }
        what << ": start it farther from the zones or heading away, or set safety.avoidance to "
                "\"off\"";
        throw InputError(index_path("agents", i) + ".state", what.str());
      }
    }
  }
  // With it off, zones the FHOCP alone cannot keep UAVs out of are refused unless asked to warn.
  if (!scenario.safety.warn_unsafe_zones) {
    if (const auto unsafe = unsafe_zone_settings(scenario); !unsafe.empty()) {
      throw InputError(index_path("zones", unsafe.front().zone) + ".d_safe", unsafe.front().reason);
    }
  }
  // A re-solve must leave some of the horizon to optimise (committed_plan.hpp).
  if (const int commit = scenario.network.commit_periods;
      commit >= scenario.timing.intervals()) {
    throw InputError("network.commit_periods",
                     std::to_string(commit) + " keeps the whole horizon of K = " +
                         std::to_string(scenario.timing.intervals()) +
                         " intervals; expected at most " +
                         std::to_string(scenario.timing.intervals() - 1));
  }
  ClosedLoopOptions options;
  options.controller = controller_from_string(scenario.controller, "controller");
  check_faults(scenario, options.controller);
  options.trigger = TriggerPolicy::from_json(scenario.trigger, "trigger");
  solvers::make_solver(scenario.solver, "solver");  // reject a bad spec before flying
  options.make_solver = [spec = scenario.solver] { return solvers::make_solver(spec, "solver"); };
  options.seed = scenario.seed;
  return options;
}

ClosedLoop::ClosedLoop(const problems::Scenario& scenario, ClosedLoopOptions options)
    : scenario_(scenario),
      // The centralized controller exchanges nothing: no message of it is late.
      flown_(options.controller == ControllerKind::kCentralized ? scenario
                                                                : delay_compensated(scenario)),
      options_(std::move(options)),
      instants_(scenario_.timing.instants()),
      flight_(flown_, options_.per_receiver_information, options_.seed),
      plant_(flight_.states),
      wind_(scenario_.wind, options_.seed, scenario_.num_agents(), scenario_.timing.substep()),
      sending_(static_cast<std::size_t>(scenario_.num_agents()), 1) {
  if (!options_.make_solver) throw std::invalid_argument("ClosedLoop: no solver factory");
  check_faults(scenario_, options_.controller);  // options built by hand skip closed_loop_options
  const auto started = Clock::now();
  const int n = scenario_.num_agents();
  switch (options_.controller) {
    case ControllerKind::kCentralized:
      pool_ = std::make_unique<ThreadPool>(1);  // one Problem 1 per instant
      // Problem 1 has N times one local problem's variables: N times its budget, unless the
      // scenario says "centralized_budget": "same".
      controller_ = std::make_unique<CentralizedController>(
          options_.make_solver, options_.seed,
          scenario_.scale_centralized_budget ? static_cast<double>(n) : 1.0);
      break;
    case ControllerKind::kDistributed:
    case ControllerKind::kEvent: {
      pool_ = std::make_unique<ThreadPool>(std::max(1, std::min(options_.threads, n)));
      // "distributed" is "event" under the time-triggered policy (controller.hpp).
      TriggerPolicy policy = options_.controller == ControllerKind::kDistributed
                                 ? TriggerPolicy::from_json({{"policy", "always"}})
                                 : options_.trigger;
      controller_ =
          std::make_unique<AgentController>(std::move(policy), options_.make_solver, n,
                                            options_.seed, pool_.get(), options_.on_local_solve);
      break;
    }
  }
  result_.solver_settings = controller_->solver_settings();
  result_.steps.assign(static_cast<std::size_t>(n), {});
  for (auto& s : result_.steps) s.reserve(static_cast<std::size_t>(instants_));
  result_.min_zone_clearance.assign(static_cast<std::size_t>(n),
                                    std::numeric_limits<double>::infinity());
  for (int i = 0; i < n; ++i) {
    const auto& z = flight_.states[i];
    for (const auto& zone : scenario_.zones) {
      result_.min_zone_clearance[i] =
          std::min(result_.min_zone_clearance[i], problems::zone_clearance({z.px, z.py}, zone));
    }
  }
  {  // the separation at t_0
    positions_.resize(static_cast<std::size_t>(n));
    flying_.assign(static_cast<std::size_t>(n), 1);
    for (int i = 0; i < n; ++i) positions_[i] = {flight_.states[i].px, flight_.states[i].py};
    separation_.observe(positions_, flying_, 0.0);
    result_.least_separation = separation_.least();
  }
  instant_.resize(static_cast<std::size_t>(n));
  if (flight_.information.detects()) {
    result_.first_declared_s.assign(static_cast<std::size_t>(n),
                                    std::numeric_limits<double>::quiet_NaN());
    result_.all_declared_s = result_.first_declared_s;
    held_lost_.assign(static_cast<std::size_t>(n) * n, 0);
  }
  if (!done()) {
    begin_instant();
    controller_->prepare(flight_);
    observe_declarations();
  }
  result_.wall_seconds += seconds_since(started);
}

void ClosedLoop::begin_instant() {
  const double t = flight_.t();
  const double delta = scenario_.timing.update_period;
  for (const problems::Fault& f : scenario_.faults) {
    // From the first update instant at or after at_s (t = c delta may round a hair below it).
    if (t >= f.at_s - 1e-9 * delta && flight_.status[f.agent] == AgentStatus::kFlying) {
      flight_.status[f.agent] =
          f.kind == problems::FaultKind::kLost ? AgentStatus::kLost : AgentStatus::kSilent;
      sending_[f.agent] = 0;
    }
  }
  for (std::size_t i = 0; i < plant_.size(); ++i) {
    flight_.states[i] = measured_state(scenario_.sensor_noise, options_.seed, static_cast<int>(i),
                                       flight_.instant, plant_[i]);
  }
}

void ClosedLoop::observe_declarations() {
  const InformationExchange& info = flight_.information;
  if (!info.detects()) return;
  const int n = flight_.num_agents();
  const double t = flight_.t();
  for (int g = 0; g < n; ++g) {
    bool any = false, all = true;
    for (int i = 0; i < n; ++i) {
      if (i == g || flight_.status[i] != AgentStatus::kFlying) continue;
      const bool held = info.considers_lost(i, g);
      char& before = held_lost_[static_cast<std::size_t>(i) * n + g];
      if (held && !before && flight_.status[g] == AgentStatus::kFlying) {
        ++result_.false_declarations;
      }
      before = held ? 1 : 0;
      any = any || held;
      all = all && held;
    }
    if (any && std::isnan(result_.first_declared_s[g])) result_.first_declared_s[g] = t;
    if (any && all && std::isnan(result_.all_declared_s[g])) result_.all_declared_s[g] = t;
  }
}

ClosedLoop::~ClosedLoop() = default;

void ClosedLoop::step() {
  if (done()) throw std::logic_error("ClosedLoop::step: the flight is over");
  const auto started = Clock::now();
  const double delta = scenario_.timing.update_period;
  const double t = flight_.t();
  controller_->decide(flight_, instant_);
  for (std::size_t i = 0; i < instant_.size(); ++i) {
    StepRecord& rec = instant_[i];
    rec.state = plant_[i];  // the record keeps the truth; the controller saw its measurement
    switch (flight_.status[i]) {
      case AgentStatus::kFlying:
        break;
      case AgentStatus::kSilent:
        rec.fault = "silent";
        break;
      case AgentStatus::kLost:
        rec.fault = "lost";
        rec.control = {0.0, 0.0};
        rec.avoiding = false;
        flight_.applied[i] = rec.control;
        result_.steps[i].push_back(rec);
        continue;
    }
    const problems::UnicycleControl<double> planned =
        problems::clip(flight_.plans[i].control_at(t, delta), scenario_.limits);
    const AvoidanceDecision safe = supervise(scenario_, flight_.states[i], planned);
    if (safe.avoiding) {
      flight_.plans[i] = escape_plan(scenario_, flight_.states[i], safe.direction, t);
    }
    rec.control = safe.control;
    rec.avoiding = safe.avoiding;
    flight_.applied[i] = rec.control;
    result_.steps[i].push_back(rec);
  }
  const bool centralized = options_.controller == ControllerKind::kCentralized;
  if (!centralized) {  // the centralized controller exchanges nothing
    flight_.information.publish(flight_.instant, flight_.states, flight_.plans, sending_);
  }
  fly_one_period(scenario_, instant_, flight_.status, wind_, plant_, result_.min_zone_clearance, t,
                 separation_, positions_, flying_, result_.least_separation_to_silent);
  result_.least_separation = separation_.least();
  ++flight_.instant;
  if (!done()) {
    begin_instant();
    controller_->prepare(flight_);
    observe_declarations();
  }
  if (!centralized) result_.network = flight_.information.counts();
  result_.messages = result_.network.sent;
  result_.wall_seconds += seconds_since(started);
  if (options_.on_instant) options_.on_instant(flight_.instant, instants_);
}

void ClosedLoop::run() {
  while (!done()) step();
}

const AgentController& ClosedLoop::agent_controller() const {
  const auto* agents = dynamic_cast<const AgentController*>(controller_.get());
  if (agents == nullptr) {
    throw std::logic_error("ClosedLoop: the centralized controller has no local problems");
  }
  if (done()) throw std::logic_error("ClosedLoop: the flight is over");
  return *agents;
}

problems::LocalFhocp ClosedLoop::local_problem(int agent) const {
  const AgentController& agents = agent_controller();
  return agents.local_problem(
      flight_, agent,
      shift_and_hold(flight_.plans[agent], flight_.t(), scenario_.timing.update_period));
}

TriggerContext ClosedLoop::trigger_context(int agent) const {
  const AgentController& agents = agent_controller();
  const Eigen::VectorXd held =
      shift_and_hold(flight_.plans[agent], flight_.t(), scenario_.timing.update_period);
  const problems::LocalFhocp problem = agents.local_problem(flight_, agent, held);
  return agents.trigger_context(flight_, agent, held, problem.cost(held));
}

const std::vector<TriggerMemory>& ClosedLoop::trigger_memory(int agent) const {
  // Unlike the coming instant's problem and context, the memory is still there once done().
  const auto* agents = dynamic_cast<const AgentController*>(controller_.get());
  if (agents == nullptr) {
    throw std::logic_error("ClosedLoop: the centralized controller has no trigger memory");
  }
  return agents->trigger_memory(agent);
}

ClosedLoopResult ClosedLoop::take_result() && { return std::move(result_); }

}  // namespace etdmpc::mpc
