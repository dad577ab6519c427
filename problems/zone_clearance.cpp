#include "problems/zone_clearance.hpp"

#include <algorithm>

namespace etdmpc::problems {

void clearance_constraints(const NodeState* tape, int last_node,
                           const std::vector<NoFlyZone>& zones, double margin, double* c) {
  const std::size_t num_zones = zones.size();
  for (int n = 1; n <= last_node; ++n) {
    for (std::size_t z = 0; z < num_zones; ++z) {
      const Eigen::Vector2d p(tape[n].px, tape[n].py);
      c[(n - 1) * num_zones + z] = zones[z].radius + margin - (p - zones[z].center).norm();
    }
  }
}

void clearance_jacobian(const NodeState* tape, const double* controls, int intervals, double delta,
                        int substeps, const std::vector<NoFlyZone>& zones,
                        Eigen::Ref<Eigen::MatrixXd> jacobian) {
  node_constraint_jacobian(
      tape, controls, intervals, delta, substeps, zones.size(),
      [&](int n, std::size_t z, NodeSensitivity* sensitivity) {
        const Eigen::Vector2d away = Eigen::Vector2d(tape[n].px, tape[n].py) - zones[z].center;
        const double d = away.norm();
        // d/dp of R + margin - ||p - centre||; at the centre itself any unit vector is a
        // subgradient: take zero rather than divide by zero.
        sensitivity[n] =
            d > 0.0 ? NodeSensitivity{-away.x() / d, -away.y() / d, 0.0} : NodeSensitivity{};
      },
      jacobian);
}

}  // namespace etdmpc::problems
