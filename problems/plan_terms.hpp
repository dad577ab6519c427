#pragma once
// Terms of a FHOCP that depend on one agent's plan alone, shared by Problem 1 and Problem 2.
#include <Eigen/Core>

#include "problems/unicycle.hpp"

namespace etdmpc::problems {

/// Our control-effort term (docs/design.md; gamma = 0 is (21) to the letter):
///   gamma * integral ((a/a_max)^2 + (omega/omega_max)^2) ds, exact for piecewise-constant u.
inline double control_effort(const double* controls, int intervals, double delta, double gamma,
                             const UnicycleLimits& limits) {
  if (gamma == 0.0) return 0.0;
  double effort = 0.0;
  for (int k = 0; k < intervals; ++k) {
    const double a = controls[2 * k] / limits.a_max, w = controls[2 * k + 1] / limits.omega_max;
    effort += a * a + w * w;
  }
  return gamma * delta * effort;
}

/// Adds the gradient of control_effort to gradient[0 .. 2K).
inline void add_control_effort_gradient(const double* controls, int intervals, double delta,
                                        double gamma, const UnicycleLimits& limits,
                                        double* gradient) {
  if (gamma == 0.0) return;
  const double wa = 2.0 * gamma * delta / (limits.a_max * limits.a_max);
  const double ww = 2.0 * gamma * delta / (limits.omega_max * limits.omega_max);
  for (int k = 0; k < intervals; ++k) {
    gradient[2 * k] += wa * controls[2 * k];
    gradient[2 * k + 1] += ww * controls[2 * k + 1];
  }
}

/// Our control-rate term (docs/design.md): weight * delta * sum_k (((a_k - a_{k-1})/a_max)^2 +
/// ((omega_k - omega_{k-1})/omega_max)^2), with (a_{-1}, omega_{-1}) = `previous`, the control
/// applied over the last period. It penalises what the plant sees as a jump between two periods.
inline double control_rate_cost(const double* controls, int intervals, double delta, double weight,
                                const UnicycleControl<double>& previous,
                                const UnicycleLimits& limits) {
  if (weight == 0.0) return 0.0;
  double sum = 0.0;
  double a_before = previous.a, w_before = previous.omega;
  for (int k = 0; k < intervals; ++k) {
    const double da = (controls[2 * k] - a_before) / limits.a_max;
    const double dw = (controls[2 * k + 1] - w_before) / limits.omega_max;
    sum += da * da + dw * dw;
    a_before = controls[2 * k];
    w_before = controls[2 * k + 1];
  }
  return weight * delta * sum;
}

/// Adds the gradient of control_rate_cost to gradient[0 .. 2K).
inline void add_control_rate_gradient(const double* controls, int intervals, double delta,
                                      double weight, const UnicycleControl<double>& previous,
                                      const UnicycleLimits& limits, double* gradient) {
  if (weight == 0.0) return;
  const double wa = 2.0 * weight * delta / (limits.a_max * limits.a_max);
  const double ww = 2.0 * weight * delta / (limits.omega_max * limits.omega_max);
  double a_before = previous.a, w_before = previous.omega;
  for (int k = 0; k < intervals; ++k) {
    // d/du_k of (u_k - u_{k-1})^2 and of (u_{k+1} - u_k)^2.
    const double da = controls[2 * k] - a_before, dw = controls[2 * k + 1] - w_before;
    gradient[2 * k] += wa * da;
    gradient[2 * k + 1] += ww * dw;
    if (k > 0) {
      gradient[2 * (k - 1)] -= wa * da;
      gradient[2 * (k - 1) + 1] -= ww * dw;
    }
    a_before = controls[2 * k];
    w_before = controls[2 * k + 1];
  }
}

/// The airspeed bounds (26) as 2K values c <= 0: [v_min - v_1, v_1 - v_max, ...]. v is linear
/// within an interval, so its values at interval ends are the whole constraint.
inline void airspeed_constraints(double v0, const double* controls, int intervals, double delta,
                                 const UnicycleLimits& limits, double* c) {
  double v = v0;
  for (int k = 0; k < intervals; ++k) {
    v += controls[2 * k] * delta;
    c[2 * k] = limits.v_min - v;
    c[2 * k + 1] = v - limits.v_max;
  }
}

}  // namespace etdmpc::problems

namespace etdmpc::problems {

/// The (constant) Jacobian of airspeed_constraints, 2K x 2K, written over a zeroed block:
/// v after interval k is v0 + delta (a_0 + ... + a_k).
inline void airspeed_jacobian(int intervals, double delta, Eigen::Ref<Eigen::MatrixXd> jacobian) {
  for (int k = 0; k < intervals; ++k) {
    for (int l = 0; l <= k; ++l) {
      jacobian(2 * k, 2 * l) = -delta;
      jacobian(2 * k + 1, 2 * l) = delta;
    }
  }
}

}  // namespace etdmpc::problems
