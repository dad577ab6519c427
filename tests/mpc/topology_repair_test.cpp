#include "mpc/topology_repair.hpp"

#include <queue>

#include <gtest/gtest.h>

namespace etdmpc::mpc {
namespace {

// A line 0 - 1 - 2 - 3 - 4.
std::vector<std::vector<int>> line_of_five() { return {{1}, {0, 2}, {1, 3}, {2, 4}, {3}}; }

// Whether the UAVs not lost are connected through their repaired links (each as it sees them).
bool remaining_connected(const std::vector<std::vector<int>>& neighbors,
                         const std::vector<char>& lost) {
  const int n = static_cast<int>(neighbors.size());
  std::vector<char> seen(n, 0);
  int start = 0;
  while (lost[start]) ++start;
  std::queue<int> frontier;
  frontier.push(start);
  seen[start] = 1;
  while (!frontier.empty()) {
    const int a = frontier.front();
    frontier.pop();
    for (int b : repaired_neighbors(neighbors, a, lost)) {
      if (!seen[b]) seen[b] = 1, frontier.push(b);
    }
  }
  for (int g = 0; g < n; ++g) {
    if (!lost[g] && !seen[g]) return false;
  }
  return true;
}

// The middle UAV of a line lost: its two neighbours link to each other and the line holds.
TEST(TopologyRepair, TheLostMiddleOfALineIsBridgedByItsNeighbours) {
  const auto line = line_of_five();
  const std::vector<char> lost = {0, 0, 1, 0, 0};
  EXPECT_EQ(repaired_neighbors(line, 1, lost), (std::vector<int>{0, 3}));
  EXPECT_EQ(repaired_neighbors(line, 3, lost), (std::vector<int>{4, 1}));
  EXPECT_EQ(repaired_neighbors(line, 0, lost), (std::vector<int>{1}));  // not next to the gap
  EXPECT_TRUE(remaining_connected(line, lost));
}

// Two lost in a row: the UAVs either side link across both; an end UAV lost leaves nothing to
// bridge.
TEST(TopologyRepair, TwoLostInARowAreBridgedAcross) {
  const auto line = line_of_five();
  const std::vector<char> two = {0, 1, 1, 0, 0};
  EXPECT_EQ(repaired_neighbors(line, 0, two), (std::vector<int>{3}));
  EXPECT_EQ(repaired_neighbors(line, 3, two), (std::vector<int>{4, 0}));
  EXPECT_TRUE(remaining_connected(line, two));
  const std::vector<char> end = {0, 0, 0, 0, 1};
  EXPECT_EQ(repaired_neighbors(line, 3, end), (std::vector<int>{2}));
  EXPECT_TRUE(remaining_connected(line, end));
  EXPECT_TRUE(remaining_connected(line, {1, 0, 1, 0, 1}));
}

// The links a repair may add: the pairs two or three hops apart (through at most two UAVs).
TEST(TopologyRepair, CandidatesAreThePairsTwoOrThreeHopsApart) {
  const auto candidates = bridge_candidates(line_of_five());
  EXPECT_EQ(candidates[0], (std::vector<int>{2, 3}));
  EXPECT_EQ(candidates[2], (std::vector<int>{0, 4}));
  EXPECT_EQ(candidates[4], (std::vector<int>{1, 2}));
  // A ring of four: the two opposite corners only.
  const std::vector<std::vector<int>> ring = {{1, 3}, {0, 2}, {1, 3}, {2, 0}};
  EXPECT_EQ(bridge_candidates(ring)[0], (std::vector<int>{2}));
  const std::vector<char> lost = {0, 1, 0, 0};
  EXPECT_EQ(repaired_neighbors(ring, 0, lost), (std::vector<int>{3, 2}));
  EXPECT_TRUE(remaining_connected(ring, lost));
}

}  // namespace
}  // namespace etdmpc::mpc
