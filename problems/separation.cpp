#include "problems/separation.hpp"

#include <algorithm>
#include <cmath>

namespace etdmpc::problems {

void SeparationMonitor::observe(const std::vector<Eigen::Vector2d>& positions,
                                const std::vector<char>& flying, double t) {
  order_.clear();
  for (int i = 0; i < static_cast<int>(positions.size()); ++i) {
    if (flying[i]) order_.push_back(i);
  }
  // Ties in x go by index, so the pair reported does not depend on the sort's whims.
  std::sort(order_.begin(), order_.end(), [&](int a, int b) {
    return positions[a].x() < positions[b].x() || (positions[a].x() == positions[b].x() && a < b);
  });
  for (std::size_t k = 0; k < order_.size(); ++k) {
    const Eigen::Vector2d& p = positions[order_[k]];
    for (std::size_t m = k + 1; m < order_.size(); ++m) {
      const Eigen::Vector2d& q = positions[order_[m]];
      if (q.x() - p.x() >= least_.distance) break;
      const double d = (q - p).norm();
      if (d < least_.distance) {
        least_.distance = d;
        least_.first = std::min(order_[k], order_[m]);
        least_.second = std::max(order_[k], order_[m]);
        least_.t = t;
      }
    }
  }
}

}  // namespace etdmpc::problems
