#pragma once
// The safe-distance-based no-fly-zone penalty of Section III.B:
//   (28)  J~_i = J_i + mu * D(d_i, sigma_i) * cos(sigma_i) / d_i^2
//   (29)  D = 1 if d_i < d_safe and |sigma_i| < pi/2, else 0,
// where d_i is the distance from UAV i to the zone's centre and sigma_i the angle between its
// heading and the line of sight to the centre. We evaluate it at every prediction node
// (docs/design.md: summed over the horizon's sub-step nodes) and for every zone.
#include <cmath>
#include <numbers>

#include <Eigen/Core>

#include "problems/scenario.hpp"

namespace etdmpc::problems {

/// (29), literally.
inline double zone_switch(double d, double sigma, double d_safe) {
  return (d < d_safe && std::abs(sigma) < std::numbers::pi / 2) ? 1.0 : 0.0;
}

/// sigma in (-pi, pi]: the heading theta measured from the line of sight to the centre.
inline double line_of_sight_angle(const Eigen::Vector2d& p, double theta,
                                  const Eigen::Vector2d& center) {
  const Eigen::Vector2d los = center - p;
  return std::remainder(theta - std::atan2(los.y(), los.x()), 2 * std::numbers::pi);
}

/// One zone's penalty (28) at one point, without trigonometry: cos(sigma) is the heading unit
/// vector dotted with the unit line of sight, and |sigma| < pi/2 is cos(sigma) > 0, so the value
/// equals mu * zone_switch(d, sigma, d_safe) * cos(sigma) / d^2.
inline double zone_penalty(double px, double py, double cos_theta, double sin_theta,
                           const NoFlyZone& zone, double mu) {
  const double dx = zone.center.x() - px, dy = zone.center.y() - py;
  const double d2 = dx * dx + dy * dy;
  if (d2 >= zone.d_safe * zone.d_safe) return 0.0;
  const double d = std::sqrt(d2);
  const double cos_sigma = (cos_theta * dx + sin_theta * dy) / d;
  return cos_sigma > 0.0 ? mu * cos_sigma / d2 : 0.0;
}

/// One zone's penalty (28) at one point and its derivatives with respect to px, py and theta
/// where D is constant (the penalty jumps where D switches; there the one-sided value is given).
/// With (dx, dy) = centre - p, q = cos(theta) dx + sin(theta) dy and r = ||(dx, dy)||, the
/// active penalty is mu q / r^3, so
///   d/dpx = mu (-cos(theta) / r^3 + 3 q dx / r^5),  d/dpy = mu (-sin(theta) / r^3 + 3 q dy / r^5),
///   d/dtheta = mu (-sin(theta) dx + cos(theta) dy) / r^3.
struct PenaltyAndGradient {
  double value = 0.0, d_px = 0.0, d_py = 0.0, d_theta = 0.0;
};
inline PenaltyAndGradient zone_penalty_and_gradient(double px, double py, double cos_theta,
                                                    double sin_theta, const NoFlyZone& zone,
                                                    double mu) {
  const double dx = zone.center.x() - px, dy = zone.center.y() - py;
  const double d2 = dx * dx + dy * dy;
  if (d2 >= zone.d_safe * zone.d_safe) return {};
  const double d = std::sqrt(d2);
  const double q = cos_theta * dx + sin_theta * dy;
  if (q / d <= 0.0) return {};
  const double inv_r3 = 1.0 / (d2 * d), inv_r5 = inv_r3 / d2;
  return {mu * (q / d) / d2, mu * (-cos_theta * inv_r3 + 3.0 * q * dx * inv_r5),
          mu * (-sin_theta * inv_r3 + 3.0 * q * dy * inv_r5),
          mu * (-sin_theta * dx + cos_theta * dy) * inv_r3};
}

/// Distance from a point to a zone's edge (negative inside).
inline double zone_clearance(const Eigen::Vector2d& p, const NoFlyZone& zone) {
  return (p - zone.center).norm() - zone.radius;
}

}  // namespace etdmpc::problems
