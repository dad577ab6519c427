#pragma once
// Problem 1, the centralised FHOCP at t_c: all N agents' controls at once (2*K*N variables, agent
// after agent, each block interleaved [a_0, omega_0, ...]) minimise
//   (4) with (16):  integral alpha sum_{(i,j) in A} ||p_i - p_j - p_ij^d||^2
//                          + beta ||(1/N) sum_i p_i - p_O^d||^2 ds
// plus, as in the local problem, the control term gamma * integral ((a/a_max)^2 + (w/w_max)^2)
// and the no-fly-zone penalty (28)-(29) of every agent, with every agent's airspeed bounds as
// inequality constraints. A is the set of undirected topology edges, each counted once.
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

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
  std::vector<NoFlyZone> zones;

  int num_agents() const { return static_cast<int>(states.size()); }
  int num_nodes() const { return intervals * substeps + 1; }
};

class CentralFhocp final : public solvers::Problem {
 public:
  explicit CentralFhocp(CentralFhocpData data);

  double cost(const ConstVectorRef& x) const override;
  void inequalities(const ConstVectorRef& x, VectorRef c) const override;
  std::string name() const override { return "central-fhocp"; }
  const CentralFhocpData& data() const { return data_; }
  /// Agent i's block of the decision vector: 2*K values.
  int block_size() const { return 2 * data_.intervals; }

 private:
  CentralFhocpData data_;
  std::vector<double> quadrature_;
};

}  // namespace etdmpc::problems
