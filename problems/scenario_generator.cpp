#include "problems/scenario_generator.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>
#include <random>
#include <sstream>
#include <tuple>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "common/did_you_mean.hpp"
#include "common/input_error.hpp"
#include "problems/reference_trajectory.hpp"
#include "problems/scenario.hpp"

namespace etdmpc::problems {

using nlohmann::json;
namespace d = generator_defaults;

namespace {

using Edge = std::pair<int, int>;  // (i, j), 0-based, i < j

struct Topology {
  enum class Kind { kLine, kRing, kKnn, kComplete } kind = Kind::kLine;
  int k = 0;  // for kKnn
};

template <typename... Args>
std::string cat(const Args&... args) {
  std::ostringstream out;
  out.precision(15);
  (out << ... << args);
  return out.str();
}

// Uniform in [0, 1) from the top 53 bits: std::uniform_real_distribution is
// implementation-defined, which would make the same seed give different files on other platforms.
class Uniform {
 public:
  explicit Uniform(std::int64_t seed) : engine_(static_cast<std::uint64_t>(seed)) {}
  double operator()() { return static_cast<double>(engine_() >> 11) * 0x1p-53; }
  double in(double low, double high) { return low + (high - low) * (*this)(); }
  int index(int n) { return std::min(n - 1, static_cast<int>((*this)() * n)); }

 private:
  std::mt19937_64 engine_;
};

void check_formation(const std::string& formation) {
  static const std::vector<std::string> kFormations{"wedge", "line", "grid", "ring", "hexagon"};
  if (std::find(kFormations.begin(), kFormations.end(), formation) == kFormations.end()) {
    throw InputError("--formation", unknown_name("formation", formation, kFormations));
  }
}

void check_options(const GeneratorOptions& o) {
  if (o.agents < 2) throw InputError("--agents", "expected a whole number >= 2");
  if (o.agents > d::kMaxAgents) {
    throw InputError("--agents", cat(o.agents, " is too many; expected at most ", d::kMaxAgents));
  }
  check_formation(o.formation);
  if (o.formation == "hexagon" && o.agents != 6) {
    throw InputError("--agents", cat(o.agents,
                                     " UAVs cannot fly a hexagon; expected --agents 6 "
                                     "(or --formation ring for other N)"));
  }
  if (o.reference != "straight" && o.reference != "turning") {
    throw InputError("--reference",
                     unknown_name("reference", o.reference, {"straight", "turning"}));
  }
  if (o.offsets_frame != "world" && o.offsets_frame != "path") {
    throw InputError("--offsets-frame",
                     unknown_name("offsets frame", o.offsets_frame, {"world", "path"}));
  }
  if (o.zones < 0 || o.zones > d::kMaxZones) {
    throw InputError("--zones", cat("expected a whole number in [0, ", d::kMaxZones, "]"));
  }
  if (o.zone_placement != "on-track" && o.zone_placement != "beside" &&
      o.zone_placement != "on-route") {
    throw InputError("--zone-placement", unknown_name("zone placement", o.zone_placement,
                                                      {"on-track", "beside", "on-route"}));
  }
  if (o.seed < 0) throw InputError("--seed", "expected a whole number >= 0");
  if (!std::isfinite(o.spacing) || o.spacing <= 0.0 || o.spacing > d::kMaxDistance) {
    throw InputError("--spacing", cat("expected a distance in (0, ", d::kMaxDistance, "] m"));
  }
  if (!std::isfinite(o.scatter) || o.scatter < 0.0 || o.scatter > d::kMaxDistance) {
    throw InputError("--scatter", cat("expected a distance in [0, ", d::kMaxDistance, "] m"));
  }
}

Topology parse_topology(const std::string& text, int agents) {
  if (text == "line") return {Topology::Kind::kLine, 0};
  if (text == "ring") return {Topology::Kind::kRing, 0};
  if (text == "complete") return {Topology::Kind::kComplete, 0};
  const std::string knn_range = cat("K a whole number in [1, ", agents - 1, "] (N - 1)");
  if (text.rfind("knn:", 0) != 0) {
    throw InputError("--topology",
                     cat(unknown_name("topology", text, {"line", "ring", "complete", "knn:K"}),
                         ", with ", knn_range));
  }
  int k = 0;
  const char* first = text.data() + 4;
  const char* last = text.data() + text.size();
  const auto [end, error] = std::from_chars(first, last, k);
  if (first == last || error != std::errc() || end != last || k < 1 || k > agents - 1) {
    throw InputError(
        "--topology",
        cat("\"", text, "\" is not valid; expected line, ring, complete or knn:K with ",
            knn_range));
  }
  return {Topology::Kind::kKnn, k};
}

std::string name_token(const Topology& t) {
  switch (t.kind) {
    case Topology::Kind::kLine:
      return "line";
    case Topology::Kind::kRing:
      return "ring";
    case Topology::Kind::kKnn:
      return cat("knn", t.k);
    case Topology::Kind::kComplete:
      return "complete";
  }
  return "";
}

class DisjointSets {
 public:
  explicit DisjointSets(int n) : parent_(static_cast<std::size_t>(n)) {
    std::iota(parent_.begin(), parent_.end(), 0);
  }
  int find(int x) {
    while (parent_[x] != x) x = parent_[x] = parent_[parent_[x]];
    return x;
  }
  bool unite(int a, int b) {
    a = find(a), b = find(b);
    if (a == b) return false;
    parent_[std::max(a, b)] = std::min(a, b);
    return true;
  }

