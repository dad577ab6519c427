#include "problems/zone_barrier.hpp"

#include <vector>

#include "problems/zone_clearance.hpp"

namespace etdmpc::problems {

void barrier_constraints(const NodeState* tape, int last_node, const std::vector<BarrierZone>& zones,
                         double r, double keep, double* c) {
  const std::size_t num_zones = zones.size();
  for (std::size_t z = 0; z < num_zones; ++z) {
    double before = turn_clearance(tape[0].px, tape[0].py, tape[0].cos_theta, tape[0].sin_theta,
                                   zones[z], r);
    for (int n = 1; n <= last_node; ++n) {
      const NodeState& s = tape[n];
      const double h = turn_clearance(s.px, s.py, s.cos_theta, s.sin_theta, zones[z], r);
      c[(n - 1) * num_zones + z] = keep * before - h;
      before = h;
    }
  }
}

void barrier_jacobian(const NodeState* tape, const double* controls, int intervals, double delta,
                      int substeps, const std::vector<BarrierZone>& zones, double r, double keep,
                      Eigen::Ref<Eigen::MatrixXd> jacobian) {
  node_constraint_jacobian(
      tape, controls, intervals, delta, substeps, zones.size(),
      [&](int n, std::size_t z, NodeSensitivity* sensitivity) {
        const NodeState& s = tape[n];
        const TurnClearance h =
            turn_clearance_and_gradient(s.px, s.py, s.cos_theta, s.sin_theta, zones[z], r);
        sensitivity[n] = {-h.d_px, -h.d_py, -h.d_theta};
        if (n > 1) {  // node 0 is measured: its h is a constant
          const NodeState& b = tape[n - 1];
          const TurnClearance hb =
              turn_clearance_and_gradient(b.px, b.py, b.cos_theta, b.sin_theta, zones[z], r);
          sensitivity[n - 1] = {keep * hb.d_px, keep * hb.d_py, keep * hb.d_theta};
        }
      },
      jacobian);
}

}  // namespace etdmpc::problems
