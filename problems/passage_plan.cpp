#include "problems/passage_plan.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <numbers>
#include <optional>
#include <sstream>
#include <tuple>

#include "problems/nearest_in_half_planes.hpp"
#include "problems/scenario.hpp"
#include "problems/separation.hpp"
#include "problems/zone_cluster.hpp"
#include "problems/zone_escape.hpp"

namespace etdmpc::problems {
namespace {

constexpr double kPi = std::numbers::pi;
/// Slots closer than this to the centre's across-track line are taken as on it (they go left).
constexpr double kSideTie = 1.0;  // m
/// Planned slots closer than half the plain distance by less than this fraction of it are not
/// warned about.
constexpr double kHalfGapTolerance = 0.005;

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

/// How the path turns under a passage's push while the passage is flown: `sine`, the largest
/// |e . tau(t)| (e the push's direction, the zone's `across`; tau(t) the path's direction: the
/// sine of the angle the path has turned from the zone's frame), and `rate`, the path's fastest
/// turn rate, rad/s. Both are zero on a straight path.
struct PathTurn {
  double sine = 0.0;
  double rate = 0.0;
  /// The fastest and slowest plain slot meanwhile, as a share of the reference's speed: slots of
  /// a formation that turns with the path fly faster on the outside of a turn, slower inside.
  double fastest = 1.0;
  double slowest = 1.0;
};

PathTurn worse(const PathTurn& a, const PathTurn& b) {
  return {std::max(a.sine, b.sine), std::max(a.rate, b.rate), std::max(a.fastest, b.fastest),
          std::min(a.slowest, b.slowest)};
}

/// L: the shortest half-cosine ramp of height H that a slot at speed v can follow within the
/// limits less their margin (the header's three bounds), or NaN when v leaves no airspeed for a
/// sideways move. Where the path turns under the push (`turn`), the push has a part along the
/// path and the path's own turn adds to the ramp's: with the push x(l) = H (1 - cos(pi l / L)) / 2
/// along e, its slope s_f = s sin(pi f) and curvature k_f = k cos(pi f) at the ramp's phase f
/// (s, k as in the header), phi the angle between e and the path's normal and omega the path's
/// turn rate, the slot's velocity V = v tau + x' e gives exactly
///   |V|^2 / v^2 = 1 + s_f^2 + 2 s_f sin(phi),
///   turn rate    (V x V') / |V|^2 = (v k_f cos(phi) + omega (1 + s_f sin(phi))) v^2 / |V|^2,
///   speed change (V . V') / |V|   = (v^2 k_f (sin(phi) + s_f) + v omega s_f cos(phi)) v / |V|,
/// each kept within (1 - m) of its limit (and |V| >= v_min / (1 - m)) at 33 phases of the ramp,
/// both ramp senses, sin(phi) in {0, +-sigma / 2, +-sigma} (sigma = turn.sine) and a turn of
/// -omega, 0 or omega (omega = turn.rate); the least such L is found by bisection. On a straight
/// path (sigma = omega = 0) these are the header's closed forms, which are used then.
double ramp_length_at(double height, double v, const UnicycleLimits& limits, double margin,
                      const PathTurn& turn) {
  if (height <= 0.0) return 0.0;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double keep = 1.0 - margin;
  const double r = keep * limits.v_max / v;
  if (r <= 1.0) return nan;
  const double turn_bound = kPi * std::sqrt(height * v / (2.0 * keep * limits.omega_max));
  const double airspeed = kPi * height / (2.0 * std::sqrt(r * r - 1.0));
  const double speed_change =
      std::cbrt(kPi * kPi * kPi * height * height * v * v / (4.0 * keep * limits.a_max));
  const double straight = std::max({turn_bound, airspeed, speed_change});
  if (turn.sine == 0.0 && turn.rate == 0.0) return straight;
  const double sigma = std::min(turn.sine, 1.0), omega = turn.rate;
  // A ramp as long as one likes still needs the path's own turn and speed within the limits.
  if (omega >= keep * limits.omega_max || keep * v < limits.v_min) return nan;
  const double fastest = keep * limits.v_max, slowest = limits.v_min / keep;
  // The ramp's phases, and the angles and turns to check at (each value once).
  constexpr int kPhases = 32;
  static const auto phases = [] {
    std::array<std::pair<double, double>, kPhases + 1> out{};  // sin(pi f), cos(pi f)
    for (int n = 0; n <= kPhases; ++n) {
      const double f = static_cast<double>(n) / kPhases;
      out[static_cast<std::size_t>(n)] = {std::sin(kPi * f), std::cos(kPi * f)};
    }
    return out;
  }();
  std::vector<double> sines = {0.0}, turns = {0.0};
  if (sigma > 0.0) sines = {-sigma, -0.5 * sigma, 0.0, 0.5 * sigma, sigma};
  if (omega > 0.0) turns = {-omega, 0.0, omega};
  const auto fits = [&](double length) {
    const double s = kPi * height / (2.0 * length);
    const double k = kPi * kPi * height / (2.0 * length * length);
    for (const auto& [sin_f, cos_f] : phases) {
      for (const double sense : {1.0, -1.0}) {
        const double slope = sense * s * sin_f;
        const double curvature = sense * k * cos_f;
        for (const double sin_phi : sines) {
          const double cos_phi = std::sqrt(1.0 - sin_phi * sin_phi);
          const double speed2 = 1.0 + slope * slope + 2.0 * slope * sin_phi;  // (|V| / v)^2
          if (v * v * speed2 > fastest * fastest || v * v * speed2 < slowest * slowest) {
            return false;
          }
          for (const double w : turns) {
            const double rate = (v * curvature * cos_phi + w * (1.0 + slope * sin_phi)) / speed2;
            const double change =
                (v * v * curvature * (sin_phi + slope) + v * w * slope * cos_phi) /
                std::sqrt(speed2);
            if (std::abs(rate) > keep * limits.omega_max ||
                std::abs(change) > keep * limits.a_max) {
              return false;
            }
          }
        }
      }
    }
    return true;
  };
  double lo = straight, hi = straight;
  for (int doubling = 0; !fits(hi); ++doubling) {
    if (doubling == 40) return nan;
    lo = hi;
    hi *= 2.0;
  }
  while (hi - lo > 1e-9 * hi) {
    const double mid = (lo + hi) / 2.0;
    (fits(mid) ? hi : lo) = mid;
  }
  return hi;
}

/// The ramp (m, along the reference at its speed v) that every slot of the passage can follow:
/// ramp_length_at for the reference's speed, and, where slots fly faster or slower than the
/// reference (`turn.fastest`, `turn.slowest`), for theirs too, each as the time it takes.
double ramp_length(double height, double v, const UnicycleLimits& limits, double margin,
                   const PathTurn& turn = {}) {
  const double at_v = ramp_length_at(height, v, limits, margin, turn);
  if (turn.fastest == 1.0 && turn.slowest == 1.0) return at_v;
  double time = at_v / v;
  for (const double share : {turn.fastest, turn.slowest}) {
    const double speed = v * share;
    const double slot_time = ramp_length_at(height, speed, limits, margin, turn) / speed;
    if (!(slot_time <= time)) time = slot_time;  // NaN (no ramp fits) is kept
  }
  return time * v;
}

/// The flight time in [0, duration] at which the reference's progress through `p` reaches
/// `target` m, searched from `start` (the closest approach, where the progress is about 0)
/// outwards in steps of `step`, then by bisection to 1e-9 s (the reference moves forward there),
/// or the end of [0, duration] it runs into. The work is the distance to the target, not the
/// flight's length.
double time_at_progress(const ReferenceTrajectory& reference, const ZonePassage& p,
                        double target, double start, double duration, double step) {
  const auto reached = [&](double t) { return p.progress(reference.position(t)) >= target; };
  double lo = start, hi = start;
  if (reached(start)) {  // the target lies before: step back until it is not reached
    while (true) {
      if (lo <= 0.0) return 0.0;
      lo = std::max(0.0, hi - step);
      if (!reached(lo)) break;
      hi = lo;
    }
  } else {
    while (true) {
      if (hi >= duration) return duration;
      hi = std::min(duration, lo + step);
      if (reached(hi)) break;
      lo = hi;
    }
  }
  while (hi - lo > 1e-9) {
    const double mid = (lo + hi) / 2.0;
    (reached(mid) ? hi : lo) = mid;
  }
  return hi;
}

/// Two zones' edge-to-edge gap, and what a lane between them needs for a UAV on it to make its
/// escape turn (`escape_width`: the turn's lateral reach and the escape margins) from a lane
/// b - R off the nearer edge (b = d_safe + the plan's margin).
struct ZoneGap {
  double gap = 0.0;
  double needed = 0.0;
};
ZoneGap zone_gap(const NoFlyZone& a, const NoFlyZone& b, double margin, double escape_width) {
  const double gap = (b.center - a.center).norm() - b.radius - a.radius;
  const double lane = std::min(a.d_safe + margin - a.radius, b.d_safe + margin - b.radius);
  return {gap, escape_width + lane};
}

/// A bound on one slot's displacement d while it is alongside one zone, from `from` to `to`
/// (s): d.direction >= value (sense +1: the slot passes on the zone's left) or <= value (sense
/// -1). A hard bound keeps the slot itself b from the centre; a soft one keeps half its gap to
/// the slot inside it on the same side.
struct SlotBound {
  double from = 0.0;
  double to = 0.0;
  Eigen::Vector2d direction{0.0, 1.0};  ///< the zone's `across`
  double value = 0.0;                   ///< m
  int sense = +1;
  bool hard = true;
  double speed = 0.0;  ///< the reference's speed there, m/s
  double ramp_in = 0.0;   ///< s: the passage's entry ramp, the same for all its slots (so gaps
                          ///< hold)
  double ramp_out = 0.0;  ///< s: its exit ramp (longer where the path turns meanwhile)
  int passage = 0;        ///< index into passages_
  PathTurn turn;          ///< how the path turns under the passage's push
};

/// What one slot does while it is alongside one or more zones at a time: moved by `push` from
/// `from` to `to`.
struct SlotHold {
  double from = 0.0;
  double to = 0.0;
  Eigen::Vector2d push{0.0, 0.0};
  double speed = 0.0;
  double ramp_in = 0.0;
  double ramp_out = 0.0;
  int passage = 0;       ///< the passage of its first bound (the one it starts with)
  int exit_passage = 0;  ///< the passage of the bound it ends with
  PathTurn turn;         ///< the worst of its bounds'
};

double half_cosine(double fraction) { return (1.0 - std::cos(kPi * fraction)) / 2.0; }

/// The displacement (along `direction`) nearest zero that meets bounds[k .. end), or all the
/// hard ones where the soft ones cannot be met too, or half way between the hard ones where not
/// even those can (two zones that want the slot on opposite sides at once: the clearance check
/// says what that leaves); `all_met` says whether every bound, soft ones included, was met.
struct GroupPush {
  double x = 0.0;
  bool all_met = true;
};
GroupPush group_push(const std::vector<SlotBound>& bounds, std::size_t k, std::size_t end,
                     const Eigen::Vector2d& direction) {
  const double inf = std::numeric_limits<double>::infinity();
  double hard_low = -inf, hard_high = inf, soft_low = -inf, soft_high = inf;
  for (std::size_t j = k; j < end; ++j) {
    const SlotBound& bound = bounds[j];
    const double c = bound.direction.dot(direction);
    if (c < 0.1) continue;  // a zone across a turn of more than 84 degrees: not comparable
    const double x = bound.value / c;
    double& low = bound.hard ? hard_low : soft_low;
    double& high = bound.hard ? hard_high : soft_high;
    if (bound.sense > 0) {
      low = std::max(low, x);
    } else {
      high = std::min(high, x);
    }
  }
  // Nearest zero within [low, high], or nothing when that is empty.
  const auto nearest_zero = [](double low, double high) -> std::optional<double> {
    if (low > high) return std::nullopt;
    return std::clamp(0.0, low, high);
  };
  if (const auto all = nearest_zero(std::max(hard_low, soft_low), std::min(hard_high, soft_high))) {
    return {*all, true};
  }
  // The soft bounds of two sides disagree: keep the hard ones and those of one side, the side
  // whose other bounds are then missed by less.
  const auto lows = nearest_zero(std::max(hard_low, soft_low), hard_high);
  const auto highs = nearest_zero(hard_low, std::min(hard_high, soft_high));
  const double miss_lows = lows ? std::max(0.0, *lows - soft_high) : inf;
  const double miss_highs = highs ? std::max(0.0, soft_low - *highs) : inf;
  if (lows && miss_lows <= miss_highs) return {*lows, false};
  if (highs) return {*highs, false};
  if (const auto hard = nearest_zero(hard_low, hard_high)) return {*hard, false};
  return {(hard_low + hard_high) / 2.0, false};  // not even the hard bounds can all be met
}

/// The displacement nearest zero, in the plane, that meets every hard bound of bounds[k .. end)
/// and the soft ones of the slot's `side` (+1 left, -1 right), each across its own zone's
/// direction; nothing where they share no point within sqrt(2) times the largest push any one
/// of them asks for. On a turn the zones' directions differ, and one displacement may meet them
/// all where none along a single direction does: two bounds of H whose directions are phi
/// apart are met H / cos(phi / 2) out, on the bisector (within sqrt(2) H up to 90 degrees
/// apart). Bounds that push opposite ways on nearly parallel directions (two zones that want
/// the slot on opposite sides) share points too, but far along the track, which no slot can
/// reach at its speed.
std::optional<Eigen::Vector2d> push_in_the_plane(const std::vector<SlotBound>& bounds,
                                                 std::size_t k, std::size_t end, int side) {
  std::vector<HalfPlane> planes;
  double largest = 0.0;  // the largest push one bound asks for on its own
  for (std::size_t j = k; j < end; ++j) {
    if (!bounds[j].hard && bounds[j].sense != side) continue;
    planes.push_back({bounds[j].sense * bounds[j].direction, bounds[j].sense * bounds[j].value});
    largest = std::max(largest, planes.back().offset);
  }
  const auto push = nearest_in_half_planes(planes);
  if (!push || push->norm() > std::numbers::sqrt2 * largest) return std::nullopt;
  return push;
}

/// The holds of one slot from its bounds: bounds whose times overlap form one hold, moved by
/// group_push (along the first bound's direction; the others' directions are projected onto
/// it). Two holds that both move the slot, too close in time to change between them within the
/// limits (`ramp_time(height, speed, turn)`, s), become one where one push can meet both (the slot
/// takes the lane that passes both zones before the first: the lanes of neighbouring zones
/// composed). A hold that moves nothing is dropped. `leads` and `trails` (when given) get, per
/// passage, the most any joined hold made its push start before its own bounds do, or end after
/// them, s.
template <typename RampTime>
std::vector<SlotHold> holds_of(std::vector<SlotBound> bounds, const RampTime& ramp_time,
                               std::map<int, double>* leads = nullptr,
                               std::map<int, double>* trails = nullptr) {
  std::stable_sort(bounds.begin(), bounds.end(),
                   [](const SlotBound& u, const SlotBound& v) { return u.from < v.from; });
  struct Group {
    std::size_t k = 0, end = 0;
    double from = 0.0, to = 0.0;
    Eigen::Vector2d push{0.0, 0.0};
    bool all_met = true;
  };
  const auto solve = [&](Group& g) {
    const Eigen::Vector2d direction = bounds[g.k].direction;
    const GroupPush p = group_push(bounds, g.k, g.end, direction);
    g.push = p.x * direction;
    g.all_met = p.all_met;
  };
  std::vector<Group> groups;
  for (std::size_t k = 0; k < bounds.size();) {
    Group g{k, k + 1, bounds[k].from, bounds[k].to};
    while (g.end < bounds.size() && bounds[g.end].from <= g.to) {
      g.to = std::max(g.to, bounds[g.end++].to);
    }
    solve(g);
    groups.push_back(g);
    k = g.end;
  }
  for (std::size_t m = 0; m + 1 < groups.size();) {
    const Group& a = groups[m];
    const Group& b = groups[m + 1];
    double speed = std::numeric_limits<double>::infinity();
    PathTurn turn;
    for (std::size_t j = a.k; j < b.end; ++j) {
      speed = std::min(speed, bounds[j].speed);
      turn = worse(turn, bounds[j].turn);
    }
    // A hold that moves nothing asks for no lane: the slot ramps back to its plain place, as its
    // neighbours do, rather than hold the other's push through it.
    const double change = (b.push - a.push).norm();
    if (a.push.isZero(0.0) || b.push.isZero(0.0) || change == 0.0 ||
        b.from - a.to >= ramp_time(change, speed, turn)) {
      ++m;
      continue;
    }
    Group joined{a.k, b.end, a.from, std::max(a.to, b.to)};
    solve(joined);
    // No push along one zone's direction meets both holds' bounds. Where both push the slot to
    // the same side, one in the plane may meet the hard bounds and those that keep the gaps on
    // that side (a lane change faster than the limits is worse than a gap narrowed on the side
    // the slot is not on).
    const int side = bounds[a.k].sense;
    if (!joined.all_met && bounds[b.k].sense == side) {
      if (const auto push = push_in_the_plane(bounds, joined.k, joined.end, side)) {
        joined.push = *push;
        joined.all_met = true;
      }
    }
    if (!joined.all_met) {  // one push cannot meet both holds' bounds: keep the lane change
      ++m;
      continue;
    }
    if (leads != nullptr) {
      double& lead = (*leads)[bounds[b.k].passage];
      lead = std::max(lead, b.from - a.from);
    }
    if (trails != nullptr) {
      double& trail = (*trails)[bounds[a.k].passage];
      trail = std::max(trail, joined.to - a.to);
    }
    groups[m] = joined;
    groups.erase(groups.begin() + static_cast<std::ptrdiff_t>(m) + 1);
    if (m > 0) --m;  // the joined hold may now be too close to the one before
  }
  std::vector<SlotHold> holds;
  const double inf = std::numeric_limits<double>::infinity();
  for (const Group& g : groups) {
    if (g.push.isZero(0.0)) continue;
    SlotHold hold{g.from, g.to, g.push, inf, 0.0, 0.0, bounds[g.k].passage, bounds[g.k].passage,
                  PathTurn{}};
    double latest = -inf;
    for (std::size_t j = g.k; j < g.end; ++j) {
      if (bounds[j].to > latest) latest = bounds[j].to, hold.exit_passage = bounds[j].passage;
      hold.speed = std::min(hold.speed, bounds[j].speed);
      hold.ramp_in = std::max(hold.ramp_in, bounds[j].ramp_in);
      hold.ramp_out = std::max(hold.ramp_out, bounds[j].ramp_out);
      hold.turn = worse(hold.turn, bounds[j].turn);
    }
    holds.push_back(hold);
  }
  return holds;
}

/// Lane changes between two zones (by index) too quick for the limits: how many slots, the
/// worst (its UAV id, the seconds it needed and had).
struct LaneChangeShortfall {
  int slots = 0;
  int id = 0;
  double needed = 0.0;
  double gap = 0.0;
};
using ShortfallsByZones = std::map<std::pair<int, int>, LaneChangeShortfall>;

/// Each slot's displacement from its holds: ramp up to its first hold, hold, then straight on
/// to the next hold's push where the two are too close to go back to the plain slot in between,
/// and ramp down after the last. `ramp_time(height, speed, turn)` is the ramp of that height in
/// seconds.
template <typename RampTime>
std::vector<DisplacementPiece> lay_pieces(const std::vector<SlotHold>& holds,
                                          const std::vector<int>& zone_of, int id,
                                          const RampTime& ramp_time,
                                          ShortfallsByZones& shortfalls) {
  std::vector<DisplacementPiece> out;
  const Eigen::Vector2d zero = Eigen::Vector2d::Zero();
  for (std::size_t k = 0; k < holds.size(); ++k) {
    const SlotHold& hold = holds[k];
    if (k == 0) out.push_back({hold.from - hold.ramp_in, hold.from, zero, hold.push});
    out.push_back({hold.from, hold.to, hold.push, hold.push});
    if (k + 1 == holds.size()) {
      out.push_back({hold.to, hold.to + hold.ramp_out, hold.push, zero});
      continue;
    }
    const SlotHold& next = holds[k + 1];
    const double gap = next.from - hold.to;
    if (hold.ramp_out + next.ramp_in <= gap) {  // back to the plain slot in between
      out.push_back({hold.to, hold.to + hold.ramp_out, hold.push, zero});
      out.push_back({next.from - next.ramp_in, next.from, zero, next.push});
      continue;
    }
    // Straight from one lane to the next, centred in the gap, as fast as the limits allow.
    double across_time =
        ramp_time((next.push - hold.push).norm(), std::min(hold.speed, next.speed),
                  worse(hold.turn, next.turn));
    if (across_time > gap) {
      LaneChangeShortfall& worst = shortfalls[{zone_of[hold.passage], zone_of[next.passage]}];
      ++worst.slots;
      if (across_time - gap > worst.needed - worst.gap) worst = {worst.slots, id, across_time, gap};
      across_time = gap;
    }
    const double begin = hold.to + (gap - across_time) / 2.0;
    if (begin > hold.to) out.push_back({hold.to, begin, hold.push, hold.push});
    out.push_back({begin, begin + across_time, hold.push, next.push});
    if (begin + across_time < next.from) {
      out.push_back({begin + across_time, next.from, next.push, next.push});
    }
  }
  return out;
}

/// The sides of zones passed together (zone_cluster.hpp), per zone and slot (empty for a zone
/// passed alone): two zones whose circles b are closer along the route, edge to edge, than a
/// slot needs to change lanes from one's side to the other's (a ramp of the larger of the two
/// crossings between their lanes, on a straight path), or alongside each other, are passed
/// together, and so is every zone passed together with one of them. Each such cluster's sides
/// are decided at once, across the track at each zone's closest approach (`order`: closest
/// times and zones, in the order the reference passes them); a slot's lateral place is its mean
/// over the cluster's zones. `as_one_block`: the cluster's zones are one block, every slot
/// passes all of them on one side.
std::vector<std::vector<int>> sides_decided_together(
    const Scenario& scenario, const PassagePlanSettings& settings,
    const std::vector<std::pair<double, std::size_t>>& order, bool as_one_block) {
  const ReferenceTrajectory& reference = scenario.reference;
  const double scan = scenario.timing.update_period;
  const int agents = scenario.num_agents();
  std::vector<std::vector<int>> cluster_sides(scenario.zones.size());
  if (order.size() > 1) {
    const std::size_t count = order.size();
    std::vector<double> lateral_of(count), speed_of(count);
    std::vector<Eigen::Vector2d> normal_of(count);
    for (std::size_t k = 0; k < count; ++k) {
      const double t = order[k].first;
      const double h = reference.heading(t);
      normal_of[k] = {-std::sin(h), std::cos(h)};
      lateral_of[k] = (scenario.zones[order[k].second].center - reference.position(t))
                          .dot(normal_of[k]);
      speed_of[k] = reference_speed(reference, t, scan);
    }
    std::vector<std::size_t> cluster(count);
    std::iota(cluster.begin(), cluster.end(), std::size_t{0});
    for (std::size_t k = 0; k < count; ++k) {
      for (std::size_t l = k + 1; l < count; ++l) {
        const NoFlyZone& a = scenario.zones[order[k].second];
        const NoFlyZone& c = scenario.zones[order[l].second];
        const double ba = a.d_safe + settings.margin, bc = c.d_safe + settings.margin;
        const double v = std::min(speed_of[k], speed_of[l]);
        const double gap = (order[l].first - order[k].first) * v - ba - bc;
        const double crossing = std::max(std::abs(lateral_of[k] + ba - (lateral_of[l] - bc)),
                                         std::abs(lateral_of[l] + bc - (lateral_of[k] - ba)));
        const double needed = ramp_length(crossing, v, scenario.limits, settings.limit_margin);
        if (!(gap >= needed)) {
          const std::size_t from = cluster[l], to = cluster[k];
          for (std::size_t& c2 : cluster) {
            if (c2 == from) c2 = to;
          }
        }
      }
    }
    for (std::size_t root = 0; root < count; ++root) {
      std::vector<std::size_t> members;
      for (std::size_t k = 0; k < count; ++k) {
        if (cluster[k] == root) members.push_back(k);
      }
      if (members.size() < 2) continue;
      std::vector<LateralZone> lateral_zones;
      double v = std::numeric_limits<double>::infinity();
      for (const std::size_t k : members) {
        const NoFlyZone& zone = scenario.zones[order[k].second];
        lateral_zones.push_back(
            {lateral_of[k], zone.radius, zone.d_safe + settings.margin, zone.center});
        v = std::min(v, speed_of[k]);
      }
      // As one block: no gap between two of the cluster's zones is wide enough.
      const double escape_width =
          as_one_block
              ? std::numeric_limits<double>::infinity()
              : escape_lateral_extent(v, scenario.limits, scan,
                                      scenario.timing.quadrature_substeps) +
                    2.0 * scenario.safety.margin;
      const std::vector<LateralBlock> blocks = lateral_blocks(lateral_zones, escape_width);
      std::vector<double> lateral(static_cast<std::size_t>(agents), 0.0);
      for (int i = 0; i < agents; ++i) {
        for (const std::size_t k : members) {
          lateral[i] += scenario.offset_at(scenario.slots[i], order[k].first).dot(normal_of[k]);
        }
        lateral[i] /= static_cast<double>(members.size());
      }
      const ChannelChoice choice = choose_channels(lateral, blocks, kSideTie);
      for (std::size_t j = 0; j < blocks.size(); ++j) {
        for (const std::size_t member : blocks[j].zones) {
          std::vector<int>& sides = cluster_sides[order[members[member]].second];
          sides.resize(static_cast<std::size_t>(agents));
          for (int i = 0; i < agents; ++i) sides[i] = side_of_block(choice.channel[i], j);
        }
      }
    }
  }
  return cluster_sides;
}

}  // namespace

PassagePlan::PassagePlan(const Scenario& scenario, const PassagePlanSettings& settings)
    : PassagePlan(scenario, settings, ShiftRule::kLargestPush,
                  settings.sides_together ? Sides::kTogether : Sides::kZoneByZone) {
  // The tries after the first, each only while the plan kept so far has a warning; a later one
  // is kept only with fewer problems. The last, round each cluster as one block, is for
  // clusters on a turn, where the zones' frames differ and lanes between them may ask for
  // lane changes faster than the limits; it moves slots further (kilometres where the others
  // move hundreds of metres), so it is kept only where it removes such a shortfall.
  const std::pair<ShiftRule, Sides> others[] = {{ShiftRule::kLargestPush, Sides::kZoneByZone},
                                                {ShiftRule::kTotalPush, Sides::kZoneByZone},
                                                {ShiftRule::kLargestPush, Sides::kRoundTheCluster}};
  for (const auto& [rule, sides] : others) {
    if (warnings_.empty()) return;
    if (!settings.sides_together && sides != Sides::kZoneByZone) continue;
    if (!settings.sides_together && rule == ShiftRule::kLargestPush) continue;  // the first
    PassagePlan other(scenario, settings, rule, sides);
    const bool removes_shortfall = lane_changes_short_ && !other.lane_changes_short_;
    if (other.problems() < problems() &&
        (sides != Sides::kRoundTheCluster || removes_shortfall)) {
      *this = std::move(other);
    }
  }
}

std::tuple<int, int, int, std::size_t> PassagePlan::problems() const {
  return {least_planned_clearance_ < 0.0 ? 1 : 0, slots_unescapable_ ? 1 : 0,
          slots_too_close_ ? 1 : 0, warnings_.size()};
}

PassagePlan::PassagePlan(const Scenario& scenario, const PassagePlanSettings& settings,
                         ShiftRule rule, Sides side_choice)
    : settings_(settings), agents_(scenario.num_agents()) {
  least_planned_clearance_ = std::numeric_limits<double>::infinity();
  least_planned_separation_ = std::numeric_limits<double>::infinity();
  pieces_.assign(static_cast<std::size_t>(agents_), {});
  if (!settings_.enabled || scenario.zones.empty()) return;
  const ReferenceTrajectory& reference = scenario.reference;
  const double duration = scenario.timing.duration;
  const double scan = scenario.timing.update_period;
  const double step = scenario.timing.substep();
  grid_step_ = step;
  const auto ramp_time = [&](double height, double speed, const PathTurn& turn) {
    return ramp_length(height, speed, scenario.limits, settings_.limit_margin, turn) / speed;
  };
  // How the path turns under a push of `slot` along `e` over [from, to] (s): sampled every
  // update period, with the turns of an arcs reference that overlap it (a polyline's corners are
  // the reference's own, and the plan adds nothing to them). Where the offsets turn with the
  // path, the slot at along-track l and across-track a flies at |(v - omega a, omega l)| while
  // the path turns at omega.
  const auto path_turn = [&](const Eigen::Vector2d& e, double from, double to, int slot) {
    PathTurn turn;
    const double begin = std::max(0.0, from), end = std::min(duration, to);
    for (double t = begin; t <= end + scan; t += scan) {
      const double h = reference.heading(std::min(t, end));
      turn.sine = std::max(turn.sine, std::abs(e.x() * std::cos(h) + e.y() * std::sin(h)));
    }
    const double h0 = reference.heading(0.0);
    const Eigen::Vector2d& offset = scenario.slots[static_cast<std::size_t>(slot)];
    const double l = offset.x() * std::cos(h0) + offset.y() * std::sin(h0);
    const double a = offset.y() * std::cos(h0) - offset.x() * std::sin(h0);
    for (const Turn& arc : reference.turns()) {
      if (arc.t < to && arc.t + arc.duration > from) {
        turn.rate = std::max(turn.rate, std::abs(arc.rate));
        if (!scenario.offsets_turn()) continue;
        const double v = reference_speed(reference, std::clamp(arc.t, begin, end), scan);
        const double share = std::hypot(v - arc.rate * a, arc.rate * l) / v;
        turn.fastest = std::max(turn.fastest, share);
        turn.slowest = std::min(turn.slowest, share);
      }
    }
    return turn;
  };
  // The ramp (m) of a push of `height` at `speed`, with how the path turns under it while its
  // slots ramp (`turn_over(lead)`, for ramps of `lead` s; set in `turn`): a longer ramp widens
  // that window, so the two are worked out in turn until the ramp stops growing (it only
  // grows; a few rounds suffice).
  const auto ramp_over = [&](double height, double speed, PathTurn& turn, const auto& turn_over) {
    double ramp = ramp_length(height, speed, scenario.limits, settings_.limit_margin);
    for (int round = 0; round < 8 && std::isfinite(ramp); ++round) {
      const PathTurn wider = turn_over(ramp / speed);
      if (wider.sine == turn.sine && wider.rate == turn.rate && wider.fastest == turn.fastest &&
          wider.slowest == turn.slowest) {
        break;
      }
      turn = wider;
      ramp = ramp_length(height, speed, scenario.limits, settings_.limit_margin, turn);
    }
    return ramp;
  };
  // Zones in the order the reference passes them.
  std::vector<std::pair<double, std::size_t>> order;
  for (std::size_t z = 0; z < scenario.zones.size(); ++z) {
    order.emplace_back(closest_time(reference, scenario.zones[z].center, duration, scan), z);
  }
  std::stable_sort(order.begin(), order.end());
  const std::vector<std::vector<int>> cluster_sides =
      side_choice == Sides::kZoneByZone
          ? std::vector<std::vector<int>>(scenario.zones.size())
          : sides_decided_together(scenario, settings_, order,
                                   side_choice == Sides::kRoundTheCluster);
  std::vector<std::vector<SlotBound>> bounds(static_cast<std::size_t>(agents_));
  std::vector<int> zone_of;  // [passage]: its zone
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
    const double escape_width =
        escape_lateral_extent(p.speed, scenario.limits, scan, scenario.timing.quadrature_substeps) +
        2.0 * scenario.safety.margin;
    // Each slot's place in the zone's frame: along-track l_i at the closest approach, and
    // across, a_i - a_c, then (which decides its side) and at its worst over the time it is
    // alongside the circle (S + l_i within +-b), which decides its push.
    std::vector<double> along(agents_), across(agents_), lowest(agents_), highest(agents_);
    std::vector<double> hold_from(agents_), hold_to(agents_);
    bool meets = false;
    for (int i = 0; i < agents_; ++i) {
      along[i] = scenario.offset_at(scenario.slots[i], p.closest_time).dot(p.along);
      hold_from[i] = time_at_progress(reference, p, -b - along[i], p.closest_time, duration, scan);
      hold_to[i] = time_at_progress(reference, p, b - along[i], p.closest_time, duration, scan);
      const auto across_at = [&](double t) {
        const Eigen::Vector2d slot = reference.position(t) + scenario.offset_at(scenario.slots[i], t);
        return (slot - zone.center).dot(p.across);
      };
      across[i] = lowest[i] = highest[i] = across_at(p.closest_time);
      for (double t = hold_from[i]; t <= hold_to[i]; t += step) {
        lowest[i] = std::min(lowest[i], across_at(t));
        highest[i] = std::max(highest[i], across_at(t));
      }
      meets = meets || (highest[i] > -b && lowest[i] < b);
    }
    if (!meets) continue;  // the swept corridor passes the circle: nothing to plan
    // Three ways past: shift everyone left, shift everyone right, or split by side. Each
    // gives every slot its bounds (bounds_for); the one that leaves fewest slots wanting both
    // sides of the zones before it at once wins, and among equals, the nearer shift when it
    // moves no slot further than the split would (its largest push is no larger; under the
    // total-push rule, its pushes sum to no more), else the split, else the farther shift.
    // Slots within kSideTie of the centre's line are on a tie: they go left, or (under the
    // total-push rule) all of them left or all right, whichever leaves fewer contradictions
    // with earlier zones, then moves the formation less in all (the sum of the pushes), then
    // left.
    std::vector<int> split_side(agents_), ties_right(agents_);
    for (int i = 0; i < agents_; ++i) {
      split_side[i] = across[i] > -kSideTie ? +1 : -1;
      ties_right[i] = across[i] >= kSideTie ? +1 : -1;
    }
    const int passage = static_cast<int>(passages_.size());
    struct Option {
      std::vector<int> sides;
      std::vector<SlotBound> bounds;  // hard and soft, all slots
      std::vector<std::size_t> owner;  // [bound]: its slot
      std::vector<double> pushes;
      double most = 0.0;   // the largest push
      double total = 0.0;  // the sum of the pushes' sizes
      int conflicts = 0;
      std::vector<char> conflicting;  // [slot]: its hard bound contradicts an earlier zone's
    };
    // Each slot's bounds, inner slots first on each side: the hard one, what it needs to clear
    // b itself (negative: how far it may move towards the zone), and the soft one, at least the
    // push of the slot inside it less half their across-track gap, so that gaps across the track
    // shrink to no less than half their width (a slot far out moves only as far as its inner
    // neighbour makes it; a slot on a tie, the same push). pushes[i] is what the zone alone asks.
    const auto bounds_for = [&](std::vector<int> sides) {
      Option o;
      o.sides = std::move(sides);
      o.pushes.assign(agents_, 0.0);
      o.conflicting.assign(agents_, 0);
      for (int side : {+1, -1}) {
        std::vector<int> members;
        for (int i = 0; i < agents_; ++i) {
          if (o.sides[i] == side) members.push_back(i);
        }
        std::stable_sort(members.begin(), members.end(),
                         [&](int u, int v) { return side * across[u] < side * across[v]; });
        double inner_need = 0.0, inner_across = 0.0;
        for (std::size_t k = 0; k < members.size(); ++k) {
          const int i = members[k];
          const double worst = side > 0 ? lowest[i] : -highest[i];
          const double own = b - worst;
          double need = own;
          if (k > 0) need = std::max(need, inner_need - side * (across[i] - inner_across) / 2.0);
          o.pushes[i] = side * std::max(0.0, need);
          o.most = std::max(o.most, std::max(0.0, need));
          o.total += std::max(0.0, need);
          const SlotBound hard{hold_from[i], hold_to[i], p.across, side * own, side, true,
                               p.speed, 0.0, 0.0, passage, PathTurn{}};
          o.bounds.push_back(hard);
          o.owner.push_back(static_cast<std::size_t>(i));
          // A hard bound that contradicts one of an earlier zone's on the other side: at the
          // same time, with no lane between the two zones or one too narrow for the escape
          // turn (zone_escape.hpp) of a UAV on it, which keeps b - R from the nearer edge; or
          // later, too soon after it to change lanes within the limits less the margin.
          for (const SlotBound& earlier : bounds[i]) {
            if (!earlier.hard || earlier.sense == side) continue;
            const double c = earlier.direction.dot(p.across);
            if (c < 0.1) continue;
            const double low = side > 0 ? hard.value : earlier.value / c;
            const double high = side > 0 ? earlier.value / c : hard.value;
            bool conflict = false;
            if (earlier.to < hard.from || hard.to < earlier.from) {
              const double between = std::max(hard.from - earlier.to, earlier.from - hard.to);
              conflict = low > high && between < ramp_time(low - high, p.speed, PathTurn{});
            } else {
              const ZoneGap between_zones =
                  zone_gap(zone, scenario.zones[zone_of[earlier.passage]], settings_.margin,
                           escape_width);
              conflict = low > high || between_zones.gap < between_zones.needed;
            }
            if (conflict) {
              ++o.conflicts;
              o.conflicting[i] = 1;
              break;
            }
          }
          if (need > own) {
            SlotBound soft = hard;
            soft.value = side * need;
            soft.hard = false;
            o.bounds.push_back(soft);
            o.owner.push_back(static_cast<std::size_t>(i));
          }
          inner_need = std::max(0.0, need);
          inner_across = across[i];
        }
      }
      return o;
    };
    Option left = bounds_for(std::vector<int>(agents_, +1));
    Option right = bounds_for(std::vector<int>(agents_, -1));
    Option split = bounds_for(split_side);
    if (rule == ShiftRule::kTotalPush && ties_right != split_side) {
      Option other = bounds_for(ties_right);
      if (other.conflicts < split.conflicts ||
          (other.conflicts == split.conflicts && other.total < split.total)) {
        split = std::move(other);
        split_side = ties_right;
      }
    }
    Option& nearer = left.most <= right.most ? left : right;
    Option& farther = left.most <= right.most ? right : left;
    std::vector<Option*> preference;
    if (rule == ShiftRule::kLargestPush ? nearer.most <= split.most
                                        : nearer.total <= split.total) {
      preference = {&nearer, &split, &farther};
    } else {
      preference = {&split, &nearer, &farther};
    }
    // A zone passed together with others takes the sides decided for all of them at once,
    // unless another way leaves fewer slots bound to opposite sides of earlier zones.
    Option together;
    if (!cluster_sides[z].empty()) {
      together = bounds_for(cluster_sides[z]);
      preference.insert(preference.begin(), &together);
    }
    Option* chosen = preference[0];
    for (Option* o : preference) {
      if (o->conflicts < chosen->conflicts) chosen = o;
    }
    // Slots that the chosen way would send to the other side of an earlier zone than it keeps
    // them on at the same time (no lane between the two) go round this zone on the other side
    // instead, as long as that leaves fewer contradictions.
    Option flipped;
    for (int round = 0; round < 4 && chosen->conflicts > 0; ++round) {
      std::vector<int> sides = chosen->sides;
      for (int i = 0; i < agents_; ++i) {
        if (chosen->conflicting[i]) sides[i] = -sides[i];
      }
      Option next = bounds_for(std::move(sides));
      if (next.conflicts >= chosen->conflicts) break;
      flipped = std::move(next);
      chosen = &flipped;
    }
    p.split = (chosen == &split || chosen == &together) &&
              std::count(chosen->sides.begin(), chosen->sides.end(), +1) > 0 &&
              std::count(chosen->sides.begin(), chosen->sides.end(), -1) > 0;
    p.sides = chosen->sides;
    p.pushes = chosen->pushes;
    for (int i = 0; i < agents_; ++i) {
      if (p.sides[i] > 0) {
        p.push_left = std::max(p.push_left, p.pushes[i]);
      } else {
        p.push_right = std::max(p.push_right, -p.pushes[i]);
      }
    }
    // The entry and exit ramps, each with how the path turns under the push while slots ramp
    // (into their holds, or out of them: a slot held moves with the reference).
    const auto ramp_with_turn = [&](bool entry, PathTurn& turn) {
      return ramp_over(chosen->most, p.speed, turn, [&](double lead) {
        PathTurn wider;
        for (std::size_t k = 0; k < chosen->bounds.size(); ++k) {
          const SlotBound& bound = chosen->bounds[k];
          if (!bound.hard || p.pushes[chosen->owner[k]] == 0.0) continue;
          const int slot = static_cast<int>(chosen->owner[k]);
          wider = worse(wider, entry ? path_turn(p.across, bound.from - lead, bound.from, slot)
                                     : path_turn(p.across, bound.to, bound.to + lead, slot));
        }
        return wider;
      });
    };
    PathTurn turn_in, turn_out;
    p.ramp_in = ramp_with_turn(true, turn_in);
    p.ramp_out = ramp_with_turn(false, turn_out);
    p.ramp = std::max(p.ramp_in, p.ramp_out);
    const PathTurn turn = worse(turn_in, turn_out);
    p.path_sine = turn.sine;
    p.path_turn_rate = turn.rate;
    if (!std::isfinite(p.ramp_in) || !std::isfinite(p.ramp_out)) {
      std::ostringstream w;
      w << "zones[" << z << "]: the reference flies at " << p.speed << " m/s";
      if (turn.rate > 0.0 || turn.sine > 0.0) {
        w << " and turns at up to " << turn.rate << " rad/s (by up to "
          << std::asin(std::min(1.0, turn.sine)) * 180.0 / kPi << " degrees from the zone's frame)";
      }
      w << ", which leaves no room within the limits less the plan's limit margin to move "
           "sideways; no passage is planned round this zone";
      warnings_.push_back(w.str());
      continue;
    }
    for (std::size_t k = 0; k < chosen->bounds.size(); ++k) {
      SlotBound bound = chosen->bounds[k];
      bound.ramp_in = p.ramp_in / p.speed;
      bound.ramp_out = p.ramp_out / p.speed;
      bound.turn = turn;
      bounds[chosen->owner[k]].push_back(bound);
    }
    zone_of.push_back(p.zone);
    passages_.push_back(std::move(p));
  }
  for (ZonePassage& p : passages_) {
    p.entry_time = std::numeric_limits<double>::infinity();
    p.exit_time = -std::numeric_limits<double>::infinity();
  }
  // A hold joined across two passages starts the later passage's push early for that slot, and
  // keeps the earlier one's until the later ends. So that its neighbours do not cross it, every
  // slot starts and ends those passages' bounds as early and as late (by the same lead and trail:
  // a passage's ramps keep their along-track pattern, and its gaps hold).
  std::map<int, double> leads, trails;
  for (int i = 0; i < agents_; ++i) holds_of(bounds[i], ramp_time, &leads, &trails);
  for (std::vector<SlotBound>& slot_bounds : bounds) {
    for (SlotBound& bound : slot_bounds) {
      if (const auto lead = leads.find(bound.passage); lead != leads.end()) {
        bound.from -= lead->second;
      }
      if (const auto trail = trails.find(bound.passage); trail != trails.end()) {
        bound.to += trail->second;
      }
    }
  }
  // A hold may move its slot further than its passages' ramps were worked out for, or along
  // another zone's direction (holds joined across passages, bounds of zones alongside at once
  // met together): each passage's entry (exit) ramp is lengthened, for every slot of the
  // passage, to what the holds that start (end) with it need, and the holds are formed again.
  std::vector<std::vector<SlotHold>> holds(static_cast<std::size_t>(agents_));
  for (int i = 0; i < agents_; ++i) holds[i] = holds_of(bounds[i], ramp_time);
  std::vector<double> need_in(passages_.size(), 0.0), need_out(passages_.size(), 0.0);  // s
  for (int i = 0; i < agents_; ++i) {
    for (const SlotHold& hold : holds[i]) {
      const double height = hold.push.norm();
      const Eigen::Vector2d e = hold.push / height;
      PathTurn turn_in, turn_out;
      const double in = ramp_over(height, hold.speed, turn_in, [&](double lead) {
        return path_turn(e, hold.from - lead, hold.from, i);
      });
      const double out = ramp_over(height, hold.speed, turn_out, [&](double lead) {
        return path_turn(e, hold.to, hold.to + lead, i);
      });
      // Where no ramp fits at all, keep the passage's (the clearance check reports the rest).
      if (std::isfinite(in)) {
        need_in[hold.passage] = std::max(need_in[hold.passage], in / hold.speed);
      }
      if (std::isfinite(out)) {
        need_out[hold.exit_passage] = std::max(need_out[hold.exit_passage], out / hold.speed);
      }
    }
  }
  bool lengthened = false;
  for (std::vector<SlotBound>& slot_bounds : bounds) {
    for (SlotBound& bound : slot_bounds) {
      if (need_in[bound.passage] > bound.ramp_in) {
        bound.ramp_in = need_in[bound.passage], lengthened = true;
      }
      if (need_out[bound.passage] > bound.ramp_out) {
        bound.ramp_out = need_out[bound.passage], lengthened = true;
      }
    }
  }
  if (lengthened) {
    for (ZonePassage& p : passages_) {
      const std::size_t k = static_cast<std::size_t>(&p - passages_.data());
      p.ramp_in = std::max(p.ramp_in, need_in[k] * p.speed);
      p.ramp_out = std::max(p.ramp_out, need_out[k] * p.speed);
      p.ramp = std::max(p.ramp_in, p.ramp_out);
    }
    for (int i = 0; i < agents_; ++i) holds[i] = holds_of(bounds[i], ramp_time);
  }
  const std::vector<int> ids = scenario.agent_ids();
  ShortfallsByZones shortfalls;
  for (int i = 0; i < agents_; ++i) {
    pieces_[i] = lay_pieces(holds[i], zone_of, ids[i], ramp_time, shortfalls);
    for (const DisplacementPiece& piece : pieces_[i]) active_.emplace_back(piece.t0, piece.t1);
    for (const SlotHold& hold : holds[i]) {
      ZonePassage& p = passages_[hold.passage];
      p.entry_time = std::min(p.entry_time, hold.from - hold.ramp_in);
      p.exit_time = std::max(p.exit_time, hold.to + hold.ramp_out);
    }
  }
  lane_changes_short_ = !shortfalls.empty();
  for (const auto& [zones, worst] : shortfalls) {
    std::ostringstream w;
    w << "zones[" << zones.first << "] and zones[" << zones.second
      << "] are too close along the route for " << worst.slots
      << (worst.slots == 1 ? " slot" : " slots")
      << " to change lanes within the limits less the margin (worst: UAV " << worst.id << ", "
      << worst.needed << " s needed, " << worst.gap << " s between them)";
    warnings_.push_back(w.str());
  }
  std::sort(active_.begin(), active_.end());
  std::vector<std::pair<double, double>> union_of;
  for (const auto& span : active_) {
    if (!union_of.empty() && span.first <= union_of.back().second) {
      union_of.back().second = std::max(union_of.back().second, span.second);
    } else {
      union_of.push_back(span);
    }
  }
  active_ = std::move(union_of);
  // The planned centre's displacement at every sub-step where the plan moves slots (zero
  // elsewhere), kept unless that would take more than kMeanGridLimit entries.
  if (!active_.empty()) {
    grid_from_ = std::floor(active_.front().first / step);
    const double last = std::ceil(active_.back().second / step);
    if (last - grid_from_ + 1 <= static_cast<double>(kMeanGridLimit)) {
      mean_grid_.resize(static_cast<std::size_t>(last - grid_from_ + 1));
      for (std::size_t k = 0; k < mean_grid_.size(); ++k) {
        mean_grid_[k] = mean_of_slots((grid_from_ + static_cast<double>(k)) * step);
      }
    }
  }
  // Where the composed plan still leaves a slot inside a d_safe circle, and how close it brings
  // two slots: sampled every sub-step while it moves any (every few sub-steps where that would
  // take more than kCheckWork distances).
  const double zones = static_cast<double>(scenario.zones.size());
  double active_time = 0.0;
  for (const auto& [from, to] : active_) active_time += to - from;
  const double work = active_time / step * agents_ * (zones + 1.0);
  const double check_step = step * std::max(1.0, std::ceil(work / kCheckWork));
  std::vector<double> worst(scenario.zones.size(), std::numeric_limits<double>::infinity());
  std::vector<int> worst_slot(scenario.zones.size(), 0);
  // Pairs of zones whose edges are closer than twice the escape turn's reach to its side (at
  // the reference's speed when it is nearer the first of the two): a planned track that crosses
  // the segment between their edges closer than that reach to both edges is a lane from which
  // a UAV could turn away from neither zone, which the escape turn could not back up.
  struct NarrowGap {
    std::size_t a = 0, b = 0;
    double gap = 0.0, reach = 0.0;
    int slot = -1;  ///< the first slot planned through it, when, and how far from a's edge
    double t = 0.0, from_a = 0.0;
  };
  std::vector<NarrowGap> narrow;
  std::vector<double> closest_of(scenario.zones.size(), 0.0);
  for (const auto& [closest, z] : order) closest_of[z] = closest;
  for (std::size_t a = 0; a < scenario.zones.size(); ++a) {
    for (std::size_t b = a + 1; b < scenario.zones.size(); ++b) {
      const double v = reference_speed(reference, std::min(closest_of[a], closest_of[b]), scan);
      const double escape_width =
          escape_lateral_extent(v, scenario.limits, scan, scenario.timing.quadrature_substeps) +
          2.0 * scenario.safety.margin;
      const ZoneGap g =
          zone_gap(scenario.zones[a], scenario.zones[b], settings_.margin, escape_width);
      if (g.gap < 2.0 * escape_width) narrow.push_back({a, b, g.gap, escape_width});
    }
  }
  const auto side_of = [&](const NarrowGap& g, const Eigen::Vector2d& x) {
    const Eigen::Vector2d d = scenario.zones[g.b].center - scenario.zones[g.a].center;
    const Eigen::Vector2d r = x - scenario.zones[g.a].center;
    return d.x() * r.y() - d.y() * r.x();
  };
  SeparationMonitor separation;
  std::vector<Eigen::Vector2d> slots(static_cast<std::size_t>(agents_));
  std::vector<Eigen::Vector2d> previous(static_cast<std::size_t>(agents_));
  const std::vector<char> all(static_cast<std::size_t>(agents_), 1);
  for (const auto& [from, to] : active_) {
    bool first_sample = true;
    for (double t = std::max(0.0, from); t <= std::min(to, duration); t += check_step) {
      const Eigen::Vector2d ref = reference.position(t);
      for (int i = 0; i < agents_; ++i) {
        slots[i] = scenario.offset_at(scenario.slots[i], t) + displacement(i, t);
        const Eigen::Vector2d planned = ref + slots[i];
        for (std::size_t z = 0; z < scenario.zones.size(); ++z) {
          const double clearance =
              (planned - scenario.zones[z].center).norm() - scenario.zones[z].d_safe;
          if (clearance < worst[z]) worst[z] = clearance, worst_slot[z] = i;
        }
        for (NarrowGap& g : narrow) {
          if (first_sample || g.slot >= 0) continue;
          const double s0 = side_of(g, previous[i]), s1 = side_of(g, planned);
          if ((s0 < 0.0) == (s1 < 0.0)) continue;
          // Where the track crosses the line through the centres: between the two edges?
          const Eigen::Vector2d x = previous[i] + (planned - previous[i]) * (s0 / (s0 - s1));
          const Eigen::Vector2d d = scenario.zones[g.b].center - scenario.zones[g.a].center;
          const double from_a = (x - scenario.zones[g.a].center).dot(d) / d.norm() -
                                scenario.zones[g.a].radius;
          const double from_b = g.gap - from_a;
          if (from_a > 0.0 && from_b > 0.0 && from_a < g.reach && from_b < g.reach) {
            g.slot = i;
            g.t = t;
            g.from_a = from_a;
          }
        }
        previous[i] = planned;
      }
      first_sample = false;
      separation.observe(slots, all, t);
    }
  }
  for (const NarrowGap& g : narrow) {
    if (g.slot < 0) continue;
    slots_unescapable_ = true;
    std::ostringstream w;
    w << "zones[" << g.a << "] and zones[" << g.b << "] are " << g.gap
      << " m apart edge to edge, and the passage plan sends UAV " << scenario.agents[g.slot].id
      << "'s slot between them at " << g.t << " s, " << g.from_a << " m from zones[" << g.a
      << "]'s edge and " << g.gap - g.from_a << " m from zones[" << g.b
      << "]'s, where its escape turn reaches " << g.reach
      << " m to its side and could turn it away from neither; the formation has no way "
         "through there that the escape turn can back up";
    warnings_.push_back(w.str());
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
  // Where the plan brings two slots closer than half the least distance between plain slots
  // (less kHalfGapTolerance of it: the gap rule keeps exactly half, and the sampled tracks
  // round off below it).
  SeparationMonitor plain_slots;
  std::vector<Eigen::Vector2d> plain_at_0(static_cast<std::size_t>(agents_));
  for (int i = 0; i < agents_; ++i) plain_at_0[i] = scenario.slots[i];
  plain_slots.observe(plain_at_0, all, 0.0);
  const double plain = plain_slots.least().distance;
  least_planned_separation_ = separation.least().distance;
  slots_too_close_ = least_planned_separation_ < plain / 2.0 * (1.0 - kHalfGapTolerance);
  if (slots_too_close_) {
    const LeastSeparation& l = separation.least();
    std::ostringstream w;
    w << "the passage plan brings the slots of UAVs " << scenario.agents[l.first].id << " and "
      << scenario.agents[l.second].id << " within " << l.distance << " m of each other at " << l.t
      << " s (less than half the " << plain << " m between the nearest plain slots)";
    warnings_.push_back(w.str());
  }
}

Eigen::Vector2d PassagePlan::displacement(int agent, double t) const {
  for (const DisplacementPiece& piece : pieces_[agent]) {
    if (t < piece.t0) break;
    if (t > piece.t1) continue;
    if (piece.start == piece.end || piece.t1 <= piece.t0) return piece.end;
    const double f = half_cosine((t - piece.t0) / (piece.t1 - piece.t0));
    return piece.start + f * (piece.end - piece.start);
  }
  return Eigen::Vector2d::Zero();
}

bool PassagePlan::active(double t) const {
  for (const auto& [from, to] : active_) {
    if (t < from) return false;
    if (t <= to) return true;
  }
  return false;
}

Eigen::Vector2d PassagePlan::mean_of_slots(double t) const {
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  for (int i = 0; i < agents_; ++i) sum += displacement(i, t);
  return sum / static_cast<double>(agents_);
}

Eigen::Vector2d PassagePlan::mean_displacement(double t) const {
  if (!active(t)) return Eigen::Vector2d::Zero();
  if (!mean_grid_.empty()) {
    const double k = std::round(t / grid_step_) - grid_from_;
    if (k >= 0.0 && k < static_cast<double>(mean_grid_.size()) &&
        std::abs(t - (k + grid_from_) * grid_step_) <= 1e-9 * std::max(1.0, std::abs(t))) {
      return mean_grid_[static_cast<std::size_t>(k)];
    }
  }
  return mean_of_slots(t);
}

}  // namespace etdmpc::problems
