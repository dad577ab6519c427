#pragma once
// Information exchange, (18)-(20), generalised to any connected topology (DESIGN.md): what agent
// i knows of agent g at t_c is g's state and plan as of hops(i, g) periods ago — a neighbour's
// from the last period (19), a neighbour's neighbour's from two periods ago relayed through it
// (20), and so on — rolled forward to t_c along that plan, and shifted and held over the horizon.
// Before anything has been transmitted, estimates use the initial states and zero controls
// (Algorithm 1, line 4).
#include <cstdint>
#include <deque>
#include <vector>

#include "mpc/plan.hpp"
#include "problems/fhocp_builder.hpp"
#include "problems/scenario.hpp"

namespace etdmpc::mpc {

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

  /// Messages sent so far: one per agent and neighbour at each published instant that has a
  /// successor (the last instant's transmission reaches nobody in time).
  std::int64_t messages() const { return messages_; }

 private:
  struct Snapshot {
    int instant = 0;
    std::vector<problems::UnicycleState<double>> states;
    std::vector<Plan> plans;
  };
  const Snapshot* snapshot(int instant) const;  // nullptr before t_0 or if dropped

  double delta_ = 0.5;
  int intervals_ = 8;
  std::vector<problems::UnicycleState<double>> initial_states_;
  std::vector<std::vector<int>> hops_;
  int max_hops_ = 1;
  std::deque<Snapshot> history_;  ///< the last max_hops_ instants
  std::int64_t links_ = 0;        ///< sum over agents of |N_i|
  std::int64_t messages_ = 0;
};

}  // namespace etdmpc::mpc
