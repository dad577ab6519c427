// The formation centre reference: lines, polylines (interpolated and extended), arcs (worked
// on a circle by hand), headings, JSON.
#include "problems/reference_trajectory.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "common/input_error.hpp"

namespace {

using etdmpc::InputError;
using etdmpc::problems::reference_from_json;
using etdmpc::problems::ReferenceTrajectory;
using etdmpc::problems::Turn;
using etdmpc::problems::Waypoint;
using nlohmann::json;

void expect_at(const ReferenceTrajectory& r, double t, double x, double y) {
  const Eigen::Vector2d p = r.position(t);
  EXPECT_NEAR(p.x(), x, 1e-12) << "t = " << t;
  EXPECT_NEAR(p.y(), y, 1e-12) << "t = " << t;
}

// Waypoints (0 s, (0, 0)), (10 s, (100, 0)), (20 s, (100, 50)): 10 m/s along x, then 5 m/s
// along y.
ReferenceTrajectory corner() {
  return ReferenceTrajectory::polyline({{0, {0, 0}}, {10, {100, 0}}, {20, {100, 50}}});
}

TEST(ReferenceTrajectory, LineIsStartPlusVelocityTimesT) {
  const auto r = ReferenceTrajectory::line({-1000, 0}, {150, 0});
  EXPECT_TRUE(r.is_line());
  expect_at(r, 0, -1000, 0);
  expect_at(r, 2, -700, 0);
  expect_at(r, 108, 15200, 0);
  expect_at(r, -1, -1150, 0);
  const auto diagonal = ReferenceTrajectory::line({1, 2}, {3, -4});
  expect_at(diagonal, 0.5, 2.5, 0);
}

TEST(ReferenceTrajectory, DefaultStaysAtTheOrigin) {
  const ReferenceTrajectory r;
  EXPECT_TRUE(r.is_line());
  expect_at(r, 5, 0, 0);
}

TEST(ReferenceTrajectory, PolylineInterpolatesLinearly) {
  const auto r = corner();
  EXPECT_FALSE(r.is_line());
  expect_at(r, 0, 0, 0);
  expect_at(r, 5, 50, 0);     // halfway along the first segment
  expect_at(r, 10, 100, 0);   // at the middle waypoint
  expect_at(r, 15, 100, 25);  // halfway along the second
  expect_at(r, 17.5, 100, 37.5);
  expect_at(r, 20, 100, 50);
}

TEST(ReferenceTrajectory, PolylineExtrapolatesAlongTheEndSegments) {
  const auto r = corner();
  expect_at(r, -5, -50, 0);    // first segment, backwards: 10 m/s along x
  expect_at(r, 30, 100, 100);  // last segment continued: 5 m/s along y
  const auto two = ReferenceTrajectory::polyline({{2, {0, 0}}, {4, {10, 20}}});
  EXPECT_FALSE(two.is_line());  // two waypoints are still a polyline, not a line
  expect_at(two, 0, -10, -20);
  expect_at(two, 6, 20, 40);
}

TEST(ReferenceTrajectory, PolylineRejectsBadWaypoints) {
  EXPECT_THROW(ReferenceTrajectory::polyline({{0, {0, 0}}}), std::invalid_argument);
  EXPECT_THROW(ReferenceTrajectory::polyline({{0, {0, 0}}, {0, {1, 0}}}), std::invalid_argument);
  EXPECT_THROW(ReferenceTrajectory::polyline({{0, {0, 0}}, {2, {1, 0}}, {1, {2, 0}}}),
               std::invalid_argument);
}

// 10 m/s along +x from the origin; from t = 2 s a left quarter turn at 0.1 rad/s (radius 100 m,
// 5 pi s), then straight along +y.
ReferenceTrajectory quarter_turn() {
  return ReferenceTrajectory::arcs({0, 0}, {10, 0}, {{2.0, 5.0 * std::numbers::pi, 0.1}});
}

TEST(ReferenceTrajectory, ArcsFollowTheCircleWorkedByHand) {
  const auto r = quarter_turn();
  const double pi = std::numbers::pi;
  const double end = 2.0 + 5.0 * pi;
  expect_at(r, -1, -10, 0);  // straight before t = 0
  expect_at(r, 0, 0, 0);
  expect_at(r, 2, 20, 0);  // the turn starts
  // Centre (20, 100), radius 100: after phi = 0.1 (t - 2) the point is
  // (20 + 100 sin phi, 100 (1 - cos phi)).
  for (const double phi : {0.3, pi / 4, 1.2}) {
    const Eigen::Vector2d p = r.position(2.0 + phi / 0.1);
    EXPECT_NEAR(p.x(), 20 + 100 * std::sin(phi), 1e-9);
    EXPECT_NEAR(p.y(), 100 * (1 - std::cos(phi)), 1e-9);
    EXPECT_NEAR(r.heading(2.0 + phi / 0.1), phi, 1e-12);
  }
  const Eigen::Vector2d at_end = r.position(end);
  EXPECT_NEAR(at_end.x(), 120, 1e-9);
  EXPECT_NEAR(at_end.y(), 100, 1e-9);
  const Eigen::Vector2d later = r.position(end + 5);  // then 10 m/s along +y
  EXPECT_NEAR(later.x(), 120, 1e-9);
  EXPECT_NEAR(later.y(), 150, 1e-9);
  EXPECT_NEAR(r.heading(end + 5), pi / 2, 1e-12);
  EXPECT_EQ(r.heading(1), 0.0);
  EXPECT_FALSE(r.is_line());
}

TEST(ReferenceTrajectory, ArcsKeepTheirSpeedAndAreContinuous) {
  const auto r = ReferenceTrajectory::arcs(
      {5, -3}, {0, 150}, {{0.0, 10.0, 0.02}, {10.0, 20.0, -0.05}, {50, 5, 1e-13}});
  double previous_heading = r.heading(-1);
  for (double t = -1.0; t < 70.0; t += 0.25) {
    // A finite difference of the position has the reference's speed, and the heading moves
    // by at most rate * dt: no jump at a knot.
    const Eigen::Vector2d step = r.position(t + 1e-4) - r.position(t - 1e-4);
    EXPECT_NEAR(step.norm() / 2e-4, 150.0, 1e-4) << "t = " << t;
    EXPECT_LE(std::abs(r.heading(t) - previous_heading), 0.05 * 0.25 + 1e-12) << "t = " << t;
    previous_heading = r.heading(t);
  }
  // Heading after the turns: pi/2 + 0.2 - 1.0 (+ 5e-13).
  EXPECT_NEAR(r.heading(60), std::numbers::pi / 2 + 0.2 - 1.0, 1e-12);
  // No turns at all is the line.
  const auto straight = ReferenceTrajectory::arcs({1, 2}, {3, -4}, {});
  for (double t : {-2.0, 0.0, 0.5, 7.0}) {
    const Eigen::Vector2d p = straight.position(t);
    EXPECT_NEAR(p.x(), 1 + 3 * t, 1e-12);
    EXPECT_NEAR(p.y(), 2 - 4 * t, 1e-12);
  }
}

TEST(ReferenceTrajectory, HeadingOfLinesAndPolylines) {
  EXPECT_NEAR(ReferenceTrajectory::line({0, 0}, {0, 2}).heading(3), std::numbers::pi / 2, 1e-15);
  EXPECT_EQ(ReferenceTrajectory().heading(1), 0.0);  // standing still
  EXPECT_EQ(corner().heading(5), 0.0);
  EXPECT_NEAR(corner().heading(10), std::numbers::pi / 2, 1e-15);  // the later segment
  EXPECT_NEAR(corner().heading(-3), 0.0, 1e-15);
  EXPECT_NEAR(corner().heading(40), std::numbers::pi / 2, 1e-15);
}

TEST(ReferenceTrajectory, ArcsRejectBadTurns) {
  EXPECT_THROW(ReferenceTrajectory::arcs({0, 0}, {0, 0}, {}), std::invalid_argument);
  EXPECT_THROW(ReferenceTrajectory::arcs({0, 0}, {1, 0}, {{-1, 2, 0.1}}), std::invalid_argument);
  EXPECT_THROW(ReferenceTrajectory::arcs({0, 0}, {1, 0}, {{1, 0, 0.1}}), std::invalid_argument);
  EXPECT_THROW(ReferenceTrajectory::arcs({0, 0}, {1, 0}, {{1, 5, 0.1}, {4, 1, 0.1}}),
               std::invalid_argument);
}

TEST(ReferenceTrajectory, JsonRoundTrip) {
  const auto line = ReferenceTrajectory::line({-1000, 0.1}, {150, 0.3});
  const json lj = line.to_json();
  EXPECT_EQ(lj, json({{"type", "line"}, {"start", {-1000.0, 0.1}}, {"velocity", {150.0, 0.3}}}));
  EXPECT_EQ(reference_from_json(lj, "reference").to_json(), lj);
  const json pj = corner().to_json();
  EXPECT_EQ(pj["type"], "polyline");
  ASSERT_EQ(pj["waypoints"].size(), 3u);
  EXPECT_EQ(pj["waypoints"][1], json({{"t", 10.0}, {"p", {100.0, 0.0}}}));
  const auto back = reference_from_json(pj, "reference");
  EXPECT_EQ(back.to_json(), pj);
  expect_at(back, 15, 100, 25);
  const json aj = quarter_turn().to_json();
  EXPECT_EQ(aj,
            json({{"type", "arcs"},
                  {"start", {0.0, 0.0}},
                  {"velocity", {10.0, 0.0}},
                  {"turns", {{{"t", 2.0}, {"duration", 5.0 * std::numbers::pi}, {"rate", 0.1}}}}}));
  const auto arcs = reference_from_json(aj, "reference");
  EXPECT_EQ(arcs.to_json(), aj);
  EXPECT_EQ(arcs.position(9.5), quarter_turn().position(9.5));
}

// The InputError reading `value` raises.
InputError error_of(const json& value) {
  try {
    reference_from_json(value, "reference");
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no InputError for " << value.dump();
  return InputError("", "");
}

void expect_error(const json& value, const std::string& path, const std::string& words) {
  const InputError e = error_of(value);
  EXPECT_EQ(e.path(), path) << e.what();
  EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
}

TEST(ReferenceTrajectory, JsonErrorsNameTheField) {
  expect_error({{"type", "lin"}, {"start", {0, 0}}, {"velocity", {1, 0}}}, "reference.type",
               "did you mean \"line\"?");
  expect_error({{"type", "poly-line"}}, "reference.type",
               "unknown reference type \"poly-line\"; did you mean \"polyline\"? (known: arcs, "
               "line, polyline)");
  expect_error({{"start", {0, 0}}}, "reference.type", "missing");
  expect_error({{"type", "line"}, {"start", {0, 0}}, {"velocty", {1, 0}}}, "reference.velocty",
               "did you mean \"velocity\"?");
  expect_error({{"type", "line"}, {"start", {0, 0}}}, "reference.velocity", "missing");
  expect_error({{"type", "line"}, {"start", {0}}, {"velocity", {1, 0}}}, "reference.start",
               "2 numbers");
  expect_error({{"type", "polyline"}, {"waypoints", {{{"t", 0}, {"p", {0, 0}}}}}},
               "reference.waypoints", "at least 2");
  expect_error(
      {{"type", "polyline"}, {"waypoints", {{{"t", 5}, {"p", {0, 0}}}, {{"t", 5}, {"p", {1, 0}}}}}},
      "reference.waypoints[1].t", "is not after reference.waypoints[0].t = 5");
  expect_error(
      {{"type", "polyline"}, {"waypoints", {{{"t", 0}, {"p", {0, 0}}}, {{"t", 1}, {"q", {1, 0}}}}}},
      "reference.waypoints[1].q", "unknown field");
  expect_error({{"type", "polyline"}, {"start", {0, 0}}, {"waypoints", json::array()}},
               "reference.start", "unknown field");
  expect_error(json::array(), "reference", "expected an object");
  const auto arcs = [](json turns) {
    return json({{"type", "arcs"}, {"start", {0, 0}}, {"velocity", {150, 0}}, {"turns", turns}});
  };
  expect_error(arcs({{{"t", -1}, {"duration", 5}, {"rate", 0.01}}}), "reference.turns[0].t",
               "turns start at t >= 0");
  expect_error(arcs({{{"t", 0}, {"duration", 5}, {"rate", 0.01}},
                     {{"t", 4}, {"duration", 5}, {"rate", 0.01}}}),
               "reference.turns[1].t", "before the end of the previous turn (5 s)");
  expect_error(arcs({{{"t", 0}, {"duration", 0}, {"rate", 0.01}}}), "reference.turns[0].duration",
               "expected a duration > 0");
  expect_error(arcs({{{"t", 0}, {"duration", 1}, {"rte", 0.01}}}), "reference.turns[0].rte",
               "did you mean \"rate\"?");
  expect_error(
      {{"type", "arcs"}, {"start", {0, 0}}, {"velocity", {0, 0}}, {"turns", json::array()}},
      "reference.velocity", "non-zero velocity");
  expect_error({{"type", "arcs"}, {"start", {0, 0}}, {"velocity", {1, 0}}}, "reference.turns",
               "missing");
}

}  // namespace
