#include "mpc/avoidance.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace etdmpc::mpc {
namespace {

using problems::TurnDirection;

double escape(const problems::Scenario& s, const problems::UnicycleState<double>& z,
              TurnDirection direction) {
  return problems::escape_clearance(z, direction, s.limits, s.zones, s.timing.update_period,
                                    s.timing.quadrature_substeps);
}

}  // namespace

Escapability escapability(const problems::Scenario& scenario,
                          const problems::UnicycleState<double>& z) {
  const double best = std::max(escape(scenario, z, TurnDirection::kLeft),
                               escape(scenario, z, TurnDirection::kRight));
  return {best >= scenario.safety.margin, best};
}

std::vector<UnsafeZoneSetting> unsafe_zone_settings(const problems::Scenario& scenario) {
  std::vector<UnsafeZoneSetting> out;
  if (scenario.safety.escape_turn) return out;
  const problems::Timing& t = scenario.timing;
  for (std::size_t k = 0; k < scenario.zones.size(); ++k) {
    const problems::NoFlyZone& zone = scenario.zones[k];
    const double needed = problems::required_safe_distance(
        zone.radius, scenario.limits, t.prediction_horizon, t.update_period, t.quadrature_substeps);
    if (zone.d_safe >= needed) continue;
    std::ostringstream reason;
    reason.precision(5);
    reason << "d_safe = " << zone.d_safe << " m is less than the " << std::ceil(needed)
           << " m a UAV needs to see this zone in time to turn away without the escape turn (its "
              "turn radius up to v_max / omega_max = "
           << scenario.limits.v_max / scenario.limits.omega_max
           << " m, look-ahead v (Tp - delta)); "
           << "raise d_safe, set safety.avoidance to \"escape-turn\", or safety.unsafe_zones to "
              "\"warn\" to fly it anyway";
    out.push_back({k, zone.d_safe, needed, reason.str()});
  }
  return out;
}

AvoidanceDecision supervise(const problems::Scenario& scenario,
                            const problems::UnicycleState<double>& z,
                            const problems::UnicycleControl<double>& planned) {
  if (!scenario.safety.escape_turn || scenario.zones.empty()) return {planned, false};
  const double margin = scenario.safety.margin;
  problems::UnicycleState<double> after = z;
  const double during =
      problems::period_clearance(after, planned, scenario.zones, scenario.timing.update_period,
                                 scenario.timing.quadrature_substeps);
  if (during >= margin && (escape(scenario, after, TurnDirection::kLeft) >= margin ||
                           escape(scenario, after, TurnDirection::kRight) >= margin)) {
    return {planned, false};
  }
  // The planned period would leave the UAV unable to escape: turn now, the better way.
  const TurnDirection direction =
      escape(scenario, z, TurnDirection::kLeft) >= escape(scenario, z, TurnDirection::kRight)
          ? TurnDirection::kLeft
          : TurnDirection::kRight;
  return {problems::escape_control(z, direction, scenario.limits, scenario.timing.update_period),
          true, direction};
}

Plan escape_plan(const problems::Scenario& scenario, const problems::UnicycleState<double>& z,
                 problems::TurnDirection direction, double t) {
  const int intervals = scenario.timing.intervals();
  const double delta = scenario.timing.update_period;
  Plan plan{t, Eigen::VectorXd(2 * intervals)};
  problems::UnicycleState<double> state = z;
  for (int k = 0; k < intervals; ++k) {
    const problems::UnicycleControl<double> u =
        problems::escape_control(state, direction, scenario.limits, delta);
    plan.controls[2 * k] = u.a;
    plan.controls[2 * k + 1] = u.omega;
    state = problems::propagate(state, u, delta);
  }
  return plan;
}

}  // namespace etdmpc::mpc
