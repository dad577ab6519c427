#pragma once
// Problem 2, the local FHOCP of agent i at update instant t_c: choose K piecewise-constant
// controls u_i = [a_0, omega_0, ..., a_{K-1}, omega_{K-1}] (bounds +-u_max) to minimise
//   (23)  J_i = integral_{t_c}^{t_c+Tp} F_i ds   with the running cost (21),
//         + gamma * integral ((a/a_max)^2 + (omega/omega_max)^2) ds   (our control term;
//         docs/design.md)
//         + sum over prediction nodes and zones of the penalty (28)-(29),
// and, where the scenario asks for them (docs/design.md, "Controller options"): the centroid
// term in its slot or own-share form instead of (21)'s, the consistency term
// rho * integral ||p_i - p^_i||^2 (deviation from the held plan's track p^_i), and the control
// rate term gamma_rate * delta * sum_k ||(u_k - u_{k-1}) / u_max||^2 (u_{-1}: the control applied
// over the last period), and the zone detour (zone_detour.hpp: the slot and the neighbours'
// mean moved round the zones before the cost is formed),
// and, where the scenario turns them on, the exact penalties of the zone barrier (zone_barrier.hpp:
// each zone's turn clearance shrinks by at most a fraction gamma per period) and of the separation
// barrier (separation_barrier.hpp: the same on the distance to UAVs a conflict is predicted with),
// subject to the airspeed bounds v_min <= v <= v_max at the end of every interval (v is linear
// within an interval), written as c(x) <= 0. With ZoneModel::kClearanceConstraint the penalty is
// replaced by the constraints of zone_clearance.hpp, after the 2K airspeed rows (by the zone
// barrier's own rows when it is on).
//
// The gradient and the constraint Jacobian are exact: a discrete adjoint (reverse sweep) of the
// closed-form propagation, see rollout_adjoint in prediction.hpp.
//
// Everything that does not depend on the decision variables (neighbours' estimated positions,
// the sum of the other agents' estimated positions for the centroid term, the reference) is
// folded at construction into one quadratic per node, so one evaluation costs O(K*substeps),
// independent of |N_i| and N, and allocates nothing.
#include <string>
#include <vector>

#include <Eigen/Core>

#include "problems/scenario.hpp"
#include "problems/separation_barrier.hpp"
#include "problems/unicycle.hpp"
#include "problems/zone_barrier.hpp"
#include "solvers/problem.hpp"

namespace etdmpc::problems {

/// Everything a local FHOCP is built from; node n is at t_c + n*delta/substeps, n = 0..K*substeps.
struct LocalFhocpData {
  double t_c = 0.0;             ///< update instant, s (for records only)
  UnicycleState<double> state;  ///< z_i(t_c), measured
  int intervals = 8;            ///< K = Tp / delta
  double delta = 0.5;           ///< control update period, s
  int substeps = 5;             ///< quadrature sub-steps per interval
  UnicycleLimits limits;
  FormationWeights weights;
  int num_agents = 1;                             ///< N, for the centroid term of (21)
  std::vector<Eigen::Vector2d> neighbor_offsets;  ///< p_ij^d for each j in N_i
  std::vector<std::vector<Eigen::Vector2d>> neighbor_positions;  ///< [j][node]: p^_j
  /// [node]: sum over all j != i of p^_j; required by needs_others_sum(), else may be all zero.
  std::vector<Eigen::Vector2d> others_sum;
  std::vector<Eigen::Vector2d> reference;   ///< [node]: p_O^d (the planned centre, see slot_shift)
  /// [node]: (cos, sin) of the angle the offsets and the slot are turned by at the node (the
  /// scenario's path frame); empty: as given (the world frame).
  std::vector<Eigen::Vector2d> offset_rotation;
  std::vector<NoFlyZone> zones;
  ZoneModel zone_model = ZoneModel::kPaperPenalty;
  double zone_margin = 0.0;  ///< m, for ZoneModel::kClearanceConstraint
  /// The turn-clearance barrier (zone_barrier.hpp): a penalty with kPaperPenalty, the zone
  /// constraints with kClearanceConstraint (replacing the plain clearance rows).
  ZoneBarrier zone_barrier;
  /// The separation barrier (separation_barrier.hpp): its settings, and [c][node] the tracks of
  /// the UAVs it keeps clear of (those a conflict is predicted with). No tracks: no term.
  SeparationBarrier separation;
  std::vector<std::vector<Eigen::Vector2d>> separation_tracks;
  /// [c]: the distance kept from separation track c (a declared-lost UAV's grows with the age of
  /// its known plan); empty: separation.min for every track.
  std::vector<double> separation_mins;
  CentroidTerm centroid_term = CentroidTerm::kPaper;
  ZoneDetour zone_detour = ZoneDetour::kNone;  ///< targets moved round the zones (zone_detour.hpp)
  Eigen::Vector2d slot{0.0, 0.0};              ///< s_i, this agent's slot about the centre (kSlot)
  /// The passage plan (passage_plan.hpp), when it moves slots over this horizon: [node] d_i - d̄,
  /// this agent's slot moved relative to the planned centre (`reference` is then that centre),
  /// and [j][node] d_j - d̄ for each neighbour, so that p_ij^d becomes p_ij^d + d_i - d_j.
  /// Both empty: the plain formation.
  std::vector<Eigen::Vector2d> slot_shift;
  std::vector<std::vector<Eigen::Vector2d>> neighbor_slot_shifts;
  /// [node]: p^_i, the agent's held plan predicted from its measured state (what the others
  /// assume of it); required by kOwnShare and by weights.consistency > 0, else may be empty.
  std::vector<Eigen::Vector2d> own_track;
  /// u_{-1}: the control applied over the last period (weights.control_rate).
  UnicycleControl<double> previous_control{0.0, 0.0};

