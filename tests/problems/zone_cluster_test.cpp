// Zones passed together (problems/zone_cluster.hpp): blocks across the track from the zones'
// intervals and the escape turn's gap, and each slot's channel and place worked by hand for one
// block and for a channel between two; the one-block-at-a-time search against the search of
// every combination where the blocks do not interact.
#include "problems/zone_cluster.hpp"

#include <vector>

#include <gtest/gtest.h>

namespace etdmpc::problems {
namespace {

// A zone of R 800 m and b 1050 m (d_safe 1000 m plus a 50 m margin) at lateral place y, abreast
// of the others (at x = 15 km on a reference along +x).
LateralZone zone(double y) { return {y, 800.0, 1050.0, {15000.0, y}}; }

TEST(ZoneCluster, ZonesCloserThanTheEscapeTurnNeedsMergeIntoOneBlock) {
  // The escape turn reaches 967 m to its side: a UAV anywhere across a gap can turn away from
  // one zone or the other where the gap is at least 1934 m edge to edge.
  const double escape = 967.0;
  // Centres at +-1300, 1000 m edge to edge (their b intervals 500 m apart): one block from
  // -2350 to 2350.
  std::vector<LateralBlock> b = lateral_blocks({zone(1300.0), zone(-1300.0)}, escape);
  ASSERT_EQ(b.size(), 1u);
  EXPECT_DOUBLE_EQ(b[0].low, -2350.0);
  EXPECT_DOUBLE_EQ(b[0].high, 2350.0);
  EXPECT_EQ(b[0].zones, (std::vector<std::size_t>{1, 0}));  // from right to left
  // Centres at +-1700, 1800 m edge to edge: still one block (a UAV in the middle, 900 m from
  // either edge, could turn away from neither).
  EXPECT_EQ(lateral_blocks({zone(1700.0), zone(-1700.0)}, escape).size(), 1u);
  // Centres at +-2000, 2400 m edge to edge: two blocks, the channel between them from -950 to
  // 950.
  b = lateral_blocks({zone(2000.0), zone(-2000.0)}, escape);
  ASSERT_EQ(b.size(), 2u);
  EXPECT_DOUBLE_EQ(b[0].high, -950.0);
  EXPECT_DOUBLE_EQ(b[1].low, 950.0);
  // The gap is between the edges as the zones lie: 500 m apart along the route as well, 1837 m
  // (one block); 3 km apart along it, 2934 m (two).
  LateralZone ahead = zone(1700.0);
  ahead.position.x() += 500.0;
  EXPECT_EQ(lateral_blocks({ahead, zone(-1700.0)}, escape).size(), 1u);
  ahead.position.x() += 2500.0;
  EXPECT_EQ(lateral_blocks({ahead, zone(-1700.0)}, escape).size(), 2u);
  // A zone too close to any zone of a block joins it, not only to the one reaching furthest
  // across: zone 0 (y = -800, 4 km back along the route) overlaps zone 1 (y = -1500) across the
  // track and reaches further; zone 2 (y = 1500) is 3014 m from zone 0's edge but 1400 m from
  // zone 1's, abreast of it, so all three are one block.
  LateralZone back = zone(-800.0);
  back.position.x() -= 4000.0;
  b = lateral_blocks({back, zone(-1500.0), zone(1500.0)}, escape);
  ASSERT_EQ(b.size(), 1u);
  EXPECT_EQ(b[0].zones.size(), 3u);
  // Overlapping intervals merge whatever the escape turn needs; a third zone far out does not.
  b = lateral_blocks({zone(0.0), zone(1500.0), zone(8000.0)}, 0.0);
  ASSERT_EQ(b.size(), 2u);
  EXPECT_DOUBLE_EQ(b[0].high, 2550.0);
  EXPECT_EQ(b[1].zones, (std::vector<std::size_t>{2}));
}

TEST(ZoneCluster, SlotsInsideOneBlockLeaveItByTheCutThatMovesThemLeast) {
  // One block from -100 to 100, slots at -50, 0 and 50 (gaps of 50 m, kept to at least 25 m).
  // All above: places 100, 125, 150 (moves 375 m); all below the same; the cut after the first
  // slot: -100 for it, 100 and max(50, 100 + 25) = 125 for the others (50 + 100 + 75 = 225 m);
  // the cut after the second is its mirror (225 m, the same largest move): the first wins.
  const ChannelChoice c = choose_channels({0.0, -50.0, 50.0}, {{-100.0, 100.0, {0}}}, 1.0);
  EXPECT_EQ(c.channel, (std::vector<int>{1, 0, 1}));
  EXPECT_DOUBLE_EQ(c.place[0], 100.0);
  EXPECT_DOUBLE_EQ(c.place[1], -100.0);
  EXPECT_DOUBLE_EQ(c.place[2], 125.0);
  EXPECT_DOUBLE_EQ(c.total_move, 225.0);
  EXPECT_DOUBLE_EQ(c.largest_move, 100.0);
  EXPECT_DOUBLE_EQ(c.overflow, 0.0);
  // Slots within the tie of each other leave on the same side.
  const ChannelChoice tied = choose_channels({-0.5, 0.0, 0.5}, {{-100.0, 100.0, {0}}}, 1.0);
  EXPECT_EQ(tied.channel[0], tied.channel[1]);
  EXPECT_EQ(tied.channel[1], tied.channel[2]);
  EXPECT_EQ(side_of_block(1, 0), +1);
  EXPECT_EQ(side_of_block(0, 0), -1);
}

TEST(ZoneCluster, AChannelBetweenTwoBlocksTakesTheSlotsItHolds) {
  const std::vector<LateralBlock> two = {{-300.0, -100.0, {0}}, {100.0, 300.0, {1}}};
  // Slots at -150, 0, 150: into the channel (-100 to 100), the least places are -100, -25, 50
  // and the most -50, 25, 100, so the slots go to -100, 0, 100 (100 m of moves); out of it,
  // -300 and 300 (300 m).
  ChannelChoice c = choose_channels({-150.0, 0.0, 150.0}, two, 1.0);
  EXPECT_EQ(c.channel, (std::vector<int>{1, 1, 1}));
  EXPECT_DOUBLE_EQ(c.place[0], -100.0);
  EXPECT_DOUBLE_EQ(c.place[1], 0.0);
  EXPECT_DOUBLE_EQ(c.place[2], 100.0);
  EXPECT_DOUBLE_EQ(c.total_move, 100.0);
  // A channel from -45 to 45 with slots at -40 and 40 already in it: the slot at -150 would
  // need -45, 10 and 50 > 45 (gaps of 55 and 40 m kept), and the one at 150 the mirror; they go
  // round the outside instead.
  const std::vector<LateralBlock> narrow = {{-300.0, -45.0, {0}}, {45.0, 300.0, {1}}};
  c = choose_channels({-150.0, -40.0, 40.0, 150.0}, narrow, 1.0);
  EXPECT_EQ(c.channel, (std::vector<int>{0, 1, 1, 2}));
  EXPECT_DOUBLE_EQ(c.overflow, 0.0);
  EXPECT_DOUBLE_EQ(c.place[0], -300.0);
  EXPECT_DOUBLE_EQ(c.place[3], 300.0);
  EXPECT_DOUBLE_EQ(c.place[1], -40.0);
}

TEST(ZoneCluster, TheCutOfOneBlockAtATimeFindsWhatEachBlockAloneWouldTake) {
  // Three blocks 10 km apart with 31 slots inside each (32^3 combinations: too many to try
  // all); the channels between are wide, so each block's best cut is its own, which the search
  // of every combination finds for each block alone.
  std::vector<double> lateral;
  std::vector<LateralBlock> blocks;
  for (int j = 0; j < 3; ++j) {
    const double centre = 10000.0 * j;
    blocks.push_back({centre - 700.0, centre + 700.0, {static_cast<std::size_t>(j)}});
    for (int k = 0; k < 31; ++k) lateral.push_back(centre - 420.0 + 30.0 * k + 7.0 * j);
  }
  const ChannelChoice all = choose_channels(lateral, blocks, 1.0);
  double total = 0.0;
  for (int j = 0; j < 3; ++j) {
    const std::vector<double> own(lateral.begin() + 31 * j, lateral.begin() + 31 * (j + 1));
    const ChannelChoice alone = choose_channels(own, {blocks[static_cast<std::size_t>(j)]}, 1.0);
    for (int k = 0; k < 31; ++k) {
      EXPECT_EQ(all.channel[static_cast<std::size_t>(31 * j + k)],
                alone.channel[static_cast<std::size_t>(k)] + j)
          << j << " " << k;
    }
    total += alone.total_move;
  }
  EXPECT_NEAR(all.total_move, total, 1e-6);
  EXPECT_DOUBLE_EQ(all.overflow, 0.0);
}

}  // namespace
}  // namespace etdmpc::problems
