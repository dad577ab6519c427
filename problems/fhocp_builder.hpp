#pragma once
// Builds the FHOCPs of a scenario at an update instant from what is known then. Which plans and
// states an agent knows of the others (shift-and-hold (19), relays (20)) is mpc/'s business; this
// only turns that knowledge into the problem data.
#include <functional>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "problems/central_fhocp.hpp"
#include "problems/local_fhocp.hpp"
#include "problems/scenario.hpp"

namespace etdmpc::problems {

/// What one agent knows of another at t_c: its (estimated) state at t_c and its (estimated)
/// controls over [t_c, t_c + Tp), interleaved, 2K values.
struct AgentEstimate {
  UnicycleState<double> state;
  Eigen::VectorXd controls;
};

/// Algorithm 1, line 4: at t_0 everyone's initial state and zero controls.
std::vector<AgentEstimate> initial_estimates(const Scenario& scenario);

/// p_O^d at the FHOCP's nodes t_c + n delta / substeps, n = 0..K substeps: the formation's
/// planned centre (Scenario::formation_center; p_O^d itself without a passage plan).
std::vector<Eigen::Vector2d> reference_nodes(const Scenario& scenario, double t_c);

/// What the optional cost terms need of the agent itself: the predicted track of the plan it
/// holds (the own-share centroid term, the consistency term) and the control it applied over the
/// last period (the control-rate term). What the scenario does not use may be left unset.
struct OwnPlan {
  const std::vector<Eigen::Vector2d>* held_track = nullptr;  ///< [node], from the measured state
  UnicycleControl<double> previous_control{0.0, 0.0};
  /// Whether to sum the others' tracks (LocalFhocpData::others_sum) even where the cost does not
  /// read them (LocalFhocpData::needs_others_sum): for a problem that is written to a file. The
  /// sum is O(N) per agent, O(N^2) per instant: at N = 1000 it was 7 % of a flight's time.
  bool keep_others_sum = false;
};

/// The formation as an agent sees it once it holds UAVs as lost (failure detection,
/// docs/network.md): the lost UAVs leave its centroid term (whose target becomes the reference
/// plus the mean slot of the UAVs left), its neighbours are those of the repaired topology (a new
/// link's desired offset the slots' difference), and it keeps clear of each lost UAV's known track
/// by keep_clear_m + uncertainty_mps * (the track's age + the horizon).
struct FormationView {
  std::span<const char> lost;                   ///< [g] != 0: held as lost; empty: nobody
  const std::vector<int>* neighbors = nullptr;  ///< the repaired N_i; null: the scenario's
  std::vector<double> age;                      ///< [g], s: how old what is known of g is
};

/// The remaining formation's centre target at t: p_O^d(t) (the planned centre) plus the mean slot
/// (and passage shift) of the UAVs not in `lost`; p_O^d(t) itself when nobody is lost.
Eigen::Vector2d remaining_center(const Scenario& scenario, double t, std::span<const char> lost);

/// Problem 2 for `agent` at t_c. estimates[agent] is its measured state and the plan it holds
/// (shifted to t_c); the others' entries are what `agent` believes of them.
LocalFhocpData local_fhocp_data(const Scenario& scenario, int agent, double t_c,
                                const std::vector<AgentEstimate>& estimates,
                                UnicycleControl<double> previous_control = {0.0, 0.0});

/// What `agent` believes agent j's positions at the prediction nodes 0 .. K*substeps are (one
/// entry per node), for any j != agent.
using TrackOf = std::function<const std::vector<Eigen::Vector2d>&(int j)>;

/// The same from tracks already predicted (mpc::InformationExchange predicts each agent's track
/// once per instant for everyone who asks): `own_state` is the agent's measured state. Gives the
/// same data, bit for bit, as the estimates overload with those tracks.
LocalFhocpData local_fhocp_data(const Scenario& scenario, int agent, double t_c,
                                const UnicycleState<double>& own_state, const TrackOf& track_of,
                                const OwnPlan& own = {}, const FormationView& view = {});
/// Whether the scenario's cost needs the agent's held track (OwnPlan::held_track).
bool needs_held_track(const Scenario& scenario);

/// Problem 1 at t_c from every agent's measured state.
CentralFhocpData central_fhocp_data(const Scenario& scenario, double t_c,
                                    const std::vector<UnicycleState<double>>& states);

}  // namespace etdmpc::problems
