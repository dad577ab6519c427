#pragma once
// The smooth alternative to the penalty (28)-(29) (ZoneModel::kClearanceConstraint): at every
// prediction sub-step node n = 1..K*substeps and for every zone z,
//   c_{n,z} = R_z + margin - ||p_n - centre_z|| <= 0,
// a constraint in metres, smooth wherever the UAV is not at a zone's centre. Row (n-1)*Z + z of
// the block of constraints (Z zones). PSO treats a violation as +inf fitness, as the paper treats
// its constraints; NLopt and Ipopt see the constraints and their exact Jacobian.
#include <vector>

#include <Eigen/Core>

#include "problems/prediction.hpp"
#include "problems/scenario.hpp"

namespace etdmpc::problems {

inline int clearance_constraint_count(int intervals, int substeps, std::size_t zones) {
  return intervals * substeps * static_cast<int>(zones);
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
