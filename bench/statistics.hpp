#pragma once
// The statistics the studies (compare, sweep, scale) report, defined once so that a "median" or
// an "ERT" means the same in every result file.
#include <cstdint>
#include <vector>

#include <nlohmann/json.hpp>

namespace etdmpc::bench {

/// Nearest-rank percentile (p in [0, 100]) of unsorted values: the smallest value with at least
/// p % of the values at or below it, always one of the values (never interpolated); the minimum
/// for p = 0; NaN when there are no values.
double percentile(std::vector<double> values, double p);

/// percentile(values, 50): for an even count, the lower of the two middle values.
double median(std::vector<double> values);

/// Median and range of a cell's values over seeds (NaN values, e.g. a window never reached, are
/// left out and counted apart).
struct Spread {
  double median = 0.0;  ///< median() of the finite values; NaN when there are none
  double min = 0.0;
  double max = 0.0;
  int count = 0;    ///< finite values
  int missing = 0;  ///< NaN values left out
  nlohmann::json to_json() const;
};
Spread spread(const std::vector<double>& values);

/// One run's effort towards a target (evaluations or seconds): up to the moment it reached the
/// target, or over the whole run when it never did.
struct RunEffort {
  double effort = 0.0;
  bool reached = false;
};

/// COCO's expected running time over a set of runs: the effort of all runs (each until it reached
/// the target or stopped) divided by the number of runs that reached it; NaN when none did.
double expected_running_time(const std::vector<RunEffort>& runs);

/// The shifted geometric mean exp(mean(log(v_i + shift))) - shift of non-negative values (the
/// qpbenchmark and Mittelmann convention for runtimes, there with shift 10 s): neither a few
/// huge values (as the arithmetic mean) nor values near 0 (as the geometric mean) dominate it.
/// NaN when there are no values, a value is negative or not finite, or shift <= 0.
double shifted_geometric_mean(const std::vector<double>& values, double shift);

/// x, or null when it is not finite (JSON has no inf or NaN: an unreached gap is null).
nlohmann::json number_or_null(double x);

}  // namespace etdmpc::bench
