#include "mpc/avoidance.hpp"

#include <algorithm>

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
