#pragma once
// The smooth alternative to the penalty (28)-(29) (ZoneModel::kClearanceConstraint): at every
// prediction sub-step node n = 1..K*substeps and for every zone z,
//   c_{n,z} = R_z + margin - ||p_n - centre_z|| <= 0,
// a constraint in metres, smooth wherever the UAV is not at a zone's centre. Row (n-1)*Z + z of
// the block of constraints (Z zones). PSO treats a violation as +inf fitness, as the paper treats
// its constraints; NLopt and Ipopt see the constraints and their exact Jacobian.
#include <algorithm>
#include <vector>

#include <Eigen/Core>

#include "problems/prediction.hpp"
#include "problems/scenario.hpp"

namespace etdmpc::problems {

inline int clearance_constraint_count(int intervals, int substeps, std::size_t zones) {
  return intervals * substeps * static_cast<int>(zones);
}

/// The Jacobian (2K columns) of a block of node-wise constraints, row (n - 1) * per_node + z for
/// n = 1..K*substeps and z < per_node, one adjoint sweep per row from its node down:
/// seed(n, z, sensitivity) writes dc/d(px, py, theta) at node n and, where the row depends on it,
/// at node n - 1 (node 0 is measured and not read); both are cleared after the row.
template <typename Seed>
void node_constraint_jacobian(const NodeState* tape, const double* controls, int intervals,
                              double delta, int substeps, std::size_t per_node, Seed&& seed,
                              Eigen::Ref<Eigen::MatrixXd> jacobian) {
  const int nodes = intervals * substeps + 1;
  // Per-thread buffers that only ever grow.
  thread_local std::vector<NodeSensitivity> sensitivity;
  thread_local std::vector<double> row;
  sensitivity.assign(static_cast<std::size_t>(nodes), NodeSensitivity{});
  row.resize(static_cast<std::size_t>(2 * intervals));
  for (int n = 1; n < nodes; ++n) {
    for (std::size_t z = 0; z < per_node; ++z) {
      seed(n, z, sensitivity.data());
      std::fill(row.begin(), row.end(), 0.0);
      rollout_adjoint(tape, sensitivity.data(), n, controls, intervals, delta, substeps,
                      row.data());
      const auto r = static_cast<Eigen::Index>(static_cast<std::size_t>(n - 1) * per_node + z);
      for (int k = 0; k < 2 * intervals; ++k) jacobian(r, k) = row[k];
      sensitivity[n] = NodeSensitivity{};
      sensitivity[n - 1] = NodeSensitivity{};
    }
  }
}

/// c_{n,z} from the node states tape[0..K*substeps] (tape[0] is not constrained: it is measured).
void clearance_constraints(const NodeState* tape, int last_node,
                           const std::vector<NoFlyZone>& zones, double margin, double* c);

/// The Jacobian of the block (K*substeps*Z rows) with respect to this agent's controls (2K
/// columns): one adjoint sweep per row from its node down.
void clearance_jacobian(const NodeState* tape, const double* controls, int intervals, double delta,
                        int substeps, const std::vector<NoFlyZone>& zones,
                        Eigen::Ref<Eigen::MatrixXd> jacobian);

}  // namespace etdmpc::problems