 private:
  std::vector<int> parent_;
};

// Distances compared in micrometres, so that slots equally far apart up to rounding (the two
// wing neighbours of a wedge slot) are a tie, broken by the id rather than by rounding noise.
std::int64_t distance_key(const std::vector<Eigen::Vector2d>& slots, int i, int j) {
  return std::llround((slots[i] - slots[j]).norm() * 1e6);
}

std::vector<Edge> nearest_edges(const std::vector<Eigen::Vector2d>& slots, int k) {
  const int n = static_cast<int>(slots.size());
  std::vector<Edge> edges;
  std::vector<int> others;
  for (int i = 0; i < n; ++i) {
    others.clear();
    for (int j = 0; j < n; ++j) {
      if (j != i) others.push_back(j);
    }
    // Ties go to the lower index, so the result does not depend on the sort's stability.
    std::partial_sort(others.begin(), others.begin() + k, others.end(), [&](int a, int b) {
      return std::pair(distance_key(slots, i, a), a) < std::pair(distance_key(slots, i, b), b);
    });
    for (int m = 0; m < k; ++m) edges.emplace_back(std::min(i, others[m]), std::max(i, others[m]));
  }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());  // symmetrised
  return edges;
}

// Links the nearest pair of slots between two components until the graph is connected
// (Kruskal's rule over all pairs, seeded with the existing edges). Returns how many it added.
int connect_components(const std::vector<Eigen::Vector2d>& slots, std::vector<Edge>& edges) {
  const int n = static_cast<int>(slots.size());
  DisjointSets sets(n);
  int components = n;
  for (const auto& [i, j] : edges) components -= sets.unite(i, j) ? 1 : 0;
  if (components == 1) return 0;
  std::vector<std::tuple<std::int64_t, int, int>> pairs;
  pairs.reserve(static_cast<std::size_t>(n) * static_cast<std::size_t>(n - 1) / 2);
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) pairs.emplace_back(distance_key(slots, i, j), i, j);
  }
  std::sort(pairs.begin(), pairs.end());
  int added = 0;
  for (const auto& [distance, i, j] : pairs) {
    if (components == 1) break;
    if (!sets.unite(i, j)) continue;
    edges.emplace_back(i, j);
    --components;
    ++added;
  }
  std::sort(edges.begin(), edges.end());
  return added;
}

