#pragma once
// The topology repaired round declared-lost UAVs (docs/network.md, "Failure detection"): a UAV
// keeps its neighbours that are not declared lost and links to every UAV not declared lost that
// a path through declared-lost UAVs only joins it to (through at most kMaxBridged of them). For
// one lost UAV that links its neighbours to each other; every path of the graph that ran through
// lost UAVs then has a shortcut, so the UAVs left stay connected (for runs of up to kMaxBridged
// lost UAVs along a path). The desired offset on a new link is the slots' difference.
#include <vector>

namespace etdmpc::mpc {

/// The most declared-lost UAVs in a row a new link bridges.
inline constexpr int kMaxBridged = 2;

/// The pairs (a, b), a != b, not neighbours, joined by a path of at most kMaxBridged + 1 links:
/// every link a repair may add, in order of a then b (both directions listed).
std::vector<std::vector<int>> bridge_candidates(const std::vector<std::vector<int>>& neighbors);

/// Agent i's neighbours in the repaired topology, as i sees it (`lost`[g] != 0: i holds g as
/// lost): its own neighbours not lost, in their order, then the bridged UAVs in index order.
std::vector<int> repaired_neighbors(const std::vector<std::vector<int>>& neighbors, int i,
                                    const std::vector<char>& lost);

}  // namespace etdmpc::mpc
