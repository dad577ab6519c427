// The formation centre reference: lines, polylines (interpolated and extended), JSON.
#include "problems/reference_trajectory.hpp"

#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "common/input_error.hpp"

namespace {

using etdmpc::InputError;
using etdmpc::problems::reference_from_json;
using etdmpc::problems::ReferenceTrajectory;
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
               "unknown reference type \"poly-line\"; did you mean \"polyline\"? (known: line, "
               "polyline)");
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
}

}  // namespace
