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

std::vector<Turn> read_turns(JsonObjectReader& reader) {
  const std::string path = join_path(reader.path(), "turns");
  const json& array = expect_array(reader.value("turns"), path);
  std::vector<Turn> turns;
  double free_from = 0.0;
  for (std::size_t k = 0; k < array.size(); ++k) {
    JsonObjectReader r(array[k], index_path(path, k));
    r.allow("t");
    r.allow("duration");
    r.allow("rate");
    r.finish();
    const Turn turn{r.number("t"), r.number("duration"), r.number("rate")};
    if (!(turn.t >= free_from)) {
      throw InputError(join_path(r.path(), "t"),
                       format_number(turn.t) +
                           (k == 0 ? " is before 0; turns start at t >= 0"
                                   : " is before the end of the previous turn (" +
                                         format_number(free_from) + " s); turns may not overlap"));
    }
    if (!(turn.duration > 0.0)) {
      throw InputError(join_path(r.path(), "duration"),
                       format_number(turn.duration) + " s; expected a duration > 0");
    }
    free_from = turn.t + turn.duration;
    turns.push_back(turn);
  }
  return turns;
}

}  // namespace

ReferenceTrajectory ReferenceTrajectory::line(const Eigen::Vector2d& start,
                                              const Eigen::Vector2d& velocity) {
  return ReferenceTrajectory(Kind::kLine, {{0.0, start}, {1.0, start + velocity}}, velocity);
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
  return ReferenceTrajectory(Kind::kPolyline, std::move(waypoints), {0.0, 0.0});
}

namespace {

// The displacement over tau at speed s from heading theta, turning at omega: the chord of the
// arc, length s tau sinc(omega tau / 2), along the mean heading theta + omega tau / 2. Exact for
// every omega, 0 included, and free of the cancellation of (s / omega)(sin(theta + omega tau) -
// sin theta) at small omega tau.
Eigen::Vector2d arc_chord(double speed, double theta, double omega, double tau) {
  const double half = 0.5 * omega * tau;
  const double sinc = std::abs(half) < 1e-8 ? 1.0 - half * half / 6.0 : std::sin(half) / half;
  const double length = speed * tau * sinc;
  const double mean = theta + half;
  return {length * std::cos(mean), length * std::sin(mean)};
}

}  // namespace

ReferenceTrajectory ReferenceTrajectory::arcs(const Eigen::Vector2d& start,
                                              const Eigen::Vector2d& velocity,
                                              std::vector<Turn> turns) {
  const double speed = std::hypot(velocity.x(), velocity.y());  // no overflow, no underflow
  if (!(speed > 0.0) || !std::isfinite(speed)) {
    throw std::invalid_argument("ReferenceTrajectory::arcs: the velocity must be non-zero");
  }
  double free_from = 0.0;  // the earliest time the next turn may start
  for (const Turn& turn : turns) {
    if (!(turn.t >= free_from) || !(turn.duration > 0.0) || !std::isfinite(turn.rate) ||
        !std::isfinite(turn.t + turn.duration)) {
      throw std::invalid_argument(
          "ReferenceTrajectory::arcs: turns must start at t >= 0, last > 0 s, have a finite "
          "rate and not overlap");
    }
    free_from = turn.t + turn.duration;
  }
  ReferenceTrajectory r(Kind::kArcs, {{0.0, start}, {1.0, start + velocity}}, velocity);
  r.speed_ = speed;
  Knot knot{0.0, start, std::atan2(velocity.y(), velocity.x()), 0.0};
  r.knots_.push_back(knot);
  const auto advance_to = [&](double t, double rate_after) {
    const Knot& last = r.knots_.back();
    const double tau = t - last.t;
    Knot next{t, last.position + arc_chord(speed, last.heading, last.rate, tau),
              last.heading + last.rate * tau, rate_after};
    if (tau == 0.0) {
      r.knots_.back().rate = rate_after;  // a turn from t = 0, or one right after another
    } else {
      r.knots_.push_back(next);
    }
  };
  for (const Turn& turn : turns) {
    advance_to(turn.t, turn.rate);
    advance_to(turn.t + turn.duration, 0.0);
  }
  r.turns_ = std::move(turns);
  return r;
}

