// The passage plan (problems/passage_plan.hpp): sides, pushes and ramp worked by hand for a
// three-slot line abreast and one circle; the planned tracks against the limits by finite
// differences and against the circle by sampling; the plan identical from every copy of the
// scenario; zones that leave no lane warned about; the local FHOCP's targets moved with the plan
// (and left bit for bit as they were where it moves nothing); bad settings refused.
#include "problems/passage_plan.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <tuple>

#include <gtest/gtest.h>

#include "common/input_error.hpp"
#include "problems/fhocp_builder.hpp"
#include "problems/fhocp_file.hpp"
#include "problems/scenario.hpp"
#include "problems/scenario_generator.hpp"
#include "problems/zone_escape.hpp"

namespace etdmpc::problems {
namespace {

using json = nlohmann::json;
constexpr double kPi = std::numbers::pi;

// Three UAVs abreast at y = -500, 0, 500 m (ids 1, 2, 3, a line topology) behind a reference
// from the origin along +x at 150 m/s; zones as given (R 800 m, d_safe 1000 m).
json line_abreast(const json& zones) {
  json agents = json::array();
  for (int k = 0; k < 3; ++k) {
    json neighbors = k == 0 ? json{2} : k == 1 ? json{1, 3} : json{2};
    agents.push_back({{"id", k + 1},
                      {"state", {{"px", 0.0}, {"py", -500.0 + 500.0 * k}, {"theta", 0.0}, {"v", 150.0}}},
                      {"neighbors", neighbors}});
  }
  return {{"name", "line-abreast"},
          {"agents", agents},
          {"desired_offsets",
           json::array({{{"i", 1}, {"j", 2}, {"p_ij", {0.0, -500.0}}},
                        {{"i", 2}, {"j", 3}, {"p_ij", {0.0, -500.0}}}})},
          {"reference", {{"type", "line"}, {"start", {0.0, 0.0}}, {"velocity", {150.0, 0.0}}}},
          {"zones", zones},
          {"centroid_term", "slot"},
          {"weights", {{"alpha", 1.0}, {"beta", 1.0}, {"mu", 3e10}, {"gamma", 100.0}}},
          {"limits", {{"a_max", 10.0}, {"omega_max", 0.15}, {"v_min", 60.0}, {"v_max", 250.0}}},
          {"timing", {{"prediction_horizon_s", 4.0}, {"update_period_s", 0.5}, {"duration_s", 200.0}}}};
}

json zone_at(double x, double y) {
  return {{"center", {x, y}}, {"radius", 800.0}, {"d_safe", 1000.0}};
}

Eigen::Vector2d planned_slot(const Scenario& s, int i, double t) {
  return s.reference.position(t) + s.offset_at(s.slots[i], t) +
         s.passage_plan->displacement(i, t);
}

// The generator's scenario file (knn:3 topology, zones placed as said) flown for `duration` s.
json generated_document(const std::string& formation, int agents, int zones, std::int64_t seed,
                        const std::string& placement = "on-track",
                        const std::string& reference = "straight", double duration = 108.0,
                        const std::string& offsets_frame = "world") {
  GeneratorOptions o;
  o.offsets_frame = offsets_frame;
  o.agents = agents;
  o.formation = formation;
  o.topology = "knn:3";
  o.zones = zones;
  o.zone_placement = placement;
  o.reference = reference;
  o.seed = seed;
  json document = generate_scenario(o);
  document["timing"]["duration_s"] = duration;
  return document;
}

Scenario generated(const std::string& formation, int agents, int zones, std::int64_t seed,
                   const std::string& placement = "on-track",
                   const std::string& reference = "straight", double duration = 108.0) {
  return scenario_from_json(
      generated_document(formation, agents, zones, seed, placement, reference, duration));
}

// The ramp length of the header's three bounds, worked independently: turn rate, airspeed and
// speed change at v = 150 m/s with 10 % of each limit kept back.
double hand_ramp(double h) {
  const double v = 150.0, keep = 0.9;
  const double turn = kPi * std::sqrt(h * v / (2 * keep * 0.15));
  const double r = keep * 250.0 / v;
  const double airspeed = kPi * h / (2 * std::sqrt(r * r - 1));
  const double change = std::pow(std::pow(kPi, 3) * h * h * v * v / (4 * keep * 10.0), 1.0 / 3.0);
  return std::max({turn, airspeed, change});
}

TEST(PassagePlan, AZoneOnTheMiddleTrackSplitsTheLineWithPushesWorkedByHand) {
  const Scenario s = scenario_from_json(line_abreast(json::array({zone_at(15000.0, 0.0)})));
  ASSERT_TRUE(s.plans_passages());
  ASSERT_EQ(s.passage_plan->passages().size(), 1u);
  const ZonePassage& p = s.passage_plan->passages()[0];
  EXPECT_NEAR(p.closest_time, 100.0, 1e-6);  // x = 15000 m at 150 m/s
  EXPECT_NEAR(p.speed, 150.0, 1e-9);
  const double b = 1050.0;  // d_safe + the 50 m margin
  EXPECT_EQ(p.lane_radius, b);
  // Slots across the centre's line: -500, 0 (a tie: left), +500. Split: left {0, 500} pushed
  // b - 0, right {-500} pushed b - 500. Shifting everyone would push by b + 500: more.
  EXPECT_TRUE(p.split);
  EXPECT_EQ(p.sides, (std::vector<int>{-1, +1, +1}));
  EXPECT_NEAR(p.push_left, b, 1e-9);
  EXPECT_NEAR(p.push_right, b - 500.0, 1e-9);
  // The outer left slot needs only b - 500 to clear, but keeps at least half its 500 m gap to
  // the inner one: b - 250.
  ASSERT_EQ(p.pushes.size(), 3u);
  EXPECT_NEAR(p.pushes[0], -(b - 500.0), 1e-9);
  EXPECT_NEAR(p.pushes[1], b, 1e-9);
  EXPECT_NEAR(p.pushes[2], b - 250.0, 1e-9);
  EXPECT_NEAR(p.ramp, hand_ramp(b), 1e-6);
  EXPECT_NEAR(p.ramp, 2774.8, 0.1);  // the speed change bounds it here
  EXPECT_NEAR(s.passage_plan->mean_displacement(100.0).y(), (b + (b - 250.0) - (b - 500.0)) / 3.0,
              1e-9);
  // At the closest approach the middle slot is on the lane, tangent to b; the right one at b too.
  EXPECT_NEAR((planned_slot(s, 1, 100.0) - p.center).norm(), b, 1e-6);
  EXPECT_NEAR((planned_slot(s, 0, 100.0) - p.center).norm(), b, 1e-6);
  EXPECT_NEAR((planned_slot(s, 2, 100.0) - p.center).norm(), b + 250.0, 1e-6);
  // Half way up the entry ramp, half the push; before it and after the exit ramp, none.
  const double half = 100.0 + (-b - p.ramp / 2) / 150.0;
  EXPECT_NEAR(s.passage_plan->displacement(1, half).y(), b / 2, 1e-6);
  for (double t : {0.0, 100.0 + (-b - p.ramp) / 150.0 - 0.2, 100.0 + (b + p.ramp) / 150.0 + 0.2}) {
    EXPECT_EQ(s.passage_plan->displacement(1, t), Eigen::Vector2d::Zero())
        << t;
  }
  EXPECT_NEAR(p.entry_time, 100.0 + (-b - p.ramp) / 150.0, 1e-6);
  EXPECT_NEAR(p.exit_time, 100.0 + (b + p.ramp) / 150.0, 1e-6);
  EXPECT_TRUE(s.passage_plan->warnings().empty());
  // 50 m at the closest approach; sampled every sub-step, so at most a few cm more.
  EXPECT_GE(s.passage_plan->least_planned_clearance(), 50.0 - 1e-9);
  EXPECT_LT(s.passage_plan->least_planned_clearance(), 50.2);
}

TEST(PassagePlan, AZoneBeyondTheEdgeShiftsTheFormationAZoneBesideTheCorridorNone) {
  // Centre 900 m left of the middle track: every slot is right of it; the nearest, at 500,
  // needs b - 400 = 650 m; the next ones move only to keep half their 500 m gaps.
  const Scenario shifted = scenario_from_json(line_abreast(json::array({zone_at(15000.0, 900.0)})));
  ASSERT_EQ(shifted.passage_plan->passages().size(), 1u);
  const ZonePassage& p = shifted.passage_plan->passages()[0];
  EXPECT_FALSE(p.split);
  EXPECT_EQ(p.sides, (std::vector<int>{-1, -1, -1}));
  EXPECT_NEAR(p.push_right, 650.0, 1e-9);
  EXPECT_EQ(p.push_left, 0.0);
  EXPECT_NEAR(p.pushes[2], -650.0, 1e-9);
  EXPECT_NEAR(p.pushes[1], -400.0, 1e-9);
  EXPECT_NEAR(p.pushes[0], -150.0, 1e-9);
  // The gaps across shrink to no less than half: p_21^d and p_32^d keep >= 250 m across.
  for (double t = 0.0; t <= 200.0; t += 0.5) {
    EXPECT_GE(shifted.planned_slot_difference(1, 0, t).y(), 250.0 - 1e-9) << t;
    EXPECT_GE(shifted.planned_slot_difference(2, 1, t).y(), 250.0 - 1e-9) << t;
  }
  // A circle whose edge the outermost track passes 1 m outside: nothing to plan.
  const Scenario clear = scenario_from_json(line_abreast(json::array({zone_at(15000.0, 1551.0)})));
  EXPECT_FALSE(clear.plans_passages());
  EXPECT_EQ(clear.formation_center(100.0), clear.reference.position(100.0));
}

// The most airspeed, turn rate and speed change, and the least airspeed, of slot i's planned
// track over [from, to], by finite differences of its positions.
struct TrackExtremes {
  double top_speed = 0.0, least_speed = 1e300, top_turn = 0.0, top_change = 0.0;
};
TrackExtremes track_extremes(const Scenario& s, int i, double from, double to) {
  const double h = 0.01;
  TrackExtremes x;
  for (double t = from; t < to; t += 0.05) {
    const Eigen::Vector2d v0 = (planned_slot(s, i, t) - planned_slot(s, i, t - h)) / h;
    const Eigen::Vector2d v1 = (planned_slot(s, i, t + h) - planned_slot(s, i, t)) / h;
    const double turn = std::abs(std::atan2(v0.x() * v1.y() - v0.y() * v1.x(), v0.dot(v1))) / h;
    x.top_speed = std::max(x.top_speed, v1.norm());
    x.least_speed = std::min(x.least_speed, v1.norm());
    x.top_turn = std::max(x.top_turn, turn);
    x.top_change = std::max(x.top_change, std::abs(v1.norm() - v0.norm()) / h);
  }
  return x;
}

TEST(PassagePlan, PlannedTracksStayWithinTheLimitsLessTheMargin) {
  // Finite differences of every slot's planned track: airspeed, turn rate and speed change.
  const Scenario s = scenario_from_json(line_abreast(json::array({zone_at(15000.0, 0.0)})));
  for (int i = 0; i < 3; ++i) {
    const TrackExtremes x = track_extremes(s, i, 60.0, 140.0);
    EXPECT_LE(x.top_speed, 0.9 * 250.0 + 0.01) << i;
    EXPECT_LE(x.top_turn, 0.9 * 0.15 + 1e-3) << i;
    EXPECT_LE(x.top_change, 0.9 * 10.0 + 0.05) << i;
    EXPECT_GT(x.top_turn, 0.01) << i;  // and it does turn
  }
}

TEST(PassagePlan, PlannedTracksStayWithinTheLimitsWhereThePathTurnsUnderThePush) {
  // The generator's turning references (60 degrees at 0.035 rad/s from 45 s) with two zones on
  // the tracks, whose pushes are ramped while the path turns and whose holds are joined across
  // the two passages. A push fixed in the zone's frame then has a part along the path, which a
  // ramp sized for a straight path does not allow for: the 6-grid of seed 1 was planned at
  // 15 m/s^2 of speed change and the 6-ring at v_max. Every slot, over the whole flight.
  for (const auto& [formation, agents, seed] :
       {std::tuple{"grid", 6, 1}, std::tuple{"ring", 6, 1}, std::tuple{"wedge", 10, 1},
        std::tuple{"line", 6, 2}}) {
    const Scenario s = generated(formation, agents, 2, seed, "on-track", "turning", 160.0);
    ASSERT_TRUE(s.plans_passages()) << formation;
    double turned = 0.0;
    for (const ZonePassage& p : s.passage_plan->passages()) turned = std::max(turned, p.path_sine);
    EXPECT_GT(turned, 0.5) << formation;  // the path turns by more than 30 degrees under a push
    for (int i = 0; i < agents; ++i) {
      const TrackExtremes x = track_extremes(s, i, 0.0, 160.0);
      EXPECT_LE(x.top_speed, 0.9 * 250.0 + 0.01) << formation << " " << i;
      EXPECT_GE(x.least_speed, 60.0 / 0.9 - 0.01) << formation << " " << i;
      EXPECT_LE(x.top_turn, 0.9 * 0.15 + 1e-3) << formation << " " << i;
      EXPECT_LE(x.top_change, 0.9 * 10.0 + 0.05) << formation << " " << i;
    }
  }
}

TEST(PassagePlan, SlotsOnTheOutsideOfATurnAreRampedForTheirOwnSpeed) {
  // The generator's 6-grid of seed 4 with one zone on the route, turning with the path (from
  // 45 s): while the path turns at omega, the slot l along and a across flies at
  // |(v - omega a, omega l)|, 186 m/s for the outer corners, 116 m/s for the inner. Its passage
  // ramps while the path turns; sized for the reference's 150 m/s, the outer slot's exit ramp
  // reached 240 m/s (v_max 250, 225 with the plan's margin). Sized for every slot's own speed,
  // the planned tracks keep within the margin; the turn rate and speed change too, except where
  // the reference itself starts and stops turning (the path-frame offsets jump there).
  const Scenario s = scenario_from_json(
      generated_document("grid", 6, 1, 4, "on-route", "turning", 200.0, "path"));
  ASSERT_TRUE(s.plans_passages());
  ASSERT_EQ(s.reference.turns().size(), 1u);
  const Turn& turn = s.reference.turns()[0];
  for (int i = 0; i < 6; ++i) {
    TrackExtremes whole = track_extremes(s, i, 0.0, 200.0);
    EXPECT_LE(whole.top_speed, 0.9 * 250.0 + 0.01) << i;
    EXPECT_GE(whole.least_speed, 60.0 / 0.9 - 0.01) << i;
    for (const auto& [from, to] : {std::pair{0.0, turn.t - 0.1},
                                   std::pair{turn.t + 0.1, turn.t + turn.duration - 0.1},
                                   std::pair{turn.t + turn.duration + 0.1, 200.0}}) {
      const TrackExtremes x = track_extremes(s, i, from, to);
      EXPECT_LE(x.top_turn, 0.9 * 0.15 + 1e-3) << i << " from " << from;
      EXPECT_LE(x.top_change, 0.9 * 10.0 + 0.05) << i << " from " << from;
    }
  }
}

TEST(PassagePlan, EveryCopyOfTheScenarioWorksOutTheSamePlan) {
  // No consensus round: each UAV reads the same shared data and gets the same bits.
  const json document = line_abreast(json::array({zone_at(15000.0, 0.0), zone_at(32000.0, -700.0)}));
  const Scenario a = scenario_from_json(document);
  const Scenario b = scenario_from_json(json::parse(document.dump()));
  const Scenario c = scenario_from_json(to_json(a));
  ASSERT_EQ(a.passage_plan->passages().size(), 2u);
  for (const Scenario* other : {&b, &c}) {
    for (double t = 0.0; t <= 200.0; t += 0.1) {
      for (int i = 0; i < 3; ++i) {
        ASSERT_EQ(a.slot_shift(i, t), other->slot_shift(i, t)) << t;
        ASSERT_EQ(a.formation_center(t), other->formation_center(t)) << t;
      }
    }
  }
}

// Whether every slot passes every zone of the plan on one side (no slot between two zones).
void expect_each_slot_on_one_side(const Scenario& s) {
  for (int i = 0; i < s.num_agents(); ++i) {
    const int side = s.passage_plan->passages()[0].sides[i];
    for (const ZonePassage& p : s.passage_plan->passages()) EXPECT_EQ(p.sides[i], side) << i;
  }
}

TEST(PassagePlan, AWallOfTwoZonesAcrossTheCorridorIsPassedAsOne) {
  // Two circles overlapping across the whole corridor (b from -1950 to 1950 m): splitting at
  // either would push slots into the other, so no slot goes between them. Round the wall as
  // one, the slot at -500 goes right (to -1950) and the others left (to 1950 and, keeping half
  // their 500 m gap, 2200): 5100 m of moves, against 6600 m for all three to one side.
  const Scenario s = scenario_from_json(
      line_abreast(json::array({zone_at(15000.0, 900.0), zone_at(15000.0, -900.0)})));
  ASSERT_EQ(s.passage_plan->passages().size(), 2u);
  EXPECT_TRUE(s.passage_plan->warnings().empty());
  EXPECT_GE(s.passage_plan->least_planned_clearance(), 50.0 - 1e-9);
  EXPECT_LT(s.passage_plan->least_planned_clearance(), 50.2);
  expect_each_slot_on_one_side(s);
  EXPECT_EQ(s.passage_plan->passages()[0].sides, (std::vector<int>{-1, +1, +1}));
  EXPECT_NEAR(planned_slot(s, 0, 100.0).y(), -1950.0, 1e-6);
  EXPECT_NEAR(planned_slot(s, 1, 100.0).y(), 1950.0, 1e-6);
  EXPECT_NEAR(planned_slot(s, 2, 100.0).y(), 2200.0, 1e-6);
}

TEST(PassagePlan, ASlotWithNoLaneBetweenTwoZonesGoesRoundTheSecondOnItsFarSide) {
  // A zone on the middle track splits the line; 1.5 km on, a second one 1.1 km right of it
  // would want the right-hand slot on its left while the first still holds it on the right:
  // there is no lane between them, so that slot goes round the second zone on its right too.
  const Scenario s = scenario_from_json(
      line_abreast(json::array({zone_at(15000.0, 0.0), zone_at(16500.0, -1100.0)})));
  ASSERT_EQ(s.passage_plan->passages().size(), 2u);
  const ZonePassage& first = s.passage_plan->passages()[0];
  const ZonePassage& second = s.passage_plan->passages()[1];
  EXPECT_EQ(first.sides[0], -1);
  EXPECT_EQ(second.sides[0], -1);  // its plain side of the second zone would be the left
  EXPECT_EQ(second.sides[1], +1);
  EXPECT_TRUE(s.passage_plan->warnings().empty());
  EXPECT_GE(s.passage_plan->least_planned_clearance(), 0.0);
}

TEST(PassagePlan, NoLaneBetweenTwoZonesNarrowerThanTheEscapeTurnNeeds) {
  // The escape turn from 150 m/s (slowing at 10 m/s^2 while turning at 0.15 rad/s, then a
  // 400 m circle at v_min) reaches about 967 m to its side; from a lane 250 m off one edge a UAV
  // between two zones needs an edge-to-edge gap of about 1217 m.
  const double extent = escape_lateral_extent(150.0, {10.0, 0.15, 60.0, 250.0}, 0.5, 5);
  EXPECT_NEAR(extent, 967.0, 5.0);
  // Side by side, 1100 m apart edge to edge: a lane of 600 m would fit between the d_safe + 50
  // circles, but the escape would not; no slot goes between them.
  const Scenario narrow = scenario_from_json(
      line_abreast(json::array({zone_at(15000.0, 1350.0), zone_at(15000.0, -1350.0)})));
  ASSERT_EQ(narrow.passage_plan->passages().size(), 2u);
  expect_each_slot_on_one_side(narrow);
  for (int i = 0; i < 3; ++i) {
    EXPECT_GE(std::abs(planned_slot(narrow, i, 100.0).y()), 1350.0 + 1050.0 - 1e-6);
  }
  // 2000 m apart, the line flies between them as it is: the plan moves nothing.
  const Scenario wide = scenario_from_json(
      line_abreast(json::array({zone_at(15000.0, 1800.0), zone_at(15000.0, -1800.0)})));
  EXPECT_FALSE(wide.plans_passages());
}

TEST(PassagePlan, HoldsTooCloseToChangeLanesBetweenAreJoined) {
  // Zone A (y = 1000, b from -50 to 2050 m across) and zone B (y = 400, from -650 to 1450) 2.5 km
  // on: 400 m between their circles b along the route, where a lane change from one's side to
  // the other's takes a ramp of about 12 s. Zone by zone, A sends the line right, the slot at
  // +500 to y <= -50 (a push of -550) while x is within 1050 m of 15000 (93-107 s); B wants it
  // at y <= -650 (-1150) from 109.7 s: 600 m of lane change in 2.7 s is beyond the limits, so the
  // slot takes -1150 from A's hold to B's. Splitting at B would need the slot to cross 1500 m in
  // those 2.7 s: the plan counts that as a contradiction and shifts right.
  json line = line_abreast(json::array({zone_at(15000.0, 1000.0), zone_at(17500.0, 400.0)}));
  line["passage_plan"] = {{"sides", "zone-by-zone"}};
  const Scenario s = scenario_from_json(line);
  ASSERT_EQ(s.passage_plan->passages().size(), 2u);
  EXPECT_EQ(s.passage_plan->passages()[1].sides, std::vector<int>(3, -1));
  EXPECT_TRUE(s.passage_plan->warnings().empty());
  EXPECT_NEAR(s.passage_plan->displacement(2, 94.0).y(), -1150.0, 1e-6);
  EXPECT_NEAR(s.passage_plan->displacement(2, 108.0).y(), -1150.0, 1e-6);
  EXPECT_NEAR(s.passage_plan->displacement(2, 123.0).y(), -1150.0, 1e-6);
  EXPECT_GE(s.passage_plan->least_planned_separation(), 250.0 - 1e-6);  // half the 500 m gaps
  // Together (the default), the two are one block from -650 to 2050: all three right of it
  // (to -650, -900, -1150: 2700 m of moves) or the slot at +500 left (to 2050) and the others
  // right (to -650 and -900): 2600 m. The second: that slot's holds for A (1550) and B (950)
  // are joined at 1550, the middle slot's at -650 (B's; A asks only -50).
  line["passage_plan"] = {{"sides", "together"}};
  const Scenario together = scenario_from_json(line);
  EXPECT_TRUE(together.passage_plan->warnings().empty());
  expect_each_slot_on_one_side(together);
  for (const double t : {94.0, 108.0, 123.0}) {
    EXPECT_NEAR(together.passage_plan->displacement(2, t).y(), 1550.0, 1e-6) << t;
    EXPECT_NEAR(together.passage_plan->displacement(1, t).y(), -650.0, 1e-6) << t;
  }
  // 10 km on instead, there is time to go back between them: two holds.
  const Scenario apart = scenario_from_json(
      line_abreast(json::array({zone_at(15000.0, 1000.0), zone_at(25000.0, 400.0)})));
  EXPECT_NEAR(apart.passage_plan->displacement(2, 100.0).y(), -550.0, 1e-6);
  EXPECT_NEAR(apart.passage_plan->displacement(2, 140.0).y(), 0.0, 1e-6);
}

TEST(PassagePlan, SlotsWhoseHoldsAreJoinedDoNotCrossTheirNeighbours) {
  // The generator's 10-UAV grid of seed 2 (zones on the tracks, straight): the whole grid passes
  // both zones on one side, and some slots' holds of the two passages are joined, so their second
  // push starts long before that passage's own bounds. Every slot starts it as early (the
  // passage's lead), so no two slots come closer than half the 1000 m spacing; with each slot's
  // own start, two crossed within 1 m.
  const Scenario s = generated("grid", 10, 2, 2);
  ASSERT_TRUE(s.plans_passages());
  EXPECT_TRUE(s.passage_plan->warnings().empty());
  EXPECT_GE(s.passage_plan->least_planned_separation(), 500.0 - 1e-6);
}

TEST(PassagePlan, AFormationThatTheLargestPushRuleLeavesInAZoneIsPlannedByTheSumOfPushes) {
  // The generator's 6-ring of seed 1 (straight, zones on the tracks): zone A at y = +866 m, 45 s
  // in, zone B at y = -866 m, 25 s later, on UAVs 5 and 6's track. Passing A, the ring splits
  // (2 and 3 left by 1050 m, 1 and 4 right by 184 m). For B, the largest-push rule shifts it all
  // left (5 and 6 by 1050 m, 1 and 4 by 617 m: the same largest push as the split with the tie
  // on the left), and 1 and 4 then have no time to cross from right of A to 617 m left of B:
  // the plan leaves their slots 134 m inside d_safe. By the sum of the pushes the split with 5
  // and 6 on the right wins (2468 m against 3702 m): 1 and 4 cross 368 m between the zones.
  // (Zone by zone: deciding both zones' sides together is another way round this.)
  json document = generated_document("ring", 6, 2, 1);
  document["passage_plan"] = {{"sides", "zone-by-zone"}};
  const Scenario s = scenario_from_json(document);
  ASSERT_TRUE(s.plans_passages());
  EXPECT_TRUE(s.passage_plan->warnings().empty());
  EXPECT_GE(s.passage_plan->least_planned_clearance(), 50.0 - 1e-6);  // the plan's margin
  EXPECT_GE(s.passage_plan->least_planned_separation(), 500.0 - 1e-6);
  ASSERT_EQ(s.passage_plan->passages().size(), 2u);
  const ZonePassage& b = s.passage_plan->passages()[1];
  EXPECT_TRUE(b.split);
  const std::vector<double> expected = {184.0, 0.0, 0.0, 184.0, -1050.0, -1050.0};
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(b.pushes[i], expected[i], 1.0) << i;
}

// How many of the plan's warnings contain `text`.
int warnings_saying(const Scenario& s, const std::string& text) {
  int count = 0;
  for (const std::string& w : s.passage_plan->warnings()) {
    count += w.find(text) != std::string::npos;
  }
  return count;
}

int narrow_gap_warnings(const Scenario& s) {
  return warnings_saying(s, "could turn it away from neither");
}

TEST(PassagePlan, ZonesNearlyAbreastArePassedTogetherNotThroughTheirNarrowGaps) {
  // The generator's 10-wedge of seed 3 with three zones anywhere across the route: nearly
  // abreast at y = -842, 1204 and 3750 m (closest approaches 72-75 s), 492 m and 946 m apart
  // edge to edge. The escape turn at 150 m/s reaches 967 m to its side, so anywhere in those
  // gaps a UAV could turn away from neither zone (a gap would need 1934 m).
  json document = generated_document("wedge", 10, 3, 3, "on-route", "straight", 160.0);
  // Zone by zone, the first zone's split sends slots into both gaps; the plan says so.
  document["passage_plan"] = {{"sides", "zone-by-zone"}};
  const Scenario by_zone = scenario_from_json(document);
  ASSERT_TRUE(by_zone.plans_passages());
  EXPECT_EQ(narrow_gap_warnings(by_zone), 2);
  // Together (the default), the three are one block across the track: every slot passes all
  // three on one side (left of all, or right of all), and the plan warns of nothing.
  document["passage_plan"] = {{"sides", "together"}};
  const Scenario together = scenario_from_json(document);
  ASSERT_EQ(together.passage_plan->passages().size(), 3u);
  EXPECT_TRUE(together.passage_plan->warnings().empty());
  EXPECT_GE(together.passage_plan->least_planned_clearance(), 50.0 - 1e-6);
  int left = 0;
  for (int i = 0; i < 10; ++i) {
    const int side = together.passage_plan->passages()[0].sides[i];
    for (const ZonePassage& p : together.passage_plan->passages()) EXPECT_EQ(p.sides[i], side);
    left += side > 0;
  }
  EXPECT_GT(left, 0);  // split round the block, not shifted
  EXPECT_LT(left, 10);
  // Two zones 1100 m apart edge to edge that the line goes round on one side: no slot between
  // them, no such warning, either way.
  for (const char* sides : {"together", "zone-by-zone"}) {
    json line = line_abreast(json::array({zone_at(15000.0, 1350.0), zone_at(15000.0, -1350.0)}));
    line["passage_plan"] = {{"sides", sides}};
    EXPECT_EQ(narrow_gap_warnings(scenario_from_json(line)), 0) << sides;
  }
}

int lane_change_warnings(const Scenario& s) {
  return warnings_saying(s, "too close along the route");
}

TEST(PassagePlan, ZonesOnATurnWithNoTimeToChangeLanesBetweenArePassedRoundAsOneBlock) {
  // The generator's 10-ring of seed 4, two zones anywhere across the route, turning (the ring
  // keeps its orientation): the zones' closest approaches are 16.7 s apart while the path turns
  // 24 degrees, so each zone's frame puts the slots elsewhere across the track. Deciding the
  // sides with one lateral place per slot (their mean over the two frames), and zone by zone,
  // the ring passes between the two zones: right of the first, left of the second, and UAV 2
  // would have to cross in 1.0 s where its ramp needs 9.7 s (the planned track reaches 338 m/s).
  // Round both as one block, no slot goes between them: every slot passes both on one side,
  // the lane changes fit, and the planned tracks keep within the limits less the margin.
  json document = generated_document("ring", 10, 2, 4, "on-route", "turning", 200.0);
  const Scenario s = scenario_from_json(document);
  ASSERT_TRUE(s.plans_passages());
  ASSERT_EQ(s.passage_plan->passages().size(), 2u);
  EXPECT_EQ(lane_change_warnings(s), 0);
  expect_each_slot_on_one_side(s);
  EXPECT_GE(s.passage_plan->least_planned_clearance(), 50.0 - 1e-6);
  for (int i = 0; i < 10; ++i) {
    const TrackExtremes x = track_extremes(s, i, 0.0, 200.0);
    EXPECT_LE(x.top_speed, 0.9 * 250.0 + 0.01) << i;
    EXPECT_GE(x.least_speed, 60.0 / 0.9 - 0.01) << i;
    EXPECT_LE(x.top_turn, 0.9 * 0.15 + 1e-3) << i;
    EXPECT_LE(x.top_change, 0.9 * 10.0 + 0.05) << i;
  }
  // Zone by zone (that try off), the shortfall stays and the plan says so.
  document["passage_plan"] = {{"sides", "zone-by-zone"}};
  EXPECT_EQ(lane_change_warnings(scenario_from_json(document)), 1);
}

TEST(PassagePlan, TwoHoldsOnOneSideAcrossATurnAreJoinedByOnePushInThePlane) {
  // The generator's 10-grid of seed 4, three zones anywhere across the route, turning (the grid
  // keeps its orientation): the zones' frames are 3, 26 and 50 degrees off the x axis, and three
  // slots have 0.4-3.6 s between their holds of two zones they pass on the same side. Along one
  // zone's direction no push meets both holds' bounds, so with one direction per hold UAV 4
  // had to cross 390 m in 0.4 s (its planned track reached 1764 m/s). Joined by the
  // push nearest zero in the plane that meets both zones' bounds (each across its own
  // direction), every slot flies one lane through the cluster, and the planned tracks keep
  // within the limits less the margin.
  const Scenario s =
      scenario_from_json(generated_document("grid", 10, 3, 4, "on-route", "turning", 200.0));
  ASSERT_TRUE(s.plans_passages());
  ASSERT_EQ(s.passage_plan->passages().size(), 3u);
  EXPECT_EQ(lane_change_warnings(s), 0);
  EXPECT_GE(s.passage_plan->least_planned_clearance(), 50.0 - 1e-6);
  for (int i = 0; i < 10; ++i) {
    const auto& pieces = s.passage_plan->pieces(i);
    ASSERT_EQ(pieces.size(), 3u) << i;  // onto its lane, along it, back
    EXPECT_EQ(pieces[1].start, pieces[1].end) << i;
    const TrackExtremes x = track_extremes(s, i, 0.0, 200.0);
    EXPECT_LE(x.top_speed, 0.9 * 250.0 + 0.01) << i;
    EXPECT_LE(x.top_turn, 0.9 * 0.15 + 1e-3) << i;
    EXPECT_LE(x.top_change, 0.9 * 10.0 + 0.05) << i;
  }
}

TEST(PassagePlan, AReferenceTooFastToMoveSidewaysPlansNothingAndSaysSo) {
  json document = line_abreast(json::array({zone_at(15000.0, 0.0)}));
  document["reference"]["velocity"] = {230.0, 0.0};  // above 0.9 v_max = 225 m/s
  document["agents"][0]["state"]["v"] = 230.0;
  const Scenario s = scenario_from_json(document);
  EXPECT_FALSE(s.plans_passages());
  ASSERT_EQ(s.passage_plan->warnings().size(), 1u);
  EXPECT_NE(s.passage_plan->warnings()[0].find("no room within the limits"), std::string::npos);
  EXPECT_TRUE(std::isinf(s.passage_plan->least_planned_clearance()));  // nothing moved
}

TEST(PassagePlan, TheLocalProblemTracksThePlannedSlotsAndOffsets) {
  const Scenario s = scenario_from_json(line_abreast(json::array({zone_at(15000.0, 0.0)})));
  // At t = 100 s the plan is fully pushed: d = (-550, +1050, +800) m across, mean 433.3 m.
  std::vector<AgentEstimate> estimates = initial_estimates(s);
  const LocalFhocpData d = local_fhocp_data(s, 1, 100.0, estimates);
  const double mean = (-550.0 + 1050.0 + 800.0) / 3.0;
  ASSERT_EQ(d.slot_shift.size(), static_cast<std::size_t>(d.num_nodes()));
  EXPECT_NEAR(d.reference[0].y(), mean, 1e-9);
  EXPECT_NEAR(d.slot_shift[0].y(), 1050.0 - mean, 1e-9);
  ASSERT_EQ(d.neighbor_slot_shifts.size(), 2u);  // neighbours 1 and 3
  EXPECT_NEAR(d.neighbor_slot_shifts[0][0].y(), -550.0 - mean, 1e-9);
  EXPECT_NEAR(d.neighbor_slot_shifts[1][0].y(), 800.0 - mean, 1e-9);
  // The slot term's target is the planned slot: a UAV exactly there pays nothing for it.
  LocalFhocpData there = d;
  there.state = {15000.0, 1050.0, 0.0, 150.0};
  there.weights.alpha = 0.0;
  there.weights.gamma = 0.0;
  const LocalFhocp problem(there);
  const Eigen::VectorXd hold = zero_plan(there.intervals);
  EXPECT_LT(problem.cost_terms(hold).centroid, 1e-6);
  // The pairwise desired offsets move with the slots: UAV 2 is planned 1600 m left of UAV 1.
  EXPECT_NEAR(s.planned_offset(1, 0, 100.0).y(), 500.0 + 1050.0 + 550.0, 1e-9);
  EXPECT_NEAR(s.planned_slot_difference(1, 0, 100.0).y(), 2100.0, 1e-9);
  // The FHOCP file keeps the moved slots.
  const LocalFhocpData back = local_fhocp_data_from_json(to_json(d), "problem");
  EXPECT_EQ(back.slot_shift, d.slot_shift);
  EXPECT_EQ(back.neighbor_slot_shifts, d.neighbor_slot_shifts);
}

TEST(PassagePlan, WhereThePlanMovesNothingTheLocalProblemIsThePlainOne) {
  json document = line_abreast(json::array({zone_at(15000.0, 0.0)}));
  const Scenario planned = scenario_from_json(document);
  document["passage_plan"] = {{"enabled", false}};
  const Scenario plain = scenario_from_json(document);
  EXPECT_EQ(plain.passage_plan, nullptr);
  const std::vector<AgentEstimate> estimates = initial_estimates(plain);
  for (double t_c : {0.0, 10.0}) {  // before the entry ramp (t = 74.5 s)
    const LocalFhocpData a = local_fhocp_data(planned, 1, t_c, estimates);
    const LocalFhocpData b = local_fhocp_data(plain, 1, t_c, estimates);
    EXPECT_TRUE(a.slot_shift.empty());
    EXPECT_EQ(a.reference, b.reference);
    EXPECT_EQ(to_json(a), to_json(b));
  }
}

TEST(PassagePlan, BadSettingsAreRefusedNamingTheField) {
  const json base = line_abreast(json::array({zone_at(15000.0, 0.0)}));
  const auto path_of = [&](const json& setting) {
    json document = base;
    document["passage_plan"] = setting;
    try {
      scenario_from_json(document);
    } catch (const InputError& e) {
      return e.path();
    }
    return std::string("(accepted)");
  };
  EXPECT_EQ(path_of({{"enabled", "yes"}}), "passage_plan.enabled");
  EXPECT_EQ(path_of({{"margin_m", -1.0}}), "passage_plan.margin_m");
  EXPECT_EQ(path_of({{"limit_margin", 1.0}}), "passage_plan.limit_margin");
  EXPECT_EQ(path_of({{"limit_margin", "a lot"}}), "passage_plan.limit_margin");
  EXPECT_EQ(path_of({{"sides", "sometimes"}}), "passage_plan.sides");
  EXPECT_EQ(path_of({{"sides", 1}}), "passage_plan.sides");
  EXPECT_EQ(path_of({{"margins", 1.0}}), "passage_plan.margins");
  EXPECT_EQ(path_of(json::array()), "passage_plan");
}

}  // namespace
}  // namespace etdmpc::problems