std::vector<Edge> topology_edges(const Topology& t, const std::vector<Eigen::Vector2d>& slots,
                                 int& added) {
  const int n = static_cast<int>(slots.size());
  std::vector<Edge> edges;
  added = 0;
  switch (t.kind) {
    case Topology::Kind::kLine:
    case Topology::Kind::kRing:
      for (int i = 0; i + 1 < n; ++i) edges.emplace_back(i, i + 1);
      if (t.kind == Topology::Kind::kRing && n >= 3) edges.emplace_back(0, n - 1);
      break;
    case Topology::Kind::kComplete:
      for (int i = 0; i < n; ++i) {
        for (int j = i + 1; j < n; ++j) edges.emplace_back(i, j);
      }
      break;
    case Topology::Kind::kKnn: {
      KnnTopology knn = knn_topology(slots, t.k);
      edges = std::move(knn.edges);
      added = knn.added;
    } break;
  }
  return edges;
}

// x rounded to `per_unit` parts (100: centimetres): the integer count divided by a power of ten
// is the double nearest the decimal, so the file shows 0.0293, not 0.029300000000000003.
double rounded(double x, double per_unit) { return std::round(x * per_unit) / per_unit; }

struct InitialState {
  double px, py, theta, v;
};

std::vector<InitialState> initial_states(const std::vector<Eigen::Vector2d>& slots,
                                         const Eigen::Vector2d& start, double heading,
                                         double scatter, Uniform& uniform) {
  std::vector<InitialState> states;
  for (const Eigen::Vector2d& slot : slots) {
    const double px = slot.x() + start.x() + uniform.in(-scatter, scatter);
    const double py = slot.y() + start.y() + uniform.in(-scatter, scatter);
    const double theta = heading + uniform.in(-d::kHeadingSpread, d::kHeadingSpread);
    const double v = uniform.in(d::kAirspeedLow, d::kAirspeedHigh);
    states.push_back({rounded(px, 100), rounded(py, 100), rounded(theta, 1e4), rounded(v, 100)});
  }
  return states;
}

