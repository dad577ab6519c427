#pragma once
// The point nearest the origin in an intersection of half-planes {d : n_k . d >= w_k} of the
// plane: the smallest displacement that keeps every bound a slot's passages put on it, when the
// bounds come from zones whose frames differ (on a turn, each zone pushes across its own
// direction, and no one direction meets them all).
#include <optional>
#include <vector>

#include <Eigen/Core>

namespace etdmpc::problems {

/// n . d >= w.
struct HalfPlane {
  Eigen::Vector2d normal{0.0, 1.0};
  double offset = 0.0;
};

/// The d of least norm with normal_k . d >= offset_k - tolerance_k for every k, tolerance_k =
/// 1e-9 (1 + |offset_k|); nothing when the half-planes share no point. The minimiser of a
/// strictly convex norm over a polygon lies where at most two of its constraints are active, so
/// it is the nearest of the feasible candidates among the origin, the projections of the origin
/// onto each boundary line and the intersections of every two of them (O(K^3) for K
/// half-planes; passages give a few). Normals need not be unit; zero normals are ignored when
/// their offset is <= 0 and make the set empty otherwise.
std::optional<Eigen::Vector2d> nearest_in_half_planes(const std::vector<HalfPlane>& planes);

}  // namespace etdmpc::problems
