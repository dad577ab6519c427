#pragma once
// Generated formation scenarios for scaling studies: N UAVs in a wedge, line,
// grid or ring, on a line, ring, k-nearest-neighbour or complete topology, with initial states
// scattered around the slots, a straight reference and optional no-fly zones on some UAVs'
// tracks. The result is an etdmpc.scenario/1 document (docs/scenario-format.md) that
// scenario_from_json accepts; the same options (seed included) give the same document, bit for
// bit, on any platform (the random numbers use no implementation-defined distribution).
//
// Choices, where the issue is silent:
// - Frame. The reference flies along +x, so "ahead" is +x and "across" is y. Slots are centred on
//   zero (the reference is the formation centre's path) and agents are numbered 1..N in slot
//   order, which is also the order the line and ring topologies chain them in.
// - wedge: a leader with two wings trailing behind it at 45 degrees (the angle of the paper's
//   examples), consecutive wing slots `spacing` apart. Slot order runs from the right wing's tip
//   (-y) through the leader to the left wing's tip, so chain neighbours are adjacent; the left
//   wing takes the extra slot when N - 1 is odd. Across the wings slots are >= sqrt(2)*spacing
//   apart, so the nearest neighbour of every slot is at exactly `spacing`.
// - line: abreast, perpendicular to the reference, `spacing` apart, y increasing with the id.
// - grid: ceil(sqrt(N)) columns across, rows behind one another, `spacing` apart; slots are
//   numbered boustrophedon (each row reverses the last), so chain neighbours are adjacent. The
//   last row may be partial (filled from the side the previous row ended on).
// - ring: on a circle whose chord between consecutive slots is `spacing`
//   (radius spacing / (2 sin(pi/N))), slot 1 ahead of the centre, counter-clockwise.
//   hexagon: the ring of N = 6 (any other N is refused).
// - Reference. straight: the line from the origin along +x at 150 m/s. turning: the same, then
//   from t = 45 s (after the formation has settled) a left turn of 60 degrees at a constant
//   rate (an "arcs" reference): rate = min(0.035 rad/s, 0.5 min(v_max - v, v - v_min) / r),
//   r the largest slot distance from the centre, so that a UAV keeping its slot in the path
//   frame needs at most half the airspeed margin (its speed is about v (1 +- rate r / v)); the
//   turn lasts 60 degrees / rate, at most 60 s (the angle is cut to 60 s x rate when the rate is
//   lower). Offsets: in the world frame (default) or the path frame (--offsets-frame path: the
//   formation turns with the path; the trigger then uses E3-ahead over the whole horizon, K
//   periods, instead of E3: measured on turning path-frame families, E3 settles 32 % of runs,
//   E3-ahead 100 % at the same solve fraction, docs/design.md). The same where the passage
//   plan moves slots round a zone (worked out from the written scenario, as the flight will):
//   the planned formation changes there too.
// - Topology. line: the chain 1-2-...-N. ring: the chain and the edge N-1 (for N = 2 the two
//   coincide: one edge). knn:K: each agent linked to its K nearest slots, then symmetrised;
//   distances are compared in micrometres and ties go to the lower id, so rounding noise never
//   decides between equally near slots. If that leaves the graph disconnected, the nearest pair
//   of slots between two components is linked, repeatedly (Kruskal), until it is connected, and
//   the description says how many edges that added. (With the four formations here this never
//   happens: every slot but the first has its predecessor among its nearest, at `spacing`, so
//   the lowest-id nearest slot always has a lower id and the graph contains a spanning tree;
//   the safeguard is for slots given to knn_topology directly.) complete: every pair.
//   Offsets p_ij^d = s_i - s_j on every edge (consistent around every cycle by construction).
// - Initial states: position = slot + reference start + uniform noise in [-scatter, scatter] on
//   each axis; heading = the reference's direction + U(-0.3, 0.3) rad; airspeed U(120, 180) m/s.
//   Rounded to 0.01 m, 1e-4 rad and 0.01 m/s so the file reads like the paper's Table 1.
// - Random numbers: std::mt19937_64 seeded with `seed` (its output sequence is fixed by the
//   standard); u = (x >> 11) * 2^-53 in [0, 1). Draws: per agent in id order px, py, theta, v;
//   then the zones. The scenario's own "seed" (the runs' PSO seed) is set to `seed` too.
// - Zones: radius 800 m, d_safe = R + 200 m, centred on a uniformly drawn agent's nominal track
//   (the line y = reference start y + slot y that the agent flies when in formation), 5 to 12 km
//   (uniform) ahead of the formation's leading slot along the reference: x = start x + max slot
//   x + U(5000, 12000). Measured from the front rather than from the centre, so that a deep
//   formation (a 1000-UAV grid is 31 km long) does not start inside the zones; a front-row UAV
//   reaches them after 33-80 s of the 108 s flight at 150 m/s. A candidate is refused if its d_safe
//   disc meets another zone's (centres < 2 d_safe apart: the zones never overlap, nor do their
//   penalty regions) or contains an initial position; after 1000 (Z + 1) candidates the generator
//   gives up with an InputError naming --zones. weights.mu = 3e10 (Example 3's) when there are
//   zones.
// - The controller: the slot form of the centroid term (centroid_term "slot") and the event
//   trigger's thresholds halved against Example 1's (eps_p = 15 m, eps_O = 10 m, against the
//   30 m the suite judges by): the configuration the formation suite shows best
//   (docs/design.md, "Controller options"); Example 1's cost (21) and 30/20 m thresholds leave
//   the centre hundreds of metres off at N >= 10 and save no solves at N = 30.
// - Everything else is Example 1's (data/scenarios/paper-example-1.json), hard-coded below so
//   the generator reads no file; with zones the trigger gets E1 first (as Example 3's), since
//   otherwise an event-triggered UAV would not re-solve on entering a zone's safe distance.
// - With a turning reference the zones are placed along the path: the point of the reference
//   the same 5-12 km ahead of the front (arc length), plus the across distance along the
//   path's left normal there (on-track: a UAV's slot projected on that normal; beside: past
//   the outermost projection; on-route: uniform within +-(R + W/2) of the middle of the
//   projections, W their spread).
//   Variants "time-triggered" (distributed, always) and "centralized", as in the examples.
// Bad options throw InputError whose path is the command-line flag ("--agents", ...).
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

