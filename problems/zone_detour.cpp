#include "problems/zone_detour.hpp"

#include <cmath>
#include <numbers>

namespace etdmpc::problems {
namespace {

constexpr double kTieAcross = 1.0;  ///< m: |a| below this is on the path's line, passed left
constexpr int kPathSamples = 32;    ///< points of a moved lane checked against the other zones

}  // namespace

double detour_bump(double along, double half_length, double ramp) {
  const double s = std::abs(along);
  if (s <= half_length) return 1.0;
  if (s >= half_length + ramp) return 0.0;
  return (1.0 + std::cos(std::numbers::pi * (s - half_length) / ramp)) / 2.0;
}

double detour_ramp(double height, double turn_radius) {
  return std::numbers::pi * std::sqrt(height * turn_radius / 2.0);
}

namespace {

/// The push of a target at (along, across) from `zone` towards side +-1, and the length of the
/// stretch it covers each side of the zone's centre (w + L).
struct Push {
  double height = 0.0, half_length = 0.0, ramp = 0.0;
  double at(double along) const { return height * detour_bump(along, half_length, ramp); }
};
Push push_towards(double across, double side, double b, double turn_radius) {
  const double height = b - side * across;
  return {height, std::sqrt(b * b - across * across), detour_ramp(height, turn_radius)};
}

/// Whether moving the target's line towards `side` round zones[z] puts a point of its lane (the
/// stretch |s| <= w at the full push) into another zone's d_safe circle that the line itself
/// passes outside (checked at kPathSamples + 1 points). The ramps are not checked: where one
/// meets another zone, that zone's own detour moves it on.
bool side_blocked(const Eigen::Vector2d& target, const std::vector<NoFlyZone>& zones, std::size_t z,
                  const Eigen::Vector2d& direction, double turn_radius, double side) {
  const Eigen::Vector2d normal(-direction.y(), direction.x());
  const NoFlyZone& zone = zones[z];
  const double across = (target - zone.center).dot(normal);
  const Push push = push_towards(across, side, zone.d_safe, turn_radius);
  for (int k = 0; k <= kPathSamples; ++k) {
    const double along = push.half_length * (2.0 * k / kPathSamples - 1.0);
    const Eigen::Vector2d on_line = zone.center + along * direction + across * normal;
    const Eigen::Vector2d moved = on_line + side * push.at(along) * normal;
    for (std::size_t other = 0; other < zones.size(); ++other) {
      const NoFlyZone& o = zones[other];
      if (other != z && (moved - o.center).norm() < o.d_safe &&
          (on_line - o.center).norm() >= o.d_safe) {
        return true;
      }
    }
  }
  return false;
}

}  // namespace

Eigen::Vector2d out_of_circle(const Eigen::Vector2d& target, const NoFlyZone& zone,
                              const Eigen::Vector2d& direction) {
  const Eigen::Vector2d r = target - zone.center;
  const double distance = r.norm();
  if (distance >= zone.d_safe) return target;
  const Eigen::Vector2d outwards = distance > 0.0 ? Eigen::Vector2d(r / distance)
                                                  : Eigen::Vector2d(-direction.y(), direction.x());
  return zone.center + zone.d_safe * outwards;
}

Eigen::Vector2d detoured(const Eigen::Vector2d& target, const std::vector<NoFlyZone>& zones,
                         std::size_t z, const Eigen::Vector2d& direction, double turn_radius) {
  const Eigen::Vector2d normal(-direction.y(), direction.x());
  const NoFlyZone& zone = zones[z];
  const Eigen::Vector2d r = target - zone.center;
  const double along = r.dot(direction), across = r.dot(normal);
  const double b = zone.d_safe;
  if (std::abs(across) >= b) return target;  // its line misses the circle
  double side = across <= -kTieAcross ? -1.0 : 1.0;
  if (side_blocked(target, zones, z, direction, turn_radius, side) &&
      !side_blocked(target, zones, z, direction, turn_radius, -side)) {
    side = -side;
  }
  return target + side * push_towards(across, side, b, turn_radius).at(along) * normal;
}

void detour_targets(std::vector<Eigen::Vector2d>& targets,
                    const std::vector<Eigen::Vector2d>& reference, double node_step,
                    const std::vector<NoFlyZone>& zones, double omega_max) {
  const std::size_t nodes = targets.size();
  if (zones.empty() || nodes < 2 || reference.size() != nodes) return;
  for (std::size_t k = 0; k < nodes; ++k) {
    // The path's velocity at the node: forward difference, backward at the last node.
    const Eigen::Vector2d step =
        k + 1 < nodes ? reference[k + 1] - reference[k] : reference[k] - reference[k - 1];
    const double length = step.norm();
    if (!(length > 0.0)) continue;
    const Eigen::Vector2d direction = step / length;
    const double turn_radius = length / node_step / omega_max;
    for (std::size_t z = 0; z < zones.size(); ++z) {
      targets[k] = detoured(targets[k], zones, z, direction, turn_radius);
    }
    // A later zone's ramp can lift a target back into an earlier zone's circle (two zones
    // diagonally across the path): put it on that circle, radially. Circles that do not overlap
    // then leave every target outside all of them.
    for (const NoFlyZone& zone : zones) targets[k] = out_of_circle(targets[k], zone, direction);
  }
}

}  // namespace etdmpc::problems
