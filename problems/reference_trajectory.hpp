#pragma once
// The formation centre's reference p_O^d(t): a straight line at constant velocity; a
// time-stamped polyline of waypoints, linear between them and extended along the first and
// last segments outside their time span (a fixed-wing formation cannot stop at the end); or a
// line with turns ("arcs"): constant speed, straight except during the given turns, each at a
// constant turn rate, so position and heading are continuous (a path a fixed-wing formation can
// follow, unlike a polyline's corners).
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

namespace etdmpc::problems {

struct Waypoint {
  double t = 0.0;                      ///< s
  Eigen::Vector2d position{0.0, 0.0};  ///< m
};

/// A turn of an "arcs" reference: from t to t + duration the heading changes at `rate`.
struct Turn {
  double t = 0.0;         ///< s, >= 0
  double duration = 0.0;  ///< s, > 0
  double rate = 0.0;      ///< rad/s, positive = counter-clockwise (left)
};

class ReferenceTrajectory {
 public:
  /// p(t) = start + velocity * t.
  static ReferenceTrajectory line(const Eigen::Vector2d& start, const Eigen::Vector2d& velocity);
  /// At least two waypoints with strictly increasing times (throws std::invalid_argument).
  static ReferenceTrajectory polyline(std::vector<Waypoint> waypoints);
  /// Starts at `start` with `velocity` (non-zero) at t = 0 and keeps its speed; turns at
  /// turns[k].rate during [t_k, t_k + duration_k), flies straight otherwise (also before t = 0).
  /// Turns must start at t >= 0, last > 0 s and not overlap (throws std::invalid_argument).
  static ReferenceTrajectory arcs(const Eigen::Vector2d& start, const Eigen::Vector2d& velocity,
                                  std::vector<Turn> turns);

  ReferenceTrajectory() : ReferenceTrajectory(line({0.0, 0.0}, {0.0, 0.0})) {}

  Eigen::Vector2d position(double t) const;
  /// The direction of travel at t (rad): a line's direction (0 when it stands still), the
  /// direction of the polyline segment position() interpolates on (the later one at a waypoint),
  /// or the arcs' continuous heading.
  double heading(double t) const;
  bool is_line() const { return kind_ == Kind::kLine; }
  nlohmann::json to_json() const;

  /// The waypoints (for a line or arcs: its points at t = 0 and t = 1 of the first segment).
  const std::vector<Waypoint>& waypoints() const { return waypoints_; }
  const std::vector<Turn>& turns() const { return turns_; }

 private:
  enum class Kind { kLine, kPolyline, kArcs };
  /// Where a straight or turning piece of an "arcs" reference begins.
  struct Knot {
    double t = 0.0;
    Eigen::Vector2d position{0.0, 0.0};
    double heading = 0.0;
    double rate = 0.0;  ///< turn rate until the next knot
  };

  /// The polyline segment position() interpolates on at t: its end waypoint (the first and last
  /// segments extend beyond their waypoints' times).
  std::vector<Waypoint>::const_iterator segment_end(double t) const;
  /// The arcs' knot whose piece holds t >= 0.
  const Knot& knot_at(double t) const;

  ReferenceTrajectory(Kind kind, std::vector<Waypoint> waypoints, const Eigen::Vector2d& velocity)
      : kind_(kind), waypoints_(std::move(waypoints)), velocity_(velocity) {}

  Kind kind_ = Kind::kLine;
  std::vector<Waypoint> waypoints_;  ///< a line is stored as its points at t = 0 and t = 1
  /// A line's (or the arcs' initial) velocity as given, so that position() and to_json()
  /// reproduce it exactly (waypoints_[1] - waypoints_[0] may differ from it in the last bit).
  Eigen::Vector2d velocity_{0.0, 0.0};
  std::vector<Turn> turns_;  ///< kArcs: as given
  std::vector<Knot> knots_;  ///< kArcs: t = 0, then each turn's start and end
  double speed_ = 0.0;       ///< kArcs: |velocity_|
};

/// Reads {"type": "line", "start": [x, y], "velocity": [vx, vy]},
/// {"type": "polyline", "waypoints": [{"t": 0, "p": [x, y]}, ...]} or
/// {"type": "arcs", "start": [x, y], "velocity": [vx, vy],
///  "turns": [{"t": 40, "duration": 30, "rate": 0.035}, ...]}; `path` is where the value
/// sits in the input ("reference"). Throws InputError naming the bad field.
ReferenceTrajectory reference_from_json(const nlohmann::json& value, const std::string& path);

}  // namespace etdmpc::problems
