#pragma once
// Rollout of one UAV's prediction over the horizon: K piecewise-constant control intervals of
// length delta, each cut into `substeps` quadrature sub-steps. Every sub-step is propagated in
// closed form (exact for constant control); within an interval the heading's cosine and sine
// advance by a rotation recurrence (no trig call per sub-step), and are recomputed from theta at
// each interval start so that rounding cannot drift. The fast-kernels build (kHeadingRecurrence)
// carries the recurrence across intervals too: no libm call after the first interval, and the
// node states move by a few ulps (docs/benchmarks.md, "The fast-kernels build").
//
// Controls are interleaved, [a_0, omega_0, a_1, omega_1, ...]: the layout of a plan and of the
// FHOCP decision vector.
#include <cmath>
#include <vector>

#include <Eigen/Core>

#include "problems/unicycle.hpp"

namespace etdmpc::problems {

#ifndef ETDMPC_HEADING_RECURRENCE
#define ETDMPC_HEADING_RECURRENCE 0
#endif
/// Whether the prediction's heading cosine and sine are carried across intervals by recurrence
/// (the ETDMPC_FAST_KERNELS build) rather than taken from libm at every interval start (the
/// default: records bit-identical on every x86-64 machine).
inline constexpr bool kHeadingRecurrence = ETDMPC_HEADING_RECURRENCE != 0;

/// The state at a prediction node, with the heading's cosine and sine at hand.
struct NodeState {
  double px, py, theta, v, cos_theta, sin_theta;
};

/// Calls visit(node, NodeState) for node = 1 .. K*substeps (node n is at t_c + n*delta/substeps).
/// Node 0 is the initial state itself and is not visited.
template <typename Visit>
inline void rollout_nodes(const UnicycleState<double>& z0, const double* controls, int intervals,
                          double delta, int substeps, Visit&& visit) {
  const double h = delta / substeps;
  NodeState s{z0.px, z0.py, z0.theta, z0.v, 0.0, 0.0};
  int node = 0;
  for (int k = 0; k < intervals; ++k) {
    const double a = controls[2 * k];
    const double omega = controls[2 * k + 1];
    const IntervalCoefficients<double> c = interval_coefficients(omega * h);
    const double theta_start = s.theta;
    if (!kHeadingRecurrence || k == 0) {
      s.cos_theta = std::cos(theta_start);
      s.sin_theta = std::sin(theta_start);
    }
    const double a_h2_c2 = a * h * h * c.c2, a_h2_s2 = a * h * h * c.s2;
    for (int j = 1; j <= substeps; ++j) {
      const double along =
          s.v * h * c.c1 + a_h2_c2;  // displacement in the sub-step's heading frame
      const double across = s.v * h * c.s1 + a_h2_s2;
      s.px += s.cos_theta * along - s.sin_theta * across;
      s.py += s.sin_theta * along + s.cos_theta * across;
      s.v += a * h;
      const double ct = s.cos_theta * c.cos_phi - s.sin_theta * c.sin_phi;
      s.sin_theta = s.sin_theta * c.cos_phi + s.cos_theta * c.sin_phi;
      s.cos_theta = ct;
      s.theta = theta_start + omega * (h * j);
      visit(++node, static_cast<const NodeState&>(s));
    }
  }
}

/// dJ/d(px, py, theta) at one prediction node: what a cost or constraint tells the adjoint.
struct NodeSensitivity {
  double px = 0.0, py = 0.0, theta = 0.0;
};

/// The discrete adjoint of rollout_nodes (exact gradient, reverse mode). `nodes[0..last]` are
/// the states rollout_nodes produced (nodes[0] = z0 with cos/sin of its heading),
/// `sensitivities[1..last]` are dJ/d(px, py, theta) at those nodes ([0] is not read: node 0 does
/// not depend on the controls), and nodes after `last` are taken to have none. Adds dJ/du to
/// gradient[0 .. 2K). O(last), allocates nothing.
///
/// Per sub-step n (node n-1 -> n, control (a, omega) of its interval, h = delta/substeps):
///   p_n = p_{n-1} + R(theta_{n-1}) [v_{n-1} h (c1, s1) + a h^2 (c2, s2)](phi = omega h),
///   theta_n = theta_{n-1} + omega h,  v_n = v_{n-1} + a h,
/// so with lambda_p, lambda_theta, lambda_v the adjoints of node n's state:
///   lambda_theta(n-1) = lambda_theta(n) + lambda_p . J (p_n - p_{n-1})   (J: +90 degrees)
///   lambda_v(n-1)     = lambda_v(n) + lambda_p . R h (c1, s1)
///   dJ/da     += lambda_v(n) h + lambda_p . R h^2 (c2, s2)
///   dJ/domega += lambda_theta(n) h + lambda_p . R h^2 [v (-s2, c2) + a h (-s3, c3)],
/// using d/dphi (c1, s1) = (-s2, c2) and d/dphi (c2, s2) = (-s3, c3).
void rollout_adjoint(const NodeState* nodes, const NodeSensitivity* sensitivities, int last,
                     const double* controls, int intervals, double delta, int substeps,
                     double* gradient);

/// Node states 0 .. K*substeps, node 0 = z0 (with its heading's cos/sin): the forward tape the
/// adjoint reads. `out` must hold K*substeps + 1 entries.
void rollout_tape(const UnicycleState<double>& z0, const double* controls, int intervals,
                  double delta, int substeps, NodeState* out);

/// Positions at nodes 0 .. K*substeps (node 0 = z0's position): what neighbours' estimated
/// trajectories look like to the local FHOCP.
std::vector<Eigen::Vector2d> node_positions(const UnicycleState<double>& z0, const double* controls,
                                            int intervals, double delta, int substeps);
/// The same, written into out[0 .. K*substeps] (no allocation).
void node_positions(const UnicycleState<double>& z0, const double* controls, int intervals,
                    double delta, int substeps, Eigen::Vector2d* out);

/// The state after `count` whole intervals of the plan (exact), e.g. to roll a relayed estimate
/// forward to the current instant.
UnicycleState<double> state_after_intervals(const UnicycleState<double>& z0, const double* controls,
                                            int count, double delta);

}  // namespace etdmpc::problems
