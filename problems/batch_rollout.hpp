#pragma once
// The prediction rollout of rollout_nodes (prediction.hpp) for L candidates at once, one per
// lane: what LocalFhocp::cost_batch evaluates a swarm with. Each lane performs exactly the
// operations of the scalar rollout in the same order (the build is ISO C++ without FP
// contraction, and Eigen's coefficient-wise expressions never fuse a multiply and an add), so every
// lane's node states, and the costs built from them, are bit-identical to the scalar path's:
// records do not depend on whether a solver asks for cost() or cost_batch().
//
// Lanes are Eigen::Array<double, L, 1>: Eigen evaluates each coefficient-wise expression with
// packed instructions (L/2 of them on the SSE2 baseline, two doubles per register), operation by
// operation as written. Plain loops over `double x[L]` were tried first: GCC 12 unrolls them
// before its loop vectoriser runs and its straight-line (SLP) vectoriser then gives up on the
// sub-step body, leaving scalar code. Controls are read from column-major candidates: lane l's
// decision vector starts at columns + l * stride, interleaved [a_0, omega_0, a_1, omega_1, ...]
// as in rollout_nodes. Nothing is allocated.
#include <cmath>

#include <Eigen/Core>

#include "problems/prediction.hpp"
#include "problems/scenario.hpp"
#include "problems/unicycle.hpp"

