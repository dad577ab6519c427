#pragma once
// Information exchange, (18)-(20), generalised to any connected topology (docs/design.md): what
// agent i knows of agent g at t_c is g's state and plan as of hops(i, g) periods ago — a
// neighbour's from the last period (19), a neighbour's neighbour's from two periods ago relayed
// through it (20), and so on — rolled forward to t_c along that plan, and shifted and held over the
// horizon. Before anything has been transmitted, estimates use the initial states and zero controls
// (Algorithm 1, line 4).
//
// Scale: what i knows of g depends only on g and hops(i, g), not on who i is. So
// prepare() works out, once per instant, every agent's estimate and predicted node track at each
// age some agent sees it at, and rolls the kept snapshots forward one period per instant
// (incrementally, the same arithmetic as rolling each from scratch). Per instant that is
// O(N * diameter) predictions shared by all askers, instead of O(N^2 * diameter) when every agent
// rebuilt all N estimates; what is left per agent is reading N tracks into the centroid sum
// (about 80 additions per other agent). Memory is O(N * diameter) tracks: fine for knn graphs of
// a 2-D formation (diameter ~ sqrt(N)); a 1000-UAV ring (diameter 500) needs ~0.4 GB.
//
// An imperfect network (problems::NetworkModel: loss, delay, a bandwidth limit, on-change
// transmission) or a fault schedule breaks that sharing: then what i knows of g is whatever it
// last received, and the exchange keeps, per receiver, the origin instant of its newest
// information about each agent (docs/network.md). Every message a sender j puts on a link
// carries its own state and plan and what it knows of the others, each with the instant it is
// from; a receiver keeps, per agent, the newest it was given. What it knows is that information
// rolled forward along its plan to t_c and shifted and held, (19)-(20), for its true age.
// Estimates are still shared: one per (agent, origin instant) that some receiver holds, rolled on
// one period per instant with the same arithmetic as the ideal exchange, so that an ideal network
// flown this way gives the ideal exchange's records bit for bit (tested).
#include <cstdint>
#include <deque>
#include <limits>
#include <map>
#include <optional>
#include <span>
#include <vector>

#include "mpc/network.hpp"
#include "mpc/plan.hpp"
#include "mpc/thread_pool.hpp"
#include "problems/fhocp_builder.hpp"
#include "problems/scenario.hpp"

namespace etdmpc::mpc {

/// What is known of one agent at t_c from one source: its estimate and its predicted positions at
/// the prediction nodes 0 .. K*substeps under the estimated controls.
struct KnownAgent {
  problems::AgentEstimate estimate;
  std::vector<Eigen::Vector2d> track;
};

/// Hop counts between all agents by breadth-first search on the topology: hops[i][g].
std::vector<std::vector<int>> hop_counts(const problems::Scenario& scenario);

/// What the network did over a flight (per-receiver exchange; on the ideal network every message
/// is delivered).
struct NetworkCounts {
  std::int64_t sent = 0;       ///< messages put on a link
  std::int64_t delivered = 0;  ///< arrived and read
  std::int64_t lost = 0;       ///< lost on the link (loss, burst or outage)
  std::int64_t dropped = 0;    ///< arrived but over the bandwidth limit
  std::int64_t bytes = 0;      ///< bytes sent (network.hpp, message_bytes)
};

class InformationExchange {
 public:
  /// The per-receiver exchange is used when the scenario's network is not ideal or it has a
  /// fault schedule, or when `per_receiver` asks for it (to check it against the ideal exchange).
  /// The network's random streams are keyed by `seed` (the run's; the scenario's by default).
  InformationExchange(const problems::Scenario& scenario, bool per_receiver, std::uint64_t seed);
  explicit InformationExchange(const problems::Scenario& scenario, bool per_receiver = false)
      : InformationExchange(scenario, per_receiver, scenario.seed) {}

  int hops(int i, int g) const { return hops_[i][g]; }
  bool per_receiver() const { return per_receiver_; }

  /// At the end of instant `instant` every agent that `sending` allows (all when empty) transmits
  /// its measured state at t_c and the plan it holds after deciding (just solved, or still held)
  /// to its neighbours, with what it knows of the others, which they relay onwards. Instants must
  /// be published in order 0, 1, 2, ...
  void publish(int instant, const std::vector<problems::UnicycleState<double>>& states,
               const std::vector<Plan>& plans, std::span<const char> sending = {});

