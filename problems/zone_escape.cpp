#include "problems/zone_escape.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "problems/no_fly_zone.hpp"

namespace etdmpc::problems {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double least_clearance(const UnicycleState<double>& z, const std::vector<NoFlyZone>& zones) {
  double least = kInf;
  for (const NoFlyZone& zone : zones) {
    least = std::min(least, zone_clearance({z.px, z.py}, zone));
  }
  return least;
}

}  // namespace

UnicycleControl<double> escape_control(const UnicycleState<double>& z, TurnDirection direction,
                                       const UnicycleLimits& limits, double delta) {
  const double a = std::clamp((limits.v_min - z.v) / delta, -limits.a_max, 0.0);
  return {a, direction == TurnDirection::kLeft ? limits.omega_max : -limits.omega_max};
}

double period_clearance(UnicycleState<double>& z, const UnicycleControl<double>& u,
                        const std::vector<NoFlyZone>& zones, double delta, int substeps) {
  const double h = delta / substeps;
  double least = kInf;
  for (int j = 0; j < substeps; ++j) {
    z = propagate(z, u, h);
    least = std::min(least, least_clearance(z, zones));
  }
  return least;
}

double escape_reach(double v, const UnicycleLimits& limits) {
  const double slowing = std::max(0.0, v * v - limits.v_min * limits.v_min) / (2 * limits.a_max);
  return slowing + 2.0 * std::max(limits.v_min, 1e-9) / limits.omega_max + v * 1e-3;
}

double escape_lateral_extent(double v, const UnicycleLimits& limits, double delta, int substeps) {
  UnicycleState<double> z{0.0, 0.0, 0.0, v};
  double extent = 0.0;
  const double h = delta / substeps;
  const auto fly_period = [&] {
    const UnicycleControl<double> u = escape_control(z, TurnDirection::kLeft, limits, delta);
    for (int j = 0; j < substeps; ++j) {
      z = propagate(z, u, h);
      extent = std::max(extent, z.py);
    }
  };
  for (int periods = 0; z.v > limits.v_min + 1e-9 && periods < 100000; ++periods) fly_period();
  const int circle_periods =
      static_cast<int>(std::ceil(2.0 * std::numbers::pi / limits.omega_max / delta));
  for (int k = 0; k < circle_periods; ++k) fly_period();
  return extent;
}

double head_on_escape_distance(double radius, double v, const UnicycleLimits& limits, double delta,
                               int substeps) {
  const std::vector<NoFlyZone> zone{NoFlyZone{{0.0, 0.0}, radius, radius}};
  // Heading at the centre from (d, 0); one side is as good as the other.
  const auto escapes = [&](double d) {
    const UnicycleState<double> z{d, 0.0, std::numbers::pi, v};
    return escape_clearance(z, TurnDirection::kLeft, limits, zone, delta, substeps) >= 0.0;
  };
  double low = radius, high = radius + escape_reach(v, limits);
  if (!escapes(high)) return high;  // cannot happen: the escape never reaches past its reach
  while (high - low > 0.1) {
    const double mid = 0.5 * (low + high);
    (escapes(mid) ? high : low) = mid;
  }
  return high;
}

double required_safe_distance(double radius, const UnicycleLimits& limits, double horizon,
                              double delta, int substeps) {
  double needed = radius;
  for (int k = 0; k <= 8; ++k) {
    const double v = limits.v_min + (limits.v_max - limits.v_min) * k / 8.0;
    needed = std::max(needed, head_on_escape_distance(radius, v, limits, delta, substeps) -
                                  v * std::max(0.0, horizon - delta));
  }
  return needed;
}

double escape_clearance(const UnicycleState<double>& z0, TurnDirection direction,
                        const UnicycleLimits& limits, const std::vector<NoFlyZone>& zones,
                        double delta, int substeps) {
  // Only the zones the escape could reach.
  const double reach = escape_reach(z0.v, limits);
  std::vector<NoFlyZone> near;
  for (const NoFlyZone& zone : zones) {
    if (zone_clearance({z0.px, z0.py}, zone) <= reach) near.push_back(zone);
  }
  if (near.empty()) return least_clearance(z0, zones);
  UnicycleState<double> z = z0;
  double least = least_clearance(z, near);
  // Slow down while turning, then one full circle at the speed reached.
  int periods = 0;
  const int max_periods = 100000;  // a bound the loop never reaches for valid limits
  while (z.v > limits.v_min + 1e-9 && periods < max_periods) {
    least = std::min(least, period_clearance(z, escape_control(z, direction, limits, delta), near,
                                             delta, substeps));
    ++periods;
  }
  const double circle = 2.0 * std::numbers::pi / limits.omega_max;
  const int circle_periods = static_cast<int>(std::ceil(circle / delta));
  for (int k = 0; k < circle_periods; ++k) {
    least = std::min(least, period_clearance(z, escape_control(z, direction, limits, delta), near,
                                             delta, substeps));
  }
  return least;
}

}  // namespace etdmpc::problems
