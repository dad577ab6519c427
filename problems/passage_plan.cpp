#include "problems/passage_plan.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

#include "problems/scenario.hpp"
#include "problems/zone_detour.hpp"

namespace etdmpc::problems {
namespace {

constexpr double kPi = std::numbers::pi;
/// Slots closer than this to the centre's across-track line are taken as on it (they go left).
constexpr double kSideTie = 1.0;  // m

/// The reference's speed at t (central difference over one update period; the reference may
/// be a polyline whose speed changes at its waypoints).
double reference_speed(const ReferenceTrajectory& reference, double t, double step) {
  return (reference.position(t + step / 2) - reference.position(t - step / 2)).norm() / step;
}

/// The time in [0, duration] at which the reference is nearest `center`: the best of a scan at
/// `step`, refined by golden-section search on the interval around it (the distance is smooth
/// and unimodal there for a reference that is straight or turns slowly within one step).
double closest_time(const ReferenceTrajectory& reference, const Eigen::Vector2d& center,
                    double duration, double step) {
  const auto distance = [&](double t) { return (reference.position(t) - center).squaredNorm(); };
  double best = 0.0, best_distance = distance(0.0);
  const int samples = static_cast<int>(std::ceil(duration / step));
  for (int n = 1; n <= samples; ++n) {
    const double t = std::min(duration, n * step);
    if (const double d = distance(t); d < best_distance) best = t, best_distance = d;
  }
  double lo = std::max(0.0, best - step), hi = std::min(duration, best + step);
  const double ratio = (std::sqrt(5.0) - 1.0) / 2.0;
  for (int k = 0; k < 60 && hi - lo > 1e-9; ++k) {
    const double a = hi - ratio * (hi - lo), b = lo + ratio * (hi - lo);
    if (distance(a) <= distance(b)) {
      hi = b;
    } else {
      lo = a;
    }
  }
  const double refined = (lo + hi) / 2;
  return distance(refined) < best_distance ? refined : best;
}

/// L: the shortest half-cosine ramp of height H that a slot at speed v can follow within the
/// limits less their margin (the header's three bounds), or NaN when v leaves no airspeed for a
/// sideways move.
double ramp_length(double height, double v, const UnicycleLimits& limits, double margin) {
  if (height <= 0.0) return 0.0;
  const double keep = 1.0 - margin;
  const double r = keep * limits.v_max / v;
  if (r <= 1.0) return std::numeric_limits<double>::quiet_NaN();
  const double turn = kPi * std::sqrt(height * v / (2.0 * keep * limits.omega_max));
  const double airspeed = kPi * height / (2.0 * std::sqrt(r * r - 1.0));
  const double speed_change =
      std::cbrt(kPi * kPi * kPi * height * height * v * v / (4.0 * keep * limits.a_max));
  return std::max({turn, airspeed, speed_change});
}

/// The flight time at which the reference's progress through `p` first reaches `target` m (a
/// scan at `step`: the reference moves forward), or the closest end of [0, duration].
double time_at_progress(const ReferenceTrajectory& reference, const ZonePassage& p,
                        double target, double duration, double step) {
  if (p.progress(reference.position(0.0)) >= target) return 0.0;
  const int samples = static_cast<int>(std::ceil(duration / step));
  for (int n = 1; n <= samples; ++n) {
    const double t = std::min(duration, n * step);
    if (p.progress(reference.position(t)) >= target) return t;
  }
  return duration;
}

}  // namespace

double ZonePassage::profile(double s) const {
  const double middle = (hold_begin + hold_end) / 2.0;
  return detour_bump(s - middle, (hold_end - hold_begin) / 2.0, ramp);
}

PassagePlan::PassagePlan(const Scenario& scenario, const PassagePlanSettings& settings)
    : settings_(settings), agents_(scenario.num_agents()) {
  least_planned_clearance_ = std::numeric_limits<double>::infinity();
  window_pad_ = scenario.timing.substep();
  if (!settings_.enabled || scenario.zones.empty()) return;
  const ReferenceTrajectory& reference = scenario.reference;
  const double duration = scenario.timing.duration;
  const double scan = scenario.timing.update_period;
  const double step = scenario.timing.substep();
  // Zones in the order the reference passes them; each sees the slots where the passages
  // before it already move them, so that lanes of neighbouring zones compose.
  std::vector<std::pair<double, std::size_t>> order;
  for (std::size_t z = 0; z < scenario.zones.size(); ++z) {
    order.emplace_back(closest_time(reference, scenario.zones[z].center, duration, scan), z);
  }
  std::stable_sort(order.begin(), order.end());
  for (const auto& [closest, z] : order) {
    const NoFlyZone& zone = scenario.zones[z];
    ZonePassage p;
    p.zone = static_cast<int>(z);
    p.center = zone.center;
    p.lane_radius = zone.d_safe + settings_.margin;
    p.closest_time = closest;
    const double heading = reference.heading(p.closest_time);
    p.along = {std::cos(heading), std::sin(heading)};
    p.across = {-p.along.y(), p.along.x()};
    p.speed = reference_speed(reference, p.closest_time, scan);
    const double b = p.lane_radius;
    // Each slot's along-track offset at the closest approach; the push is held while any slot
    // is alongside the circle (slot along-track S + l_i within +-b).
    std::vector<double> along(agents_);
    for (int i = 0; i < agents_; ++i) {
      along[i] = scenario.offset_at(scenario.slots[i], p.closest_time).dot(p.along);
    }
    const auto [front, back] = std::minmax_element(along.begin(), along.end());
    p.hold_begin = -b - *back;
    p.hold_end = b - *front;
    // Each slot's across-track place relative to the centre, a_i - a_c, as the earlier passages
    // leave it: at the closest approach (which decides its side) and its least and largest
    // over the hold (which decide the push).
    const auto across_at = [&](int i, double t) {
      const Eigen::Vector2d ref = reference.position(t);
      const Eigen::Vector2d slot = ref + scenario.offset_at(scenario.slots[i], t) + displacement(i, t, ref);
      return (slot - zone.center).dot(p.across);
    };
    const double hold_from = time_at_progress(reference, p, p.hold_begin, duration, step);
    const double hold_to = time_at_progress(reference, p, p.hold_end, duration, step);
    std::vector<double> across(agents_), lowest(agents_), highest(agents_);
    bool meets = false;
    for (int i = 0; i < agents_; ++i) {
      across[i] = across_at(i, p.closest_time);
      lowest[i] = highest[i] = across[i];
      for (double t = hold_from; t <= hold_to; t += step) {
        const double a = across_at(i, t);
        lowest[i] = std::min(lowest[i], a);
        highest[i] = std::max(highest[i], a);
      }
      meets = meets || (highest[i] > -b && lowest[i] < b);
    }
    if (!meets) continue;  // the swept corridor passes the circle: nothing to plan
    // Split: each side clears its innermost slot; shift: everyone on the nearer side.
    double least_left = std::numeric_limits<double>::infinity();
    double least_right = std::numeric_limits<double>::infinity();
    double least_all_left = std::numeric_limits<double>::infinity();   // min (a_i - a_c)
    double least_all_right = std::numeric_limits<double>::infinity();  // min (a_c - a_i)
    std::vector<int> split_side(agents_);
    for (int i = 0; i < agents_; ++i) {
      split_side[i] = across[i] > -kSideTie ? +1 : -1;
      if (split_side[i] > 0) {
        least_left = std::min(least_left, lowest[i]);
      } else {
        least_right = std::min(least_right, -highest[i]);
      }
      least_all_left = std::min(least_all_left, lowest[i]);
      least_all_right = std::min(least_all_right, -highest[i]);
    }
    const auto push = [b](double least) {
      return std::isfinite(least) ? std::max(0.0, b - least) : 0.0;
    };
    const double split_left = push(least_left), split_right = push(least_right);
    const double shift_left = push(least_all_left), shift_right = push(least_all_right);
    const double split_most = std::max(split_left, split_right);
    if (std::min(shift_left, shift_right) <= split_most) {
      p.split = false;
      const int side = shift_left <= shift_right ? +1 : -1;
      p.sides.assign(agents_, side);
      (side > 0 ? p.push_left : p.push_right) = std::min(shift_left, shift_right);
    } else {
      p.split = true;
      p.sides = split_side;
      p.push_left = split_left;
      p.push_right = split_right;
    }
    // Each slot's own push, inner slots first on each side: what it needs to clear b, and at
    // least what keeps the gap to the slot inside it at half its width or more (so a slot far
    // out moves only as far as its inner neighbour makes it; a slot on a tie, the same push).
    p.pushes.assign(agents_, 0.0);
    for (int side : {+1, -1}) {
      std::vector<int> members;
      for (int i = 0; i < agents_; ++i) {
        if (p.sides[i] == side) members.push_back(i);
      }
      std::stable_sort(members.begin(), members.end(),
                       [&](int u, int v) { return side * across[u] < side * across[v]; });
      double inner_push = 0.0, inner_across = 0.0;
      for (std::size_t k = 0; k < members.size(); ++k) {
        const int i = members[k];
        const double worst = side > 0 ? lowest[i] : -highest[i];  // least clearance side * (a - a_c)
        double need = std::max(0.0, b - worst);
        if (k > 0) need = std::max(need, inner_push - side * (across[i] - inner_across) / 2.0);
        p.pushes[i] = side * need;
        inner_push = need;
        inner_across = across[i];
      }
    }
    p.ramp = ramp_length(std::max(p.push_left, p.push_right), p.speed, scenario.limits,
                         settings_.limit_margin);
    if (!std::isfinite(p.ramp)) {
      std::ostringstream w;
      w << "zones[" << z << "]: the reference flies at " << p.speed
        << " m/s, which leaves no airspeed below v_max less the plan's limit margin to move "
           "sideways; no passage is planned round this zone";
      warnings_.push_back(w.str());
      continue;
    }
    p.entry_time = time_at_progress(reference, p, p.hold_begin - p.ramp, duration, step);
    p.exit_time = time_at_progress(reference, p, p.hold_end + p.ramp, duration, step);
    for (int i = 0; i < agents_; ++i) p.mean_push += p.pushes[i];
    p.mean_push /= agents_;
    passages_.push_back(std::move(p));
  }
  // Where the composed plan still leaves a slot inside a d_safe circle.
  const int samples = static_cast<int>(std::floor(duration / step));
  std::vector<double> worst(scenario.zones.size(), std::numeric_limits<double>::infinity());
  std::vector<int> worst_slot(scenario.zones.size(), 0);
  for (int n = 0; n <= samples; ++n) {
    const double t = n * step;
    const Eigen::Vector2d ref = reference.position(t);
    for (int i = 0; i < agents_; ++i) {
      const Eigen::Vector2d planned =
          ref + scenario.offset_at(scenario.slots[i], t) + displacement(i, t, ref);
      for (std::size_t z = 0; z < scenario.zones.size(); ++z) {
        const double clearance = (planned - scenario.zones[z].center).norm() - scenario.zones[z].d_safe;
        if (clearance < worst[z]) worst[z] = clearance, worst_slot[z] = i;
      }
    }
  }
  for (std::size_t z = 0; z < scenario.zones.size(); ++z) {
    least_planned_clearance_ = std::min(least_planned_clearance_, worst[z]);
    if (worst[z] < 0.0) {
      std::ostringstream w;
      w << "zones[" << z << "]: the passage plan leaves UAV " << scenario.agents[worst_slot[z]].id
        << "'s slot " << -worst[z]
        << " m inside d_safe (the zones leave no lane for the formation between them); the "
           "penalty and the escape turn must keep it out";
      warnings_.push_back(w.str());
    }
  }
}

double PassagePlan::fraction(const ZonePassage& p, double t,
                             const Eigen::Vector2d& reference_position) const {
  if (t < p.entry_time - window_pad_ || t > p.exit_time + window_pad_) return 0.0;
  return p.profile(p.progress(reference_position));
}

Eigen::Vector2d PassagePlan::displacement(int agent, double t,
                                          const Eigen::Vector2d& reference_position) const {
  Eigen::Vector2d d = Eigen::Vector2d::Zero();
  for (const ZonePassage& p : passages_) {
    const double f = fraction(p, t, reference_position);
    if (f != 0.0) d += (p.pushes[agent] * f) * p.across;
  }
  return d;
}

bool PassagePlan::active(double t, const Eigen::Vector2d& reference_position) const {
  for (const ZonePassage& p : passages_) {
    if (fraction(p, t, reference_position) != 0.0) return true;
  }
  return false;
}

Eigen::Vector2d PassagePlan::mean_displacement(double t,
                                               const Eigen::Vector2d& reference_position) const {
  Eigen::Vector2d d = Eigen::Vector2d::Zero();
  for (const ZonePassage& p : passages_) {
    const double f = fraction(p, t, reference_position);
    if (f != 0.0) d += (p.mean_push * f) * p.across;
  }
  return d;
}

}  // namespace etdmpc::problems