  /// Ideal exchange only: what agent i knows of agent g at instant `instant` (g != i), worked out
  /// from scratch: g's state rolled forward to t_c and its controls over [t_c, t_c + Tp) by
  /// shift and hold. Throws std::logic_error for the per-receiver exchange.
  problems::AgentEstimate estimate(int i, int g, int instant) const;
  /// Every agent's estimate as seen by i, with i's own entry set to `own_state`.
  std::vector<problems::AgentEstimate> estimates_for(
      int i, int instant, const problems::UnicycleState<double>& own_state) const;

  /// Works out what everyone knows at `instant` (instants 0 .. instant-1 published, prepared in
  /// order 0, 1, 2, ...), on `pool` when given. Equal, bit for bit, to estimate() for every pair.
  void prepare(int instant, ThreadPool* pool = nullptr);
  /// After prepare(instant): what i knows of g (g != i) at that instant.
  const KnownAgent& known(int i, int g) const {
    if (per_receiver_) return *known_of_[static_cast<std::size_t>(i) * n_ + g];
    const int age = hops_[i][g];
    return prepared_ - age < 0 ? before_any_[g] : by_age_[age][g];
  }
  /// After prepare(instant): the age of what i knows of g, in periods (the instant's number
  /// while it is still the t_0 knowledge).
  int information_age(int i, int g) const;

  /// Failure detection (problems::FaultDetection; per-receiver exchange only): whether agent i,
  /// after prepare(), holds agent g as lost — it holds a declaration that g is lost as of an
  /// origin no older than the newest it knows of g.
  bool detects() const { return detect_after_ > 0; }
  bool considers_lost(int i, int g) const {
    return detect_after_ > 0 && lost_view_[static_cast<std::size_t>(i) * n_ + g] != 0;
  }
  /// [g]: whether i holds g as lost (all zero without detection), after prepare().
  std::span<const char> lost_view(int i) const {
    if (detect_after_ == 0) return {};
    return {lost_view_.data() + static_cast<std::size_t>(i) * n_, n_};
  }
  /// Agent i's neighbours in the topology repaired round the UAVs it holds as lost
  /// (mpc/topology_repair.hpp), after prepare(); its own neighbours without detection.
  const std::vector<int>& formation_neighbors(int i) const { return partners_[i]; }

  /// Messages sent so far: one per sending agent and neighbour at each published instant that
  /// has a successor (the last instant's transmission reaches nobody in time).
  std::int64_t messages() const { return counts().sent; }
  NetworkCounts counts() const;

 private:
  struct Snapshot {
    int instant = 0;
    std::vector<problems::UnicycleState<double>> states;
    std::vector<Plan> plans;
    /// For prepare(): the states rolled forward along the plans to instant `rolled_to`.
    std::vector<problems::UnicycleState<double>> rolled;
    int rolled_to = 0;
  };
  const Snapshot* snapshot(int instant) const;  // nullptr before t_0 or if dropped
  /// (19)/(20): `state` rolled forward over period `period` after `known_at` along `plan`.
  problems::UnicycleState<double> roll_one_period(const problems::UnicycleState<double>& state,
                                                  const Plan& plan, double known_at,
                                                  int period) const;
  /// prepare()'s work for agent g: roll its entries forward, then its estimates and tracks.
  void prepare_agent(int g, int instant);

  double delta_ = 0.5;
  int intervals_ = 8;
  std::vector<problems::UnicycleState<double>> initial_states_;
  std::vector<std::vector<int>> hops_;
  int max_hops_ = 1;
  std::deque<Snapshot> history_;  ///< the last max_hops_ instants
  std::int64_t links_ = 0;        ///< sum over agents of |N_i|
  std::vector<int> degree_;       ///< |N_j|
  std::int64_t messages_ = 0;

  // prepare()'s results. needed_[a][g]: some agent sees g at age a (a = 1 .. max_hops_).
  int substeps_ = 5;
  int prepared_ = -1;
  std::vector<std::vector<char>> needed_;
  std::vector<std::vector<KnownAgent>> by_age_;  ///< [a][g], filled where needed_
  std::vector<KnownAgent> before_any_;           ///< [g]: t_0 knowledge rolled to the instant
  std::vector<problems::UnicycleState<double>> before_any_rolled_;
  int before_any_rolled_to_ = 0;
  Plan zero_plan_;
  std::vector<std::vector<std::int64_t>> known_within_;  ///< [j][h]: #{g: hops(j, g) <= h}
  std::int64_t bytes_ = 0;

