#pragma once
// The summary of a flight: solves (per agent, per condition, per instant), messages, formation
// errors over the flight's steady window and at its end, the least zone clearance of every UAV on
// the plant, and the solver's effort. A typed struct that studies and benchmarks read directly;
// JSON is written (and read back) at the edge, in the run record's "summary" block.
//
// The steady window is the part of the flight from the scenario's metrics.steady_after_s (40 s
// for the paper's examples, where Section IV sees the formation settle "before about 18 s" to
// "40 s") to its end. A flight that never reaches the window has no steady value: the field is
// empty (null in JSON), never 0.
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mpc/closed_loop.hpp"
#include "mpc/passage_metrics.hpp"
#include "problems/scenario.hpp"

namespace etdmpc::mpc {

/// Formation errors along the flight, from the recorded true states at each update instant, over
/// the agents still in the formation (a lost agent leaves it, and with fault detection on a silent
/// one too; the centroid's target is then the reference plus the mean slot of those left; with
/// detection on, the pairwise error runs over the topology repaired round those out of it).
struct FormationErrors {
  std::vector<double> t;         ///< instants, s
  std::vector<double> centroid;  ///< ||(1/N) sum p_i - p_O^d|| per instant, m
  std::vector<double> pairwise;  ///< max over edges (i,j) of ||p_i - p_j - p_ij^d|| per instant, m
};
FormationErrors formation_errors(const problems::Scenario& scenario, const ClosedLoopResult& run);

/// One error's reading over the flight.
struct ErrorSummary {
  std::optional<double> max_steady;  ///< the largest value in the steady window; empty if none
  std::optional<double> rms_steady;  ///< the root mean square over the steady window
  double final = 0.0;                ///< at the last update instant
};

struct RunSummary {
  std::vector<int> solves;  ///< per agent
  /// Per deciding condition ("initial", "always", "E4", ...): solves per agent.
  std::map<std::string, std::vector<int>> solves_by_condition;
  /// [k]: instants at which exactly k agents solved (E4's synchronisation shows here).
  std::vector<int> instants_by_agents_solving;
  /// [k]: gaps of k periods between an agent's consecutive solves, over all agents ([0] is 0):
  /// the inter-event times, whose empirical distribution trigger studies draw.
  std::vector<int> inter_solve_periods;
  /// Decisions to solve that a cap on solves per instant deferred (TriggerCap).
  std::int64_t deferred_decisions = 0;
  std::int64_t failed_solves = 0;    ///< solves whose answer was not usable
  std::vector<int> avoidance_steps;  ///< per agent: periods flown on the escape turn
  std::int64_t messages = 0;         ///< messages sent (network.sent)
  /// What the network did: sent, delivered, lost, dropped by the bandwidth limit, bytes.
  NetworkCounts network;
  /// The scheduled faults as they happened: which UAV (its id), what, and from which instant.
  struct FaultEvent {
    int agent = 0;  ///< the UAV's id
    std::string kind;
    double from_s = 0.0;  ///< the first update instant it applied at (empty: after the flight)
    bool happened = false;
  };
  std::vector<FaultEvent> faults;
  double steady_after_s = 40.0;  ///< the steady window starts here (the scenario's metrics)
  /// The first instant from which both errors stay below the scenario's thresholds to the end
  /// (metrics.centroid_threshold_m, pairwise_threshold_m); empty if they never do.
  std::optional<double> settle_time_s;
  /// Over the steady window: the fraction of consecutive steps at which some control component
  /// jumps by at least 1.5 times its bound (|a_k - a_{k-1}| >= 1.5 a_max, or the same for
  /// omega): bang-bang chattering. Empty without two steps in the window.
  std::optional<double> chattering_index;
  ErrorSummary centroid_error_m;
  ErrorSummary pairwise_error_m;
  /// Per agent, over every plant sub-step; empty for a scenario without zones.
  std::vector<std::optional<double>> min_zone_clearance_m;
  /// The least distance between any two UAVs on the plant, over every sub-step: how far, which
  /// two (their ids) and when. Empty with fewer than two UAVs (or in a record written before
  /// it was measured).
  struct Separation {
    double m = 0.0;
    int first = 0;  ///< id
    int second = 0;
    double t_s = 0.0;
  };
  std::optional<Separation> least_separation;
  /// Failure detection (scenario.fault_detection; absent when it is off).
  struct Detection {
    struct Declared {
      int agent = 0;                  ///< the UAV's id
      std::optional<double> first_s;  ///< first instant some UAV still flying held it as lost
      std::optional<double> all_s;    ///< first instant every UAV still flying did
    };
    std::vector<Declared> declared;       ///< the UAVs some UAV held as lost, in agent order
    std::int64_t false_declarations = 0;  ///< declarations begun about a UAV still flying
    /// From the first declaration of a faulty UAV to the first instant from which both errors
    /// stay within twice their thresholds to the end, s; empty if they never do (or none).
    std::optional<double> reformed_after_s;
    std::optional<double> least_separation_to_silent_m;  ///< empty: no UAV went silent
  };
  std::optional<Detection> fault_detection;
  /// How the flight went through each passage of the scenario's passage plan (empty without).
  std::vector<PassageMetrics> passages;
  double solver_seconds = 0.0;
  std::int64_t evaluations = 0;
  double wall_seconds = 0.0;

  std::int64_t total_solves() const;
  /// What a reader of the record must know before trusting it, one sentence each: today, that
  /// most solves failed (failed_solves > half of all solves: the flight shows the held plans and
  /// fallbacks, not the controller). Written into the record as "warnings" and printed by `run`.
  std::vector<std::string> warnings() const;
  /// The least clearance over every agent; empty without zones.
  std::optional<double> least_zone_clearance() const;

  nlohmann::json to_json() const;
  /// Reads a summary written by to_json (schema etdmpc.run/2). Throws InputError naming the field.
  static RunSummary from_json(const nlohmann::json& summary, const std::string& path = "summary");
};

RunSummary summarize(const problems::Scenario& scenario, const ClosedLoopResult& run);

/// The summary's "passages" (run-record-format.md), written and read with the summary's own
/// number rules; the reader throws InputError naming the field.
nlohmann::json to_json(const std::vector<PassageMetrics>& passages);
std::vector<PassageMetrics> passage_metrics_from_json(const nlohmann::json& value,
                                                      const std::string& path);

}  // namespace etdmpc::mpc
