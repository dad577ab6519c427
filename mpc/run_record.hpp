#pragma once
// The run record, schema "etdmpc.run/1": everything a closed-loop run produced, as JSON. Field
// names are part of the schema (README, "Run records"); wall-clock times are the only values
// that differ between two runs with the same seed.
#include <string>

#include <nlohmann/json.hpp>

#include "mpc/closed_loop.hpp"
#include "problems/scenario.hpp"

namespace etdmpc::mpc {

/// Formation errors along the flight, from the recorded true states.
struct FormationErrors {
  std::vector<double> t;         ///< instants
  std::vector<double> centroid;  ///< ||(1/N) sum p_i - p_O^d|| per instant, m
  std::vector<double> pairwise;  ///< max over edges (i,j) of ||p_i - p_j - p_ij^d|| per instant, m
};
FormationErrors formation_errors(const problems::Scenario& scenario, const ClosedLoopResult& run);

/// The summary block: solves, messages, errors, clearance, solver time.
nlohmann::json run_summary(const problems::Scenario& scenario, const ClosedLoopResult& run);

/// The whole record. `trigger` is the resolved trigger spec (or {"policy":"always"}).
nlohmann::json make_run_record(const problems::Scenario& scenario, const ClosedLoopOptions& options,
                               const ClosedLoopResult& run);

/// Time after which settling happens: errors stay below the threshold from here to the end
/// (NaN if the last error is above it).
double settling_time(const std::vector<double>& t, const std::vector<double>& error,
                     double threshold);

}  // namespace etdmpc::mpc
