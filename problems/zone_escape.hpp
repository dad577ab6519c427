#pragma once
// The escape manoeuvre from no-fly zones: the hardest turn one way, slowing to v_min on the way,
// held until a full circle at v_min has been flown. It is the loiter a fixed-wing UAV can always
// fall back on: once on its v_min circle the path repeats, so if neither the turn nor the circle
// comes near a zone, the UAV is safe forever from that state. A state from which one of the two
// turns keeps out of every zone is *escapable*. Controls are constant over each update period,
// as the plant applies them: a = max(-a_max, (v_min - v) / delta), omega = +-omega_max. Flying the
// escape for one period and escaping again from there is the same path (the manoeuvre is
// consistent), which is what lets mpc/avoidance.hpp keep an escapable UAV escapable for ever.
#include <vector>

#include <Eigen/Core>

#include "problems/scenario.hpp"
#include "problems/unicycle.hpp"

namespace etdmpc::problems {

enum class TurnDirection { kLeft, kRight };  ///< omega = +omega_max / -omega_max

/// The escape's control for one period from state z.
UnicycleControl<double> escape_control(const UnicycleState<double>& z, TurnDirection direction,
                                       const UnicycleLimits& limits, double delta);

/// The least clearance (distance to a zone's edge, negative inside) along the escape from z,
/// sampled at every sub-step (delta / substeps) until a full circle at v_min is done; +inf
/// without zones, and zones too far to be reached by the escape are skipped.
double escape_clearance(const UnicycleState<double>& z, TurnDirection direction,
                        const UnicycleLimits& limits, const std::vector<NoFlyZone>& zones,
                        double delta, int substeps);

/// The least clearance along one period flown under control u from z (sub-steps, the end
/// included); z is advanced to the period's end.
double period_clearance(UnicycleState<double>& z, const UnicycleControl<double>& u,
                        const std::vector<NoFlyZone>& zones, double delta, int substeps);

/// The least distance from a zone's centre at which a UAV at airspeed v heading straight at it
/// can still escape it (its escape turn keeps clearance >= 0), by bisection to 0.1 m.
double head_on_escape_distance(double radius, double v, const UnicycleLimits& limits, double delta,
                               int substeps);

/// The d_safe a zone of this radius needs for the FHOCP alone (no escape turn) to have a chance
/// of keeping a UAV out: the zone's penalty or constraint is seen once a predicted node comes
/// within d_safe, i.e. at d_safe + v Tp from the centre for a UAV heading at it, and acted on
/// at the next update, d_safe + v (Tp - delta); from there the UAV must still be able to turn
/// away (head_on_escape_distance). The maximum over airspeeds in [v_min, v_max] (9 values) of
/// head_on_escape_distance(v) - v (Tp - delta), and at least the radius. Necessary, not
/// sufficient: whether the solver does turn depends on the penalty's weight and the solver.
double required_safe_distance(double radius, const UnicycleLimits& limits, double horizon,
                              double delta, int substeps);

/// How far (m) the escape turn from airspeed v reaches to the side it turns to, measured across
/// the heading it starts on (the slowing turn and its v_min circle, sampled every sub-step): a
/// lane between two zones narrower than this, edge to edge, leaves the UAV in it no escape.
double escape_lateral_extent(double v, const UnicycleLimits& limits, double delta, int substeps);

/// How far (m) from its start any point of the escape can be: the slowing turn's path length
/// plus the v_min circle's diameter. Zones whose edge is farther than this do not matter.
double escape_reach(double v, const UnicycleLimits& limits);

}  // namespace etdmpc::problems