std::vector<Eigen::Vector2d> place_zones(int count, const std::string& placement,
                                         const std::vector<Eigen::Vector2d>& slots,
                                         const Eigen::Vector2d& start,
                                         const std::vector<InitialState>& states,
                                         const ReferenceTrajectory* turning, bool path_frame,
                                         Uniform& uniform) {
  const double d_safe = d::kZoneRadius + d::kZoneSafeMargin;
  std::vector<Eigen::Vector2d> centres;
  const long attempts = 1000L * (count + 1);
  double front = -std::numeric_limits<double>::infinity();
  double left = -std::numeric_limits<double>::infinity();
  double right = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector2d& slot : slots) {
    front = std::max(front, slot.x());
    left = std::max(left, slot.y());
    right = std::min(right, slot.y());
  }
  for (long attempt = 0; attempt < attempts && static_cast<int>(centres.size()) < count;
       ++attempt) {
    double across = 0.0;
    Eigen::Vector2d centre;
    if (turning == nullptr) {
      if (placement == "beside") {
        const bool to_the_left = uniform.index(2) == 1;
        const double out = d::kZoneRadius + uniform.in(d::kZoneBesideMin, d::kZoneBesideMax);
        across = to_the_left ? left + out : right - out;
      } else if (placement == "on-route") {
        // Across the whole corridor: from the zone's edge touching one outermost track to
        // touching the other, +-(R + W/2) about the middle of the formation's width W.
        const double half = d::kZoneRadius + (left - right) / 2.0;
        across = (left + right) / 2.0 + uniform.in(-half, half);
      } else {
        across = slots[uniform.index(static_cast<int>(slots.size()))].y();
      }
      centre = {start.x() + front + uniform.in(d::kZoneAheadMin, d::kZoneAheadMax),
                start.y() + across};
    } else {
      // Along the path: the same draws in the same order, measured from the reference's point
      // `ahead` metres of arc length on and across its left normal there.
      const bool to_the_left = placement == "beside" && uniform.index(2) == 1;
      const double out = placement == "beside"
                             ? d::kZoneRadius + uniform.in(d::kZoneBesideMin, d::kZoneBesideMax)
                             : 0.0;
      const int slot =
          placement == "on-track" ? uniform.index(static_cast<int>(slots.size())) : 0;
      const double spread = placement == "on-route" ? uniform.in(-1.0, 1.0) : 0.0;
      const double ahead = front + uniform.in(d::kZoneAheadMin, d::kZoneAheadMax);
      const double t = ahead / d::kReferenceSpeed;
      const double heading = turning->heading(t);
      const Eigen::Vector2d normal(-std::sin(heading), std::cos(heading));
      // The slots as they lie across the path there: turned with it in the path frame, as
      // given in the world frame.
      const double turn = heading - turning->heading(0.0);
      const auto across_of = [&](const Eigen::Vector2d& v) {
        return (path_frame ? rotated({std::cos(turn), std::sin(turn)}, v) : v).dot(normal);
      };
      if (placement == "beside") {
        double most_left = -std::numeric_limits<double>::infinity();
        double most_right = std::numeric_limits<double>::infinity();
        for (const Eigen::Vector2d& v : slots) {
          most_left = std::max(most_left, across_of(v));
          most_right = std::min(most_right, across_of(v));
        }
        across = to_the_left ? most_left + out : most_right - out;
      } else if (placement == "on-route") {
        double most_left = -std::numeric_limits<double>::infinity();
        double most_right = std::numeric_limits<double>::infinity();
        for (const Eigen::Vector2d& v : slots) {
          most_left = std::max(most_left, across_of(v));
          most_right = std::min(most_right, across_of(v));
        }
        across = (most_left + most_right) / 2.0 +
                 spread * (d::kZoneRadius + (most_left - most_right) / 2.0);
      } else {
        across = across_of(slots[slot]);
      }
      centre = turning->position(t) + across * normal;
    }
    const bool overlaps = std::any_of(centres.begin(), centres.end(), [&](const auto& other) {
      return (other - centre).norm() < 2.0 * d_safe;
    });
    const bool holds_a_uav = std::any_of(states.begin(), states.end(), [&](const auto& z) {
      return (Eigen::Vector2d(z.px, z.py) - centre).norm() <= d_safe;
    });
    if (!overlaps && !holds_a_uav) centres.push_back(centre);
  }
  if (static_cast<int>(centres.size()) < count) {
    throw InputError(
        "--zones",
        cat("could place only ", centres.size(), " of ", count, " zones (R = ", d::kZoneRadius,
            " m, d_safe = ", d_safe, " m, centres >= ", 2.0 * d_safe, " m apart) ",
            placement == "beside" ? "beside" : "on", " this formation's ",
            placement == "on-route" ? "route " : "tracks ", d::kZoneAheadMin,
            " to ", d::kZoneAheadMax, " m ahead of its front; expected fewer zones"));
  }
  return centres;
}

json vec_json(const Eigen::Vector2d& v) { return json::array({v.x(), v.y()}); }

// The turning reference's one turn (scenario_generator.hpp): slow enough that the slot farthest
// from the centre needs at most half the airspeed margin in the path frame.
Turn generated_turn(const std::vector<Eigen::Vector2d>& slots) {
  double reach = 0.0;
  for (const Eigen::Vector2d& slot : slots) reach = std::max(reach, slot.norm());
  const double margin = std::min(d::kVMax - d::kReferenceSpeed, d::kReferenceSpeed - d::kVMin);
  const double rate = std::min(d::kTurnRateMax, 0.5 * margin / reach);
  const double duration = std::min(d::kTurnAngle / rate, d::kTurnDurationMax);
  return {d::kTurnStartS, duration, rate};
}

