#include "mpc/passage_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/input_error.hpp"
#include "common/json_reader.hpp"
#include "mpc/closed_loop.hpp"
#include "mpc/run_summary.hpp"
#include "problems/separation.hpp"
#include "problems/no_fly_zone.hpp"

namespace etdmpc::mpc {
namespace {

using json = nlohmann::json;

json optional_number_json(const std::optional<double>& x) { return x ? json(*x) : json(nullptr); }

std::optional<double> optional_read(const json& value, const std::string& path) {
  if (value.is_null()) return std::nullopt;
  if (!value.is_number()) throw InputError(path, "expected a number or null");
  return value.get<double>();
}

}  // namespace

std::vector<PassageMetrics> passage_metrics(const problems::Scenario& scenario,
                                            const ClosedLoopResult& run,
                                            const FormationErrors& errors) {
  std::vector<PassageMetrics> out;
  if (!scenario.plans_passages() || run.steps.empty()) return out;
  const double end = errors.t.empty() ? 0.0 : errors.t.back();
  const double centroid_limit = scenario.metrics.centroid_threshold;
  const double pairwise_limit = scenario.metrics.pairwise_threshold;
  // When the formation first formed: the opening transient from scattered starts is not the
  // passage's doing, and an entry ramp can begin before it ends.
  double formed = end;
  for (std::size_t c = 0; c < errors.t.size(); ++c) {
    if (errors.centroid[c] <= centroid_limit && errors.pairwise[c] <= pairwise_limit) {
      formed = errors.t[c];
      break;
    }
  }
  for (const problems::ZonePassage& p : scenario.passage_plan->passages()) {
    if (!(p.entry_time <= end)) continue;  // begins after the flight (or moves no slot)
    PassageMetrics m;
    m.zone = p.zone;
    m.entry_s = p.entry_time;
    m.exit_s = p.exit_time;
    m.errors_from_s = std::min(std::max(m.entry_s, formed), m.exit_s);
    const problems::NoFlyZone& zone = scenario.zones[static_cast<std::size_t>(p.zone)];
    problems::SeparationMonitor separation;
    std::vector<Eigen::Vector2d> positions(run.steps.size());
    std::vector<char> flying(run.steps.size());
    double clearance = std::numeric_limits<double>::infinity();
    for (std::size_t c = 0; c < errors.t.size(); ++c) {
      const double t = errors.t[c];
      if (t < m.entry_s || t > m.exit_s) continue;
      if (t >= m.errors_from_s) {
        m.max_centroid_m = std::max(m.max_centroid_m, errors.centroid[c]);
        m.max_pairwise_m = std::max(m.max_pairwise_m, errors.pairwise[c]);
      }
      for (std::size_t i = 0; i < run.steps.size(); ++i) {
        const StepRecord& step = run.steps[i][c];
        flying[i] = step.fault != "lost";
        positions[i] = {step.state.px, step.state.py};
        if (!flying[i]) continue;
        clearance = std::min(clearance, problems::zone_clearance(positions[i], zone));
        m.escape_periods += step.avoiding;
      }
      separation.observe(positions, flying, t);
    }
    if (std::isfinite(clearance)) m.least_clearance_m = clearance;
    if (std::isfinite(separation.least().distance)) m.least_separation_m = separation.least().distance;
    // The rejoin: the first instant at or after the exit from which both errors stay within
    // (the instant after the last one outside them).
    std::size_t within_from = 0;
    for (std::size_t c = errors.t.size(); c-- > 0;) {
      if (errors.centroid[c] > centroid_limit || errors.pairwise[c] > pairwise_limit) {
        within_from = c + 1;
        break;
      }
    }
    if (m.exit_s <= end && within_from < errors.t.size()) {
      m.rejoin_s = std::max(errors.t[within_from], m.exit_s);
    }
    out.push_back(m);
  }
  return out;
}

json to_json(const std::vector<PassageMetrics>& passages) {
  json out = json::array();
  for (const PassageMetrics& m : passages) {
    out.push_back({{"zone", m.zone},
                   {"entry_s", m.entry_s},
                   {"exit_s", m.exit_s},
                   {"errors_from_s", m.errors_from_s},
                   {"max_centroid_error_m", m.max_centroid_m},
                   {"max_pairwise_error_m", m.max_pairwise_m},
                   {"rejoin_s", optional_number_json(m.rejoin_s)},
                   {"least_zone_clearance_m", optional_number_json(m.least_clearance_m)},
                   {"least_separation_m", optional_number_json(m.least_separation_m)},
                   {"escape_periods", m.escape_periods}});
  }
  return out;
}

std::vector<PassageMetrics> passage_metrics_from_json(const json& value, const std::string& path) {
  const json& array = expect_array(value, path);
  std::vector<PassageMetrics> out;
  for (std::size_t k = 0; k < array.size(); ++k) {
    const std::string p = index_path(path, k);
    JsonObjectReader r(array[k], p);
    PassageMetrics m;
    m.zone = static_cast<int>(r.integer("zone"));
    m.entry_s = r.number("entry_s");
    m.exit_s = r.number("exit_s");
    m.errors_from_s = r.number("errors_from_s");
    m.max_centroid_m = r.number("max_centroid_error_m");
    m.max_pairwise_m = r.number("max_pairwise_error_m");
    m.rejoin_s = optional_read(r.value("rejoin_s"), join_path(p, "rejoin_s"));
    m.least_clearance_m =
        optional_read(r.value("least_zone_clearance_m"), join_path(p, "least_zone_clearance_m"));
    m.least_separation_m =
        optional_read(r.value("least_separation_m"), join_path(p, "least_separation_m"));
    m.escape_periods = static_cast<int>(r.integer("escape_periods"));
    r.finish();
    out.push_back(m);
  }
  return out;
}

}  // namespace etdmpc::mpc