namespace etdmpc::problems {

template <int L>
using Lanes = Eigen::Array<double, L, 1>;

/// The states of L candidates at one prediction node (what NodeState is for one).
template <int L>
struct LaneNodes {
  Lanes<L> px, py, v, cos_theta, sin_theta;
};

/// interval_coefficients for L lanes.
template <int L>
struct LaneCoefficients {
  Lanes<L> c1, s1, c2, s2, cos_phi, sin_phi;
};

namespace detail {
/// interval_coefficients out of line, for the rare lanes that need its closed form: called from
/// each lane, the inline function would otherwise stop being inlined into the scalar rollout too
/// (GCC's inlining budget), which slowed cost() by a fifth.
[[gnu::noinline]] inline IntervalCoefficients<double> closed_form_coefficients(double phi) {
  return interval_coefficients(phi);
}
}  // namespace detail

/// interval_coefficients for L lanes. The series (|phi| < kSeriesLimit) is evaluated for every
/// lane at once; lanes at or beyond the limit, and NaN lanes (the scalar test is false for them
/// too), are then overwritten by the scalar function's closed form, so each lane gets exactly
/// what interval_coefficients(phi[l]) returns.
template <int L>
inline LaneCoefficients<L> lane_interval_coefficients(const Lanes<L>& phi) {
  // Horner in phi^2 as interval_coefficients writes it. It starts from 0 there; 0 * q + c_last is
  // exactly c_last for the finite q >= 0 of the series branch, so starting from c_last is the
  // same arithmetic, one multiply-add shorter.
  constexpr int kLast = detail::kSeriesTerms - 1;
  const Lanes<L> q = phi * phi;
  Lanes<L> c1 = Lanes<L>::Constant(detail::kSeries.c1[kLast]);
  Lanes<L> s1 = Lanes<L>::Constant(detail::kSeries.s1[kLast]);
  Lanes<L> c2 = Lanes<L>::Constant(detail::kSeries.c2[kLast]);
  Lanes<L> s2 = Lanes<L>::Constant(detail::kSeries.s2[kLast]);
  for (int n = kLast - 1; n >= 0; --n) {
    c1 = c1 * q + detail::kSeries.c1[n];
    s1 = s1 * q + detail::kSeries.s1[n];
    c2 = c2 * q + detail::kSeries.c2[n];
    s2 = s2 * q + detail::kSeries.s2[n];
  }
  LaneCoefficients<L> k;
  k.c1 = c1;
  k.s1 = s1 * phi;
  k.c2 = c2;
  k.s2 = s2 * phi;
  k.sin_phi = phi * k.c1;
  k.cos_phi = 1.0 - phi * k.s1;
  if ((phi.abs() < kSeriesLimit).all()) return k;  // always, within the paper's limits
  for (int l = 0; l < L; ++l) {
    if (std::abs(phi[l]) < kSeriesLimit) continue;
    const IntervalCoefficients<double> c = detail::closed_form_coefficients(phi[l]);
    k.c1[l] = c.c1;
    k.s1[l] = c.s1;
    k.c2[l] = c.c2;
    k.s2[l] = c.s2;
    k.cos_phi[l] = c.cos_phi;
    k.sin_phi[l] = c.sin_phi;
  }
  return k;
}

/// rollout_nodes for L candidates: calls visit(node, LaneNodes<L>) for node = 1 .. K*substeps.
/// Per lane the arithmetic is rollout_nodes' own: closed-form sub-steps, the heading's cosine and
/// sine advanced by the rotation recurrence within an interval and taken from std::cos/std::sin of
/// theta at each interval start (one scalar sincos per lane and interval after the first: libm has
/// no packed version that rounds like the scalar one), or carried on by the recurrence where
/// kHeadingRecurrence (prediction.hpp) says so, as rollout_nodes does. CarryHeading other than
/// kHeadingRecurrence is for benchmarks and tests that compare the two in one build.
template <int L, bool CarryHeading = kHeadingRecurrence, typename Visit>
inline void rollout_lanes(const UnicycleState<double>& z0, const double* columns,
                          Eigen::Index stride, int intervals, double delta, int substeps,
                          Visit&& visit) {
  const double h = delta / substeps;
  // rollout_nodes sets theta = theta_start + omega * (h * j) at every sub-step j; only the last,
  // j = substeps, is read (as the next interval's start).
  const double h_interval = h * static_cast<double>(substeps);
  LaneNodes<L> s;
  s.px.setConstant(z0.px);
  s.py.setConstant(z0.py);
  s.v.setConstant(z0.v);
  Lanes<L> theta_start = Lanes<L>::Constant(z0.theta);
  int node = 0;
  for (int k = 0; k < intervals; ++k) {
    Lanes<L> a, omega;
    for (int l = 0; l < L; ++l) {
      a[l] = columns[l * stride + 2 * k];
      omega[l] = columns[l * stride + 2 * k + 1];
    }
    const LaneCoefficients<L> c = lane_interval_coefficients<L>(omega * h);
    const Lanes<L> a_h = a * h;
    const Lanes<L> a_h2_c2 = a_h * h * c.c2;  // a * h * h * c2, left to right as in rollout_nodes
    const Lanes<L> a_h2_s2 = a_h * h * c.s2;
    if (k == 0) {  // every lane starts from z0.theta: one sincos for all
      s.cos_theta.setConstant(std::cos(z0.theta));
      s.sin_theta.setConstant(std::sin(z0.theta));
    } else if constexpr (!CarryHeading) {
      for (int l = 0; l < L; ++l) {
        s.cos_theta[l] = std::cos(theta_start[l]);
        s.sin_theta[l] = std::sin(theta_start[l]);
      }
    }
    for (int j = 1; j <= substeps; ++j) {
      const Lanes<L> v_h = s.v * h;
      const Lanes<L> along = v_h * c.c1 + a_h2_c2;  // in the sub-step's heading frame
      const Lanes<L> across = v_h * c.s1 + a_h2_s2;
      s.px += s.cos_theta * along - s.sin_theta * across;
      s.py += s.sin_theta * along + s.cos_theta * across;
      s.v += a_h;
      const Lanes<L> ct = s.cos_theta * c.cos_phi - s.sin_theta * c.sin_phi;
      s.sin_theta = s.sin_theta * c.cos_phi + s.cos_theta * c.sin_phi;
      s.cos_theta = ct;
      visit(++node, static_cast<const LaneNodes<L>&>(s));
    }
    theta_start += omega * h_interval;
  }
}

/// Adds one zone's penalty (28) at one node to each lane, as zone_penalty (no_fly_zone.hpp)
/// computes it. Lanes outside d_safe get 0, which is what the scalar path adds there; when no
/// lane is inside, nothing more is computed. Otherwise the rest is evaluated for every lane and
/// the inactive lanes are masked out (their quotients may be meaningless: never used).
template <int L>
inline void add_lane_zone_penalty(const LaneNodes<L>& s, const NoFlyZone& zone, double mu,
                                  Lanes<L>& penalty) {
  const double d_safe2 = zone.d_safe * zone.d_safe;
  const Lanes<L> dx = zone.center.x() - s.px, dy = zone.center.y() - s.py;
  const Lanes<L> d2 = dx * dx + dy * dy;
  if (!(d2 < d_safe2).any()) return;
  // Eigen's packed square root and division: correctly rounded, as std::sqrt and / are.
  const Lanes<L> cos_sigma = (s.cos_theta * dx + s.sin_theta * dy) / d2.sqrt();
  const Lanes<L> value = mu * cos_sigma / d2;
  for (int l = 0; l < L; ++l) {
    if (d2[l] < d_safe2 && cos_sigma[l] > 0.0) penalty[l] += value[l];
  }
}

/// control_effort (plan_terms.hpp) for L lanes, same operations in the same order.
template <int L>
inline Lanes<L> lane_control_effort(const double* columns, Eigen::Index stride, int intervals,
                                    double delta, double gamma, const UnicycleLimits& limits) {
  Lanes<L> effort = Lanes<L>::Zero();
  if (gamma == 0.0) return effort;
  for (int k = 0; k < intervals; ++k) {
    Lanes<L> a, w;
    for (int l = 0; l < L; ++l) {
      a[l] = columns[l * stride + 2 * k];
      w[l] = columns[l * stride + 2 * k + 1];
    }
    a /= limits.a_max;
    w /= limits.omega_max;
    effort += a * a + w * w;
  }
  return gamma * delta * effort;
}

/// control_rate_cost for L candidates at once, the same sums in the same order per lane.
template <int L>
inline Lanes<L> lane_control_rate(const double* columns, Eigen::Index stride, int intervals,
                                  double delta, double weight,
                                  const UnicycleControl<double>& previous,
                                  const UnicycleLimits& limits) {
  Lanes<L> sum = Lanes<L>::Zero();
  if (weight == 0.0) return sum;
  Lanes<L> a_before = Lanes<L>::Constant(previous.a), w_before = Lanes<L>::Constant(previous.omega);
  for (int k = 0; k < intervals; ++k) {
    Lanes<L> a, w;
    for (int l = 0; l < L; ++l) {
      a[l] = columns[l * stride + 2 * k];
      w[l] = columns[l * stride + 2 * k + 1];
    }
    const Lanes<L> da = (a - a_before) / limits.a_max;
    const Lanes<L> dw = (w - w_before) / limits.omega_max;
    sum += da * da + dw * dw;
    a_before = a;
    w_before = w;
  }
  return weight * delta * sum;
}

}  // namespace etdmpc::problems
