#pragma once
// The separation barrier of Problem 2 (Scenario::separation): keeps agent i at least `min` from
// the UAVs it predicts a conflict with. For each such UAV j, with p^_j its track as i knows it
// (the relayed plan, shifted and held), the distance h_n = ||p_n - p^_j,n|| - min must satisfy
// the zone barrier's discrete-time condition (zone_barrier.hpp),
//   h_n >= (1 - gamma_s) h_{n-1},  n = 1..K*substeps,  h_0 from the measured position,
// entered in the cost as the exact penalty weight * sum max(0, (1 - gamma_s) h_{n-1} - h_n).
// Both UAVs of a pair keep it, each against what it knows of the other; a UAV that has drifted
// inside `min` (h_0 < 0) is let out at the same rate rather than asked to jump.
//
// On demand (after Luis & Schoellig, "Trajectory generation for multiagent point-to-point
// transitions via distributed model predictive control", RA-L 2019): j enters i's problem only
// when the plans both hold bring them within min + buffer at some node (conflicting_agents), so a
// formation flying apart solves the plain problem.
#include <cmath>
#include <functional>
#include <vector>

#include <Eigen/Core>

#include "problems/batch_rollout.hpp"

namespace etdmpc::problems {

/// h = ||p - q|| - min.
inline double separation_distance(double px, double py, const Eigen::Vector2d& q, double min) {
  const double dx = px - q.x(), dy = py - q.y();
  return std::sqrt(dx * dx + dy * dy) - min;
}
template <int L>
inline Lanes<L> lane_separation_distance(const LaneNodes<L>& s, const Eigen::Vector2d& q,
                                         double min) {
  const Lanes<L> dx = s.px - q.x(), dy = s.py - q.y();
  return (dx * dx + dy * dy).sqrt() - min;
}

/// The agents j != agent, in index order, whose track comes within `distance` of the agent's own
/// held track at some node. Agents farther apart at node 0 than distance + 2 * reach (reach: how
/// far either can fly over the horizon) are not compared node by node.
std::vector<int> conflicting_agents(int agent, int num_agents,
                                    const std::vector<Eigen::Vector2d>& own_track,
                                    const std::function<const std::vector<Eigen::Vector2d>&(int)>& track_of,
                                    double distance, double reach);

}  // namespace etdmpc::problems