  int num_nodes() const { return intervals * substeps + 1; }
  /// Whether others_sum is read: by (21)'s centre term and the own-share term, not the slot term.
  bool needs_others_sum() const { return centroid_term != CentroidTerm::kSlot; }
  /// Whether own_track is used (and so required).
  bool needs_own_track() const {
    return centroid_term == CentroidTerm::kOwnShare || weights.consistency > 0.0;
  }
};

/// The parts of J_i, for records and tests.
struct LocalCostTerms {
  double formation = 0.0;     ///< integral of alpha * sum_j ||p_i - p^_j - p_ij^d||^2
  double centroid = 0.0;      ///< integral of the centroid term (paper, slot or own-share)
  double control = 0.0;       ///< gamma term
  double penalty = 0.0;       ///< (28) summed over nodes and zones
  double consistency = 0.0;   ///< integral of rho * ||p_i - p^_i||^2
  double control_rate = 0.0;  ///< the control-rate term
  double barrier = 0.0;       ///< the zone barrier's exact penalty (zone_barrier.hpp)
  double separation = 0.0;    ///< the separation barrier's (separation_barrier.hpp)
  double total() const {
    return formation + centroid + control + penalty + consistency + control_rate + barrier +
           separation;
  }
};

class LocalFhocp final : public solvers::Problem {
 public:
  /// Throws std::invalid_argument when the data's sizes disagree.
  explicit LocalFhocp(LocalFhocpData data);

  double cost(const ConstVectorRef& x) const override;
  /// cost() of each column, several columns per SIMD register (batch_rollout.hpp): bit-identical
  /// to cost() column by column.
  void cost_batch(const ConstMatrixRef& points, VectorRef costs) const override;
  bool has_gradient() const override { return true; }
  double cost_and_gradient(const ConstVectorRef& x, VectorRef gradient) const override;
  void inequalities(const ConstVectorRef& x, VectorRef c) const override;
  bool has_inequality_jacobian() const override { return true; }
  void inequality_jacobian(const ConstVectorRef& x, MatrixRef jacobian) const override;
  std::string name() const override { return "local-fhocp"; }

  /// The same cost, split into its terms (slower: for records and tests).
  LocalCostTerms cost_terms(const ConstVectorRef& x) const;
  /// Predicted states at nodes 0..K*substeps under the controls x.
  std::vector<UnicycleState<double>> predicted_states(const ConstVectorRef& x) const;

  const LocalFhocpData& data() const { return data_; }
  /// How the gradient is computed, for records.
  static constexpr const char* kGradientMethod = "discrete-adjoint";

 private:
  bool uses_penalty() const {
    return data_.zone_model == ZoneModel::kPaperPenalty && !data_.zones.empty();
  }
  /// Whether the barrier's penalty form is in the cost (some zone within its reach).
  bool uses_barrier_penalty() const {
    return data_.zone_model == ZoneModel::kPaperPenalty && !barrier_zones_.empty();
  }
  bool uses_separation() const { return !data_.separation_tracks.empty(); }
  double separation_min(std::size_t track) const {
    return data_.separation_mins.empty() ? data_.separation.min : data_.separation_mins[track];
  }
  bool uses_barrier_constraints() const {
    return data_.zone_model == ZoneModel::kClearanceConstraint && data_.zone_barrier.enabled;
  }

  template <bool kSplit>
  LocalCostTerms evaluate(const double* x) const;
  /// cost() of the L candidates at columns + l * stride, into costs[0 .. L).
  template <int L>
  void cost_lanes(const double* columns, Eigen::Index stride, double* costs) const;

  LocalFhocpData data_;
  double centroid_weight_ = 0.0;  ///< A2: beta / N^2 for (21), beta for the slot and own share
  double node_weight_ = 0.0;      ///< A = alpha |N_i| + A2 + rho
  std::vector<Eigen::Vector2d> targets_;  ///< [node] m_n: F_i = A ||p - m_n||^2 + const_n
  double constant_cost_ = 0.0;            ///< quadrature of const_n and of node 0's F_i
  std::vector<double> quadrature_;        ///< trapezoid weights [node]
  std::vector<double> node_weights_;      ///< [node] quadrature_ * node_weight_, as cost() forms it
  // For cost_terms only: the formation and centroid parts kept apart.
  std::vector<Eigen::Vector2d> neighbor_mean_;    ///< [node] mean of p^_j + p_ij^d
  std::vector<double> neighbor_spread_;           ///< [node] sum_j ||q_j - mean||^2
  std::vector<Eigen::Vector2d> centroid_target_;  ///< [node] g: F's centroid part is A2 ||p - g||^2
  // The zone barrier: the zones it acts on (all of them for its constraints; for its penalty
  // those within reach, barrier_can_act), h at node 0 for each, the turn radius and 1 - gamma_s.
  std::vector<BarrierZone> barrier_zones_;
  std::vector<double> barrier_h0_;
  double turn_radius_ = 0.0;
  double barrier_keep_ = 1.0;
  // The separation barrier: h at node 0 for each track, and its 1 - gamma_s.
  std::vector<double> separation_h0_;
  double separation_keep_ = 1.0;
};

/// The interleaved zero plan [0, 0, ..., 0] of K intervals (Algorithm 1, line 4).
Eigen::VectorXd zero_plan(int intervals);

}  // namespace etdmpc::problems
