#pragma once
// Zone safety on the plant. The FHOCP keeps UAVs out of the zones only as well as its penalty or
// constraints and its solver manage, and a solve that fails leaves the UAV flying its old plan.
// So before a UAV applies its control for the coming period, the closed loop asks: after that
// period, could it still escape every zone (problems/zone_escape.hpp), and does the period itself
// stay out? If not, it flies the escape turn instead (the better of the two directions), and the
// escape becomes the plan it holds, so that its neighbours know what it does. By induction an
// escapable UAV stays escapable, so no UAV that starts escapable ever enters a zone, whatever the
// controller, trigger, solver or zone model; `etdmpc validate` refuses starts that are not.
#include <optional>
#include <string>
#include <vector>

#include "mpc/plan.hpp"
#include "problems/scenario.hpp"
#include "problems/unicycle.hpp"
#include "problems/zone_escape.hpp"

namespace etdmpc::mpc {

struct AvoidanceDecision {
  problems::UnicycleControl<double> control;  ///< what to apply over the coming period
  bool avoiding = false;                      ///< the escape turn replaced the planned control
  problems::TurnDirection direction = problems::TurnDirection::kLeft;  ///< when avoiding
};

/// The control a UAV in state z may apply over the coming period instead of `planned` (already
/// clipped to the limits). Scenarios without zones, or with avoidance off, keep `planned`.
AvoidanceDecision supervise(const problems::Scenario& scenario,
                            const problems::UnicycleState<double>& z,
                            const problems::UnicycleControl<double>& planned);

/// The escape turn from z as a plan starting at t: its K controls, period by period.
Plan escape_plan(const problems::Scenario& scenario, const problems::UnicycleState<double>& z,
                 problems::TurnDirection direction, double t);

/// Whether a UAV in state z can escape every zone (the better turn keeps the scenario's margin),
/// and that turn's least clearance.
struct Escapability {
  bool escapable = true;
  double clearance = 0.0;  ///< m, of the better turn (+inf without zones in reach)
};
Escapability escapability(const problems::Scenario& scenario,
                          const problems::UnicycleState<double>& z);

/// A zone whose d_safe is below what the FHOCP alone needs (problems::required_safe_distance).
struct UnsafeZoneSetting {
  std::size_t zone = 0;  ///< index into scenario.zones
  double d_safe = 0.0;   ///< m, as given
  double needed = 0.0;   ///< m
  std::string reason;    ///< one line: what is wrong and the fixes
};
/// With the escape turn off, every zone whose d_safe is too small for the UAVs' dynamics, the
/// horizon and the update period; empty with the escape turn on (it keeps UAVs out whatever
/// d_safe is).
std::vector<UnsafeZoneSetting> unsafe_zone_settings(const problems::Scenario& scenario);

}  // namespace etdmpc::mpc
