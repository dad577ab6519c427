#pragma once
// The links of an imperfect network (problems::NetworkModel, docs/network.md): what happens to a
// message sent on a directed link at an update instant — lost or delivered, and how many periods
// late — and which of the messages due at an instant a bandwidth limit lets through. Every draw
// comes from a stream keyed by (seed, link, instant), so a fate does not depend on what else was
// sent, on the order of the calls or on the thread count.
#include <cstdint>
#include <span>
#include <vector>

#include "problems/imperfections.hpp"

namespace etdmpc::mpc {

/// What becomes of one message.
struct MessageFate {
  bool lost = false;
  int delay_periods = 0;  ///< arrives at instant sent + 1 + delay_periods
};

/// The directed links j -> N_j[k], numbered in order of (j, k), with their burst-loss states;
/// then, numbered after all of them in the same order, the links j -> B_j[k] a topology repair
/// may add (mpc/topology_repair.hpp; none unless given), so that the topology's own links draw
/// the same fates with or without them.
class LinkModel {
 public:
  LinkModel(const problems::NetworkModel& model, std::uint64_t seed,
            const std::vector<std::vector<int>>& neighbors, double update_period,
            const std::vector<std::vector<int>>& bridges = {});

  int links() const { return static_cast<int>(receivers_.size()); }
  /// The number of sender j's link to its neighbour in slot k of N_j.
  int link(int sender, int slot) const { return first_link_[sender] + slot; }
  /// The number of sender j's added link to B_j[k].
  int bridge_link(int sender, int slot) const { return first_bridge_[sender] + slot; }
  int sender(int link) const { return senders_[link]; }
  int receiver(int link) const { return receivers_[link]; }

  /// Steps every link's Gilbert-Elliott state to `instant` (call once per instant, in order
  /// 0, 1, 2, ...; a no-op without bursts). At instant 0 every link starts in the good state.
  void advance(int instant);
  /// The fate of a message sent on `link` at the end of `instant` (after advance(instant)).
  MessageFate fate(int link, int instant) const;
  /// Whether the link is in the bad (burst) state at the last advanced instant.
  bool in_burst(int link) const { return bad_[link] != 0; }

 private:
  problems::NetworkModel model_;
  std::uint64_t loss_seed_ = 0;
  std::uint64_t burst_seed_ = 0;
  std::uint64_t delay_seed_ = 0;
  double delta_ = 0.5;
  std::vector<int> first_link_, first_bridge_, senders_, receivers_;
  std::vector<char> bad_;
  int advanced_ = -1;
};

/// A message due at the receiver this instant, for the bandwidth limit.
struct DueMessage {
  int sender = 0;
  int receiver = 0;
  /// Periods since the receiver's newest information about the sender was sent (instant + 1 when
  /// it has none yet): the staleness priority serves the largest first.
  int staleness = 0;
};

/// Which of `due` are delivered under the model's bandwidth limit (all without one): at most
/// `bandwidth` per receiver or in the whole network, in the model's priority order — staleness:
/// the largest staleness first, then the lowest sender, then the lowest receiver; index: the
/// lowest sender, then the lowest receiver. The others are dropped.
std::vector<char> admitted(const problems::NetworkModel& model, std::span<const DueMessage> due);

/// Bytes on the air for one message carrying `entries` agents' information: each entry is the
/// agent's id (4 bytes), the time it is from, its state (4 numbers) and its plan (2K numbers),
/// 8 bytes a number.
std::int64_t message_bytes(int entries, int intervals);
/// Bytes for `declarations` lost-UAV declarations carried (failure detection): the agent's id
/// (4 bytes) and the origin instant it is declared lost as of (8 bytes) each.
inline std::int64_t declaration_bytes(int declarations) { return 12 * std::int64_t{declarations}; }

}  // namespace etdmpc::mpc
