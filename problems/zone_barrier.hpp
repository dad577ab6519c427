#pragma once
// The zone barrier of Problem 2 (Scenario::zone_barrier): a discrete-time control-barrier
// condition on each zone's *turn clearance*, so that every predicted state keeps a way out.
//
// Turn clearance. A fixed-wing UAV at p heading theta can always turn away from a zone on the
// circle of radius r = v_0 / omega_max (v_0: its measured airspeed) whose centre o lies on the
// side away from the zone: o = p - r s n, with n = (-sin theta, cos theta) the left normal and
// s = +1 when the zone's centre is to the left (n . (c - p) > 0), else -1. That circle stays
// out of the zone, grown by a margin m, exactly when
//   h(p, theta) = ||o - c|| - r - (R + m) >= 0.
// Beside the zone (heading along its edge) h is the plain clearance to R + m; heading at the
// centre from distance D it is sqrt(D^2 + r^2) - r - R - m, zero where the turn would just graze
// the zone. h is continuous where s flips (both circles are then equally far) and 1-Lipschitz in
// p and r-Lipschitz in theta. The escape turn (zone_escape.hpp) also slows down, so h >= 0 is
// the stricter of the two: a plan that keeps it leaves the supervisor nothing to do.
//
// The condition. At sub-step nodes n = 1..K*substeps, with h_0 from the measured state,
//   h_n >= (1 - gamma_s) h_{n-1},   gamma_s = 1 - (1 - gamma)^(1/substeps),
// so that over one update period the clearance shrinks by at most the fraction gamma (the
// standard discrete-time CBF of Zeng, Zhang, Sreenath, "Safety-critical model predictive control
// with discrete-time control barrier function", ACC 2021, with the step taken per sub-step).
// It approaches a zone at most geometrically, and if h_0 >= 0 every h_n >= 0. With the paper's
// penalty model it enters the cost as the exact penalty
//   weight * sum_n sum_z max(0, (1 - gamma_s) h_{n-1} - h_n)     (metres of violation),
// and with the clearance-constraint model as the constraints (1 - gamma_s) h_{n-1} - h_n <= 0.
//
// On demand: a zone whose h_0 is so large that no plan within the control bounds can violate the
// condition over the horizon (barrier_can_act) contributes exactly nothing and is skipped.
#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Core>

#include "problems/batch_rollout.hpp"
#include "problems/prediction.hpp"
#include "problems/scenario.hpp"

namespace etdmpc::problems {

/// The constants of one zone's turn clearance: its centre and R + m + r.
struct BarrierZone {
  double cx = 0.0, cy = 0.0;
  double offset = 0.0;  ///< r + R + m: h = ||o - c|| - offset
};

/// h and its derivatives with respect to px, py and theta.
struct TurnClearance {
  double value = 0.0, d_px = 0.0, d_py = 0.0, d_theta = 0.0;
};

/// h(p, theta) for turn radius r.
inline double turn_clearance(double px, double py, double cos_theta, double sin_theta,
                             const BarrierZone& zone, double r) {
  const double nx = -sin_theta, ny = cos_theta;  // left normal
  const double cross = nx * (zone.cx - px) + ny * (zone.cy - py);
  const double rs = cross > 0.0 ? r : -r;  // turn right when the zone is to the left
  const double ex = (px - zone.cx) - rs * nx, ey = (py - zone.cy) - rs * ny;
  return std::sqrt(ex * ex + ey * ey) - zone.offset;
}

/// h and its gradient: with e = o - c and u = e / ||e||, dh/dp = u and
/// dh/dtheta = u . do/dtheta = u . (r s (cos theta, sin theta)). At o = c (a UAV exactly one
/// turn radius from the centre, turning round it) the gradient is taken as zero.
inline TurnClearance turn_clearance_and_gradient(double px, double py, double cos_theta,
                                                 double sin_theta, const BarrierZone& zone,
                                                 double r) {
  const double nx = -sin_theta, ny = cos_theta;
  const double cross = nx * (zone.cx - px) + ny * (zone.cy - py);
  const double rs = cross > 0.0 ? r : -r;
  const double ex = (px - zone.cx) - rs * nx, ey = (py - zone.cy) - rs * ny;
  const double norm = std::sqrt(ex * ex + ey * ey);
  TurnClearance h;
  h.value = norm - zone.offset;
  if (norm > 0.0) {
    h.d_px = ex / norm;
    h.d_py = ey / norm;
    h.d_theta = (ex * rs * cos_theta + ey * rs * sin_theta) / norm;
  }
  return h;
}

/// turn_clearance for L lanes, the same operations in the same order per lane.
template <int L>
inline Lanes<L> lane_turn_clearance(const LaneNodes<L>& s, const BarrierZone& zone, double r) {
  const Lanes<L> nx = -s.sin_theta;
  const Lanes<L>& ny = s.cos_theta;
  const Lanes<L> cross = nx * (zone.cx - s.px) + ny * (zone.cy - s.py);
  const Lanes<L> rs = (cross > 0.0).select(Lanes<L>::Constant(r), Lanes<L>::Constant(-r));
  const Lanes<L> ex = (s.px - zone.cx) - rs * nx, ey = (s.py - zone.cy) - rs * ny;
  return (ex * ex + ey * ey).sqrt() - zone.offset;
}

/// gamma_s: the per-sub-step fraction that compounds to gamma over one update period.
inline double barrier_substep_gamma(double gamma, int substeps) {
  return 1.0 - std::pow(1.0 - gamma, 1.0 / substeps);
}

/// One node's barrier violation, max(0, keep h_{n-1} - h_n), keep = 1 - gamma_s.
inline double barrier_violation(double keep, double h_before, double h) {
  return std::max(0.0, keep * h_before - h);
}
template <int L>
inline Lanes<L> lane_barrier_violation(double keep, const Lanes<L>& h_before, const Lanes<L>& h) {
  return (keep * h_before - h).max(0.0);
}

/// Whether a zone with turn clearance h0 at the measured state can violate the condition at any
/// of the `nodes - 1` sub-steps: h changes by at most step = (v_0 + a_max Tp + r omega_max) h_s
/// per sub-step (speed bounded by the control box, h 1-Lipschitz in p and r-Lipschitz in theta),
/// so h_{n-1} >= h0 - (nodes - 2) step and the condition cannot fail when
/// gamma_s (h0 - (nodes - 2) step) >= step. The test is exact: a skipped zone adds zero.
inline bool barrier_can_act(double h0, double gamma_s, double step, int nodes) {
  return gamma_s * (h0 - (nodes - 2) * step) < step;
}

/// The barrier's constraint block (clearance-constraint model): row (n-1) Z + z is
/// keep h_{n-1,z} - h_{n,z} <= 0 for n = 1..last_node, from the node states tape[0..last_node].
void barrier_constraints(const NodeState* tape, int last_node, const std::vector<BarrierZone>& zones,
                         double r, double keep, double* c);

/// Its Jacobian with respect to the 2K controls: one adjoint sweep per row.
void barrier_jacobian(const NodeState* tape, const double* controls, int intervals, double delta,
                      int substeps, const std::vector<BarrierZone>& zones, double r, double keep,
                      Eigen::Ref<Eigen::MatrixXd> jacobian);

}  // namespace etdmpc::problems
