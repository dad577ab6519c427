#pragma once
// Builds the FHOCPs of a scenario at an update instant from what is known then. Which plans and
// states an agent knows of the others (shift-and-hold (19), relays (20)) is mpc/'s business; this
// only turns that knowledge into the problem data.
#include <functional>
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
                                const OwnPlan& own = {});
/// Whether the scenario's cost needs the agent's held track (OwnPlan::held_track).
bool needs_held_track(const Scenario& scenario);

/// Problem 1 at t_c from every agent's measured state.
CentralFhocpData central_fhocp_data(const Scenario& scenario, double t_c,
                                    const std::vector<UnicycleState<double>>& states);

}  // namespace etdmpc::problems
