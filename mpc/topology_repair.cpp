#include "mpc/topology_repair.hpp"

#include <algorithm>

namespace etdmpc::mpc {
namespace {

bool adjacent(const std::vector<std::vector<int>>& neighbors, int a, int b) {
  return std::find(neighbors[a].begin(), neighbors[a].end(), b) != neighbors[a].end();
}

/// The UAVs reached from `from` by a path whose inner UAVs all pass `inner` (at most
/// kMaxBridged of them), not `from` itself, not its neighbours: sorted.
template <typename Inner>
std::vector<int> bridged(const std::vector<std::vector<int>>& neighbors, int from,
                         const Inner& inner) {
  std::vector<int> out;
  std::vector<int> depth(neighbors.size(), -1);
  std::vector<int> frontier{from};
  depth[from] = 0;
  for (int d = 1; d <= kMaxBridged + 1 && !frontier.empty(); ++d) {
    std::vector<int> next;
    for (int a : frontier) {
      if (a != from && !inner(a)) continue;  // only inner UAVs carry the path on
      for (int b : neighbors[a]) {
        if (depth[b] >= 0) continue;
        depth[b] = d;
        next.push_back(b);
        if (d >= 2 && !adjacent(neighbors, from, b)) out.push_back(b);
      }
    }
    frontier = std::move(next);
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

std::vector<std::vector<int>> bridge_candidates(const std::vector<std::vector<int>>& neighbors) {
  std::vector<std::vector<int>> out;
  for (int a = 0; a < static_cast<int>(neighbors.size()); ++a) {
    out.push_back(bridged(neighbors, a, [](int) { return true; }));
  }
  return out;
}

std::vector<int> repaired_neighbors(const std::vector<std::vector<int>>& neighbors, int i,
                                    const std::vector<char>& lost) {
  std::vector<int> out;
  for (int j : neighbors[i]) {
    if (!lost[j]) out.push_back(j);
  }
  for (int b : bridged(neighbors, i, [&](int a) { return lost[a] != 0; })) {
    if (!lost[b]) out.push_back(b);
  }
  return out;
}

}  // namespace etdmpc::mpc
