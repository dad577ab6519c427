#pragma once
// The zone detour: where the local FHOCP's targets (an agent's slot, its neighbours' mean plus
// offsets) lie inside a zone's d_safe circle, they are moved across the path, out of it, before
// the cost is formed. Without it a zone on a slot's track leaves the tracking term pulling the
// UAV straight at the zone until the penalty (28) or the escape turn stops it at the circle; with
// it the target itself goes round, early enough to be flown.
//
// In the frame of a zone at centre c and the path's direction d at the node (n its left normal),
// a target g has along-track s = (g - c).d and across-track a = (g - c).n. If its line of travel
// crosses the d_safe circle (|a| < b = d_safe) it goes round on the side it lies (the left on a
// tie, |a| below 1 m, so that a zone exactly on a track is always passed the same way): moved
// across by
//   push(s) = h                                       for |s| <= w = sqrt(b^2 - a^2),
//           = h (1 + cos(pi (|s| - w) / L)) / 2        for w < |s| < w + L,   0 beyond,
// h = b - |a| the way to the circle's side (b + |a| for a tie just right of the line), so the moved
// target runs along the tangent lane at b while its line is inside the circle, reached and left on
// a half-cosine ramp of length L. The ramp's largest curvature is h pi^2 / (2 L^2); L = pi sqrt(h
// rho / 2) makes it 1 / rho, with rho = v / omega_max the turn radius at the path's speed v, so the
// moved target is one a UAV can follow. A line that only grazes the circle is moved little and
// briefly (h, w and L all go to zero as |a| -> b). Where the moved line on that side would run
// through another zone's d_safe circle and the other side's would not (two zones close together
// across the path), the target goes round the other side. Zones are taken in order, and a
// target that a later zone's ramp has put back inside an earlier zone's circle is then moved
// radially onto that circle, so that with circles that do not overlap (the generator keeps them
// 2 d_safe apart) no target is left inside any.
#include <vector>

#include <Eigen/Core>

#include "problems/scenario.hpp"

namespace etdmpc::problems {

/// The ramp's profile above: 1 for |s| <= w, the half-cosine down to 0 over L beyond.
double detour_bump(double along, double half_length, double ramp);

/// The ramp length L for a push of `height` and turn radius rho.
double detour_ramp(double height, double turn_radius);

/// The target g moved out of zones[z] (the others deciding the side only) for a path of unit
/// direction `direction` and turn radius rho.
Eigen::Vector2d detoured(const Eigen::Vector2d& target, const std::vector<NoFlyZone>& zones,
                         std::size_t z, const Eigen::Vector2d& direction, double turn_radius);

/// The target moved radially onto the zone's d_safe circle if it lies inside (at the centre: to
/// the path's left).
Eigen::Vector2d out_of_circle(const Eigen::Vector2d& target, const NoFlyZone& zone,
                              const Eigen::Vector2d& direction);

/// Every node's target moved out of every zone, in place. The path's direction and speed at a
/// node come from the reference nodes (spacing `node_step` seconds); a node where the reference
/// stands still (no direction) is left alone.
void detour_targets(std::vector<Eigen::Vector2d>& targets,
                    const std::vector<Eigen::Vector2d>& reference, double node_step,
                    const std::vector<NoFlyZone>& zones, double omega_max);

}  // namespace etdmpc::problems
