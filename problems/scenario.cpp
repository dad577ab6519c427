#include "problems/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <queue>
#include <sstream>
#include <unordered_map>

#include "common/did_you_mean.hpp"
#include "common/input_error.hpp"
#include "common/json_path.hpp"
#include "common/json_reader.hpp"

namespace etdmpc::problems {

using nlohmann::json;

namespace {

constexpr const char* kSchema = "etdmpc.scenario/1";

// Message text; numbers with up to 15 significant digits (60, not 60.000000).
template <typename... Args>
std::string cat(const Args&... args) {
  std::ostringstream out;
  out.precision(15);
  (out << ... << args);
  return out.str();
}

template <typename... Args>
[[noreturn]] void fail(const std::string& path, const Args&... args) {
  throw InputError(path, cat(args...));
}

std::string vec_text(const Eigen::Vector2d& v) { return cat("[", v.x(), ", ", v.y(), "]"); }
json vec_json(const Eigen::Vector2d& v) { return json::array({v.x(), v.y()}); }

template <typename T>
std::string join(const std::vector<T>& items) {
  std::string out;
  for (const T& item : items) out += cat(out.empty() ? "" : ", ", item);
  return out;
}

Eigen::Vector2d read_vector(JsonObjectReader& r, std::string_view key) {
  const std::vector<double> v = r.numbers(key, 2);
  return {v[0], v[1]};
}

// A number that must be > 0 (or >= 0 when `zero_ok`); `fallback` makes the field optional.
double bounded(JsonObjectReader& r, std::string_view key, bool zero_ok,
               std::optional<double> fallback = std::nullopt) {
  if (fallback && !r.has(key)) return *fallback;
  const double x = r.number(key);
  if (zero_ok ? x < 0.0 : x <= 0.0) {
    fail(join_path(r.path(), key), x, zero_ok ? " must be >= 0" : " must be > 0");
  }
  return x;
}

Timing read_timing(const json& value) {
  auto r =
      open_object(value, "timing",
                  {"prediction_horizon_s", "update_period_s", "duration_s", "quadrature_substeps"});
  Timing t;
  t.prediction_horizon = bounded(r, "prediction_horizon_s", false);
  t.update_period = bounded(r, "update_period_s", false);
  t.duration = bounded(r, "duration_s", false, 108.0);
  // Controls are piecewise constant on delta, so Tp = K delta with a whole K >= 1 (Section II).
  const double k = std::round(t.prediction_horizon / t.update_period);
  if (k < 1.0 ||
      std::abs(t.prediction_horizon - k * t.update_period) > 1e-9 * t.prediction_horizon) {
    fail("timing.prediction_horizon_s", t.prediction_horizon,
         " s is not a whole multiple of timing.update_period_s = ", t.update_period,
         " s; expected Tp = K * delta with a whole K >= 1");
  }
  if (t.duration < t.update_period) {
    fail("timing.duration_s", t.duration,
         " s is shorter than timing.update_period_s = ", t.update_period,
         " s; expected at least one period");
  }
  const std::int64_t substeps = r.integer_or("quadrature_substeps", 5);
  if (substeps < 1 || substeps > 10000) {
    fail("timing.quadrature_substeps", substeps, " is outside [1, 10000] (sub-steps per delta)");
  }
  t.quadrature_substeps = static_cast<int>(substeps);
  // Counts the program works in (ints, and arrays of them): bounded here, in doubles, before
  // anything is sized by them. Memory is bounded by the flight as a whole (mpc/flight_size.hpp).
  if (k > kMaxIntervals) {
    fail("timing.prediction_horizon_s", t.prediction_horizon, " s is more than K = ", kMaxIntervals,
         " periods of timing.update_period_s = ", t.update_period,
         " s; expected K <= ", kMaxIntervals);
  }
  if (k * static_cast<double>(substeps) > kMaxNodes) {
    fail("timing.quadrature_substeps", substeps, " sub-steps on each of K = ", k, " periods make ",
         k * static_cast<double>(substeps), " quadrature nodes per prediction; expected at most ",
         kMaxNodes);
  }
  if (std::ceil((t.duration - 1e-9) / t.update_period) > kMaxInstants) {
    fail("timing.duration_s", t.duration, " s is more than ", kMaxInstants,
         " periods of timing.update_period_s = ", t.update_period, " s; expected at most ",
         kMaxInstants, " update instants");
  }
  return t;
}

/// The reference against the limits: one no UAV can keep up with (faster than v_max on some
/// stretch) is refused, not flown into costs that overflow. Its speed is the fastest chord
/// between consecutive waypoints (a line's and arcs' first second: their speed).
void check_reference_speed(const ReferenceTrajectory& reference, const UnicycleLimits& limits) {
  const auto& w = reference.waypoints();
  for (std::size_t k = 1; k < w.size(); ++k) {
    const Eigen::Vector2d chord = w[k].position - w[k - 1].position;
    const double speed = std::hypot(chord.x(), chord.y()) / (w[k].t - w[k - 1].t);
    if (!(speed <= limits.v_max)) {
      const bool polyline = reference.to_json().at("type") == "polyline";
      fail(polyline ? index_path("reference.waypoints", k) : std::string("reference.velocity"),
           "its speed ", speed, " m/s", polyline ? " (from the waypoint before)" : "",
           " is past limits.v_max = ", limits.v_max,
           " m/s: no UAV could keep up; slow the reference or raise limits.v_max");
    }
  }
}

UnicycleLimits read_limits(const json& value) {
  auto r = open_object(value, "limits", {"a_max", "omega_max", "v_min", "v_max"});
  UnicycleLimits l;
  l.a_max = bounded(r, "a_max", false);
  l.omega_max = bounded(r, "omega_max", false);
  l.v_min = bounded(r, "v_min", true);
  l.v_max = r.number("v_max");
  if (!(l.v_max > l.v_min)) {
    fail("limits.v_max", l.v_max, " must be greater than limits.v_min = ", l.v_min);
  }
  return l;
}

std::vector<NoFlyZone> read_zones(const json* value) {
  std::vector<NoFlyZone> zones;
  if (value == nullptr) return zones;
  const json& array = expect_array(*value, "zones");
  for (std::size_t k = 0; k < array.size(); ++k) {
    auto r = open_object(array[k], index_path("zones", k), {"center", "radius", "d_safe"});
    NoFlyZone z;
    z.center = read_vector(r, "center");
    z.radius = bounded(r, "radius", false);
    z.d_safe = r.number("d_safe");
    if (z.d_safe < z.radius) {  // the penalty (28) must act before the boundary is reached
      fail(r.path() + ".d_safe", z.d_safe, " is less than ", r.path(), ".radius = ", z.radius,
           "; expected d_safe >= radius");
    }
    zones.push_back(z);
  }
  return zones;
}

ZoneModel read_zone_model(JsonObjectReader& top) {
  const std::string name = top.string_or("zone_model", "paper-penalty");
  for (ZoneModel m : {ZoneModel::kPaperPenalty, ZoneModel::kClearanceConstraint}) {
    if (name == to_string(m)) return m;
  }
  fail("zone_model", unknown_name("zone model", name, {"paper-penalty", "clearance-constraint"}));
}

OffsetsFrame read_offsets_frame(JsonObjectReader& top) {
  const std::string name = top.string_or("offsets_frame", "world");
  for (OffsetsFrame f : {OffsetsFrame::kWorld, OffsetsFrame::kPath}) {
    if (name == to_string(f)) return f;
  }
  fail("offsets_frame", unknown_name("offsets frame", name, {"world", "path"}));
}

ZoneDetour read_zone_detour(JsonObjectReader& top) {
  const std::string name = top.string_or("zone_detour", "none");
  for (ZoneDetour d : {ZoneDetour::kNone, ZoneDetour::kLateral}) {
    if (name == to_string(d)) return d;
  }
  fail("zone_detour", unknown_name("zone detour", name, {"none", "lateral"}));
}

// A file that does not say gets the slot term: (21) chatters on rings and leaves the centre of
// larger formations hundreds of metres off (docs/design.md, "Controller options"); the paper's
// scenario files say "paper".
CentroidTerm read_centroid_term(JsonObjectReader& top) {
  const std::string name = top.string_or("centroid_term", to_string(CentroidTerm::kSlot));
  for (CentroidTerm t : {CentroidTerm::kPaper, CentroidTerm::kSlot, CentroidTerm::kOwnShare}) {
    if (name == to_string(t)) return t;
  }
  fail("centroid_term", unknown_name("centroid term", name, centroid_term_names()));
}

FormationWeights read_weights(const json& value, bool has_zones) {
  auto r = open_object(value, "weights",
                       {"alpha", "beta", "mu", "gamma", "consistency", "control_rate"});
  FormationWeights w;
  w.alpha = bounded(r, "alpha", true);
  w.beta = bounded(r, "beta", true);
  if (w.alpha == 0.0 && w.beta == 0.0) {
    throw InputError("weights", "alpha and beta are both 0; at least one must be > 0 (cost (21))");
  }
  if (has_zones) {  // without mu the no-fly-zone penalty (28) would be switched off silently
    if (!r.has("mu")) fail("weights.mu", "missing; required (> 0) because zones is non-empty");
    w.mu = bounded(r, "mu", false);
  } else {
    w.mu = bounded(r, "mu", true, 0.0);
  }
  w.gamma = bounded(r, "gamma", true, 0.0);
  w.consistency = bounded(r, "consistency", true, 0.0);
  w.control_rate = bounded(r, "control_rate", true, 0.0);
  return w;
}

// Agent id -> index into Scenario::agents, built while reading the agents: references to agents
// (neighbours, offsets) are resolved through it in constant time, so reading a scenario stays
// near-linear in its size (Scenario::index_of is a linear search).
using IdIndex = std::unordered_map<std::int64_t, int>;

// Reads ids and states; the neighbour lists come back as ids, resolved by resolve_neighbors.
std::vector<std::vector<std::int64_t>> read_agents(const json& value, Scenario& s, IdIndex& ids) {
  const json& array = expect_array(value, "agents");
  if (array.empty()) throw InputError("agents", "empty; expected at least one agent");
  std::vector<std::vector<std::int64_t>> neighbor_ids;
  for (std::size_t k = 0; k < array.size(); ++k) {
    const std::string path = index_path("agents", k);
    auto r = open_object(array[k], path, {"id", "state", "neighbors"});
    const std::int64_t id = r.integer("id");
    if (id < 1 || id > std::numeric_limits<int>::max()) {
      fail(path + ".id", id, " is not a valid id; expected a positive integer");
    }
    if (const auto [it, fresh] = ids.try_emplace(id, static_cast<int>(k)); !fresh) {
      fail(path + ".id", "id ", id, " is already used by agents[", it->second,
           "]; ids must be unique");
    }
    auto state = open_object(r.value("state"), path + ".state", {"px", "py", "theta", "v"});
    AgentSpec a;
    a.id = static_cast<int>(id);
    a.initial_state = {state.number("px"), state.number("py"), state.number("theta"),
                       state.number("v")};
    if (a.initial_state.v < s.limits.v_min || a.initial_state.v > s.limits.v_max) {
      fail(path + ".state.v", a.initial_state.v, " is outside [limits.v_min, limits.v_max] = [",
           s.limits.v_min, ", ", s.limits.v_max, "]");
    }
    const json& list = expect_array(r.value("neighbors"), path + ".neighbors");
    neighbor_ids.emplace_back();
    for (std::size_t n = 0; n < list.size(); ++n) {
      neighbor_ids.back().push_back(expect_integer(list[n], index_path(path + ".neighbors", n)));
    }
    s.agents.push_back(a);
  }
  return neighbor_ids;
}

// The index of a referenced agent id, or an error naming the reference.
int resolve_id(const Scenario& s, const IdIndex& index, std::int64_t id, const std::string& path) {
  if (const auto it = index.find(id); it != index.end()) return it->second;
  std::vector<int> ids;
  for (const AgentSpec& a : s.agents) ids.push_back(a.id);
  fail(path, "agent ", id, " is not defined; known ids: ", join(ids));
}

// Resolves N_i from ids to indices: each a known agent other than i, listed once.
void resolve_neighbors(Scenario& s, const IdIndex& ids,
                       const std::vector<std::vector<std::int64_t>>& neighbor_ids) {
  std::vector<std::size_t> listed_by(s.agents.size(), s.agents.size());  // last lister of b
  for (std::size_t a = 0; a < s.agents.size(); ++a) {
    const std::string path = index_path("agents", a) + ".neighbors";
    std::vector<int>& neighbors = s.agents[a].neighbors;
    for (std::size_t n = 0; n < neighbor_ids[a].size(); ++n) {
      const std::string entry = index_path(path, n);
      const int b = resolve_id(s, ids, neighbor_ids[a][n], entry);
      if (b == static_cast<int>(a)) fail(entry, "agent ", s.agents[a].id, " lists itself");
      if (listed_by[b] == a) fail(entry, "agent ", s.agents[b].id, " is listed twice");
      listed_by[b] = a;
      neighbors.push_back(b);
    }
  }
}

// The information exchange (18)-(20) needs an undirected graph, and relaying estimates of
// non-neighbours needs it connected.
void check_topology(const Scenario& s) {
  std::vector<std::vector<int>> sorted;  // binary search keeps this O(E log degree)
  sorted.reserve(s.agents.size());
  for (const AgentSpec& agent : s.agents) {
    sorted.push_back(agent.neighbors);
    std::sort(sorted.back().begin(), sorted.back().end());
  }
  for (std::size_t a = 0; a < s.agents.size(); ++a) {
    for (int b : s.agents[a].neighbors) {
      if (std::binary_search(sorted[b].begin(), sorted[b].end(), static_cast<int>(a))) continue;
      const int i = s.agents[a].id, j = s.agents[b].id;
      fail(index_path("agents", a) + ".neighbors", "agent ", i, " lists ", j,
           " as a neighbour but agent ", j, " does not list ", i,
           "; the topology must be undirected");
    }
  }
  std::vector<bool> reached(s.agents.size(), false);
  std::queue<int> queue;
  reached[0] = true;
  for (queue.push(0); !queue.empty(); queue.pop()) {
    for (int b : s.agents[queue.front()].neighbors) {
      if (!reached[b]) {
        reached[b] = true;
        queue.push(b);
      }
    }
  }
  std::vector<int> unreached;
  for (std::size_t a = 0; a < s.agents.size(); ++a) {
    if (!reached[a]) unreached.push_back(s.agents[a].id);
  }
  if (!unreached.empty()) {
    fail("agents", "the topology is disconnected: agent(s) ", join(unreached),
         " cannot be reached from agent ", s.agents[0].id, " through neighbours");
  }
}

struct OffsetEntry {
  int i, j;           // indices, i < j
  Eigen::Vector2d p;  // p_ij^d for this orientation
  std::size_t entry;  // position in desired_offsets
  bool flipped;       // the file gave p_ji
};

std::string offset_name(const Scenario& s, int i, int j) {
  const int a = s.agents[i].id, b = s.agents[j].id;
  return cat("p_", a, a < 10 && b < 10 ? "" : ",", b);
}

std::vector<OffsetEntry> read_offset_entries(const json& value, const Scenario& s,
                                             const IdIndex& ids) {
  const json& array = expect_array(value, "desired_offsets");
  std::vector<OffsetEntry> entries;
  std::map<std::pair<int, int>, std::size_t> by_pair;  // -> index into entries
  for (std::size_t k = 0; k < array.size(); ++k) {
    const std::string path = index_path("desired_offsets", k);
    auto r = open_object(array[k], path, {"i", "j", "p_ij"});
    const int i = resolve_id(s, ids, r.integer("i"), path + ".i");
    const int j = resolve_id(s, ids, r.integer("j"), path + ".j");
    if (i == j) fail(path + ".j", "equals i; an offset relates two different agents");
    const Eigen::Vector2d p = read_vector(r, "p_ij");
    OffsetEntry e{std::min(i, j), std::max(i, j), i < j ? p : Eigen::Vector2d(-p), k, i > j};
    const auto [it, inserted] = by_pair.try_emplace({e.i, e.j}, entries.size());
    if (inserted) {
      entries.push_back(e);
      continue;
    }
    const OffsetEntry& first = entries[it->second];
    const std::string first_path = index_path("desired_offsets", first.entry);
    if (first.flipped == e.flipped) {
      fail(path, "duplicate offset ", offset_name(s, i, j), "; already given at ", first_path);
    }
    if ((first.p - e.p).norm() > 1e-6) {  // p_ji must be -p_ij
      fail(path + ".p_ij", offset_name(s, i, j), " = ", vec_text(p), " is not -",
           offset_name(s, j, i), " = ", vec_text(i < j ? first.p : -first.p), " (", first_path,
           "); expected p_ji = -p_ij");
    }
  }
  return entries;
}

// Slot positions with p_ij^d = s_i - s_j, by BFS over all offsets; every offset off the BFS tree
// closes a cycle and must agree with the slots (otherwise no formation satisfies them all).
std::vector<Eigen::Vector2d> solve_slots(const Scenario& s,
                                         const std::vector<OffsetEntry>& entries) {
  const std::size_t n = s.agents.size();
  std::vector<std::vector<std::pair<int, Eigen::Vector2d>>> adjacent(n);  // (other, p_self,other)
  for (const OffsetEntry& e : entries) {
    adjacent[e.i].emplace_back(e.j, e.p);
    adjacent[e.j].emplace_back(e.i, -e.p);
  }
  std::vector<Eigen::Vector2d> slots(n, Eigen::Vector2d::Zero());
  std::vector<bool> placed(n, false);
  for (std::size_t root = 0; root < n; ++root) {
    if (placed[root]) continue;
    placed[root] = true;
    std::queue<int> queue;
    for (queue.push(static_cast<int>(root)); !queue.empty(); queue.pop()) {
      const int u = queue.front();
      for (const auto& [v, p_uv] : adjacent[u]) {
        if (placed[v]) continue;
        placed[v] = true;
        slots[v] = slots[u] - p_uv;  // p_uv = s_u - s_v
        queue.push(v);
      }
    }
  }
  for (const OffsetEntry& e : entries) {
    const Eigen::Vector2d implied = slots[e.i] - slots[e.j];
    const double mismatch = (implied - e.p).norm();
    if (mismatch > 1e-6 * (1.0 + e.p.norm())) {
      const int a = e.flipped ? e.j : e.i, b = e.flipped ? e.i : e.j;
      const double sign = e.flipped ? -1.0 : 1.0;
      fail(index_path("desired_offsets", e.entry), offset_name(s, a, b), " = ",
           vec_text(sign * e.p), " disagrees by ", mismatch,
           " m around a cycle with the other offsets, which give ", vec_text(sign * implied),
           "; offsets around every cycle must sum to zero");
    }
  }
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& slot : slots) mean += slot / static_cast<double>(n);
  for (auto& slot : slots) slot -= mean;
  return slots;
}

void read_offsets(const json& value, Scenario& s, const IdIndex& ids) {
  const std::vector<OffsetEntry> entries = read_offset_entries(value, s, ids);
  // Looked up by (i, j), i < j: linear search would make reading O(edges^2), which a generated
  // 1000-UAV complete topology (half a million edges) cannot afford.
  std::map<std::pair<int, int>, const OffsetEntry*> by_pair;
  for (const OffsetEntry& e : entries) by_pair.emplace(std::pair{e.i, e.j}, &e);
  auto find = [&](int i, int j) -> const OffsetEntry* {
    const auto it = by_pair.find({std::min(i, j), std::max(i, j)});
    return it == by_pair.end() ? nullptr : it->second;
  };
  for (const auto& [i, j] : s.edges()) {
    if (find(i, j) != nullptr) continue;
    const int a = s.agents[i].id, b = s.agents[j].id;
    fail("desired_offsets", "no offset for the neighbours ", a, " and ", b, "; add {\"i\": ", a,
         ", \"j\": ", b, ", \"p_ij\": [x, y]}");
  }
  s.slots = solve_slots(s, entries);
  for (std::size_t a = 0; a < s.agents.size(); ++a) {
    for (int b : s.agents[a].neighbors) {
      const auto e = find(static_cast<int>(a), b);
      s.agents[a].offsets.push_back(static_cast<int>(a) < b ? e->p : Eigen::Vector2d(-e->p));
    }
  }
  const auto edges = s.edges();  // sorted
  for (const OffsetEntry& e : entries) {
    if (!std::binary_search(edges.begin(), edges.end(), std::pair{e.i, e.j})) {
      s.non_edge_offsets.push_back({e.i, e.j, e.p});
    }
  }
}

// A spec stored as-is for another component, which validates it; here it must be an object.
json read_spec(const json* value, const std::string& path, const json& fallback,
               const char* required = nullptr) {
  if (value == nullptr) return fallback;
  JsonObjectReader r(*value, path);
  if (required != nullptr) r.string(required);
  return *value;
}

Safety read_safety(const json* value) {
  Safety s;
  if (value == nullptr) return s;
  auto r = open_object(*value, "safety", {"avoidance", "margin_m", "unsafe_zones"});
  const std::string avoidance = r.string_or("avoidance", "escape-turn");
  if (avoidance != "escape-turn" && avoidance != "off") {
    fail("safety.avoidance", unknown_name("avoidance", avoidance, {"escape-turn", "off"}));
  }
  s.escape_turn = avoidance == "escape-turn";
  s.margin = bounded(r, "margin_m", true, s.margin);
  const std::string unsafe = r.string_or("unsafe_zones", "refuse");
  if (unsafe != "refuse" && unsafe != "warn") {
    fail("safety.unsafe_zones", unknown_name("unsafe-zone handling", unsafe, {"refuse", "warn"}));
  }
  s.warn_unsafe_zones = unsafe == "warn";
  return s;
}

PassagePlanSettings read_passage_plan(const json* value) {
  PassagePlanSettings p;
  if (value == nullptr) return p;
  auto r = open_object(*value, "passage_plan", {"enabled", "margin_m", "limit_margin", "sides"});
  p.enabled = r.boolean_or("enabled", p.enabled);
  const std::string sides = r.string_or("sides", "together");
  if (sides != "together" && sides != "zone-by-zone") {
    fail("passage_plan.sides", unknown_name("way to decide sides", sides,
                                            {"together", "zone-by-zone"}));
  }
  p.sides_together = sides == "together";
  p.margin = bounded(r, "margin_m", true, p.margin);
  p.limit_margin = bounded(r, "limit_margin", true, p.limit_margin);
  if (p.limit_margin >= 1.0) {
    fail("passage_plan.limit_margin", p.limit_margin,
         " leaves nothing of the limits; expected a fraction in [0, 1), e.g. 0.1");
  }
  return p;
}

// The barriers are on for every scenario file that does not say (the paper's three say off);
// their structs default to off, so that code building problems by hand gets the plain problem.
constexpr bool kBarriersOnByDefault = true;

ZoneBarrier read_zone_barrier(const json* value) {
  ZoneBarrier b;
  b.enabled = kBarriersOnByDefault;
  if (value == nullptr) return b;
  auto r = open_object(*value, "zone_barrier", {"enabled", "gamma", "weight", "margin_m"});
  b.enabled = r.boolean_or("enabled", b.enabled);
  b.gamma = bounded(r, "gamma", false, b.gamma);
  if (b.gamma > 1.0) {
    fail("zone_barrier.gamma", b.gamma,
         " is more than the whole clearance per period; expected a fraction in (0, 1], e.g. 0.2");
  }
  b.weight = bounded(r, "weight", false, b.weight);
  b.margin = bounded(r, "margin_m", true, b.margin);
  return b;
}

SeparationBarrier read_separation(const json* value) {
  SeparationBarrier b;
  b.enabled = kBarriersOnByDefault;
  if (value == nullptr) return b;
  auto r = open_object(*value, "separation", {"enabled", "min_m", "buffer_m", "gamma", "weight"});
  b.enabled = r.boolean_or("enabled", b.enabled);
  b.min = bounded(r, "min_m", false, b.min);
  b.buffer = bounded(r, "buffer_m", true, b.buffer);
  b.gamma = bounded(r, "gamma", false, b.gamma);
  if (b.gamma > 1.0) {
    fail("separation.gamma", b.gamma,
         " is more than the whole distance per period; expected a fraction in (0, 1], e.g. 0.2");
  }
  b.weight = bounded(r, "weight", false, b.weight);
  return b;
}

Metrics read_metrics(const json* value) {
  Metrics m;
  if (value == nullptr) return m;
  auto r = open_object(*value, "metrics",
                       {"steady_after_s", "centroid_threshold_m", "pairwise_threshold_m"});
  m.steady_after = bounded(r, "steady_after_s", true, m.steady_after);
  m.centroid_threshold = bounded(r, "centroid_threshold_m", false, m.centroid_threshold);
  m.pairwise_threshold = bounded(r, "pairwise_threshold_m", false, m.pairwise_threshold);
  return m;
}

json variant_document(json document, const json& variant, const std::string& path) {
  if (const auto set = variant.find("set"); set != variant.end()) {
    apply_overrides(document, *set, path + ".set");
  }
  if (const auto c = variant.find("controller"); c != variant.end()) document["controller"] = *c;
  document.erase("variants");  // a variant's document is read without variants of its own
  return document;
}

// Checks every variant by reading the document with it applied.
json read_variants(const json& document, const json& value) {
  const json& array = expect_array(value, "variants");
  std::map<std::string, std::size_t> names;
  for (std::size_t k = 0; k < array.size(); ++k) {
    const std::string path = index_path("variants", k);
    auto r = open_object(array[k], path, {"name", "description", "controller", "set"});
    const std::string name = r.string("name");
    if (name.empty()) fail(path + ".name", "empty; expected a name");
    if (const auto [it, fresh] = names.emplace(name, k); !fresh) {
      fail(path + ".name", "\"", name, "\" is already used by variants[", it->second, "]");
    }
    r.string_or("description", "");
    try {
      scenario_from_json(variant_document(document, array[k], path));
    } catch (const InputError& e) {
      if (e.path() == "controller" && r.has("controller")) fail(path + ".controller", e.reason());
      if (e.path().rfind(path, 0) == 0) throw;  // already names the variant (a bad override)
      throw InputError(path + ".set", e.what());
    }
  }
  return array;
}

}  // namespace

