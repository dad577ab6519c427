#pragma once
// Riding out late messages (docs/network.md, "Late messages"). Under a delay of d periods what a
// UAV knows of a neighbour is d + 1 periods old, and of a UAV h hops away h (d + 1) periods old,
// each rolled forward along the plan it was sent. Measured on Examples 1-2 (paper's cost), from
// d = 2 on the UAVs re-solve at nearly every instant, time-triggered and event-triggered alike:
// each re-solve moves a UAV's plan by up to the control bounds, its neighbours go on predicting
// it from the plan before (estimate errors of 30-70 m on average, up to 300 m at d = 3), react
// to where it no longer is, and the formation oscillates.
//
// The compensation changes two terms of each UAV's cost, both existing options (docs/design.md,
// "Controller options"): the centroid term in its slot form, which asks each UAV for its own slot
// about the reference instead of the whole formation's centre from everyone's (relayed, oldest)
// estimates; and the consistency term rho = 1, which keeps a UAV near the track its neighbours
// predict of it, the one they will fly by until its new plan reaches them. A scenario that
// already asks for a centroid form other than the paper's, or a consistency weight, keeps its own.
#include "problems/scenario.hpp"

namespace etdmpc::mpc {

/// The consistency weight the compensation flies with, when the scenario sets none.
inline constexpr double kDelayConsistency = 1.0;

/// The scenario as its agents fly it: unchanged unless network.compensates_delay(); then the
/// paper's centroid term becomes the slot form and a zero consistency weight kDelayConsistency.
problems::Scenario delay_compensated(const problems::Scenario& scenario);

}  // namespace etdmpc::mpc