std::string description(const GeneratorOptions& o, const Topology& t, std::size_t edges, int added,
                        const Turn& turn, bool looks_ahead) {
  std::string text = cat("Generated by `etdmpc generate --agents ", o.agents, " --formation ",
                         o.formation, " --topology ", o.topology, " --zones ", o.zones,
                         o.zone_placement != "on-track" ? " --zone-placement " + o.zone_placement : "",
                         o.reference == "turning" ? " --reference turning" : "",
                         o.offsets_frame == "path" ? " --offsets-frame path" : "", " --seed ",
                         o.seed, " --spacing ", o.spacing, " --scatter ", o.scatter, "`. ");
  text += cat(o.agents, " UAVs in a ", o.formation, " formation, slots ", o.spacing,
              " m from their nearest neighbour, centred on the reference");
  if (o.formation == "wedge") text += " (a leader, wings trailing at 45 degrees)";
  if (o.formation == "line") text += " (abreast, across the reference)";
  if (o.formation == "grid")
    text += " (ceil(sqrt N) columns across, rows behind, boustrophedon ids)";
  if (o.formation == "ring") text += " (consecutive slots one spacing apart on a circle)";
  text += cat("; topology ", o.topology, ", ", edges, " edges");
  if (t.kind == Topology::Kind::kKnn) {
    text += cat(" (each UAV linked to its ", t.k, " nearest slots, symmetrised");
    if (added > 0)
      text +=
          cat("; ", added, " edges added between the nearest slots of components to connect it");
    text += ")";
  }
  text += cat("; p_ij^d = s_i - s_j on every edge. Initial states: slot + U(-", o.scatter, ", ",
              o.scatter, ") m per axis, heading U(-", d::kHeadingSpread, ", ", d::kHeadingSpread,
              ") rad about +x, airspeed U(", d::kAirspeedLow, ", ", d::kAirspeedHigh,
              ") m/s (std::mt19937_64, seed ", o.seed,
              "). Reference line from (0, 0) m along +x at ", d::kReferenceSpeed, " m/s");
  if (o.reference == "turning") {
    text += cat(", turning left from t = ", turn.t, " s for ", turn.duration, " s at ", turn.rate,
                " rad/s (", turn.rate * turn.duration * 180.0 / std::numbers::pi, " degrees)");
  }
  text += o.offsets_frame == "path" ? "; offsets in the path frame (the formation turns with it). "
                                    : ". ";
  if (o.zones > 0) {
    text +=
        cat(o.zones, " no-fly zones (R = ", d::kZoneRadius,
            " m, d_safe = ", d::kZoneRadius + d::kZoneSafeMargin, " m) ",
            o.zone_placement == "beside"
                ? cat("beside the formation's outermost tracks (edge ", d::kZoneBesideMin, " to ",
                      d::kZoneBesideMax, " m out), ")
                : o.zone_placement == "on-route"
                ? cat("across the route (centre within +-(R + W/2) of the middle of the "
                      "formation's width W), ")
                : std::string("on UAVs' nominal tracks "),
            d::kZoneAheadMin / 1000, " to ", d::kZoneAheadMax / 1000,
            " km ahead of the leading slot, not overlapping, no UAV starting inside; mu = ", d::kMu,
            " (Example 3's); trigger E1 first. ");
  } else {
    text += "No zones. ";
  }
  text +=
      cat("As Example 1: Tp = ", d::kPredictionHorizonS, " s, delta = ", d::kUpdatePeriodS, " s, ",
          d::kDurationS, " s, ", d::kQuadratureSubsteps, " sub-steps; alpha = ", d::kAlpha,
          ", beta = ", d::kBeta, ", gamma = ", d::kGamma, "; a_max = ", d::kAMax,
          ", omega_max = ", d::kOmegaMax, ", v in [", d::kVMin, ", ", d::kVMax, "]; PSO ",
          d::kParticles, " x ", d::kIterations,
          ". Ours, chosen by the formation suite: centroid term \"", d::kCentroidTerm,
          "\" and the event trigger ", looks_ahead ? "E3-ahead (K periods)" : "E3",
          ", E4, E6 with eps_p = ", d::kEpsP, " m, eps_o = ", d::kEpsO,
          " m (Example 1: \"paper\", 30 and 20 m).");
  return text;
}

}  // namespace

