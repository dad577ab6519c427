#include "bench/statistics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace etdmpc::bench {

double percentile(std::vector<double> values, double p) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(values.begin(), values.end());
  const double rank = std::ceil(p / 100.0 * static_cast<double>(values.size()));
  const auto index = static_cast<std::size_t>(std::clamp(rank, 1.0, double(values.size()))) - 1;
  return values[index];
}

double median(std::vector<double> values) { return percentile(std::move(values), 50.0); }

Spread spread(const std::vector<double>& values) {
  std::vector<double> finite;
  Spread out;
  for (double v : values) {
    if (std::isnan(v)) {
      ++out.missing;
    } else {
      finite.push_back(v);
    }
  }
  out.count = static_cast<int>(finite.size());
  if (finite.empty()) {
    out.median = out.min = out.max = std::numeric_limits<double>::quiet_NaN();
    return out;
  }
  const auto [lo, hi] = std::minmax_element(finite.begin(), finite.end());
  out.min = *lo;
  out.max = *hi;
  out.median = median(std::move(finite));
  return out;
}

nlohmann::json Spread::to_json() const {
  return {{"median", number_or_null(median)},
          {"min", number_or_null(min)},
          {"max", number_or_null(max)},
          {"count", count},
          {"missing", missing}};
}

double expected_running_time(const std::vector<RunEffort>& runs) {
  double effort = 0.0;
  int reached = 0;
  for (const RunEffort& run : runs) {
    effort += run.effort;
    reached += run.reached;
  }
  return reached > 0 ? effort / reached : std::numeric_limits<double>::quiet_NaN();
}

double shifted_geometric_mean(const std::vector<double>& values, double shift) {
  if (values.empty() || !(shift > 0.0)) return std::numeric_limits<double>::quiet_NaN();
  double sum = 0.0;
  for (double v : values) {
    if (!std::isfinite(v) || v < 0.0) return std::numeric_limits<double>::quiet_NaN();
    sum += std::log(v + shift);
  }
  return std::exp(sum / static_cast<double>(values.size())) - shift;
}

nlohmann::json number_or_null(double x) {
  return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr);
}

}  // namespace etdmpc::bench
