#include "problems/prediction.hpp"

namespace etdmpc::problems {

std::vector<Eigen::Vector2d> node_positions(const UnicycleState<double>& z0, const double* controls,
                                            int intervals, double delta, int substeps) {
  std::vector<Eigen::Vector2d> positions(static_cast<std::size_t>(intervals * substeps + 1));
  positions[0] = {z0.px, z0.py};
  rollout_nodes(z0, controls, intervals, delta, substeps, [&](int node, const NodeState& s) {
    positions[node] = {s.px, s.py};
  });
  return positions;
}

UnicycleState<double> state_after_intervals(const UnicycleState<double>& z0, const double* controls,
                                            int count, double delta) {
  UnicycleState<double> z = z0;
  for (int k = 0; k < count; ++k) {
    z = propagate(z, UnicycleControl<double>{controls[2 * k], controls[2 * k + 1]}, delta);
  }
  return z;
}

}  // namespace etdmpc::problems