int Timing::intervals() const {
  return static_cast<int>(std::lround(prediction_horizon / update_period));
}

int Timing::instants() const {
  return static_cast<int>(std::ceil((duration - 1e-9) / update_period));
}

int Scenario::index_of(int id) const {
  for (std::size_t k = 0; k < agents.size(); ++k) {
    if (agents[k].id == id) return static_cast<int>(k);
  }
  return -1;
}

std::vector<std::pair<int, int>> Scenario::edges() const {
  std::vector<std::pair<int, int>> out;
  for (std::size_t a = 0; a < agents.size(); ++a) {
    for (int b : agents[a].neighbors) {
      if (static_cast<int>(a) < b) out.emplace_back(static_cast<int>(a), b);
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

Scenario scenario_from_json(const json& document) {
  auto top = open_object(document, "",
                         {"schema",
                          "name",
                          "description",
                          "agents",
                          "desired_offsets",
                          "reference",
                          "zones",
                          "zone_model",
                          "zone_margin",
                          "zone_barrier",
                          "separation",
                          "centroid_term",
                          "offsets_frame",
                          "zone_detour",
                          "passage_plan",
                          "centralized_budget",
                          "safety",
                          "weights",
                          "limits",
                          "timing",
                          "metrics",
                          "network",
                          "wind",
                          "sensor_noise",
                          "faults",
                          "fault_detection",
                          "solver",
                          "seed",
                          "controller",
                          "trigger",
                          "variants"});
  if (const std::string schema = top.string_or("schema", kSchema); schema != kSchema) {
    fail("schema", "\"", schema, "\" is not supported; expected \"", kSchema, "\"");
  }
  Scenario s;
  s.name = top.string("name");
  if (s.name.empty()) fail("name", "empty; expected a non-empty name");
  s.description = top.string_or("description", "");
  s.limits = read_limits(top.value("limits"));
  s.timing = read_timing(top.value("timing"));
  s.zones = read_zones(top.optional("zones"));
  s.zone_model = read_zone_model(top);
  s.zone_margin = top.number_or("zone_margin", 0.0);
  if (s.zone_margin < 0.0) fail("zone_margin", s.zone_margin, " is negative; expected >= 0 m");
  s.zone_barrier = read_zone_barrier(top.optional("zone_barrier"));
  s.separation = read_separation(top.optional("separation"));
  s.centroid_term = read_centroid_term(top);
  s.offsets_frame = read_offsets_frame(top);
  s.zone_detour = read_zone_detour(top);
  s.passage = read_passage_plan(top.optional("passage_plan"));
  if (const std::string budget = top.string_or("centralized_budget", "scaled");
      budget == "same" || budget == "scaled") {
    s.scale_centralized_budget = budget == "scaled";
  } else {
    fail("centralized_budget", unknown_name("centralized budget", budget, {"scaled", "same"}));
  }
  // mu is required only where the penalty (28) is what keeps UAVs out of the zones.
  s.weights = read_weights(top.value("weights"),
                           !s.zones.empty() && s.zone_model == ZoneModel::kPaperPenalty);
  s.reference = reference_from_json(top.value("reference"), "reference");
  check_reference_speed(s.reference, s.limits);
  IdIndex ids;
  const auto neighbor_ids = read_agents(top.value("agents"), s, ids);
  resolve_neighbors(s, ids, neighbor_ids);
  check_topology(s);
  read_offsets(top.value("desired_offsets"), s, ids);
  s.solver = read_spec(top.optional("solver"), "solver", {{"backend", "pso"}}, "backend");
  const std::int64_t seed = top.integer_or("seed", 1);
  if (seed < 0) fail("seed", seed, " is negative; expected an integer >= 0");
  s.seed = static_cast<std::uint64_t>(seed);
  s.safety = read_safety(top.optional("safety"));
  s.metrics = read_metrics(top.optional("metrics"));
  {
    std::vector<std::vector<int>> neighbors;
    for (const AgentSpec& a : s.agents) neighbors.push_back(a.neighbors);
    s.network = read_network(top.optional("network"), s.agent_ids(), neighbors);
  }
  s.wind = read_wind(top.optional("wind"));
  s.sensor_noise = read_sensor_noise(top.optional("sensor_noise"));
  s.faults = read_faults(top.optional("faults"), s.agent_ids());
  s.fault_detection = read_fault_detection(top.optional("fault_detection"), s.network);
  // The controller's name is checked where controllers are made (mpc/controller.hpp).
  s.controller = top.string_or("controller", "event");
  s.trigger = read_spec(top.optional("trigger"), "trigger", {{"policy", "always"}});
  const json* variants = top.optional("variants");
  s.variants = variants == nullptr ? json::array() : read_variants(document, *variants);
  s.plan_passages();
  return s;
}

std::vector<int> Scenario::agent_ids() const {
  std::vector<int> ids;
  for (const AgentSpec& a : agents) ids.push_back(a.id);
  return ids;
}

std::string to_string(CentroidTerm term) {
  switch (term) {
    case CentroidTerm::kSlot:
      return "slot";
    case CentroidTerm::kOwnShare:
      return "own-share";
    case CentroidTerm::kPaper:
      break;
  }
  return "paper";
}

std::vector<std::string> centroid_term_names() { return {"paper", "slot", "own-share"}; }

std::string to_string(ZoneDetour detour) {
  return detour == ZoneDetour::kLateral ? "lateral" : "none";
}

std::string to_string(OffsetsFrame frame) {
  return frame == OffsetsFrame::kPath ? "path" : "world";
}

Eigen::Vector2d Scenario::offset_rotation(double t) const {
  if (!offsets_turn()) return {1.0, 0.0};
  const double angle = reference.heading(t) - reference.heading(0.0);
  return {std::cos(angle), std::sin(angle)};
}

void Scenario::plan_passages() {
  passage_plan.reset();
  if (passage.enabled && !zones.empty()) {
    passage_plan = std::make_shared<const PassagePlan>(*this, passage);
  }
}

Eigen::Vector2d Scenario::formation_center(double t) const {
  const Eigen::Vector2d p = reference.position(t);
  if (!plans_passages()) return p;
  return p + passage_plan->mean_displacement(t);
}

Eigen::Vector2d Scenario::slot_shift(int agent, double t) const {
  if (!plans_passages()) return Eigen::Vector2d::Zero();
  return passage_plan->displacement(agent, t) - passage_plan->mean_displacement(t);
}

Eigen::Vector2d Scenario::planned_offset(int agent, std::size_t neighbor, double t) const {
  const AgentSpec& a = agents[agent];
  const Eigen::Vector2d offset = offset_at(a.offsets[neighbor], t);
  if (!plans_passages()) return offset;
  return offset + passage_plan->displacement(agent, t) -
         passage_plan->displacement(a.neighbors[neighbor], t);
}

Eigen::Vector2d Scenario::planned_slot_difference(int i, int j, double t) const {
  const Eigen::Vector2d offset = offset_at(slots[i] - slots[j], t);
  if (!plans_passages()) return offset;
  return offset + passage_plan->displacement(i, t) - passage_plan->displacement(j, t);
}

std::string to_string(ZoneModel model) {
  return model == ZoneModel::kClearanceConstraint ? "clearance-constraint" : "paper-penalty";
}

Scenario read_scenario_file(const std::string& file_name) {
  return scenario_from_json(read_json_file(file_name));
}

json to_json(const Scenario& s) {
  json out = {{"schema", kSchema}, {"name", s.name}, {"description", s.description}};
  json& agents = out["agents"] = json::array();
  for (const AgentSpec& a : s.agents) {
    json neighbors = json::array();
    for (int b : a.neighbors) neighbors.push_back(s.agents[b].id);
    const auto& z = a.initial_state;
    const json state = {{"px", z.px}, {"py", z.py}, {"theta", z.theta}, {"v", z.v}};
    agents.push_back({{"id", a.id}, {"state", state}, {"neighbors", neighbors}});
  }
  json& offsets = out["desired_offsets"] = json::array();
  auto write_offset = [&](int i, int j, const Eigen::Vector2d& p) {
    offsets.push_back({{"i", s.agents[i].id}, {"j", s.agents[j].id}, {"p_ij", vec_json(p)}});
  };
  for (const auto& [i, j] : s.edges()) {
    const auto& n = s.agents[i].neighbors;
    write_offset(i, j, s.agents[i].offsets[std::find(n.begin(), n.end(), j) - n.begin()]);
  }
  for (const DesiredOffset& o : s.non_edge_offsets) write_offset(o.i, o.j, o.p_ij);
  out["reference"] = s.reference.to_json();
  json& zones = out["zones"] = json::array();
  for (const NoFlyZone& z : s.zones) {
    zones.push_back({{"center", vec_json(z.center)}, {"radius", z.radius}, {"d_safe", z.d_safe}});
  }
  out["zone_model"] = to_string(s.zone_model);
  out["zone_margin"] = s.zone_margin;
  out["zone_barrier"] = {{"enabled", s.zone_barrier.enabled},
                         {"gamma", s.zone_barrier.gamma},
                         {"weight", s.zone_barrier.weight},
                         {"margin_m", s.zone_barrier.margin}};
  out["separation"] = {{"enabled", s.separation.enabled},
                       {"min_m", s.separation.min},
                       {"buffer_m", s.separation.buffer},
                       {"gamma", s.separation.gamma},
                       {"weight", s.separation.weight}};
  const FormationWeights& w = s.weights;
  out["centroid_term"] = to_string(s.centroid_term);
  out["offsets_frame"] = to_string(s.offsets_frame);
  out["zone_detour"] = to_string(s.zone_detour);
  out["passage_plan"] = {{"enabled", s.passage.enabled},
                         {"margin_m", s.passage.margin},
                         {"limit_margin", s.passage.limit_margin},
                         {"sides", s.passage.sides_together ? "together" : "zone-by-zone"}};
  out["centralized_budget"] = s.scale_centralized_budget ? "scaled" : "same";
  out["weights"] = {{"alpha", w.alpha},
                    {"beta", w.beta},
                    {"mu", w.mu},
                    {"gamma", w.gamma},
                    {"consistency", w.consistency},
                    {"control_rate", w.control_rate}};
  const UnicycleLimits& l = s.limits;
  out["limits"] = {{"a_max", l.a_max}, {"omega_max", l.omega_max}, {"v_min", l.v_min}};
  out["limits"]["v_max"] = l.v_max;
  const Timing& t = s.timing;
  out["timing"] = {{"prediction_horizon_s", t.prediction_horizon},
                   {"update_period_s", t.update_period}};
  out["timing"]["duration_s"] = t.duration;
  out["timing"]["quadrature_substeps"] = t.quadrature_substeps;
  out["safety"] = {{"avoidance", s.safety.escape_turn ? "escape-turn" : "off"},
                   {"margin_m", s.safety.margin},
                   {"unsafe_zones", s.safety.warn_unsafe_zones ? "warn" : "refuse"}};
  out["metrics"] = {{"steady_after_s", s.metrics.steady_after},
                    {"centroid_threshold_m", s.metrics.centroid_threshold},
                    {"pairwise_threshold_m", s.metrics.pairwise_threshold}};
  // The imperfections are written only when asked for, so that a record of the paper's ideal
  // world reads as it did before they existed.
  if (const json network = to_json(s.network, s.agent_ids());
      network != to_json(NetworkModel{}, {})) {
    out["network"] = network;
  }
  if (const json wind = to_json(s.wind); wind != to_json(Wind{})) out["wind"] = wind;
  if (const json noise = to_json(s.sensor_noise); noise != to_json(SensorNoise{})) {
    out["sensor_noise"] = noise;
  }
  if (!s.faults.empty()) out["faults"] = to_json(s.faults, s.agent_ids());
  if (s.fault_detection.enabled) out["fault_detection"] = to_json(s.fault_detection);
  // A Scenario built in code may leave these unset: write the defaults the reader would use.
  out["solver"] = s.solver.is_null() ? json{{"backend", "pso"}} : s.solver;
  out["seed"] = s.seed;
  out["controller"] = s.controller.empty() ? "event" : s.controller;
  out["trigger"] = s.trigger.is_null() ? json{{"policy", "always"}} : s.trigger;
  out["variants"] = s.variants.is_null() ? json::array() : s.variants;
  return out;
}

Scenario scenario_variant(const Scenario& scenario, const std::string& variant_name) {
  std::vector<std::string> names;
  for (std::size_t k = 0; k < scenario.variants.size(); ++k) {
    const json& variant = scenario.variants[k];
    if (variant.value("name", "") != variant_name) {
      names.push_back(variant.value("name", ""));
      continue;
    }
    Scenario result =
        scenario_from_json(variant_document(to_json(scenario), variant, index_path("variants", k)));
    result.name = scenario.name + "/" + variant_name;
    if (variant.contains("description"))
      result.description = variant["description"].get<std::string>();
    return result;
  }
  fail("variants", unknown_name("variant", variant_name, names));
}

}  // namespace etdmpc::problems
