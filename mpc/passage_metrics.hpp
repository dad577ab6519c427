#pragma once
// How a flight went through each zone passage of its passage plan (problems/passage_plan.hpp):
// the plan's entry and exit times, the errors against the planned formation in between, when
// the formation was back within its thresholds after the exit (the rejoin), and the safety
// readings of the passage (least clearance to the zone and least separation between UAVs at the
// update instants inside it, periods flown on the escape turn).
#include <optional>
#include <vector>

namespace etdmpc::problems {
struct Scenario;
}

namespace etdmpc::mpc {

struct ClosedLoopResult;
struct FormationErrors;

struct PassageMetrics {
  int zone = 0;          ///< index into the scenario's zones
  double entry_s = 0.0;  ///< the plan's: the first slot starts to move aside
  double exit_s = 0.0;   ///< the plan's: the last slot is back
  /// From when the errors are read: the entry, or when the formation first formed if that is
  /// later (the opening transient from scattered starts is not the passage's doing), at most
  /// the exit. It has formed at the first instant from which both errors stay within their
  /// thresholds for one prediction horizon: a UAV that catches up from a scattered start can
  /// overshoot its slot, crossing the thresholds for an instant on the way.
  double errors_from_s = 0.0;
  /// The largest errors against the planned formation at the instants in [errors_from, exit], m.
  double max_centroid_m = 0.0;
  double max_pairwise_m = 0.0;
  /// The first instant at or after the exit from which both errors stay within the scenario's
  /// thresholds to the end of the flight; empty if they never do (or the flight ends first).
  std::optional<double> rejoin_s;
  /// The least distance from any UAV to this zone's edge at the instants in [entry, exit], m.
  std::optional<double> least_clearance_m;
  /// The least distance between two UAVs at the instants in [entry, exit], m.
  std::optional<double> least_separation_m;
  int escape_periods = 0;  ///< periods in [entry, exit] flown on the escape turn, all UAVs
};

/// The metrics of every passage the scenario's plan makes that begins before the flight ends.
std::vector<PassageMetrics> passage_metrics(const problems::Scenario& scenario,
                                            const ClosedLoopResult& run,
                                            const FormationErrors& errors);

}  // namespace etdmpc::mpc