std::vector<Waypoint>::const_iterator ReferenceTrajectory::segment_end(double t) const {
  return std::upper_bound(waypoints_.begin() + 1, waypoints_.end() - 1, t,
                          [](double s, const Waypoint& w) { return s < w.t; });
}

const ReferenceTrajectory::Knot& ReferenceTrajectory::knot_at(double t) const {
  return *(std::upper_bound(knots_.begin() + 1, knots_.end(), t,
                            [](double s, const Knot& k) { return s < k.t; }) -
           1);
}

Eigen::Vector2d ReferenceTrajectory::position(double t) const {
  switch (kind_) {
    case Kind::kLine:
      return waypoints_[0].position + velocity_ * t;
    case Kind::kPolyline: {
      // The segment whose time span holds t; before the first waypoint the first segment and
      // after the last waypoint the last segment are extended (the formation keeps flying).
      const auto after = segment_end(t);
      const Waypoint& a = *(after - 1);
      const Waypoint& b = *after;
      return a.position + (t - a.t) / (b.t - a.t) * (b.position - a.position);
    }
    case Kind::kArcs: {
      if (t < 0.0) return knots_.front().position + velocity_ * t;  // straight before t = 0
      const Knot& k = knot_at(t);
      return k.position + arc_chord(speed_, k.heading, k.rate, t - k.t);
    }
  }
  return {0.0, 0.0};
}

double ReferenceTrajectory::heading(double t) const {
  switch (kind_) {
    case Kind::kLine:
      return velocity_.isZero() ? 0.0 : std::atan2(velocity_.y(), velocity_.x());
    case Kind::kPolyline: {
      const auto after = segment_end(t);
      const Eigen::Vector2d d = after->position - (after - 1)->position;
      return d.isZero() ? 0.0 : std::atan2(d.y(), d.x());
    }
    case Kind::kArcs: {
      if (t < 0.0) return knots_.front().heading;
      const Knot& k = knot_at(t);
      return k.heading + k.rate * (t - k.t);
    }
  }
  return 0.0;
}

json ReferenceTrajectory::to_json() const {
  if (kind_ == Kind::kPolyline) {
    json waypoints = json::array();
    for (const Waypoint& w : waypoints_) {
      waypoints.push_back({{"t", w.t}, {"p", vector_json(w.position)}});
    }
    return {{"type", "polyline"}, {"waypoints", std::move(waypoints)}};
  }
  json out = {{"type", kind_ == Kind::kLine ? "line" : "arcs"},
              {"start", vector_json(waypoints_[0].position)},
              {"velocity", vector_json(velocity_)}};
  if (kind_ == Kind::kArcs) {
    json turns = json::array();
    for (const Turn& turn : turns_) {
      turns.push_back({{"t", turn.t}, {"duration", turn.duration}, {"rate", turn.rate}});
    }
    out["turns"] = std::move(turns);
  }
  return out;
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
  if (type == "arcs") {
    reader.allow("start");
    reader.allow("velocity");
    reader.allow("turns");
    reader.finish();
    const Eigen::Vector2d start = read_vector(reader, "start");
    const Eigen::Vector2d velocity = read_vector(reader, "velocity");
    if (velocity.x() == 0.0 && velocity.y() == 0.0) {
      throw InputError(join_path(path, "velocity"),
                       "is [0, 0]; an arcs reference needs a non-zero velocity (its heading)");
    }
    if (!std::isfinite(std::hypot(velocity.x(), velocity.y()))) {
      throw InputError(join_path(path, "velocity"),
                       "has a speed past the largest number; expected a speed in m/s");
    }
    return ReferenceTrajectory::arcs(start, velocity, read_turns(reader));
  }
  throw InputError(join_path(path, "type"),
                   unknown_name("reference type", type, {"arcs", "line", "polyline"}));
}

}  // namespace etdmpc::problems