  // The per-receiver exchange.
  /// What is known of one agent as of one instant, and its estimate at the prepared instant.
  struct Entry {
    problems::UnicycleState<double> rolled;  ///< its state rolled forward to `rolled_to`
    Plan plan;
    int known_at = 0;  ///< the instant the plan is rolled from (0 for the t_0 knowledge)
    int rolled_to = 0;
    bool needed = false;      ///< some receiver other than the agent holds it
    bool referenced = false;  ///< held by someone or carried by a message in flight
    KnownAgent known;
  };
  /// One sender's transmission at one instant: (agent, origin instant) pairs.
  struct Packet {
    std::vector<std::pair<int, int>> entries;
    /// (agent, origin): "agent is lost; the newest I know of it is from origin".
    std::vector<std::pair<int, int>> declarations;
    int pending = 0;  ///< messages carrying it still in flight
  };
  struct Message {
    int deliver_at = 0;
    int sender = 0;
    int receiver = 0;
    int packet = 0;
  };
  static constexpr int kInitialKnowledge = -1;  ///< origin of the t_0 knowledge
  void publish_per_receiver(int instant, const std::vector<problems::UnicycleState<double>>& states,
                            const std::vector<Plan>& plans, std::span<const char> sending);
  void prepare_per_receiver(int instant, ThreadPool* pool);
  void deliver(int instant);
  void collect_garbage();
  /// Agent g's entry as of `origin`, sized, from a spare one when there is one.
  Entry& new_entry(int g, int origin);
  int new_packet();
  void fill(KnownAgent& k, const problems::UnicycleState<double>& state, const Plan& plan,
            int instant) const;

  bool per_receiver_ = false;
  int published_ = -1;
  std::size_t n_ = 0;
  int instants_ = 0;
  problems::NetworkModel network_;
  std::optional<LinkModel> link_model_;
  std::vector<std::map<int, Entry>> entries_;  ///< [g][origin instant]
  std::vector<std::map<int, Entry>::node_type> spare_entries_;
  std::vector<int> origin_;                  ///< [i * n + g]: origin of i's newest on g
  std::vector<const KnownAgent*> known_of_;  ///< [i * n + g], after prepare()
  std::vector<Packet> packets_;
  std::vector<int> free_packets_;
  std::vector<Message> in_flight_;
  std::vector<DueMessage> due_;
  std::vector<std::size_t> due_index_;
  std::vector<int> last_sent_;          ///< [j * n + g]: origin j last sent of g (on-change)
  std::vector<double> last_sent_plan_;  ///< [j]: start time of the own plan j last sent
  std::vector<int> last_own_send_;      ///< [j]: instant j last sent its own plan
  /// [j]: the state and plan j last sent (for the change tolerance), and scratch tracks.
  std::vector<problems::UnicycleState<double>> sent_state_;
  std::vector<Plan> sent_plan_;
  Eigen::VectorXd held_scratch_;
  std::vector<Eigen::Vector2d> sent_track_, own_track_;
  /// On-change with a change tolerance: whether j's plan now departs from what it last sent.
  bool departs_from_sent(int j, int instant, const problems::UnicycleState<double>& state,
                         const Plan& plan);
  NetworkCounts counts_;

  // Failure detection (detect_after_ > 0).
  static constexpr int kNoDeclaration = std::numeric_limits<int>::min();
  /// Declares, per receiver, the neighbours not heard from directly for detect_after_ periods,
  /// then works out who each agent holds as lost and its repaired neighbours.
  void detect(int instant);
  int detect_after_ = 0;
  std::vector<std::vector<int>> neighbors_;  ///< N_i
  std::vector<std::vector<int>> bridges_;    ///< the links a repair may add (sorted per agent)
  std::vector<int> last_heard_;              ///< [i * n + j]: instant i last heard j directly
  std::vector<int> declared_;                ///< [i * n + g]: origin g is declared lost as of
  std::vector<int> last_sent_declaration_;   ///< [j * n + g] (on-change)
  std::vector<char> lost_view_;              ///< [i * n + g]
  std::vector<std::vector<int>> partners_;   ///< [i]: repaired neighbours
};

}  // namespace etdmpc::mpc
