#include "problems/zone_cluster.hpp"

#include <algorithm>
#include <limits>
#include <numeric>
#include <tuple>

namespace etdmpc::problems {
namespace {

/// Every combination of cuts is tried up to this many; beyond, one block's cut at a time.
constexpr double kExhaustiveLimit = 20000.0;
constexpr int kDescentRounds = 32;

/// The slots inside one block, in order across the track, in groups that go to one side.
struct Inside {
  std::vector<std::size_t> group_start;  ///< into `order` positions: where each group starts
  std::size_t first = 0;                 ///< position in `order` of the first inside slot
  std::size_t end = 0;                   ///< one past the last
};

}  // namespace

std::vector<LateralBlock> lateral_blocks(const std::vector<LateralZone>& zones,
                                         double escape_width) {
  std::vector<std::size_t> order(zones.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t u, std::size_t v) {
    return zones[u].center - zones[u].lane_radius < zones[v].center - zones[v].lane_radius;
  });
  std::vector<LateralBlock> blocks;
  for (const std::size_t k : order) {
    const LateralZone& zone = zones[k];
    const double low = zone.center - zone.lane_radius, high = zone.center + zone.lane_radius;
    // The first block that the zone overlaps, or one of whose zones lies closer to it, edge to
    // edge, than twice the escape turn's reach: it and every block after it join the zone.
    const auto too_close = [&](const LateralBlock& block) {
      if (low < block.high) return true;
      for (const std::size_t other : block.zones) {
        const LateralZone& z = zones[other];
        if ((zone.position - z.position).norm() - zone.radius - z.radius < 2.0 * escape_width) {
          return true;
        }
      }
      return false;
    };
    std::size_t first = blocks.size();
    for (std::size_t j = 0; j < blocks.size(); ++j) {
      if (too_close(blocks[j])) {
        first = j;
        break;
      }
    }
    if (first == blocks.size()) {
      blocks.push_back({low, high, {k}});
      continue;
    }
    LateralBlock& joined = blocks[first];
    for (std::size_t j = first + 1; j < blocks.size(); ++j) {
      joined.high = std::max(joined.high, blocks[j].high);
      joined.zones.insert(joined.zones.end(), blocks[j].zones.begin(), blocks[j].zones.end());
    }
    blocks.resize(first + 1);
    joined.low = std::min(joined.low, low);
    joined.high = std::max(joined.high, high);
    joined.zones.push_back(k);
  }
  return blocks;
}