namespace etdmpc::problems {

/// Example 1's choices (data/scenarios/paper-example-1.json) and Example 3's zone weight, plus
/// the generator's own defaults; named so the generator has no file dependency.
namespace generator_defaults {
// Example 1: timing.
inline constexpr double kPredictionHorizonS = 4.0;  ///< Tp
inline constexpr double kUpdatePeriodS = 0.5;       ///< delta
inline constexpr double kDurationS = 108.0;         ///< 216 update instants
inline constexpr int kQuadratureSubsteps = 5;
// Example 1: weights of cost (21) and the control-effort term.
inline constexpr double kAlpha = 1.0;
inline constexpr double kBeta = 1.0;
inline constexpr double kGamma = 100.0;
// Example 3: the no-fly-zone penalty weight (28).
inline constexpr double kMu = 3e10;
// Example 1: limits.
inline constexpr double kAMax = 10.0;      ///< m/s^2
inline constexpr double kOmegaMax = 0.15;  ///< rad/s
inline constexpr double kVMin = 60.0;      ///< m/s
inline constexpr double kVMax = 250.0;     ///< m/s
// Example 1: PSO M x NIT and the event trigger E3, E4, E6; ours: its thresholds and the
// centroid term (see above).
inline constexpr int kParticles = 40;
inline constexpr int kIterations = 100;
inline constexpr double kEpsP = 15.0;                 ///< m, E3 (Example 1: 30)
inline constexpr double kEpsO = 10.0;                 ///< m, E4 (Example 1: 20)
inline constexpr const char* kCentroidTerm = "slot";  ///< Example 1: "paper"
// Example 1: the reference's speed along +x (its start is ours: the origin).
inline constexpr double kReferenceSpeed = 150.0;  ///< m/s
// Ours.
inline constexpr double kSpacing = 1000.0;  ///< m, the paper's offset components
inline constexpr double kScatter = 300.0;   ///< m, half-width of the position noise
/// The largest --spacing and --scatter (m): 1000 km keeps every coordinate, offset and squared
/// distance of a 10000-UAV formation far from overflow, and is beyond any formation flight.
inline constexpr double kMaxDistance = 1e6;
/// The most zones (--zones): each is placed and checked against the others and the tracks.
inline constexpr int kMaxZones = 1000;
inline constexpr double kHeadingSpread = 0.3;     ///< rad, half-width of the heading noise
inline constexpr double kAirspeedLow = 120.0;     ///< m/s
inline constexpr double kAirspeedHigh = 180.0;    ///< m/s
inline constexpr double kZoneRadius = 800.0;      ///< m
inline constexpr double kZoneSafeMargin = 200.0;  ///< m, d_safe = R + margin
inline constexpr double kZoneAheadMin = 5000.0;   ///< m ahead of the leading slot
inline constexpr double kZoneAheadMax = 12000.0;  ///< m ahead of the leading slot
inline constexpr double kZoneBesideMin = 150.0;   ///< m from the outermost track to the edge
inline constexpr double kZoneBesideMax = 400.0;   ///< m
inline constexpr double kTurnStartS = 45.0;       ///< s, the turning reference's turn
inline constexpr double kTurnAngle = 1.0471975511965976;  ///< rad, 60 degrees, left
inline constexpr double kTurnRateMax = 0.035;             ///< rad/s (2 degrees/s)
inline constexpr double kTurnDurationMax = 60.0;          ///< s
inline constexpr int kMaxAgents = 100000;
}  // namespace generator_defaults

struct GeneratorOptions {
  int agents = 3;                   ///< N >= 2
  std::string formation = "wedge";  ///< "wedge" | "line" | "grid" | "ring" | "hexagon" (N = 6)
  std::string topology = "line";    ///< "line" | "ring" | "knn:K" (1 <= K <= N-1) | "complete"
  int zones = 0;                    ///< Z >= 0
  std::int64_t seed = 1;            ///< >= 0
  double spacing = generator_defaults::kSpacing;  ///< m, > 0
  double scatter = generator_defaults::kScatter;  ///< m, >= 0
  /// "on-track": centred on a UAV's nominal track (the formation must split or detour);
  /// "on-route": its centre uniform within +-(R + W/2) of the middle of the formation's width W
  /// across the route (from the edge touching one outermost track to touching the other);
  /// "beside": beside the formation's outermost track, its edge 150 to 400 m (uniform) out from
  /// it, on a uniformly drawn side (the formation can pass it in formation).
  std::string zone_placement = "on-track";
  std::string reference = "straight";   ///< "straight" | "turning" (see above)
  std::string offsets_frame = "world";  ///< "world" | "path": the scenario's offsets_frame
};

/// The scenario document, named "generated-<formation>-<N>-<topology>" (knn:K written knnK, so
/// the name is safe in file names), its description listing every choice. Throws InputError
/// naming the flag ("--agents", "--formation", "--topology", "--zones", "--seed", "--spacing",
/// "--scatter", "--reference", "--offsets-frame") for a bad option, or "--zones" when the zones
/// cannot all be placed.
nlohmann::json generate_scenario(const GeneratorOptions& options);

/// The formation's slots s_1..s_N (index 0 is id 1), centred on zero, as described above.
/// Throws InputError at "--formation" for an unknown name.
std::vector<Eigen::Vector2d> formation_slots(const std::string& formation, int agents,
                                             double spacing);

struct KnnTopology {
  std::vector<std::pair<int, int>> edges;  ///< (i, j), 0-based, i < j, sorted
  int added = 0;                           ///< edges added between components to connect the graph
};
/// Each slot linked to its k nearest (ties to the lower index), symmetrised, then connected by
/// nearest pairs between components. Throws InputError at "--topology" unless 1 <= k <= N - 1.
KnnTopology knn_topology(const std::vector<Eigen::Vector2d>& slots, int k);

}  // namespace etdmpc::problems
