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
#include <cstdint>
#include <deque>
#include <vector>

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

class InformationExchange {
 public:
  explicit InformationExchange(const problems::Scenario& scenario);

  int hops(int i, int g) const { return hops_[i][g]; }

  /// At the end of instant `instant` every agent transmits its measured state at t_c and the
  /// plan it holds after deciding (just solved, or still held) to its neighbours, who relay what
  /// they know onwards one hop per period. Instants must be published in order 0, 1, 2, ...
  void publish(int instant, const std::vector<problems::UnicycleState<double>>& states,
               const std::vector<Plan>& plans);

  /// What agent i knows of agent g at instant `instant` (g != i): g's state rolled forward to
  /// t_c and its controls over [t_c, t_c + Tp) by shift and hold.
  problems::AgentEstimate estimate(int i, int g, int instant) const;
  /// Every agent's estimate as seen by i, with i's own entry set to `own_state`.
  std::vector<problems::AgentEstimate> estimates_for(
      int i, int instant, const problems::UnicycleState<double>& own_state) const;

  /// Works out what everyone knows at `instant` (instants 0 .. instant-1 published, prepared in
  /// order 0, 1, 2, ...), on `pool` when given. Equal, bit for bit, to estimate() for every pair.
  void prepare(int instant, ThreadPool* pool = nullptr);
  /// After prepare(instant): what i knows of g (g != i) at that instant.
  const KnownAgent& known(int i, int g) const {
    const int age = hops_[i][g];
    return prepared_ - age < 0 ? before_any_[g] : by_age_[age][g];
  }

  /// Messages sent so far: one per agent and neighbour at each published instant that has a
  /// successor (the last instant's transmission reaches nobody in time).
  std::int64_t messages() const { return messages_; }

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
  /// Throws InputError when the relayed estimates would not fit in memory.
  void check_memory(const problems::Scenario& scenario) const;
  /// prepare()'s work for agent g: roll its entries forward, then its estimates and tracks.
  void prepare_agent(int g, int instant);

  double delta_ = 0.5;
  int intervals_ = 8;
  std::vector<problems::UnicycleState<double>> initial_states_;
  std::vector<std::vector<int>> hops_;
  int max_hops_ = 1;
  std::deque<Snapshot> history_;  ///< the last max_hops_ instants
  std::int64_t links_ = 0;        ///< sum over agents of |N_i|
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
};

}  // namespace etdmpc::mpc
