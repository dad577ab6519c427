#include "bench/mcap_export.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <utility>
#include <vector>

#include "bench/mcap_schemas.hpp"
#include "bench/mcap_writer.hpp"
#include "bench/replay_view.hpp"
#include "common/build_info.hpp"
#include "common/input_error.hpp"
#include "common/json_reader.hpp"

namespace etdmpc::bench {
namespace {

using nlohmann::json;

using namespace replay_flags;  // a step's flags, as the page reads them (replay_view.hpp)

std::string_view schema_text(const std::string& name) {
  for (const McapSchemaFile& f : kMcapSchemaFiles) {
    if (name == f.name) return {reinterpret_cast<const char*>(f.bytes), f.size};
  }
  throw std::logic_error("no embedded MCAP schema " + name);  // a broken build
}

/// `value` to `decimals` places, as the nearest double to that decimal, so that it prints short
/// (what is only drawn is rounded, as the viewer rounds it: 1 cm, 1e-6 in a quaternion).
double rounded(double value, int decimals) {
  const double scale = std::pow(10.0, decimals);
  return std::round(value * scale) / scale;
}

json number_or_null(const json& v) { return v.is_number() ? v : json(); }

json time_json(std::uint64_t ns) {
  return {{"sec", ns / 1'000'000'000u}, {"nsec", ns % 1'000'000'000u}};
}
json color(double r, double g, double b, double a = 1.0) {
  return {{"r", r}, {"g", g}, {"b", b}, {"a", a}};
}
json point(double x, double y, double z = 0.0) { return {{"x", x}, {"y", y}, {"z", z}}; }
/// A pose at (x, y, z) turned by `heading` about z (the quaternion of a yaw).
json pose(double x, double y, double z, double heading) {
  return {{"position", point(x, y, z)},
          {"orientation",
           {{"x", 0.0},
            {"y", 0.0},
            {"z", rounded(std::sin(heading / 2), 6)},
            {"w", rounded(std::cos(heading / 2), 6)}}}};
}

/// A SceneEntity with every field its schema declares (empty where unused): readers that
/// fill in defaults and readers that do not draw it alike.
json entity(const std::string& id, std::uint64_t ns,
            std::vector<std::pair<std::string, std::string>> metadata = {}) {
  json meta = json::array();
  for (auto& [key, value] : metadata) meta.push_back({{"key", key}, {"value", value}});
  json e = {{"timestamp", time_json(ns)},
            {"frame_id", kMcapFrame},
            {"id", id},
            {"lifetime", {{"sec", 0}, {"nsec", 0}}},  // until replaced
            {"frame_locked", false},
            {"metadata", std::move(meta)}};
  for (const char* primitives :
       {"arrows", "cubes", "spheres", "cylinders", "lines", "triangles", "texts", "models"}) {
    e[primitives] = json::array();
  }
  return e;
}

json line(int type, json points, json line_color, double pixels) {
  return {{"type", type},  // 0 LINE_STRIP, 1 LINE_LOOP, 2 LINE_LIST
          {"pose", pose(0, 0, 0, 0)},
          {"thickness", pixels},
          {"scale_invariant", true},  // thickness in pixels, whatever the zoom
          {"points", std::move(points)},
          {"color", std::move(line_color)},
          {"colors", json::array()},
          {"indices", json::array()}};
}

json scene_update(json entities) {
  return {{"deletions", json::array()}, {"entities", std::move(entities)}};
}

/// What a UAV did at an instant, in words (its entity's metadata) and as its arrow's colour.
std::pair<std::string, json> uav_state(int flags, const std::vector<std::string>& conditions) {
  const int c = flags >> kConditionShift;
  const std::string condition = c > 0 ? " " + conditions.at(c - 1) : "";
  if (flags & kLost) return {"lost", color(0.5, 0.5, 0.5, 0.5)};
  if (flags & kAvoiding) return {"escape turn", color(0.84, 0.15, 0.16)};
  if (flags & kFailed) return {"failed solve" + condition, color(0.2, 0.2, 0.2)};
  if (flags & kSolved) return {"solved" + condition, color(1.0, 0.5, 0.05)};
  if (flags & kDeferred) return {"deferred" + condition, color(0.58, 0.4, 0.74)};
  if (flags & kSilent) return {"silent", color(0.6, 0.75, 0.85)};
  return {"flying", color(0.12, 0.47, 0.71)};
}

/// The drawn size of a UAV: 0.4 of the median distance from a slot to its nearest at the first
/// instant (so that neighbours' arrows do not overlap whatever the formation's spacing), or a
/// 1/80 of the scene's extent for a lone UAV.
double uav_size(const json& data) {
  const std::size_t n = data.at("ids").size();
  if (n >= 2) {
    std::vector<double> x, y, nearest;
    for (std::size_t i = 0; i < n; ++i) {
      x.push_back(data["slot_x"][i][0].get<double>());
      y.push_back(data["slot_y"][i][0].get<double>());
    }
    for (std::size_t i = 0; i < n; ++i) {  // O(N^2) once: 10^6 distances at N = 1000
      double best = std::numeric_limits<double>::infinity();
      for (std::size_t j = 0; j < n; ++j) {
        if (j != i) best = std::min(best, std::hypot(x[i] - x[j], y[i] - y[j]));
      }
      nearest.push_back(best);
    }
    std::nth_element(nearest.begin(), nearest.begin() + n / 2, nearest.end());
    if (nearest[n / 2] > 0) return rounded(0.4 * nearest[n / 2], 3);
  }
  double lo_x = std::numeric_limits<double>::infinity(), hi_x = -lo_x, lo_y = lo_x, hi_y = hi_x;
  const json& ref = data.at("reference");
  for (std::size_t k = 0; k < ref.at("x").size(); ++k) {
    lo_x = std::min(lo_x, ref["x"][k].get<double>());
    hi_x = std::max(hi_x, ref["x"][k].get<double>());
    lo_y = std::min(lo_y, ref["y"][k].get<double>());
    hi_y = std::max(hi_y, ref["y"][k].get<double>());
  }
  const double extent = std::max(hi_x - lo_x, hi_y - lo_y);
  return std::isfinite(extent) && extent > 0 ? rounded(extent / 80, 3) : 1.0;
}

}  // namespace

std::uint64_t flight_time_ns(double seconds, const std::string& path) {
  constexpr double kLimit = 1.8e10;  // s: 570 years, below 2^64 ns
  if (!std::isfinite(seconds) || seconds < 0 || seconds > kLimit) {
    throw InputError(path, "a flight time of " + json(seconds).dump() +
                               " s is no MCAP timestamp (0 to 1.8e10 s)");
  }
  return static_cast<std::uint64_t>(std::round(seconds * 1e9));
}

std::string mcap_source_marker(const std::string& record_file) {
  return mcap_metadata_record("etdmpc.export",
                              {{"record", std::filesystem::path(record_file).filename().string()}});
}

McapExport mcap_from_replay(const json& data, const std::string& file) {
  McapExport out;
  const json& times = data.at("times");
  const json& ids = data.at("ids");
  out.uavs = ids.size();
  out.instants = times.size();
  std::vector<std::uint64_t> ns;
  for (std::size_t k = 0; k < times.size(); ++k) {
    ns.push_back(flight_time_ns(times[k].get<double>(),
                                file + ": " + index_path("agents[0].steps", k) + ".t"));
  }
  const auto conditions = data.at("conditions").get<std::vector<std::string>>();
  const double size = uav_size(data);

  McapWriter mcap(std::string("etdmpc ") + build_info::kVersion + " export --mcap");
  mcap.add_metadata("etdmpc.export", {{"record", data.at("source").get<std::string>()}});
  const auto text = [&](const char* key) {
    const json& v = data.at(key);
    return v.is_string() ? v.get<std::string>() : v.dump();
  };
  mcap.add_metadata("etdmpc.flight", {{"scenario", text("scenario")},
                                      {"controller", text("controller")},
                                      {"trigger", text("trigger")},
                                      {"seed", text("seed")},
                                      {"record_schema", text("record_schema")},
                                      {"update_period_s", text("delta")}});
  std::map<std::string, std::uint16_t> schema_ids;
  const auto channel = [&](const std::string& topic, const std::string& schema) {
    auto it = schema_ids.find(schema);
    if (it == schema_ids.end()) {
      it = schema_ids.emplace(schema, mcap.add_schema(schema, "jsonschema", schema_text(schema)))
               .first;
    }
    out.messages[topic] = 0;
    return mcap.add_channel(it->second, topic, "json");
  };
  const std::uint16_t zones_channel = channel("/zones", "foxglove.SceneUpdate");
  const std::uint16_t reference_channel = channel("/reference", "foxglove.SceneUpdate");
  const std::uint16_t uavs_channel = channel("/uavs", "foxglove.SceneUpdate");
  const std::uint16_t slots_channel = channel("/slots", "foxglove.SceneUpdate");
  const std::uint16_t poses_channel = channel("/poses", "foxglove.PosesInFrame");
  const std::uint16_t metrics_channel = channel("/metrics", "etdmpc.Metrics");
  const auto publish = [&](std::uint16_t id, const std::string& topic, std::uint64_t t,
                           const json& message) {
    mcap.add_message(id, t, t, message.dump());
    ++out.messages[topic];
  };

  // The scene that does not move, once, at the first instant: entities live until replaced.
  json zones = json::array();
  for (std::size_t z = 0; z < data.at("zones").size(); ++z) {
    const json& zone = data["zones"][z];
    const double x = zone.at("x"), y = zone.at("y"), r = zone.at("R"), d = zone.at("d_safe");
    json e = entity("zone " + std::to_string(z), ns.front(),
                    {{"R", json(r).dump()}, {"d_safe", json(d).dump()}});
    e["cylinders"].push_back({{"pose", pose(x, y, size / 2, 0)},
                              {"size", point(2 * r, 2 * r, size)},
                              {"bottom_scale", 1.0},
                              {"top_scale", 1.0},
                              {"color", color(0.84, 0.15, 0.16, 0.35)}});
    json ring = json::array();
    constexpr int kRing = 96;
    for (int k = 0; k < kRing; ++k) {
      const double a = 2 * std::numbers::pi * k / kRing;
      ring.push_back(point(rounded(x + d * std::cos(a), 2), rounded(y + d * std::sin(a), 2)));
    }
    e["lines"].push_back(line(1, std::move(ring), color(1.0, 0.5, 0.05, 0.9), 2.0));
    zones.push_back(std::move(e));
  }
  publish(zones_channel, "/zones", ns.front(), scene_update(std::move(zones)));
  json path = json::array();
  const json& ref = data.at("reference");
  for (std::size_t k = 0; k < ref.at("x").size(); ++k)
    path.push_back(point(ref["x"][k], ref["y"][k]));
  json reference = entity("reference", ns.front());
  reference["lines"].push_back(line(0, std::move(path), color(0.5, 0.5, 0.5, 0.8), 1.5));
  publish(reference_channel, "/reference", ns.front(), scene_update(json::array({reference})));

  const json& series = data.at("series");
  const json& solves = series.at("solves");
  for (std::size_t k = 0; k < times.size(); ++k) {
    json uavs = json::array(), spheres = json::array(), errors = json::array();
    json poses = json::array();
    for (std::size_t i = 0; i < ids.size(); ++i) {
      const double x = data["x"][i][k], y = data["y"][i][k], heading = data["heading"][i][k];
      const double sx = data["slot_x"][i][k], sy = data["slot_y"][i][k];
      const int flags = data["flags"][i][k];
      auto [state, uav_color] = uav_state(flags, conditions);
      json e = entity("uav " + ids[i].dump(), ns[k], {{"id", ids[i].dump()}, {"state", state}});
      // The arrow's tail half a length behind the UAV, so that the arrow is centred on it.
      e["arrows"].push_back(
          {{"pose", pose(rounded(x - size / 2 * std::cos(heading), 2),
                         rounded(y - size / 2 * std::sin(heading), 2), 0, heading)},
           {"shaft_length", rounded(0.65 * size, 3)},
           {"shaft_diameter", rounded(0.2 * size, 3)},
           {"head_length", rounded(0.35 * size, 3)},
           {"head_diameter", rounded(0.5 * size, 3)},
           {"color", std::move(uav_color)}});
      uavs.push_back(std::move(e));
      spheres.push_back({{"pose", pose(sx, sy, 0, 0)},
                         {"size", point(0.3 * size, 0.3 * size, 0.3 * size)},
                         {"color", color(0.17, 0.63, 0.17, 0.6)}});
      if (!(flags & kLost)) {
        errors.push_back(point(rounded(x, 2), rounded(y, 2)));
        errors.push_back(point(sx, sy));
      }
      poses.push_back(pose(x, y, 0, heading));
    }
    publish(uavs_channel, "/uavs", ns[k], scene_update(std::move(uavs)));
    json slots = entity("slots", ns[k]);
    slots["spheres"] = std::move(spheres);
    slots["lines"].push_back(line(2, std::move(errors), color(0.17, 0.63, 0.17, 0.8), 1.0));
    publish(slots_channel, "/slots", ns[k], scene_update(json::array({slots})));
    publish(poses_channel, "/poses", ns[k],
            {{"timestamp", time_json(ns[k])}, {"frame_id", kMcapFrame}, {"poses", poses}});

    json by_condition = json::object();
    int total = 0;
    for (const auto& [condition, counts] : solves.items()) {
      by_condition[condition] = counts[k];
      total += counts[k].get<int>();
    }
    const auto at = [&](const char* name) {
      const json& s = series.at(name);
      return s.is_array() ? number_or_null(s[k]) : json();
    };
    publish(metrics_channel, "/metrics", ns[k],
            {{"t", times[k]},
             {"centroid_error_m", at("centroid")},
             {"pairwise_error_m", at("pairwise")},
             {"centroid_threshold_m", series.at("centroid_threshold")},
             {"pairwise_threshold_m", series.at("pairwise_threshold")},
             {"solves", std::move(by_condition)},
             {"solves_total", total},
             {"deferred", series.at("deferred")[k]},
             {"avoiding", series.at("avoiding")[k]},
             {"failed", series.at("failed")[k]},
             {"zone_clearance_m", at("zone_clearance")},
             {"separation_m", at("separation")},
             {"separation_min_m", data.at("separation_min")}});
  }
  out.bytes = mcap.finish();
  return out;
}

McapExport export_mcap(const std::string& file) {
  const json record = read_run_record(file);
  return mcap_from_replay(replay_data(record, file), file);
}

}  // namespace etdmpc::bench
