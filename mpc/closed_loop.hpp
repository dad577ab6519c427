#pragma once
// The closed loop: the plant (exact dynamics (1), controls clipped to the limits, plus the
// scenario's wind if any) flown from
// t_c = 0 in steps of delta up to the scenario's duration, under one of the controllers of
// mpc/controller.hpp (centralized; event, Algorithm 2; distributed, Algorithm 1).
//
// ClosedLoop is steppable: step() runs one update instant (every agent decides and, where it
// must, solves; plans are published; the plant flies one period), and between steps the flight's
// state is open to read: the measured states, the plans held, what each agent knows, and, for the
// per-agent controllers, each agent's local problem and trigger context at the coming instant.
// Within an instant the agents are independent: they may be solved on several threads, with
// results identical for any thread count (each solve's random stream is keyed by seed, agent and
// instant). Solvers are warm-started with the shifted plan; a failed solve is recorded and the
// agent keeps its shifted plan. mpc/run_result.hpp's fly() runs a whole flight and summarises it.
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mpc/controller.hpp"
#include "mpc/disturbances.hpp"
#include "mpc/flight_state.hpp"
#include "mpc/step_record.hpp"
#include "mpc/thread_pool.hpp"
#include "mpc/trigger.hpp"
#include "problems/local_fhocp.hpp"
#include "problems/scenario.hpp"
#include "problems/separation.hpp"

namespace etdmpc::mpc {

class AgentController;

struct ClosedLoopOptions {
  ControllerKind controller = ControllerKind::kEvent;
  TriggerPolicy trigger;      ///< used by the event controller only
  SolverFactory make_solver;  ///< required
  std::uint64_t seed = 1;
  int threads = 1;  ///< agents solved in parallel within an instant
  /// Called after each instant with (instants done, instants): progress reporting.
  std::function<void(int, int)> on_instant;
  /// Called after every local solve (distributed and event controllers), on the solving thread:
  /// must be safe to call concurrently for different agents.
  LocalSolveCallback on_local_solve;
  /// The per-receiver information exchange even on an ideal network (information.hpp): for
  /// checking it against the ideal exchange, which it must match bit for bit.
  bool per_receiver_information = false;
};

/// The options a scenario asks for: its controller, trigger policy, solver (one per agent, made by
/// solvers::make_solver) and seed. Throws InputError naming the bad field. This is every check a
/// flight makes before it starts, the rules across fields among them (the controller against the
/// faults, the faults against the flight); nothing later refuses what it accepts.
ClosedLoopOptions closed_loop_options(const problems::Scenario& scenario);

/// closed_loop_options of each of the scenario's variants (problems::scenario_variant), errors
/// prefixed "variants[k] (<name>): ": what `etdmpc validate` adds to the one validation path, as
/// it checks everything a file can fly. Other commands fly one scenario (the file's own, or the
/// variant asked for) and check that one: a variant is a scenario of its own, and an override
/// (--set faults=...) may rightly leave a variant unflyable (a centralized one) that nobody flies.
void check_variants(const problems::Scenario& scenario);

/// What a flight produced, instant by instant.
struct ClosedLoopResult {
  std::vector<std::vector<StepRecord>> steps;  ///< [agent][instant]
  std::vector<double> min_zone_clearance;      ///< per agent, over every sub-step (inf: no zone)
  problems::LeastSeparation least_separation;            ///< between any two UAVs, over every sub-step
  std::int64_t messages = 0;
  NetworkCounts network;  ///< what the network did (zero for the centralized controller)
  /// Failure detection (scenario.fault_detection), per agent: the first instant some UAV still
  /// flying held it as lost, and the first at which every UAV still flying did (NaN: never).
  std::vector<double> first_declared_s, all_declared_s;
  /// Declarations begun (a UAV still flying coming to hold another as lost) about a UAV that was
  /// flying then: false alarms.
  std::int64_t false_declarations = 0;
  /// The least distance between a silent UAV and one still in the formation, over every sub-step
  /// (inf: none silent).
  double least_separation_to_silent = std::numeric_limits<double>::infinity();
  double wall_seconds = 0.0;
  nlohmann::json solver_settings;
};

class ClosedLoop {
 public:
  /// Sets up the flight at t_0. Throws InputError for a bad configuration (checked before
  /// anything is flown) and std::invalid_argument without a solver factory.
  ClosedLoop(const problems::Scenario& scenario, ClosedLoopOptions options);
  ~ClosedLoop();
  ClosedLoop(const ClosedLoop&) = delete;
  ClosedLoop& operator=(const ClosedLoop&) = delete;

  /// c: the next update instant to decide (0 .. instants()).
  int instant() const { return flight_.instant; }
  int instants() const { return instants_; }
  bool done() const { return flight_.instant >= instants_; }
  /// t_c of the next instant, s.
  double time() const { return flight_.t(); }

  /// One update instant: decide (and solve), record, publish, fly the plant over delta.
  /// Throws std::logic_error when done().
  void step();
  /// step() until done().
  void run();

  const problems::Scenario& scenario() const { return scenario_; }
  const ClosedLoopOptions& options() const { return options_; }
  /// Measured states at t_c, held plans, cost histories, what each agent knows.
  const FlightState& flight() const { return flight_; }
  /// Everything recorded so far: [agent][instant], instants 0 .. instant() - 1.
  const std::vector<std::vector<StepRecord>>& steps() const { return result_.steps; }

  /// Per-agent controllers (event, distributed) only; std::logic_error otherwise or when done():
  /// agent i's local problem at the coming instant, built from what it knows then, and the
  /// context its trigger policy will see (under the plan it holds).
  problems::LocalFhocp local_problem(int agent) const;
  TriggerContext trigger_context(int agent) const;
  /// Agent i's memory of each condition of its policy (the dynamic conditions' eta_i, the
  /// self-triggered due instant; trigger.hpp), as its coming decision will find it (after the
  /// last instant: as the flight left it). Per-agent controllers only.
  const std::vector<TriggerMemory>& trigger_memory(int agent) const;

  /// The result so far (the whole flight once done()).
  const ClosedLoopResult& result() const { return result_; }
  ClosedLoopResult take_result() &&;

 private:
  const AgentController& agent_controller() const;
  /// Faults that start at this instant, and every agent's measurement of its own state.
  void begin_instant();
  /// Failure detection: who holds whom as lost at the coming instant (after prepare()).
  void observe_declarations();

  const problems::Scenario scenario_;  ///< a copy: the loop outlives the caller's scenario
  /// The scenario as the agents fly it (their local problems): scenario_ with the delay
  /// compensation's cost terms where the network asks for them (delay_compensation.hpp).
  const problems::Scenario flown_;
  ClosedLoopOptions options_;
  int instants_ = 0;
  FlightState flight_;
  std::vector<problems::UnicycleState<double>> plant_;  ///< the true states at t_c
  WindField wind_;
  std::vector<char> sending_;  ///< [agent]: sends at this instant (not failed)
  std::unique_ptr<ThreadPool> pool_;
  std::unique_ptr<Controller> controller_;
  ClosedLoopResult result_;
  std::vector<StepRecord> instant_;  ///< this instant's records, one per agent
  problems::SeparationMonitor separation_;
  std::vector<Eigen::Vector2d> positions_;  ///< the plant's positions at a sub-step
  std::vector<char> flying_;                ///< [agent]: not lost
  std::vector<char> held_lost_;             ///< [i * n + g]: i held g as lost last instant
};

}  // namespace etdmpc::mpc
