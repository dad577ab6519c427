#pragma once
// The formation centre's reference p_O^d(t): a straight line at constant velocity, or a
// time-stamped polyline of waypoints, linear between them and extended along the first and
// last segments outside their time span (a fixed-wing formation cannot stop at the end).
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

class ReferenceTrajectory {
 public:
  /// p(t) = start + velocity * t.
  static ReferenceTrajectory line(const Eigen::Vector2d& start, const Eigen::Vector2d& velocity);
  /// At least two waypoints with strictly increasing times (throws std::invalid_argument).
  static ReferenceTrajectory polyline(std::vector<Waypoint> waypoints);

  ReferenceTrajectory() : ReferenceTrajectory(line({0.0, 0.0}, {0.0, 0.0})) {}

  Eigen::Vector2d position(double t) const;
  bool is_line() const { return waypoints_.size() == 2 && is_line_; }
  nlohmann::json to_json() const;

  /// The waypoints (for a line: its points at t = 0 and t = 1).
  const std::vector<Waypoint>& waypoints() const { return waypoints_; }

 private:
  ReferenceTrajectory(std::vector<Waypoint> waypoints, bool is_line,
                      const Eigen::Vector2d& velocity)
      : waypoints_(std::move(waypoints)), is_line_(is_line), velocity_(velocity) {}

  std::vector<Waypoint> waypoints_;  ///< a line is stored as its points at t = 0 and t = 1
  bool is_line_ = true;
  /// A line's velocity as given, so that position() and to_json() reproduce it exactly
  /// (waypoints_[1] - waypoints_[0] may differ from it in the last bit).
  Eigen::Vector2d velocity_{0.0, 0.0};
};

/// Reads {"type": "line", "start": [x, y], "velocity": [vx, vy]} or
/// {"type": "polyline", "waypoints": [{"t": 0, "p": [x, y]}, ...]}; `path` is where the value
/// sits in the input ("reference"). Throws InputError naming the bad field.
ReferenceTrajectory reference_from_json(const nlohmann::json& value, const std::string& path);

}  // namespace etdmpc::problems
