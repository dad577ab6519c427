#include "problems/fhocp_file.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "common/json_reader.hpp"

namespace etdmpc::problems {
namespace {

using nlohmann::json;

json vec_json(const Eigen::Vector2d& v) { return json::array({v.x(), v.y()}); }

json track_json(const std::vector<Eigen::Vector2d>& track) {
  json out = json::array();
  for (const auto& p : track) out.push_back(vec_json(p));
  return out;
}

json vector_json(const Eigen::VectorXd& x) {
  json out = json::array();
  for (Eigen::Index i = 0; i < x.size(); ++i) out.push_back(x[i]);
  return out;
}

Eigen::Vector2d read_pair(const json& value, const std::string& path) {
  const json& array = expect_array(value, path);
  if (array.size() != 2) {
    throw InputError(path, "expected [x, y], got " + std::to_string(array.size()) + " numbers");
  }
  return {expect_finite_number(array[0], index_path(path, 0)),
          expect_finite_number(array[1], index_path(path, 1))};
}

std::vector<Eigen::Vector2d> read_track(const json& value, const std::string& path,
                                        std::size_t nodes) {
  const json& array = expect_array(value, path);
  if (array.size() != nodes) {
    throw InputError(path, "expected " + std::to_string(nodes) +
                               " [x, y] samples (K*substeps + 1)" + ", got " +
                               std::to_string(array.size()));
  }
  std::vector<Eigen::Vector2d> track;
  track.reserve(nodes);
  for (std::size_t n = 0; n < nodes; ++n) track.push_back(read_pair(array[n], index_path(path, n)));
  return track;
}

Eigen::VectorXd read_vector(const json& value, const std::string& path, Eigen::Index size) {
  const json& array = expect_array(value, path);
  if (static_cast<Eigen::Index>(array.size()) != size) {
    throw InputError(
        path, "expected " + std::to_string(size) + " numbers, got " + std::to_string(array.size()));
  }
  Eigen::VectorXd x(size);
  for (Eigen::Index i = 0; i < size; ++i) {
    x[i] = expect_finite_number(array[static_cast<std::size_t>(i)],
                                index_path(path, static_cast<std::size_t>(i)));
  }
  return x;
}

int read_positive_int(JsonObjectReader& r, std::string_view key) {
  const std::int64_t v = r.integer(key);
  if (v < 1 || v > 100000) {
    throw InputError(join_path(r.path(), key),
                     "expected a whole number in 1..100000, got " + std::to_string(v));
  }
  return static_cast<int>(v);
}

double read_positive(JsonObjectReader& r, std::string_view key) {
  const double v = r.number(key);
  if (!(v > 0.0)) {
    throw InputError(join_path(r.path(), key), "expected a number > 0, got " + std::to_string(v));
  }
  return v;
}

double read_non_negative(JsonObjectReader& r, std::string_view key) {
  const double v = r.number(key);
  if (v < 0.0) {
    throw InputError(join_path(r.path(), key), "expected a number >= 0, got " + std::to_string(v));
  }
  return v;
}

json known_json(const KnownPoint& p) {
  return {{"x", vector_json(p.x)}, {"cost", p.cost}, {"found_by", p.found_by}};
}

KnownPoint read_known(const json& value, const std::string& path, const LocalFhocp& problem) {
  JsonObjectReader r(value, path);
  KnownPoint p;
  p.x = read_vector(r.value("x"), join_path(path, "x"), problem.dimension());
  p.cost = r.number("cost");
  p.found_by = r.string("found_by");
  r.finish();
  for (Eigen::Index i = 0; i < p.x.size(); ++i) {
    if (p.x[i] < problem.lower()[i] || p.x[i] > problem.upper()[i]) {
      throw InputError(index_path(join_path(path, "x"), static_cast<std::size_t>(i)),
                       "outside the control bounds");
    }
  }
  return p;
}

}  // namespace

json to_json(const LocalFhocpData& d) {
  json neighbors = json::array();
  for (std::size_t j = 0; j < d.neighbor_offsets.size(); ++j) {
    neighbors.push_back({{"offset", vec_json(d.neighbor_offsets[j])},
                         {"positions", track_json(d.neighbor_positions[j])}});
  }
  json zones = json::array();
  for (const NoFlyZone& z : d.zones) {
    zones.push_back({{"center", vec_json(z.center)}, {"radius", z.radius}, {"d_safe", z.d_safe}});
  }
  json out;
  out["t_c"] = d.t_c;
  out["state"] = {
      {"px", d.state.px}, {"py", d.state.py}, {"theta", d.state.theta}, {"v", d.state.v}};
  out["intervals"] = d.intervals;
  out["delta"] = d.delta;
  out["substeps"] = d.substeps;
  out["limits"] = {{"a_max", d.limits.a_max},
                   {"omega_max", d.limits.omega_max},
                   {"v_min", d.limits.v_min},
                   {"v_max", d.limits.v_max}};
  out["weights"] = {{"alpha", d.weights.alpha},
                    {"beta", d.weights.beta},
                    {"mu", d.weights.mu},
                    {"gamma", d.weights.gamma}};
  // The optional terms are written only when used, so files of (21)'s problem stay as they were.
  if (d.weights.consistency != 0.0) out["weights"]["consistency"] = d.weights.consistency;
  if (d.weights.control_rate != 0.0) out["weights"]["control_rate"] = d.weights.control_rate;
  out["num_agents"] = d.num_agents;
  out["neighbors"] = neighbors;
  out["others_sum"] = track_json(d.others_sum);
  out["reference"] = track_json(d.reference);
  if (!d.offset_rotation.empty()) out["offset_rotation"] = track_json(d.offset_rotation);
  out["zones"] = zones;
  out["zone_model"] = to_string(d.zone_model);
  out["zone_margin"] = d.zone_margin;
  if (d.zone_barrier.enabled) {
    out["zone_barrier"] = {{"gamma", d.zone_barrier.gamma},
                           {"weight", d.zone_barrier.weight},
                           {"margin_m", d.zone_barrier.margin}};
  }
  if (!d.separation_tracks.empty()) {
    out["separation"] = {{"min_m", d.separation.min},
                         {"gamma", d.separation.gamma},
                         {"weight", d.separation.weight}};
    json tracks = json::array();
    for (const auto& track : d.separation_tracks) tracks.push_back(track_json(track));
    out["separation_tracks"] = tracks;
  }
  if (d.centroid_term != CentroidTerm::kPaper) out["centroid_term"] = to_string(d.centroid_term);
  if (d.centroid_term == CentroidTerm::kSlot) out["slot"] = vec_json(d.slot);
  if (d.zone_detour != ZoneDetour::kNone) out["zone_detour"] = to_string(d.zone_detour);
  if (d.needs_own_track()) out["own_track"] = track_json(d.own_track);
  if (!d.slot_shift.empty()) {
    out["slot_shift"] = track_json(d.slot_shift);
    json shifts = json::array();
    for (const auto& shift : d.neighbor_slot_shifts) shifts.push_back(track_json(shift));
    out["neighbor_slot_shifts"] = shifts;
  }
  if (d.weights.control_rate != 0.0) {
    out["previous_control"] = {d.previous_control.a, d.previous_control.omega};
  }
  return out;
}

LocalFhocpData local_fhocp_data_from_json(const json& value, const std::string& path) {
  JsonObjectReader r(value, path);
  LocalFhocpData d;
  d.t_c = r.number("t_c");
  {
    JsonObjectReader s(r.value("state"), join_path(path, "state"));
    d.state = {s.number("px"), s.number("py"), s.number("theta"), s.number("v")};
    s.finish();
  }
  d.intervals = read_positive_int(r, "intervals");
  d.delta = read_positive(r, "delta");
  d.substeps = read_positive_int(r, "substeps");
  {
    JsonObjectReader l(r.value("limits"), join_path(path, "limits"));
    d.limits = {read_positive(l, "a_max"), read_positive(l, "omega_max"), l.number("v_min"),
                l.number("v_max")};
    l.finish();
  }
  {
    JsonObjectReader w(r.value("weights"), join_path(path, "weights"));
    d.weights = {read_non_negative(w, "alpha"), read_non_negative(w, "beta"),
                 read_non_negative(w, "mu"), read_non_negative(w, "gamma")};
    if (w.has("consistency")) d.weights.consistency = read_non_negative(w, "consistency");
    if (w.has("control_rate")) d.weights.control_rate = read_non_negative(w, "control_rate");
    w.allow("consistency");
    w.allow("control_rate");
    w.finish();
  }
  d.num_agents = read_positive_int(r, "num_agents");
  const auto nodes = static_cast<std::size_t>(d.num_nodes());
  const std::string neighbors_path = join_path(path, "neighbors");
  const json& neighbors = expect_array(r.value("neighbors"), neighbors_path);
  for (std::size_t j = 0; j < neighbors.size(); ++j) {
    const std::string p = index_path(neighbors_path, j);
    JsonObjectReader n(neighbors[j], p);
    d.neighbor_offsets.push_back(read_pair(n.value("offset"), join_path(p, "offset")));
    d.neighbor_positions.push_back(
        read_track(n.value("positions"), join_path(p, "positions"), nodes));
    n.finish();
  }
  d.others_sum = read_track(r.value("others_sum"), join_path(path, "others_sum"), nodes);
  d.reference = read_track(r.value("reference"), join_path(path, "reference"), nodes);
  if (r.has("offset_rotation")) {
    const std::string p = join_path(path, "offset_rotation");
    d.offset_rotation = read_track(r.value("offset_rotation"), p, nodes);
    for (std::size_t k = 0; k < nodes; ++k) {
      if (std::abs(d.offset_rotation[k].norm() - 1.0) > 1e-9) {
        throw InputError(index_path(p, k), "is not a unit vector [cos, sin] of a rotation");
      }
    }
  }
  r.allow("offset_rotation");
  const std::string zones_path = join_path(path, "zones");
  const json& zones = expect_array(r.value("zones"), zones_path);
  for (std::size_t k = 0; k < zones.size(); ++k) {
    const std::string p = index_path(zones_path, k);
    JsonObjectReader z(zones[k], p);
    NoFlyZone zone;
    zone.center = read_pair(z.value("center"), join_path(p, "center"));
    zone.radius = read_positive(z, "radius");
    zone.d_safe = z.number("d_safe");
    z.finish();
    if (zone.d_safe < zone.radius) throw InputError(join_path(p, "d_safe"), "less than radius");
    d.zones.push_back(zone);
  }
  const std::string model = r.string("zone_model");
  if (model == to_string(ZoneModel::kPaperPenalty)) {
    d.zone_model = ZoneModel::kPaperPenalty;
  } else if (model == to_string(ZoneModel::kClearanceConstraint)) {
    d.zone_model = ZoneModel::kClearanceConstraint;
  } else {
    throw InputError(
        join_path(path, "zone_model"),
        "expected \"paper-penalty\" or \"clearance-constraint\", got \"" + model + "\"");
  }
  d.zone_margin = read_non_negative(r, "zone_margin");
  if (r.has("zone_barrier")) {  // the zone barrier (zone_barrier.hpp), written only when on
    const std::string p = join_path(path, "zone_barrier");
    JsonObjectReader b(r.value("zone_barrier"), p);
    d.zone_barrier.enabled = true;
    d.zone_barrier.gamma = read_positive(b, "gamma");
    if (d.zone_barrier.gamma > 1.0) {
      throw InputError(join_path(p, "gamma"), "is more than 1; expected a fraction in (0, 1]");
    }
    d.zone_barrier.weight = read_positive(b, "weight");
    d.zone_barrier.margin = read_non_negative(b, "margin_m");
    b.finish();
  }
  r.allow("zone_barrier");
  if (r.has("separation")) {  // the separation barrier, written only where it acts
    const std::string p = join_path(path, "separation");
    JsonObjectReader b(r.value("separation"), p);
    d.separation.enabled = true;
    d.separation.min = read_positive(b, "min_m");
    d.separation.gamma = read_positive(b, "gamma");
    if (d.separation.gamma > 1.0) {
      throw InputError(join_path(p, "gamma"), "is more than 1; expected a fraction in (0, 1]");
    }
    d.separation.weight = read_positive(b, "weight");
    b.finish();
    const std::string tp = join_path(path, "separation_tracks");
    const json& tracks = expect_array(r.value("separation_tracks"), tp);
    if (tracks.empty()) throw InputError(tp, "is empty; give at least one track or no separation");
    for (std::size_t c = 0; c < tracks.size(); ++c) {
      d.separation_tracks.push_back(read_track(tracks[c], index_path(tp, c), nodes));
    }
  } else if (r.has("separation_tracks")) {
    throw InputError(join_path(path, "separation_tracks"),
                     "given without separation; give both or neither");
  }
  r.allow("separation_tracks");
  if (r.has("centroid_term")) {
    const std::string term = r.string("centroid_term");
    bool known = false;
    for (CentroidTerm t : {CentroidTerm::kPaper, CentroidTerm::kSlot, CentroidTerm::kOwnShare}) {
      if (term == to_string(t)) {
        d.centroid_term = t;
        known = true;
      }
    }
    if (!known) {
      throw InputError(join_path(path, "centroid_term"),
                       unknown_name("centroid term", term, centroid_term_names()));
    }
  }
  r.allow("centroid_term");
  if (r.has("zone_detour")) {
    const std::string detour = r.string("zone_detour");
    if (detour == to_string(ZoneDetour::kLateral)) {
      d.zone_detour = ZoneDetour::kLateral;
    } else if (detour != to_string(ZoneDetour::kNone)) {
      throw InputError(join_path(path, "zone_detour"),
                       unknown_name("zone detour", detour, {"none", "lateral"}));
    }
  }
  r.allow("zone_detour");
  if (d.centroid_term == CentroidTerm::kSlot) {
    d.slot = read_pair(r.value("slot"), join_path(path, "slot"));
  }
  if (d.needs_own_track()) {
    d.own_track = read_track(r.value("own_track"), join_path(path, "own_track"), nodes);
  }
  if (r.has("slot_shift")) {
    // The passage plan's moved slots (passage_plan.hpp): one track per neighbour as well.
    d.slot_shift = read_track(r.value("slot_shift"), join_path(path, "slot_shift"), nodes);
    const std::string p = join_path(path, "neighbor_slot_shifts");
    const json& shifts = expect_array(r.value("neighbor_slot_shifts"), p);
    if (shifts.size() != d.neighbor_offsets.size()) {
      throw InputError(p, "has " + std::to_string(shifts.size()) + " tracks; expected one per "
                       "neighbour (" + std::to_string(d.neighbor_offsets.size()) + ")");
    }
    for (std::size_t j = 0; j < shifts.size(); ++j) {
      d.neighbor_slot_shifts.push_back(read_track(shifts[j], index_path(p, j), nodes));
    }
  }
  if (!r.has("slot_shift") && r.has("neighbor_slot_shifts")) {
    throw InputError(join_path(path, "neighbor_slot_shifts"),
                     "given without slot_shift; give both or neither");
  }
  r.allow("slot_shift");
  r.allow("neighbor_slot_shifts");
  if (d.weights.control_rate != 0.0) {
    const Eigen::Vector2d u =
        read_pair(r.value("previous_control"), join_path(path, "previous_control"));
    d.previous_control = {u.x(), u.y()};
  }
  r.finish();
  if (!(d.limits.v_max > d.limits.v_min)) {
    throw InputError(join_path(path, "limits.v_max"), "must be greater than limits.v_min");
  }
  return d;
}

json to_json(const FhocpFile& f) {
  json out;
  out["schema"] = kFhocpSchema;
  out["name"] = f.name;
  out["origin"] = f.origin.is_null() ? json::object() : f.origin;
  out["problem"] = to_json(f.data);
  out["start"] = vector_json(f.start);
  out["recorded"] = known_json(f.recorded);
  out["best_known"] = known_json(f.best_known);
  return out;
}

FhocpFile fhocp_file_from_json(const json& document, const std::string& source) {
  JsonObjectReader r(document, source);
  const std::string schema = r.string("schema");
  if (schema != kFhocpSchema) {
    throw InputError(
        join_path(source, "schema"),
        "\"" + schema + "\" is not supported; expected \"" + std::string(kFhocpSchema) + "\"");
  }
  FhocpFile f;
  f.name = r.string("name");
  f.origin = r.value("origin");
  if (!f.origin.is_object()) throw InputError(join_path(source, "origin"), "expected an object");
  f.data = local_fhocp_data_from_json(r.value("problem"), join_path(source, "problem"));
  const LocalFhocp problem(f.data);
  f.start = read_vector(r.value("start"), join_path(source, "start"), problem.dimension());
  f.recorded = read_known(r.value("recorded"), join_path(source, "recorded"), problem);
  f.best_known = read_known(r.value("best_known"), join_path(source, "best_known"), problem);
  r.finish();
  return f;
}

FhocpFile read_fhocp_file(const std::string& file_name) {
  return fhocp_file_from_json(read_json_file(file_name), file_name);
}

std::vector<std::string> fhocp_files_in(const std::string& directory) {
  namespace fs = std::filesystem;
  std::error_code error;
  if (!fs::is_directory(directory, error)) {
    throw InputError(directory, "not a directory (expected a folder of FHOCP .json files)");
  }
  std::vector<std::string> files;
  fs::directory_iterator it(directory, error);
  for (; !error && it != fs::directory_iterator(); it.increment(error)) {
    if (it->path().extension() != ".json") continue;
    // A link that loops or dangles is named, not thrown as a filesystem_error.
    const bool regular = it->is_regular_file(error);
    if (error) {
      throw InputError(it->path().string(),
                       "cannot be read (" + error.message() + "); remove it or fix the link");
    }
    if (regular) files.push_back(it->path().string());
  }
  if (error) {
    throw InputError(directory, "cannot list the folder (" + error.message() + ")");
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) throw InputError(directory, "holds no .json files");
  return files;
}

}  // namespace etdmpc::problems