ChannelChoice choose_channels(const std::vector<double>& lateral,
                              const std::vector<LateralBlock>& blocks, double tie) {
  const std::size_t n = lateral.size();
  const int m = static_cast<int>(blocks.size());
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t u, std::size_t v) { return lateral[u] < lateral[v]; });
  // Each slot's channel when it is inside no block; each block's inside slots, in groups.
  std::vector<int> base(n, 0);
  std::vector<Inside> inside(blocks.size());
  for (std::size_t q = 0; q < n; ++q) {
    const double a = lateral[order[q]];
    int below = 0;
    for (int j = 0; j < m; ++j) {
      const LateralBlock& block = blocks[static_cast<std::size_t>(j)];
      if (block.high <= a) ++below;
      if (a > block.low && a < block.high) {
        Inside& in = inside[static_cast<std::size_t>(j)];
        if (in.group_start.empty()) in.first = q;
        if (in.group_start.empty() || a - lateral[order[q - 1]] >= tie) {
          in.group_start.push_back(q);
        }
        in.end = q + 1;
      }
    }
    base[q] = below;
  }
  // The channels and places that cuts (per block: how many of its groups go below) give.
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<int> channel(n);
  std::vector<double> least(n), most(n);
  const auto evaluate = [&](const std::vector<std::size_t>& cuts) {
    ChannelChoice c;
    c.channel.assign(n, 0);
    c.place.assign(n, 0.0);
    channel.assign(base.begin(), base.end());
    for (std::size_t j = 0; j < blocks.size(); ++j) {
      const Inside& in = inside[j];
      if (in.group_start.empty()) continue;
      const std::size_t up_from =
          cuts[j] < in.group_start.size() ? in.group_start[cuts[j]] : in.end;
      for (std::size_t q = in.first; q < in.end; ++q) {
        channel[q] = q < up_from ? static_cast<int>(j) : static_cast<int>(j) + 1;
      }
    }
    for (std::size_t q = 0; q < n;) {
      std::size_t end = q;
      while (end < n && channel[end] == channel[q]) ++end;
      const int k = channel[q];
      const double wall_low = k > 0 ? blocks[static_cast<std::size_t>(k) - 1].high : -inf;
      const double wall_high = k < m ? blocks[static_cast<std::size_t>(k)].low : inf;
      // Half the gap to the neighbour below (above) in the channel.
      const auto half_gap_below = [&](std::size_t r) {
        return (lateral[order[r]] - lateral[order[r - 1]]) / 2.0;
      };
      for (std::size_t r = q; r < end; ++r) {
        least[r] = r == q ? wall_low : std::max(wall_low, least[r - 1] + half_gap_below(r));
      }
      for (std::size_t r = end; r-- > q;) {
        most[r] =
            r + 1 == end ? wall_high : std::min(wall_high, most[r + 1] - half_gap_below(r + 1));
      }
      for (std::size_t r = q; r < end; ++r) {
        const std::size_t i = order[r];
        c.overflow += std::max(0.0, least[r] - most[r]);
        const double place = std::min(std::max(lateral[i], least[r]), most[r]);
        c.channel[i] = k;
        c.place[i] = place;
        const double move = std::abs(place - lateral[i]);
        c.total_move += move;
        c.largest_move = std::max(c.largest_move, move);
      }
      q = end;
    }
    return c;
  };
  const auto better = [](const ChannelChoice& u, const ChannelChoice& v) {
    return std::tie(u.overflow, u.total_move, u.largest_move) <
           std::tie(v.overflow, v.total_move, v.largest_move);
  };
  std::vector<std::size_t> cuts(blocks.size(), 0);
  double combinations = 1.0;
  for (const Inside& in : inside) combinations *= static_cast<double>(in.group_start.size() + 1);
  if (combinations <= kExhaustiveLimit) {
    ChannelChoice best = evaluate(cuts);
    while (true) {  // the next combination, the first block's cut counting fastest
      std::size_t j = 0;
      for (; j < cuts.size(); ++j) {
        if (++cuts[j] <= inside[j].group_start.size()) break;
        cuts[j] = 0;
      }
      if (j == cuts.size()) break;
      ChannelChoice c = evaluate(cuts);
      if (better(c, best)) best = std::move(c);
    }
    return best;
  }
  // Too many: start from each block cut at its middle, then improve one block's cut at a time.
  for (std::size_t j = 0; j < blocks.size(); ++j) {
    const double middle = (blocks[j].low + blocks[j].high) / 2.0;
    for (const std::size_t start : inside[j].group_start) {
      if (lateral[order[start]] < middle) ++cuts[j];
    }
  }
  ChannelChoice best = evaluate(cuts);
  for (int round = 0; round < kDescentRounds; ++round) {
    bool changed = false;
    for (std::size_t j = 0; j < blocks.size(); ++j) {
      const std::size_t kept = cuts[j];
      std::size_t chosen = kept;
      for (std::size_t cut = 0; cut <= inside[j].group_start.size(); ++cut) {
        if (cut == kept) continue;
        cuts[j] = cut;
        ChannelChoice c = evaluate(cuts);
        if (better(c, best)) best = std::move(c), chosen = cut;
      }
      cuts[j] = chosen;
      changed = changed || chosen != kept;
    }
    if (!changed) break;
  }
  return best;
}

}  // namespace etdmpc::problems
