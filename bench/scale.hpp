#pragma once
// `etdmpc scale SPEC`: the scaling study. How do the controllers' cost and
// formation quality grow with the number of UAVs N? For each N of the spec (ascending) a scenario
// is generated (problems/scenario_generator.hpp: formation, topology, zones, seed) and flown once
// per controller (centralized / distributed / event) up to that controller's max_agents; each run
// is summarised with the run record's own summary (mpc::run_summary) plus its timing: wall
// seconds, the real-time factor (flight duration / wall), and the time per agent and instant.
// The spec (data/studies/scaling.json) and the result (schema etdmpc.scale-result/1) are
// described in docs/scale-format.md.
//
// Choices, where the issue is silent:
// - knn:K with K > N - 1 uses K = N - 1 for that N (every other agent: the complete graph); the
//   row records the topology actually flown.
// - Everything is validated before anything is flown: every N's scenario is generated and read
//   back, so a bad option (e.g. zones that cannot be placed for some N) fails in seconds.
// - Time per agent and instant: wall * threads_used / (N * instants) ("per_agent_instant_us", the
//   thread time one agent-instant costs if all threads are busy) and wall / (N * instants)
//   ("per_agent_instant_wall_us"). threads_used is min(threads, N) for the distributed and event
//   controllers and 1 for the centralized one, whose single Problem 1 per instant runs on one
//   thread. "non_solver_per_agent_instant_us" is the part of the former not spent in the solver
//   (FHOCP set-up, information exchange, triggers, the plant, threads waiting): the loop's own
//   overhead, which is what grows with N when the information exchange is O(N) per agent.
// - The same spec and seed give the same rows whatever the thread count, apart from the timing
//   fields (kTimingFields).
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mpc/closed_loop.hpp"
#include "problems/scenario.hpp"

namespace etdmpc::bench {

struct ScaleController {
  std::string label;  ///< unique within the spec, e.g. "event"
  mpc::ControllerKind controller = mpc::ControllerKind::kEvent;
  int max_agents = std::numeric_limits<int>::max();  ///< rows with a larger N are skipped
};

struct ScaleSpec {
  std::string file;  ///< where it was read from (for messages)
  std::string name;
  std::string description;
  std::vector<int> agents;  ///< distinct, >= 2, sorted ascending
  std::string formation = "grid";
  std::string topology = "knn:4";
  int zones = 0;
  std::int64_t seed = 1;
  double duration = 0.0;            ///< s; 0 = the generated scenario's (108 s)
  int threads = 1;                  ///< agents solved in parallel per instant
  nlohmann::json solver = nullptr;  ///< solver spec; null = the generated scenario's
  std::vector<ScaleController> controllers;
  nlohmann::json canonical;  ///< the spec with every default filled in (echoed in the result)
};

/// Reads and checks a spec, generating (and reading back) every N's scenario once so that nothing
/// can fail for bad input after flying has begun. Throws InputError naming the field, e.g.
/// "data/studies/scaling.json.agents[2]".
ScaleSpec read_scale_spec(const std::string& file);

/// The topology flown for N agents: the spec's, with knn:K capped at K = N - 1.
std::string topology_for(const ScaleSpec& spec, int agents);

/// The scenario for N agents flown by `controller` (its controller and, for distributed and
/// centralized, the trigger {"policy":"always"} set in the document, so a run record says what
/// ran), with the spec's duration and solver.
problems::Scenario scale_scenario(const ScaleSpec& spec, int agents,
                                  mpc::ControllerKind controller);

struct ScaleOptions {
  int threads = 0;      ///< > 0 overrides the spec's threads
  int max_agents = 0;   ///< > 0: skip rows with N above it (a quick look)
  std::string records;  ///< "" or a folder: each run's full record goes there (etdmpc.run/2)
  /// One line per event: a run starting, its progress every 10 % of its instants, its end.
  std::function<void(const std::string&)> progress;
};

/// Row fields that depend on the machine, the moment (wall clock) or the thread count; all
/// others are a function of the spec alone.
inline constexpr const char* kTimingFields[] = {"wall_seconds",
                                                "real_time_factor",
                                                "faster_than_real_time",
                                                "per_agent_instant_us",
                                                "per_agent_instant_wall_us",
                                                "non_solver_per_agent_instant_us",
                                                "solver_seconds",
                                                "threads_used"};

/// Throws InputError for options that cannot run `spec` (threads, --max-agents below the smallest
/// N, --records not a folder): run_scale checks them first, and a command may call it earlier
/// (before its banner) to end bad input in one line.
void check_scale_options(const ScaleSpec& spec, const ScaleOptions& options);

/// Runs the study; the result (schema etdmpc.scale-result/1). Throws InputError for bad options
/// (check_scale_options) before anything is flown.
nlohmann::json run_scale(const ScaleSpec& spec, const ScaleOptions& options);

/// The rows as a markdown table (agents, controller, topology, max hops, wall s, x real time,
/// per-agent us per instant, solves per agent, solver s, steady errors), then the skipped.
std::string format_scale_table(const nlohmann::json& result);

}  // namespace etdmpc::bench
