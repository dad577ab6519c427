#include "problems/reference_trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "common/did_you_mean.hpp"
#include "common/json_reader.hpp"

namespace etdmpc::problems {

using nlohmann::json;

namespace {

std::string format_number(double x) {
  std::ostringstream out;
  out.precision(15);
  out << x;
  return out.str();
}

Eigen::Vector2d read_vector(JsonObjectReader& reader, std::string_view key) {
  const std::vector<double> v = reader.numbers(key, 2);
  return {v[0], v[1]};
}

json vector_json(const Eigen::Vector2d& v) { return json::array({v.x(), v.y()}); }

std::vector<Waypoint> read_waypoints(JsonObjectReader& reader) {
  const std::string path = join_path(reader.path(), "waypoints");
  const json& array = expect_array(reader.value("waypoints"), path);
  if (array.size() < 2) {
    throw InputError(path, std::to_string(array.size()) +
                               " waypoint(s) given; expected at least 2 with increasing t");
  }
  std::vector<Waypoint> waypoints;
  for (std::size_t k = 0; k < array.size(); ++k) {
    JsonObjectReader w(array[k], index_path(path, k));
    w.allow("t");
    w.allow("p");
    w.finish();  // before reading, so that a misspelt field gets its suggestion
    const Waypoint waypoint{w.number("t"), read_vector(w, "p")};
    if (k > 0 && !(waypoint.t > waypoints.back().t)) {
      throw InputError(join_path(w.path(), "t"), format_number(waypoint.t) + " is not after " +
                                                     join_path(index_path(path, k - 1), "t") +
                                                     " = " + format_number(waypoints.back().t) +
                                                     "; times must increase strictly");
    }
    waypoints.push_back(waypoint);
  }
  return waypoints;
}

}  // namespace

ReferenceTrajectory ReferenceTrajectory::line(const Eigen::Vector2d& start,
                                              const Eigen::Vector2d& velocity) {
  return ReferenceTrajectory({{0.0, start}, {1.0, start + velocity}}, true, velocity);
}

ReferenceTrajectory ReferenceTrajectory::polyline(std::vector<Waypoint> waypoints) {
  if (waypoints.size() < 2) {
    throw std::invalid_argument("ReferenceTrajectory::polyline: at least 2 waypoints needed");
  }
  for (std::size_t k = 1; k < waypoints.size(); ++k) {
    if (!(waypoints[k].t > waypoints[k - 1].t)) {
      throw std::invalid_argument(
          "ReferenceTrajectory::polyline: waypoint times must increase strictly");
    }
  }
  return ReferenceTrajectory(std::move(waypoints), false, {0.0, 0.0});
}

Eigen::Vector2d ReferenceTrajectory::position(double t) const {
  if (is_line_) return waypoints_[0].position + velocity_ * t;
  // The segment whose time span holds t; before the first waypoint the first segment and after
  // the last waypoint the last segment are extended (the formation keeps flying).
  const auto after = std::upper_bound(waypoints_.begin() + 1, waypoints_.end() - 1, t,
                                      [](double s, const Waypoint& w) { return s < w.t; });
  const Waypoint& a = *(after - 1);
  const Waypoint& b = *after;
  return a.position + (t - a.t) / (b.t - a.t) * (b.position - a.position);
}

json ReferenceTrajectory::to_json() const {
  if (is_line_) {
    return {{"type", "line"},
            {"start", vector_json(waypoints_[0].position)},
            {"velocity", vector_json(velocity_)}};
  }
  json waypoints = json::array();
  for (const Waypoint& w : waypoints_) {
    waypoints.push_back({{"t", w.t}, {"p", vector_json(w.position)}});
  }
  return {{"type", "polyline"}, {"waypoints", std::move(waypoints)}};
}

ReferenceTrajectory reference_from_json(const json& value, const std::string& path) {
  JsonObjectReader reader(value, path);
  const std::string type = reader.string("type");
  // Unknown fields are reported before missing ones, so that a misspelt field gets its
  // "did you mean" rather than "missing required field" for the intended name.
  if (type == "line") {
    reader.allow("start");
    reader.allow("velocity");
    reader.finish();
    const Eigen::Vector2d start = read_vector(reader, "start");
    return ReferenceTrajectory::line(start, read_vector(reader, "velocity"));
  }
  if (type == "polyline") {
    reader.allow("waypoints");
    reader.finish();
    return ReferenceTrajectory::polyline(read_waypoints(reader));
  }
  throw InputError(join_path(path, "type"),
                   unknown_name("reference type", type, {"line", "polyline"}));
}

}  // namespace etdmpc::problems
