#include "mpc/passage_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "mpc/closed_loop.hpp"
#include "mpc/run_summary.hpp"
#include "problems/separation.hpp"
#include "problems/no_fly_zone.hpp"

namespace etdmpc::mpc {
std::vector<PassageMetrics> passage_metrics(const problems::Scenario& scenario,
                                            const ClosedLoopResult& run,
                                            const FormationErrors& errors) {
  std::vector<PassageMetrics> out;
  if (!scenario.plans_passages() || run.steps.empty()) return out;
  const double end = errors.t.empty() ? 0.0 : errors.t.back();
  const double centroid_limit = scenario.metrics.centroid_threshold;
  const double pairwise_limit = scenario.metrics.pairwise_threshold;
  // When the formation first formed (within both thresholds at every instant of one prediction
  // horizon): the opening transient from scattered starts is not the passage's doing, and an
  // entry ramp can begin before it ends.
  const auto within = [&](std::size_t c) {
    return errors.centroid[c] <= centroid_limit && errors.pairwise[c] <= pairwise_limit;
  };
  const double dwell = scenario.timing.prediction_horizon;
  double formed = end;
  for (std::size_t c = 0, run_from = 0; c < errors.t.size(); ++c) {
    if (!within(c)) {
      run_from = c + 1;
      continue;
    }
    if (errors.t[c] - errors.t[run_from] >= dwell) {
      formed = errors.t[run_from];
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

}  // namespace etdmpc::mpc
