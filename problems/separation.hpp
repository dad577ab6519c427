#pragma once
// The least separation between any two of a set of points looked at over time: the UAVs on the
// plant at every sub-step (mpc/closed_loop.cpp, as the zone clearance is, so that two UAVs that
// pass close between update instants are seen), the passage plan's slots. Each look sorts the UAVs by x and sweeps, comparing only pairs whose x differ by less than the
// least distance seen so far: after the first look, O(N log N) per sub-step for a formation
// whose UAVs keep apart. Allocation-free after the first look.
#include <limits>
#include <vector>

#include <Eigen/Core>

namespace etdmpc::problems {

struct LeastSeparation {
  double distance = std::numeric_limits<double>::infinity();  ///< m (inf: fewer than 2 UAVs)
  int first = -1;                                             ///< agent indices, first < second
  int second = -1;
  double t = 0.0;  ///< s: when
};

class SeparationMonitor {
 public:
  /// Looks at the positions of the UAVs whose `flying` entry is non-zero at time t.
  void observe(const std::vector<Eigen::Vector2d>& positions, const std::vector<char>& flying,
               double t);
  const LeastSeparation& least() const { return least_; }

 private:
  LeastSeparation least_;
  std::vector<int> order_;
};

}  // namespace etdmpc::problems
