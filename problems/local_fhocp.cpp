#include "problems/local_fhocp.hpp"

#include <stdexcept>

#include "problems/batch_rollout.hpp"
#include "problems/no_fly_zone.hpp"
#include "problems/plan_terms.hpp"
#include "problems/prediction.hpp"
#include "problems/zone_clearance.hpp"
#include "problems/zone_detour.hpp"

namespace etdmpc::problems {
namespace {

Eigen::VectorXd control_bounds(int intervals, const UnicycleLimits& limits, double sign) {
  Eigen::VectorXd b(2 * intervals);
  for (int k = 0; k < intervals; ++k) {
    b[2 * k] = sign * limits.a_max;
    b[2 * k + 1] = sign * limits.omega_max;
  }
  return b;
}

/// The forward tape of one rollout and the adjoint's inputs, per thread, grown as needed: the
/// gradient and Jacobian allocate nothing after a thread's first call at a given size.
struct AdjointBuffers {
  std::vector<NodeState> tape;
  std::vector<NodeSensitivity> sensitivity;
};
AdjointBuffers& adjoint_buffers(int nodes) {
  thread_local AdjointBuffers buffers;
  buffers.tape.resize(static_cast<std::size_t>(nodes));
  buffers.sensitivity.resize(static_cast<std::size_t>(nodes));
  return buffers;
}

/// Per-thread h_{n-1} of each barrier zone while a rollout is evaluated (grown, never shrunk).
std::vector<double>& barrier_before(std::size_t zones) {
  thread_local std::vector<double> before;
  before.resize(zones);
  return before;
}
std::vector<TurnClearance>& barrier_gradient_before(std::size_t zones) {
  thread_local std::vector<TurnClearance> before;
  before.resize(zones);
  return before;
}
template <int L>
std::vector<Lanes<L>>& lane_barrier_before(std::size_t zones) {
  thread_local std::vector<Lanes<L>> before;
  before.resize(zones);
  return before;
}

void check_size(std::size_t actual, std::size_t expected, const char* what) {
  if (actual != expected) {
    throw std::invalid_argument(std::string("LocalFhocpData: ") + what + " has " +
                                std::to_string(actual) + " entries, expected " +
                                std::to_string(expected));
  }
}

}  // namespace

Eigen::VectorXd zero_plan(int intervals) { return Eigen::VectorXd::Zero(2 * intervals); }

LocalFhocp::LocalFhocp(LocalFhocpData data)
    : solvers::Problem(
          control_bounds(data.intervals, data.limits, -1.0),
          control_bounds(data.intervals, data.limits, +1.0),
          2 * data.intervals +
              (data.zone_model == ZoneModel::kClearanceConstraint
                   ? clearance_constraint_count(data.intervals, data.substeps, data.zones.size())
                   : 0)),
      data_(std::move(data)) {
  const auto nodes = static_cast<std::size_t>(data_.num_nodes());
  const std::size_t neighbors = data_.neighbor_offsets.size();
  check_size(data_.neighbor_positions.size(), neighbors, "neighbor_positions");
  for (const auto& track : data_.neighbor_positions) check_size(track.size(), nodes, "a track");
  check_size(data_.others_sum.size(), nodes, "others_sum");
  check_size(data_.reference.size(), nodes, "reference");
  if (!data_.offset_rotation.empty()) {
    check_size(data_.offset_rotation.size(), nodes, "offset_rotation");
  }
  if (data_.needs_own_track()) check_size(data_.own_track.size(), nodes, "own_track");
  const bool shifted = !data_.slot_shift.empty();
  if (shifted) {
    check_size(data_.slot_shift.size(), nodes, "slot_shift");
    check_size(data_.neighbor_slot_shifts.size(), neighbors, "neighbor_slot_shifts");
    for (const auto& shift : data_.neighbor_slot_shifts) check_size(shift.size(), nodes, "a shift");
  } else if (!data_.neighbor_slot_shifts.empty()) {
    throw std::invalid_argument("LocalFhocpData: neighbor_slot_shifts without slot_shift");
  }
  for (const auto& track : data_.separation_tracks) {
    check_size(track.size(), nodes, "a separation track");
  }
  if (!data_.separation_mins.empty()) {
    check_size(data_.separation_mins.size(), data_.separation_tracks.size(), "separation_mins");
  }
  if (data_.num_agents < 1 || data_.substeps < 1 || data_.delta <= 0.0) {
    throw std::invalid_argument("LocalFhocpData: need num_agents, substeps >= 1 and delta > 0");
  }

  // (21) at node n, with q_j = p^_j + p_ij^d and g = N p_O^d - sum_{j != i} p^_j:
  //   F = alpha sum_j ||p - q_j||^2 + beta ||(p + sum_{j != i} p^_j)/N - p_O^d||^2
  //     = alpha n ||p - q_mean||^2 + alpha spread + (beta/N^2) ||p - g||^2        (exact identity)
  //     = A ||p - m||^2 + (A1 A2 / A) ||q_mean - g||^2 + alpha spread,
  // with A1 = alpha n, A2 = beta / N^2, A = A1 + A2, m = (A1 q_mean + A2 g) / A: one quadratic
  // per node, no cancellation (all differences are of nearby points). The other centroid terms
  // have the same form A2 ||p - g||^2 with A2 = beta and g = p_O^d + s_i (slot) or
  // g = p^_i - e^ (own share); the consistency term adds A3 ||p - h||^2 with A3 = rho, h = p^_i,
  // folded the same way: sum_k w_k ||p - x_k||^2 = W ||p - m||^2 + sum_k w_k ||x_k - m||^2.
  const double n = static_cast<double>(neighbors);
  const double big_n = static_cast<double>(data_.num_agents);
  const double a1 = data_.weights.alpha * n;
  const double a2 = data_.centroid_term == CentroidTerm::kPaper
                        ? data_.weights.beta / (big_n * big_n)
                        : data_.weights.beta;
  const double a3 = data_.weights.consistency;
  centroid_weight_ = a2;
  node_weight_ = a1 + a2 + a3;
  const double h = data_.delta / data_.substeps;
  quadrature_.assign(nodes, h);  // trapezoid
  quadrature_.front() = quadrature_.back() = h / 2;
  node_weights_.resize(nodes);
  for (std::size_t k = 0; k < nodes; ++k) node_weights_[k] = quadrature_[k] * node_weight_;

  targets_.resize(nodes);
  neighbor_mean_.resize(nodes);
  neighbor_spread_.resize(nodes);
  centroid_target_.resize(nodes);
  const Eigen::Vector2d p0(data_.state.px, data_.state.py);
  constant_cost_ = 0.0;
  const bool turning = !data_.offset_rotation.empty();
  // The offset or slot at node k: as given, or turned with the path (the same sums either way).
  const auto at_node = [&](const Eigen::Vector2d& v, std::size_t k) -> Eigen::Vector2d {
    return turning ? rotated(data_.offset_rotation[k], v) : v;
  };
  // q_j = p^_j + p_ij^d at node k, p_ij^d moved by the passage plan when it moves the slots.
  const auto desired = [&](std::size_t j, std::size_t k) -> Eigen::Vector2d {
    const Eigen::Vector2d q = data_.neighbor_positions[j][k] + at_node(data_.neighbor_offsets[j], k);
    if (!shifted) return q;
    return q + (data_.slot_shift[k] - data_.neighbor_slot_shifts[j][k]);
  };
  for (std::size_t k = 0; k < nodes; ++k) {
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (std::size_t j = 0; j < neighbors; ++j) mean += desired(j, k);
    if (neighbors > 0) mean /= n;
    double spread = 0.0;
    for (std::size_t j = 0; j < neighbors; ++j) spread += (desired(j, k) - mean).squaredNorm();
    Eigen::Vector2d g = Eigen::Vector2d::Zero();
    switch (data_.centroid_term) {
      case CentroidTerm::kPaper:
        g = big_n * data_.reference[k] - data_.others_sum[k];
        break;
      case CentroidTerm::kSlot:
        g = data_.reference[k] + at_node(data_.slot, k);
        if (shifted) g += data_.slot_shift[k];
        break;
      case CentroidTerm::kOwnShare: {
        // Move by the estimated centre error e^ (own held track included), not N times it.
        const Eigen::Vector2d error =
            (data_.own_track[k] + data_.others_sum[k]) / big_n - data_.reference[k];
        g = data_.own_track[k] - error;
        break;
      }
    }
    neighbor_mean_[k] = mean;
    neighbor_spread_[k] = spread;
    centroid_target_[k] = g;
  }
  if (data_.zone_detour == ZoneDetour::kLateral) {
    // The neighbours' mean and the slot or own-share target go round the zones (zone_detour.hpp);
    // the formation term becomes alpha n ||p - mean'||^2 + alpha spread. (21)'s centre target
    // N p_O^d - sum p^_j is no place to be, so it is left as it is.
    if (neighbors > 0) {
      detour_targets(neighbor_mean_, data_.reference, h, data_.zones, data_.limits.omega_max);
    }
    if (data_.centroid_term != CentroidTerm::kPaper) {
      detour_targets(centroid_target_, data_.reference, h, data_.zones, data_.limits.omega_max);
    }
  }
  for (std::size_t k = 0; k < nodes; ++k) {
    const Eigen::Vector2d& mean = neighbor_mean_[k];
    const double spread = neighbor_spread_[k];
    const Eigen::Vector2d& g = centroid_target_[k];
    double constant = data_.weights.alpha * spread;
    if (node_weight_ > 0.0 && a3 == 0.0) {
      targets_[k] = (a1 * mean + a2 * g) / node_weight_;
      constant += a1 * a2 / node_weight_ * (mean - g).squaredNorm();
    } else if (node_weight_ > 0.0) {
      const Eigen::Vector2d& held = data_.own_track[k];
      const Eigen::Vector2d m = (a1 * mean + a2 * g + a3 * held) / node_weight_;
      targets_[k] = m;
      constant += a1 * (mean - m).squaredNorm() + a2 * (g - m).squaredNorm() +
                  a3 * (held - m).squaredNorm();
    } else {
      targets_[k].setZero();
    }
    constant_cost_ += quadrature_[k] * constant;
  }
  // Node 0 is the measured state: its running cost does not depend on the controls.
  constant_cost_ += quadrature_[0] * node_weight_ * (p0 - targets_[0]).squaredNorm();

  // The zone barrier (zone_barrier.hpp): h_0 from the measured state; for the penalty only the
  // zones some plan within the control bounds could bring into play.
  const ZoneBarrier& barrier = data_.zone_barrier;
  if (barrier.enabled && !data_.zones.empty()) {
    turn_radius_ = std::abs(data_.state.v) / data_.limits.omega_max;
    const double gamma_s = barrier_substep_gamma(barrier.gamma, data_.substeps);
    barrier_keep_ = 1.0 - gamma_s;
    const double horizon = data_.delta * data_.intervals;
    const double step = (std::abs(data_.state.v) + data_.limits.a_max * horizon +
                         turn_radius_ * data_.limits.omega_max) * h;
    const double c0 = std::cos(data_.state.theta), s0 = std::sin(data_.state.theta);
    const bool all = data_.zone_model == ZoneModel::kClearanceConstraint;
    for (const NoFlyZone& zone : data_.zones) {
      const BarrierZone b{zone.center.x(), zone.center.y(),
                          turn_radius_ + zone.radius + barrier.margin};
      const double h0 = turn_clearance(data_.state.px, data_.state.py, c0, s0, b, turn_radius_);
      if (all || barrier_can_act(h0, gamma_s, step, data_.num_nodes())) {
        barrier_zones_.push_back(b);
        barrier_h0_.push_back(h0);
      }
    }
  }
  // The separation barrier (separation_barrier.hpp): h_0 from the measured position.
  separation_keep_ = 1.0 - barrier_substep_gamma(data_.separation.gamma, data_.substeps);
  for (std::size_t c = 0; c < data_.separation_tracks.size(); ++c) {
    separation_h0_.push_back(separation_distance(data_.state.px, data_.state.py,
                                                 data_.separation_tracks[c][0], separation_min(c)));
  }
}

template <bool kSplit>
LocalCostTerms LocalFhocp::evaluate(const double* x) const {
  LocalCostTerms terms;
  const double alpha_n = data_.weights.alpha * static_cast<double>(data_.neighbor_offsets.size());
  const double rho = data_.weights.consistency;
  // The consistency term's part at a node (for the split only; cost() folds it into targets_).
  const auto consistency = [&](int node, const Eigen::Vector2d& p) {
    return rho == 0.0 ? 0.0 : quadrature_[node] * rho * (p - data_.own_track[node]).squaredNorm();
  };
  if constexpr (kSplit) {
    const Eigen::Vector2d p0(data_.state.px, data_.state.py);
    terms.formation = quadrature_[0] * (alpha_n * (p0 - neighbor_mean_[0]).squaredNorm() +
                                        data_.weights.alpha * neighbor_spread_[0]);
    terms.centroid = quadrature_[0] * centroid_weight_ * (p0 - centroid_target_[0]).squaredNorm();
    terms.consistency = consistency(0, p0);
  } else {
    terms.formation = constant_cost_;
  }
  const bool has_zones = uses_penalty();
  const bool has_barrier = uses_barrier_penalty();
  const double barrier_weight = data_.zone_barrier.weight;
  std::vector<double>& before = barrier_before(barrier_zones_.size() + separation_h0_.size());
  std::copy(barrier_h0_.begin(), barrier_h0_.end(), before.begin());
  std::copy(separation_h0_.begin(), separation_h0_.end(), before.begin() + barrier_zones_.size());
  const bool has_separation = uses_separation();
  const double separation_weight = data_.separation.weight;
  rollout_nodes(
      data_.state, x, data_.intervals, data_.delta, data_.substeps,
      [&](int node, const NodeState& s) {
        const Eigen::Vector2d p(s.px, s.py);
        if constexpr (kSplit) {
          terms.formation +=
              quadrature_[node] * (alpha_n * (p - neighbor_mean_[node]).squaredNorm() +
                                   data_.weights.alpha * neighbor_spread_[node]);
          terms.centroid +=
              quadrature_[node] * centroid_weight_ * (p - centroid_target_[node]).squaredNorm();
          terms.consistency += consistency(node, p);
        } else {
          terms.formation += quadrature_[node] * node_weight_ * (p - targets_[node]).squaredNorm();
        }
        if (has_zones) {
          for (const NoFlyZone& zone : data_.zones) {
            terms.penalty +=
                zone_penalty(s.px, s.py, s.cos_theta, s.sin_theta, zone, data_.weights.mu);
          }
        }
        if (has_barrier) {
          for (std::size_t b = 0; b < barrier_zones_.size(); ++b) {
            const double h = turn_clearance(s.px, s.py, s.cos_theta, s.sin_theta,
                                            barrier_zones_[b], turn_radius_);
            terms.barrier += barrier_weight * barrier_violation(barrier_keep_, before[b], h);
            before[b] = h;
          }
        }
        if (has_separation) {
          const std::size_t first = barrier_zones_.size();
          for (std::size_t c = 0; c < separation_h0_.size(); ++c) {
            const double h = separation_distance(s.px, s.py, data_.separation_tracks[c][node],
                                                 separation_min(c));
            terms.separation +=
                separation_weight * barrier_violation(separation_keep_, before[first + c], h);
            before[first + c] = h;
          }
        }
      });
  terms.control =
      control_effort(x, data_.intervals, data_.delta, data_.weights.gamma, data_.limits);
  terms.control_rate =
      control_rate_cost(x, data_.intervals, data_.delta, data_.weights.control_rate,
                        data_.previous_control, data_.limits);
  return terms;
}

double LocalFhocp::cost(const ConstVectorRef& x) const { return evaluate<false>(x.data()).total(); }

// evaluate<false> for L candidates: the same sums in the same order per lane (formation from
// constant_cost_ over nodes 1.., penalty and barrier from 0 over nodes and zones, then the
// control term and LocalCostTerms::total()), so each cost equals cost() of its column bit for bit.
template <int L>
void LocalFhocp::cost_lanes(const double* columns, Eigen::Index stride, double* costs) const {
  Lanes<L> formation = Lanes<L>::Constant(constant_cost_), penalty = Lanes<L>::Zero();
  Lanes<L> barrier = Lanes<L>::Zero();
  const bool has_zones = uses_penalty();
  const bool has_barrier = uses_barrier_penalty();
  const double mu = data_.weights.mu, barrier_weight = data_.zone_barrier.weight;
  Lanes<L> separation = Lanes<L>::Zero();
  const bool has_separation = uses_separation();
  const double separation_weight = data_.separation.weight;
  const std::size_t first = barrier_zones_.size();
  std::vector<Lanes<L>>& before = lane_barrier_before<L>(first + separation_h0_.size());
  for (std::size_t b = 0; b < first; ++b) before[b].setConstant(barrier_h0_[b]);
  for (std::size_t c = 0; c < separation_h0_.size(); ++c) {
    before[first + c].setConstant(separation_h0_[c]);
  }
  rollout_lanes<L>(data_.state, columns, stride, data_.intervals, data_.delta, data_.substeps,
                   [&](int node, const LaneNodes<L>& s) {
                     const Eigen::Vector2d& target = targets_[node];
                     formation += node_weights_[node] *
                                  ((s.px - target.x()).square() + (s.py - target.y()).square());
                     if (has_zones) {
                       for (const NoFlyZone& zone : data_.zones) {
                         add_lane_zone_penalty(s, zone, mu, penalty);
                       }
                     }
                     if (has_barrier) {
                       for (std::size_t b = 0; b < barrier_zones_.size(); ++b) {
                         const Lanes<L> h =
                             lane_turn_clearance<L>(s, barrier_zones_[b], turn_radius_);
                         barrier += barrier_weight *
                                    lane_barrier_violation<L>(barrier_keep_, before[b], h);
                         before[b] = h;
                       }
                     }
                     if (has_separation) {
                       for (std::size_t c = 0; c < separation_h0_.size(); ++c) {
                         const Lanes<L> h = lane_separation_distance<L>(
                             s, data_.separation_tracks[c][node], separation_min(c));
                         separation += separation_weight * lane_barrier_violation<L>(
                                                               separation_keep_, before[first + c], h);
                         before[first + c] = h;
                       }
                     }
                   });
  const Lanes<L> control = lane_control_effort<L>(columns, stride, data_.intervals, data_.delta,
                                                  data_.weights.gamma, data_.limits);
  const Lanes<L> rate =
      lane_control_rate<L>(columns, stride, data_.intervals, data_.delta,
                           data_.weights.control_rate, data_.previous_control, data_.limits);
  for (int l = 0; l < L; ++l) {
    costs[l] =
        LocalCostTerms{formation[l], 0.0,     control[l], penalty[l],
                       0.0,          rate[l], barrier[l], separation[l]}
            .total();
  }
}

void LocalFhocp::cost_batch(const ConstMatrixRef& points, VectorRef costs) const {
  // Blocks of 8 lanes (measured faster than 4 or 2 on the SSE2 baseline: more independent work
  // per sub-step to hide latency), then at most one block of 4, then the rest one by one.
  const Eigen::Index columns = points.cols(), stride = points.outerStride();
  Eigen::Index k = 0;
  for (; k + 8 <= columns; k += 8) cost_lanes<8>(points.data() + k * stride, stride, &costs[k]);
  if (k + 4 <= columns) {
    cost_lanes<4>(points.data() + k * stride, stride, &costs[k]);
    k += 4;
  }
  for (; k < columns; ++k) costs[k] = cost(points.col(k));
}

LocalCostTerms LocalFhocp::cost_terms(const ConstVectorRef& x) const {
  return evaluate<true>(x.data());
}

double LocalFhocp::cost_and_gradient(const ConstVectorRef& x, VectorRef gradient) const {
  const int nodes = data_.num_nodes();
  AdjointBuffers& b = adjoint_buffers(nodes);
  rollout_tape(data_.state, x.data(), data_.intervals, data_.delta, data_.substeps, b.tape.data());
  // Same terms in the same order as evaluate<false>, so the value equals cost(x).
  double formation = constant_cost_;
  double penalty = 0.0, barrier = 0.0;
  const bool has_zones = uses_penalty();
  const bool has_barrier = uses_barrier_penalty();
  const double barrier_weight = data_.zone_barrier.weight;
  const std::size_t first = barrier_zones_.size();
  std::vector<TurnClearance>& before = barrier_gradient_before(first + separation_h0_.size());
  for (std::size_t z = 0; z < first; ++z) before[z] = {barrier_h0_[z], 0, 0, 0};
  for (std::size_t c = 0; c < separation_h0_.size(); ++c) {
    before[first + c] = {separation_h0_[c], 0, 0, 0};
  }
  double separation = 0.0;
  const bool has_separation = uses_separation();
  const double separation_weight = data_.separation.weight;
  for (int n = 1; n < nodes; ++n) {
    const NodeState& s = b.tape[n];
    const Eigen::Vector2d p(s.px, s.py);
    const Eigen::Vector2d r = p - targets_[n];
    const double w = quadrature_[n] * node_weight_;
    formation += w * r.squaredNorm();
    NodeSensitivity g{2.0 * w * r.x(), 2.0 * w * r.y(), 0.0};
    if (has_zones) {
      for (const NoFlyZone& zone : data_.zones) {
        const PenaltyAndGradient z =
            zone_penalty_and_gradient(s.px, s.py, s.cos_theta, s.sin_theta, zone, data_.weights.mu);
        penalty += z.value;
        g.px += z.d_px;
        g.py += z.d_py;
        g.theta += z.d_theta;
      }
    }
    if (has_barrier) {
      // weight * max(0, keep h_{n-1} - h_n): where active, -weight dh_n here and
      // +weight keep dh_{n-1} at node n-1 (node 0 is measured: nothing there).
      for (std::size_t z = 0; z < barrier_zones_.size(); ++z) {
        const TurnClearance hz = turn_clearance_and_gradient(s.px, s.py, s.cos_theta, s.sin_theta,
                                                             barrier_zones_[z], turn_radius_);
        const double violation = barrier_violation(barrier_keep_, before[z].value, hz.value);
        barrier += barrier_weight * violation;
        if (violation > 0.0) {
          g.px -= barrier_weight * hz.d_px;
          g.py -= barrier_weight * hz.d_py;
          g.theta -= barrier_weight * hz.d_theta;
          if (n > 1) {
            NodeSensitivity& earlier = b.sensitivity[n - 1];
            const double weighted_keep = barrier_weight * barrier_keep_;
            earlier.px += weighted_keep * before[z].d_px;
            earlier.py += weighted_keep * before[z].d_py;
            earlier.theta += weighted_keep * before[z].d_theta;
          }
        }
        before[z] = hz;
      }
    }
    if (has_separation) {
      // The same for each separation track, with dh/dp = (p - q) / ||p - q||.
      for (std::size_t c = 0; c < separation_h0_.size(); ++c) {
        const Eigen::Vector2d& q = data_.separation_tracks[c][n];
        const double dx = s.px - q.x(), dy = s.py - q.y();
        const double distance = std::sqrt(dx * dx + dy * dy);
        TurnClearance hc{distance - separation_min(c), 0.0, 0.0, 0.0};
        if (distance > 0.0) hc.d_px = dx / distance, hc.d_py = dy / distance;
        TurnClearance& earlier_h = before[first + c];
        const double violation = barrier_violation(separation_keep_, earlier_h.value, hc.value);
        separation += separation_weight * violation;
        if (violation > 0.0) {
          g.px -= separation_weight * hc.d_px;
          g.py -= separation_weight * hc.d_py;
          if (n > 1) {
            NodeSensitivity& earlier = b.sensitivity[n - 1];
            const double weighted_keep = separation_weight * separation_keep_;
            earlier.px += weighted_keep * earlier_h.d_px;
            earlier.py += weighted_keep * earlier_h.d_py;
          }
        }
        earlier_h = hc;
      }
    }
    b.sensitivity[n] = g;
  }
  gradient.setZero();
  rollout_adjoint(b.tape.data(), b.sensitivity.data(), nodes - 1, x.data(), data_.intervals,
                  data_.delta, data_.substeps, gradient.data());
  add_control_effort_gradient(x.data(), data_.intervals, data_.delta, data_.weights.gamma,
                              data_.limits, gradient.data());
  add_control_rate_gradient(x.data(), data_.intervals, data_.delta, data_.weights.control_rate,
                            data_.previous_control, data_.limits, gradient.data());
  const double control =
      control_effort(x.data(), data_.intervals, data_.delta, data_.weights.gamma, data_.limits);
  const double rate =
      control_rate_cost(x.data(), data_.intervals, data_.delta, data_.weights.control_rate,
                        data_.previous_control, data_.limits);
  return LocalCostTerms{formation, 0.0, control, penalty, 0.0, rate, barrier, separation}.total();
}

void LocalFhocp::inequalities(const ConstVectorRef& x, VectorRef c) const {
  airspeed_constraints(data_.state.v, x.data(), data_.intervals, data_.delta, data_.limits,
                       c.data());
  if (num_inequalities() == 2 * data_.intervals) return;
  AdjointBuffers& b = adjoint_buffers(data_.num_nodes());
  rollout_tape(data_.state, x.data(), data_.intervals, data_.delta, data_.substeps, b.tape.data());
  if (uses_barrier_constraints()) {
    barrier_constraints(b.tape.data(), data_.num_nodes() - 1, barrier_zones_, turn_radius_,
                        barrier_keep_, c.data() + 2 * data_.intervals);
    return;
  }
  clearance_constraints(b.tape.data(), data_.num_nodes() - 1, data_.zones, data_.zone_margin,
                        c.data() + 2 * data_.intervals);
}

void LocalFhocp::inequality_jacobian(const ConstVectorRef& x, MatrixRef jacobian) const {
  jacobian.setZero();
  airspeed_jacobian(data_.intervals, data_.delta, jacobian.topRows(2 * data_.intervals));
  if (num_inequalities() == 2 * data_.intervals) return;
  AdjointBuffers& b = adjoint_buffers(data_.num_nodes());
  rollout_tape(data_.state, x.data(), data_.intervals, data_.delta, data_.substeps, b.tape.data());
  auto rows = jacobian.bottomRows(num_inequalities() - 2 * data_.intervals);
  if (uses_barrier_constraints()) {
    barrier_jacobian(b.tape.data(), x.data(), data_.intervals, data_.delta, data_.substeps,
                     barrier_zones_, turn_radius_, barrier_keep_, rows);
    return;
  }
  clearance_jacobian(b.tape.data(), x.data(), data_.intervals, data_.delta, data_.substeps,
                     data_.zones, rows);
}

std::vector<UnicycleState<double>> LocalFhocp::predicted_states(const ConstVectorRef& x) const {
  std::vector<UnicycleState<double>> states(static_cast<std::size_t>(data_.num_nodes()));
  states[0] = data_.state;
  rollout_nodes(data_.state, x.data(), data_.intervals, data_.delta, data_.substeps,
                [&](int node, const NodeState& s) {
                  states[node] = {s.px, s.py, s.theta, s.v};
                });
  return states;
}

}  // namespace etdmpc::problems
