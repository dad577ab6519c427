#include "problems/prediction.hpp"

#include <algorithm>

namespace etdmpc::problems {

void rollout_tape(const UnicycleState<double>& z0, const double* controls, int intervals,
                  double delta, int substeps, NodeState* out) {
  out[0] = {z0.px, z0.py, z0.theta, z0.v, std::cos(z0.theta), std::sin(z0.theta)};
  rollout_nodes(z0, controls, intervals, delta, substeps,
                [&](int node, const NodeState& s) { out[node] = s; });
}

void rollout_adjoint(const NodeState* nodes, const NodeSensitivity* sensitivities, int last,
                     const double* controls, int intervals, double delta, int substeps,
                     double* gradient) {
  const double h = delta / substeps;
  double lambda_px = 0.0, lambda_py = 0.0, lambda_theta = 0.0, lambda_v = 0.0;
  const int last_interval = std::min(intervals - 1, (last - 1) / substeps);
  for (int k = last_interval; k >= 0; --k) {
    const double a = controls[2 * k];
    const double omega = controls[2 * k + 1];
    const double phi = omega * h;
    const IntervalCoefficients<double> c = interval_coefficients(phi);
    const SecondMoment m = interval_second_moment(phi, c);
    double grad_a = 0.0, grad_omega = 0.0;
    const int first_node = k * substeps + 1;
    for (int n = std::min(last, (k + 1) * substeps); n >= first_node; --n) {
      lambda_px += sensitivities[n].px;
      lambda_py += sensitivities[n].py;
      lambda_theta += sensitivities[n].theta;
      const NodeState& from = nodes[n - 1];
      // lambda_p rotated into the sub-step's heading frame: lambda_p . R w = rotated . w.
      const double l_along = lambda_px * from.cos_theta + lambda_py * from.sin_theta;
      const double l_across = -lambda_px * from.sin_theta + lambda_py * from.cos_theta;
      grad_a += lambda_v * h + h * h * (l_along * c.c2 + l_across * c.s2);
      grad_omega += lambda_theta * h + h * h *
                                           (from.v * (-l_along * c.s2 + l_across * c.c2) +
                                            a * h * (-l_along * m.s3 + l_across * m.c3));
      const double dx = nodes[n].px - from.px, dy = nodes[n].py - from.py;
      lambda_theta += -lambda_px * dy + lambda_py * dx;
      lambda_v += h * (l_along * c.c1 + l_across * c.s1);
    }
    gradient[2 * k] += grad_a;
    gradient[2 * k + 1] += grad_omega;
  }
}

void node_positions(const UnicycleState<double>& z0, const double* controls, int intervals,
                    double delta, int substeps, Eigen::Vector2d* out) {
  out[0] = {z0.px, z0.py};
  rollout_nodes(z0, controls, intervals, delta, substeps, [&](int node, const NodeState& s) {
    out[node] = {s.px, s.py};
  });
}

std::vector<Eigen::Vector2d> node_positions(const UnicycleState<double>& z0, const double* controls,
                                            int intervals, double delta, int substeps) {
  std::vector<Eigen::Vector2d> positions(static_cast<std::size_t>(intervals * substeps + 1));
  node_positions(z0, controls, intervals, delta, substeps, positions.data());
  return positions;
}

UnicycleState<double> state_after_intervals(const UnicycleState<double>& z0, const double* controls,
                                            int count, double delta) {
  UnicycleState<double> z = z0;
  for (int k = 0; k < count; ++k) {
    z = propagate(z, UnicycleControl<double>{controls[2 * k], controls[2 * k + 1]}, delta);
  }
  return z;
}

}  // namespace etdmpc::problems
