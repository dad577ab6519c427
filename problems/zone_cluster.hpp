#pragma once
// Zones passed together: where zones lie so close along the route that a slot cannot change
// lanes between them, the side each slot takes of one zone binds the side it can take of the
// others. Deciding zone by zone, in the order the reference reaches them, then sends slots
// through gaps too narrow for the formation, or round one zone on the side that the next one
// blocks. Here the sides are decided for all the cluster's zones at once, across the track:
//
// - Each zone blocks, across the track, the interval y +- b of its centre's lateral place y
//   (b = d_safe + the plan's margin: a straight lane outside it is tangent to b or further).
//   Intervals that overlap, or whose zones' edges are less than twice `escape_width` apart
//   (the escape turn's reach to one side; edge to edge in the world, as the zones lie), merge
//   into one block: no slot goes between them.
//   In a narrower gap there are places, across its middle, from which a UAV's escape turn
//   reaches a zone whichever way it turns (flown: a slot planned there made its UAV escape).
//   Between blocks, and beyond the outermost, lie the channels.
// - Every slot takes one channel; a slot already in one keeps it, a slot inside a block leaves it
//   below or above. Order across the track is kept (a slot never crosses a neighbour), so each
//   block's choice is one cut through the slots inside it (slots within `tie` m of each other
//   on the same side of the cut).
// - In its channel, a slot is moved as little as it can be while the channel's walls are met
//   and every gap to its neighbour in the channel keeps at least half its width (the passage
//   plan's gap rule): the least and most places each slot can take are worked out from each
//   wall inwards, and each slot is clamped to its own place between them.
// - The cuts taken are those whose channels hold their slots (least overflow: how far the
//   slots would need to pass beyond a wall), then that move the slots least in all (the sum of
//   the moves), then whose largest move is least; every combination of cuts is tried where
//   there are few enough, else each block's cut in turn, given the others', until none
//   changes.
#include <cstddef>
#include <vector>

#include <Eigen/Core>

namespace etdmpc::problems {

/// One zone as the slots see it across the track, m: its centre's lateral place, its radius R
/// and its lane radius b = d_safe + margin (lateral places relative to the reference, positive
/// to its left).
struct LateralZone {
  double center = 0.0;
  double radius = 0.0;
  double lane_radius = 0.0;
  Eigen::Vector2d position{0.0, 0.0};  ///< its centre in the world, for the gap between edges
};

/// Zones that no straight lane passes between, across the track from `low` to `high`, m.
struct LateralBlock {
  double low = 0.0;
  double high = 0.0;
  std::vector<std::size_t> zones;  ///< indices into the zones given
};

/// The blocks of `zones`, from right to left (increasing lateral place): intervals
/// [center - b, center + b] merged where they overlap or the gap between the zones' edges is
/// less than 2 `escape_width` (how far the escape turn reaches to its side, m).
std::vector<LateralBlock> lateral_blocks(const std::vector<LateralZone>& zones,
                                         double escape_width);

/// The channel each slot takes, and what that costs.
struct ChannelChoice {
  std::vector<int> channel;   ///< per slot: 0 below the first block, k between blocks k-1, k
  std::vector<double> place;  ///< per slot: its lateral place in the channel, m
  double overflow = 0.0;      ///< m: how far the channels' slots would need beyond their walls
  double total_move = 0.0;    ///< m: the sum of |place - lateral|
  double largest_move = 0.0;  ///< m
};

/// Works out each slot's channel past `blocks` (from lateral_blocks) from its lateral place
/// (`lateral`, m, relative to the same line as the blocks); `tie` m: slots closer across the
/// track than this go to the same side of a block.
ChannelChoice choose_channels(const std::vector<double>& lateral,
                              const std::vector<LateralBlock>& blocks, double tie);

/// The side a slot in `channel` passes the zones of block `block` on: +1 left (above it),
/// -1 right.
inline int side_of_block(int channel, std::size_t block) {
  return channel > static_cast<int>(block) ? +1 : -1;
}

}  // namespace etdmpc::problems