std::vector<Eigen::Vector2d> formation_slots(const std::string& formation, int n, double s) {
  check_formation(formation);
  std::vector<Eigen::Vector2d> slots;
  slots.reserve(static_cast<std::size_t>(n));
  if (formation == "wedge") {
    const double a = s / std::numbers::sqrt2;     // 45-degree wings: each step is (-a, +-a)
    const int left = n / 2, right = (n - 1) / 2;  // left = ceil((n-1)/2)
    for (int k = right; k >= 1; --k) slots.emplace_back(-k * a, -k * a);
    slots.emplace_back(0.0, 0.0);
    for (int k = 1; k <= left; ++k) slots.emplace_back(-k * a, k * a);
  } else if (formation == "line") {
    for (int k = 0; k < n; ++k) slots.emplace_back(0.0, k * s);
  } else if (formation == "grid") {
    int columns = 1;
    while (columns * columns < n) ++columns;
    for (int k = 0; k < n; ++k) {
      const int row = k / columns, in_row = k % columns;
      const int column = row % 2 == 0 ? in_row : columns - 1 - in_row;
      slots.emplace_back(-row * s, column * s);
    }
  } else {  // ring (and the hexagon, its N = 6): consecutive chords of length s
    const double radius = s / (2.0 * std::sin(std::numbers::pi / n));
    for (int k = 0; k < n; ++k) {
      const double phi = 2.0 * std::numbers::pi * k / n;
      slots.emplace_back(radius * std::cos(phi), radius * std::sin(phi));
    }
  }
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& slot : slots) mean += slot;
  mean /= n;
  for (auto& slot : slots) slot -= mean;
  return slots;
}

KnnTopology knn_topology(const std::vector<Eigen::Vector2d>& slots, int k) {
  if (k < 1 || k > static_cast<int>(slots.size()) - 1) {
    throw InputError("--topology", cat("knn:", k, " needs K in [1, ", slots.size() - 1, "]"));
  }
  KnnTopology result;
  result.edges = nearest_edges(slots, k);
  result.added = connect_components(slots, result.edges);
  return result;
}

