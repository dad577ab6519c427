#include "problems/separation_barrier.hpp"

namespace etdmpc::problems {

std::vector<int> conflicting_agents(
    int agent, int num_agents, const std::vector<Eigen::Vector2d>& own_track,
    const std::function<const std::vector<Eigen::Vector2d>&(int)>& track_of, double distance,
    double reach) {
  std::vector<int> out;
  if (own_track.empty()) return out;
  const double far2 = (distance + 2.0 * reach) * (distance + 2.0 * reach);
  const double near2 = distance * distance;
  for (int j = 0; j < num_agents; ++j) {
    if (j == agent) continue;
    const std::vector<Eigen::Vector2d>& track = track_of(j);
    if ((track.front() - own_track.front()).squaredNorm() > far2) continue;
    const std::size_t nodes = std::min(track.size(), own_track.size());
    for (std::size_t n = 0; n < nodes; ++n) {
      if ((track[n] - own_track[n]).squaredNorm() < near2) {
        out.push_back(j);
        break;
      }
    }
  }
  return out;
}

}  // namespace etdmpc::problems
