#pragma once
// Problem 1, the centralised FHOCP at t_c: all N agents' controls at once (2*K*N variables, agent
// after agent, each block interleaved [a_0, omega_0, ...]) minimise
//   (4) with (16):  integral alpha sum_{(i,j) in A} ||p_i - p_j - p_ij^d||^2
//                          + beta ||(1/N) sum_i p_i - p_O^d||^2 ds
// plus, as in the local problem, the control term gamma * integral ((a/a_max)^2 + (w/w_max)^2)
// and the no-fly-zone penalty (28)-(29) of every agent, with every agent's airspeed bounds as
// inequality constraints. A is the set of undirected topology edges, each counted once.
// With ZoneModel::kClearanceConstraint the penalty is replaced by every agent's clearance
// constraints (zone_clearance.hpp). Gradient and Jacobian are exact (discrete adjoint).
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "problems/prediction.hpp"
#include "problems/scenario.hpp"
#include "solvers/problem.hpp"

namespace etdmpc::problems {

struct CentralFhocpData {
  double t_c = 0.0;
  std::vector<UnicycleState<double>> states;  ///< z_i(t_c) for every agent
  int intervals = 8;
  double delta = 0.5;
  int substeps = 5;
  UnicycleLimits limits;
  FormationWeights weights;
  std::vector<std::pair<int, int>> edges;     ///< A: (i, j), i < j
  std::vector<Eigen::Vector2d> edge_offsets;  ///< p_ij^d per edge
  std::vector<Eigen::Vector2d> reference;     ///< [node]
  /// [node]: (cos, sin) of the offsets' rotation (the path frame); empty: as given.
  std::vector<Eigen::Vector2d> offset_rotation;
  std::vector<NoFlyZone> zones;
  ZoneModel zone_model = ZoneModel::kPaperPenalty;
  double zone_margin = 0.0;

  int num_agents() const { return static_cast<int>(states.size()); }
  int num_nodes() const { return intervals * substeps + 1; }
  /// p_ij^d of edge e at the node.
  Eigen::Vector2d offset(std::size_t e, int node) const {
    return offset_rotation.empty() ? edge_offsets[e]
                                   : rotated(offset_rotation[node], edge_offsets[e]);
  }
};

class CentralFhocp final : public solvers::Problem {
 public:
  explicit CentralFhocp(CentralFhocpData data);

  double cost(const ConstVectorRef& x) const override;
  bool has_gradient() const override { return true; }
  double cost_and_gradient(const ConstVectorRef& x, VectorRef gradient) const override;
  void inequalities(const ConstVectorRef& x, VectorRef c) const override;
  bool has_inequality_jacobian() const override { return true; }
  void inequality_jacobian(const ConstVectorRef& x, MatrixRef jacobian) const override;
  std::string name() const override { return "central-fhocp"; }
  const CentralFhocpData& data() const { return data_; }
  /// Agent i's block of the decision vector: 2*K values.
  int block_size() const { return 2 * data_.intervals; }
  /// Constraint rows per agent: 2K airspeed rows, then its clearance rows (if any).
  int constraints_per_agent() const;

 private:
  bool uses_penalty() const {
    return data_.zone_model == ZoneModel::kPaperPenalty && !data_.zones.empty();
  }
  /// Every agent's rollout into a per-thread tape, agent i's nodes at [i * num_nodes()].
  std::vector<NodeState>& tapes(const ConstVectorRef& x) const;

  CentralFhocpData data_;
  std::vector<double> quadrature_;
};

}  // namespace etdmpc::problems