json generate_scenario(const GeneratorOptions& o) {
  check_options(o);
  const Topology topology = parse_topology(o.topology, o.agents);
  const std::vector<Eigen::Vector2d> slots = formation_slots(o.formation, o.agents, o.spacing);
  int added = 0;
  const std::vector<Edge> edges = topology_edges(topology, slots, added);
  const Eigen::Vector2d start(0.0, 0.0), velocity(d::kReferenceSpeed, 0.0);
  const double heading = std::atan2(velocity.y(), velocity.x());
  const bool turning = o.reference == "turning";
  const Turn turn = turning ? generated_turn(slots) : Turn{};
  const ReferenceTrajectory path = ReferenceTrajectory::arcs(
      start, velocity, turning ? std::vector<Turn>{turn} : std::vector<Turn>{});
  const bool path_frame = o.offsets_frame == "path";
  Uniform uniform(o.seed);
  const std::vector<InitialState> states =
      initial_states(slots, start, heading, o.scatter, uniform);
  const std::vector<Eigen::Vector2d> centres =
      place_zones(o.zones, o.zone_placement, slots, start, states, turning ? &path : nullptr,
                  path_frame, uniform);
  json reference = {{"type", "line"}, {"start", vec_json(start)}, {"velocity", vec_json(velocity)}};
  if (turning) reference = path.to_json();
  std::string name = cat("generated-", o.formation, "-", o.agents, "-", name_token(topology));
  if (turning) name += "-turning";
  if (path_frame) name += "-path";

  std::vector<std::vector<int>> neighbors(slots.size());
  json offsets = json::array();
  for (const auto& [i, j] : edges) {
    neighbors[i].push_back(j + 1);
    neighbors[j].push_back(i + 1);
    offsets.push_back({{"i", i + 1}, {"j", j + 1}, {"p_ij", vec_json(slots[i] - slots[j])}});
  }
  json agents = json::array();
  for (std::size_t a = 0; a < slots.size(); ++a) {
    std::sort(neighbors[a].begin(), neighbors[a].end());
    const InitialState& z = states[a];
    agents.push_back({{"id", a + 1},
                      {"state", {{"px", z.px}, {"py", z.py}, {"theta", z.theta}, {"v", z.v}}},
                      {"neighbors", neighbors[a]}});
  }
  json zones = json::array();
  for (const Eigen::Vector2d& c : centres) {
    zones.push_back({{"center", vec_json(c)},
                     {"radius", d::kZoneRadius},
                     {"d_safe", d::kZoneRadius + d::kZoneSafeMargin}});
  }
  json weights = {{"alpha", d::kAlpha}, {"beta", d::kBeta}, {"gamma", d::kGamma}};
  json conditions = json::array({"E3", "E4", "E6"});
  if (!centres.empty()) {
    weights["mu"] = d::kMu;
    conditions.insert(conditions.begin(), "E1");
  }
  json document = {
      {"schema", "etdmpc.scenario/1"},
      {"name", name},
      {"description", description(o, topology, edges.size(), added, turn, path_frame)},
      {"agents", std::move(agents)},
      {"desired_offsets", std::move(offsets)},
      {"reference", std::move(reference)},
      {"zones", std::move(zones)},
      {"centroid_term", d::kCentroidTerm},
      {"weights", std::move(weights)},
      {"limits",
       {{"a_max", d::kAMax},
        {"omega_max", d::kOmegaMax},
        {"v_min", d::kVMin},
        {"v_max", d::kVMax}}},
      {"timing",
       {{"prediction_horizon_s", d::kPredictionHorizonS},
        {"update_period_s", d::kUpdatePeriodS},
        {"duration_s", d::kDurationS},
        {"quadrature_substeps", d::kQuadratureSubsteps}}},
      {"solver",
       {{"backend", "pso"}, {"particles", d::kParticles}, {"iterations", d::kIterations}}},
      {"seed", o.seed},
      {"controller", "event"},
      {"trigger",
       {{"policy", "event"}, {"conditions", conditions}, {"eps_p", d::kEpsP}, {"eps_o", d::kEpsO}}},
  };
  if (path_frame) document["offsets_frame"] = "path";
  // Where the planned formation moves (offsets turning with the path, or a passage plan moving
  // slots round a zone), the held plans were optimised for the formation as it was planned
  // then, and a static E3 sees the change only once the error has grown: E3-ahead checks the
  // held plans against the planned slots over the whole coming horizon instead. The plan is a
  // pure function of the scenario, so it is worked out here exactly as the flight will (for the
  // file's own duration: the zones lie 5-12 km ahead, well inside it).
  const bool looks_ahead =
      path_frame || (!centres.empty() && scenario_from_json(document).plans_passages());
  if (looks_ahead) {
    const std::size_t e3 = centres.empty() ? 0 : 1;
    document["trigger"]["conditions"][e3] = "E3-ahead";
    document["trigger"]["lookahead_periods"] =
        static_cast<int>(std::lround(d::kPredictionHorizonS / d::kUpdatePeriodS));  // K
    document["description"] = description(o, topology, edges.size(), added, turn, true);
  }
  document["variants"] =
      json::array({{{"name", "time-triggered"},
                    {"description", "Distributed MPC solving Problem 2 every delta (Algorithm 1)."},
                    {"controller", "distributed"},
                    {"set", {{"trigger", {{"policy", "always"}}}}}},
                   {{"name", "centralized"},
                    {"description", "Problem 1 for all agents every delta."},
                    {"controller", "centralized"},
                    {"set", {{"trigger", {{"policy", "always"}}}}}}});
  return document;
}

}  // namespace etdmpc::problems
