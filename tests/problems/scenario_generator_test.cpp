// The scenario generator: every formation x topology reads back as a valid scenario with the
// requested shape and graph; seeds; zones; bad options.
#include "problems/scenario_generator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <queue>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "common/input_error.hpp"
#include "problems/scenario.hpp"

namespace {

using etdmpc::InputError;
using nlohmann::json;
namespace pr = etdmpc::problems;

const std::vector<std::string> kFormations{"wedge", "line", "grid", "ring"};

pr::GeneratorOptions options(int agents, const std::string& formation, const std::string& topology,
                             int zones = 0, std::int64_t seed = 1) {
  pr::GeneratorOptions o;
  o.agents = agents;
  o.formation = formation;
  o.topology = topology;
  o.zones = zones;
  o.seed = seed;
  return o;
}

// Agents reachable from agent 0 through the neighbour lists.
int reachable(const pr::Scenario& s) {
  std::vector<bool> seen(s.agents.size(), false);
  std::queue<int> queue;
  seen[0] = true;
  int count = 0;
  for (queue.push(0); !queue.empty(); queue.pop()) {
    ++count;
    for (int b : s.agents[queue.front()].neighbors) {
      if (!seen[b]) {
        seen[b] = true;
        queue.push(b);
      }
    }
  }
  return count;
}

double distance(const pr::Scenario& s, int i, int j) { return (s.slots[i] - s.slots[j]).norm(); }

// Each slot's nearest other slot is exactly `spacing` away.
void expect_nearest_at_spacing(const pr::Scenario& s, double spacing) {
  for (int i = 0; i < s.num_agents(); ++i) {
    double nearest = std::numeric_limits<double>::infinity();
    for (int j = 0; j < s.num_agents(); ++j) {
      if (j != i) nearest = std::min(nearest, distance(s, i, j));
    }
    EXPECT_NEAR(nearest, spacing, 1e-9) << s.name << " slot " << i + 1;
  }
}

// Every agent has at least K neighbours among the slots no farther than its K-th nearest (the
// knn rule, whatever the tie-breaking).
void expect_knn(const pr::Scenario& s, int k) {
  for (int i = 0; i < s.num_agents(); ++i) {
    std::vector<double> d;
    for (int j = 0; j < s.num_agents(); ++j) {
      if (j != i) d.push_back(distance(s, i, j));
    }
    std::nth_element(d.begin(), d.begin() + (k - 1), d.end());
    const double kth = d[static_cast<std::size_t>(k - 1)];
    const auto& n = s.agents[i].neighbors;
    const auto close =
        std::count_if(n.begin(), n.end(), [&](int j) { return distance(s, i, j) <= kth + 1e-9; });
    EXPECT_GE(close, k) << s.name << " agent " << i + 1;
  }
}

void check(int agents, const std::string& formation, const std::string& topology, int k = 0) {
  const json document = pr::generate_scenario(options(agents, formation, topology));
  const pr::Scenario s = pr::scenario_from_json(document);  // throws if invalid
  SCOPED_TRACE(s.name);
  ASSERT_EQ(s.num_agents(), agents);
  expect_nearest_at_spacing(s, 1000.0);
  EXPECT_EQ(reachable(s), agents) << "disconnected";
  const auto edges = s.edges().size();
  const auto n = static_cast<std::size_t>(agents);
  if (topology == "line") {
    EXPECT_EQ(edges, n - 1);
  } else if (topology == "ring") {
    EXPECT_EQ(edges, n);
  } else if (topology == "complete") {
    EXPECT_EQ(edges, n * (n - 1) / 2);
  }
  if (k > 0) expect_knn(s, k);
  // The offsets are the slots' differences, edge by edge.
  for (int i = 0; i < agents; ++i) {
    const auto& a = s.agents[i];
    for (std::size_t m = 0; m < a.neighbors.size(); ++m) {
      EXPECT_LT((a.offsets[m] - (s.slots[i] - s.slots[a.neighbors[m]])).norm(), 1e-6);
    }
  }
}

TEST(GeneratorScenario, EveryFormationAndTopologyReadsBack) {
  for (const std::string& formation : kFormations) {
    for (int n : {3, 10, 30}) {
      for (const std::string topology : {"line", "ring", "complete"}) check(n, formation, topology);
      const int k = std::min(3, n - 1);
      check(n, formation, "knn:" + std::to_string(k), k);
    }
    check(100, formation, "knn:3", 3);
  }
}

TEST(GeneratorScenario, ShapesAreTheRequestedOnes) {
  auto slots = [](int n, const std::string& formation) {
    return pr::scenario_from_json(pr::generate_scenario(options(n, formation, "line"))).slots;
  };
  // wedge: one leader ahead of everyone, the others on two wings symmetric about its y.
  const auto wedge = slots(7, "wedge");
  const auto leader = std::max_element(wedge.begin(), wedge.end(),
                                       [](const auto& a, const auto& b) { return a.x() < b.x(); });
  for (const auto& p : wedge) {
    if (&p == &*leader) continue;
    EXPECT_LT(p.x(), leader->x() - 1.0);
    EXPECT_NEAR(std::abs(p.y() - leader->y()), leader->x() - p.x(), 1e-9);  // 45 degrees
  }
  // line: abreast (same x), perpendicular to the reference.
  for (const auto& p : slots(5, "line")) EXPECT_NEAR(p.x(), 0.0, 1e-9);
  // grid: ceil(sqrt(10)) = 4 columns, 3 rows.
  std::set<long> columns, rows;
  for (const auto& p : slots(10, "grid")) {
    columns.insert(std::lround(p.y()));
    rows.insert(std::lround(p.x()));
  }
  EXPECT_EQ(columns.size(), 4u);
  EXPECT_EQ(rows.size(), 3u);
  // ring: every slot at the same distance from the centre.
  const auto ring = slots(12, "ring");
  for (const auto& p : ring) EXPECT_NEAR(p.norm(), ring[0].norm(), 1e-9);
  // --spacing is honoured.
  auto o = options(9, "grid", "line");
  o.spacing = 250.0;
  expect_nearest_at_spacing(pr::scenario_from_json(pr::generate_scenario(o)), 250.0);
}

TEST(GeneratorScenario, NameAndInitialStates) {
  auto o = options(20, "wedge", "knn:3");
  const json document = pr::generate_scenario(o);
  EXPECT_EQ(document["name"], "generated-wedge-20-knn3");
  const pr::Scenario s = pr::scenario_from_json(document);
  for (int i = 0; i < s.num_agents(); ++i) {
    const auto& z = s.agents[i].initial_state;
    EXPECT_LE(std::abs(z.px - s.slots[i].x()), o.scatter + 0.01);
    EXPECT_LE(std::abs(z.py - s.slots[i].y()), o.scatter + 0.01);
    EXPECT_LE(std::abs(z.theta), 0.3 + 1e-4);
    EXPECT_GE(z.v, 120.0);
    EXPECT_LE(z.v, 180.0);
  }
  EXPECT_EQ(s.seed, 1u);
  EXPECT_EQ(s.controller, "event");
  EXPECT_EQ(s.trigger["conditions"], json({"E3", "E4", "E6"}));
  EXPECT_TRUE(s.zones.empty());
}

TEST(GeneratorKnn, DisconnectedClustersAreJoinedByTheirNearestPair) {
  // Two pairs of slots 100 km apart: 1-nearest-neighbour links each pair only.
  const std::vector<Eigen::Vector2d> slots{{0, 0}, {1000, 0}, {101000, 0}, {100000, 0}};
  const pr::KnnTopology knn = pr::knn_topology(slots, 1);
  EXPECT_EQ(knn.added, 1);
  const std::vector<std::pair<int, int>> expected{{0, 1}, {1, 3}, {2, 3}};
  EXPECT_EQ(knn.edges, expected);  // 1-3 is the nearest pair between the clusters (99 km)
  // Three clusters need two links.
  const std::vector<Eigen::Vector2d> three{{0, 0}, {1, 0}, {50, 0}, {51, 0}, {200, 0}, {201, 0}};
  EXPECT_EQ(pr::knn_topology(three, 1).added, 2);
  EXPECT_EQ(pr::knn_topology(three, 1).edges.size(), 5u);
}

TEST(GeneratorKnn, GeneratedFormationsAreConnectedWithoutAddedEdges) {
  // Ties between equally near slots go to the lower id, and every slot's predecessor is among
  // its nearest, so even knn:1 needs no added edge (see the header).
  for (const std::string& formation : kFormations) {
    for (int n : {2, 5, 6, 17, 36, 64}) {
      const pr::Scenario s =
          pr::scenario_from_json(pr::generate_scenario(options(n, formation, "knn:1")));
      EXPECT_EQ(reachable(s), n) << s.name;
      EXPECT_EQ(s.description.find("edges added"), std::string::npos) << s.description;
    }
  }
}

TEST(GeneratorSeed, SameSeedSameFileOtherSeedDiffers) {
  const auto o = options(30, "grid", "knn:3", 2, 7);
  EXPECT_EQ(pr::generate_scenario(o).dump(), pr::generate_scenario(o).dump());
  auto other = o;
  other.seed = 8;
  const json a = pr::generate_scenario(o), b = pr::generate_scenario(other);
  EXPECT_NE(a["agents"], b["agents"]);
  EXPECT_NE(a["zones"], b["zones"]);
  EXPECT_EQ(a["desired_offsets"], b["desired_offsets"]);  // the formation does not depend on it
}

TEST(GeneratorZones, OnTracksApartAndClearOfEveryStart) {
  int checked = 0;
  for (const std::string& formation : kFormations) {
    for (std::int64_t seed = 1; seed <= 5; ++seed) {
      const int zones = formation == "line" ? 2 : 3;
      const pr::Scenario s = pr::scenario_from_json(
          pr::generate_scenario(options(10, formation, "ring", zones, seed)));
      SCOPED_TRACE(s.name + " seed " + std::to_string(seed));
      ASSERT_EQ(s.zones.size(), static_cast<std::size_t>(zones));
      EXPECT_EQ(s.weights.mu, 3e10);
      EXPECT_EQ(s.trigger["conditions"][0], "E1");
      for (std::size_t z = 0; z < s.zones.size(); ++z) {
        const pr::NoFlyZone& zone = s.zones[z];
        EXPECT_EQ(zone.radius, 800.0);
        EXPECT_EQ(zone.d_safe, 1000.0);
        // 5 to 12 km ahead of the leading slot (the reference starts at the origin).
        double front = -1e300;
        for (const auto& slot : s.slots) front = std::max(front, slot.x());
        EXPECT_GE(zone.center.x(), front + 5000.0);
        EXPECT_LE(zone.center.x(), front + 12000.0);
        // On some UAV's nominal track: the reference starts at y = 0 and flies along +x.
        EXPECT_TRUE(std::any_of(s.slots.begin(), s.slots.end(), [&](const auto& slot) {
          return std::abs(slot.y() - zone.center.y()) < 1e-6;
        }));
        for (const auto& a : s.agents) {
          const Eigen::Vector2d p(a.initial_state.px, a.initial_state.py);
          EXPECT_GT((p - zone.center).norm(), zone.d_safe);
        }
        for (std::size_t w = z + 1; w < s.zones.size(); ++w) {
          EXPECT_GE((s.zones[w].center - zone.center).norm(), zone.d_safe + s.zones[w].d_safe);
        }
        ++checked;
      }
    }
  }
  EXPECT_EQ(checked, 5 * (3 + 2 + 3 + 3));
}

TEST(GeneratorZones, OnTheRouteTheyCoverTheWholeCorridorAndNoMore) {
  // "on-route": each centre within +-(R + W/2) of the middle of the formation's width W, so the
  // zone meets at least one slot's track; over many seeds the draws reach both ends and the
  // middle, and on-track placements are left as they were.
  double lowest = 1.0, highest = -1.0;
  for (const std::string& formation : kFormations) {
    for (std::int64_t seed = 1; seed <= 10; ++seed) {
      auto o = options(10, formation, "knn:3", 2, seed);
      o.zone_placement = "on-route";
      const pr::Scenario s = pr::scenario_from_json(pr::generate_scenario(o));
      SCOPED_TRACE(s.name + " seed " + std::to_string(seed));
      double left = -1e300, right = 1e300;
      for (const auto& slot : s.slots) left = std::max(left, slot.y()), right = std::min(right, slot.y());
      const double half = 800.0 + (left - right) / 2.0;
      for (const pr::NoFlyZone& zone : s.zones) {
        const double u = (zone.center.y() - (left + right) / 2.0) / half;
        EXPECT_LE(std::abs(u), 1.0);
        lowest = std::min(lowest, u);
        highest = std::max(highest, u);
        for (const auto& a : s.agents) {
          EXPECT_GT((Eigen::Vector2d(a.initial_state.px, a.initial_state.py) - zone.center).norm(),
                    zone.d_safe);
        }
      }
    }
  }
  EXPECT_LT(lowest, -0.7);
  EXPECT_GT(highest, 0.7);
  auto on_track = options(10, "wedge", "knn:3", 2, 3);
  const json before = pr::generate_scenario(on_track);
  on_track.zone_placement = "on-track";
  EXPECT_EQ(pr::generate_scenario(on_track), before);
  auto turning = options(10, "wedge", "knn:3", 2, 3);
  turning.zone_placement = "on-route";
  turning.reference = "turning";
  EXPECT_EQ(pr::scenario_from_json(pr::generate_scenario(turning)).zones.size(), 2u);
}

TEST(GeneratorZones, DeepFormationsGetZonesAheadOfThem) {
  // A 20 x 20 grid is 19 km deep: zones are placed ahead of its front row, never on top of it.
  const pr::Scenario s =
      pr::scenario_from_json(pr::generate_scenario(options(400, "grid", "ring", 3)));
  ASSERT_EQ(s.zones.size(), 3u);
  for (const pr::NoFlyZone& zone : s.zones) {
    for (const auto& a : s.agents) {
      EXPECT_GT((Eigen::Vector2d(a.initial_state.px, a.initial_state.py) - zone.center).norm(),
                zone.d_safe);
    }
  }
}

TEST(GeneratorScenario, HexagonIsTheRingOfSix) {
  const json hexagon = pr::generate_scenario(options(6, "hexagon", "ring"));
  const json ring = pr::generate_scenario(options(6, "ring", "ring"));
  EXPECT_EQ(hexagon["desired_offsets"], ring["desired_offsets"]);
  EXPECT_EQ(hexagon["agents"], ring["agents"]);
  // The ring of 6 with chords of 1000 m is the regular hexagon of side 1000 m.
  const pr::Scenario s = pr::scenario_from_json(hexagon);
  for (const auto& slot : s.slots) EXPECT_NEAR(slot.norm(), 1000.0, 1e-9);
}

// The turning reference: straight along +x until 45 s, then a left turn at a constant rate no
// faster than the slot farthest from the centre can follow in the path frame with half the
// airspeed margin, ending after 60 degrees or 60 s; its zones lie along the path.
TEST(GeneratorScenario, TurningReferenceFollowsTheStatedRule) {
  for (const std::string& formation : kFormations) {
    for (int agents : {6, 30}) {
      auto o = options(agents, formation, "knn:3", 2, 3);
      o.reference = "turning";
      o.offsets_frame = "path";
      o.zone_placement = "beside";
      const pr::Scenario s = pr::scenario_from_json(pr::generate_scenario(o));
      SCOPED_TRACE(s.name);
      EXPECT_EQ(s.offsets_frame, pr::OffsetsFrame::kPath);
      // The path frame's trigger looks ahead over the whole horizon (K = 8 periods).
      EXPECT_EQ(s.trigger.at("conditions"), json({"E1", "E3-ahead", "E4", "E6"}));
      EXPECT_EQ(s.trigger.at("lookahead_periods"), 8);
      ASSERT_EQ(s.reference.turns().size(), 1u);
      const pr::Turn& turn = s.reference.turns()[0];
      double reach = 0.0;
      for (const auto& slot : s.slots) reach = std::max(reach, slot.norm());
      EXPECT_EQ(turn.t, 45.0);
      EXPECT_NEAR(turn.rate, std::min(0.035, 0.5 * 90.0 / reach), 1e-15);
      EXPECT_NEAR(turn.rate * turn.duration, std::min(std::numbers::pi / 3, 60.0 * turn.rate),
                  1e-12);
      // A UAV holding the farthest slot turns on a radius 150 / rate +- reach: its speed stays
      // inside [v_min, v_max] with half the margin to spare.
      EXPECT_LE(150.0 + turn.rate * reach, 250.0 - 45.0 + 1e-9);
      EXPECT_GE(150.0 - turn.rate * reach, 60.0 + 45.0 - 1e-9);
      // Beside the path: every zone's edge is 150-400 m out from the outermost slot's track
      // at the point of the path nearest to it (sampled finely).
      for (const pr::NoFlyZone& zone : s.zones) {
        double nearest = std::numeric_limits<double>::infinity();
        double t_nearest = 0.0;
        for (double t = 0.0; t < 200.0; t += 0.01) {
          const double d = (s.reference.position(t) - zone.center).norm();
          if (d < nearest) nearest = d, t_nearest = t;
        }
        double widest = 0.0;
        for (const auto& slot : s.slots) {
          const Eigen::Vector2d toward =
              (zone.center - s.reference.position(t_nearest)).normalized();
          widest = std::max(widest, s.offset_at(slot, t_nearest).dot(toward));
        }
        const double gap = nearest - zone.radius - widest;
        EXPECT_GE(gap, 150.0 - 80.0);  // the path's curvature: at most 800^2 / (2 * 4.3 km)
        EXPECT_LE(gap, 400.0 + 1.0);
      }
    }
  }
  // Straight stays the line it always was.
  const pr::Scenario straight =
      pr::scenario_from_json(pr::generate_scenario(options(6, "ring", "ring")));
  EXPECT_TRUE(straight.reference.is_line());
  EXPECT_EQ(straight.offsets_frame, pr::OffsetsFrame::kWorld);
  EXPECT_EQ(straight.trigger.at("conditions"), json({"E3", "E4", "E6"}));
}

// Where the passage plan moves slots, the planned formation changes over the flight and the
// trigger looks ahead (E3-ahead over K = 8 periods); where no zone needs a passage it keeps the
// static E3. The plan is worked out again here from the written file, as a flight would.
TEST(GeneratorScenario, TriggerLooksAheadWhereThePlanMovesSlots) {
  int moved = 0, still = 0;
  for (const std::string placement : {"beside", "on-route", "on-track"}) {
    for (std::int64_t seed = 1; seed <= 3; ++seed) {
      auto o = options(10, "ring", "knn:3", 2, seed);
      o.zone_placement = placement;
      const pr::Scenario s = pr::scenario_from_json(pr::generate_scenario(o));
      SCOPED_TRACE(placement + " seed " + std::to_string(seed));
      if (s.plans_passages()) {
        ++moved;
        EXPECT_EQ(s.trigger.at("conditions"), json({"E1", "E3-ahead", "E4", "E6"}));
        EXPECT_EQ(s.trigger.at("lookahead_periods"), 8);
      } else {
        ++still;
        EXPECT_EQ(s.trigger.at("conditions"), json({"E1", "E3", "E4", "E6"}));
        EXPECT_FALSE(s.trigger.contains("lookahead_periods"));
      }
    }
  }
  // Both kinds occur (the beside ring of seed 3 passes its zones with no slot moved).
  EXPECT_GE(moved, 6);
  EXPECT_GE(still, 1);
}

// The InputError that generating with `o` raises (a test failure if none).
InputError error_of(const pr::GeneratorOptions& o) {
  try {
    pr::generate_scenario(o);
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no InputError for " << o.agents << " " << o.formation << " " << o.topology;
  return InputError("", "");
}

TEST(GeneratorOptions, BadOptionsNameTheFlag) {
  EXPECT_EQ(error_of(options(1, "wedge", "line")).path(), "--agents");
  EXPECT_EQ(std::string(error_of(options(1, "wedge", "line")).what()),
            "--agents: expected a whole number >= 2");
  EXPECT_EQ(error_of(options(5, "star", "line")).path(), "--formation");
  EXPECT_EQ(error_of(options(5, "rng", "line")).reason(),
            "unknown formation \"rng\"; did you mean \"ring\"? (known: wedge, line, grid, ring, "
            "hexagon)");
  EXPECT_EQ(error_of(options(7, "hexagon", "ring")).path(), "--agents");
  {
    auto bad = options(6, "ring", "ring");
    bad.reference = "curvy";
    EXPECT_EQ(error_of(bad).path(), "--reference");
    bad = options(6, "ring", "ring");
    bad.offsets_frame = "body";
    EXPECT_EQ(error_of(bad).path(), "--offsets-frame");
  }
  EXPECT_EQ(error_of(options(5, "line", "knn:0")).path(), "--topology");
  EXPECT_EQ(error_of(options(5, "line", "knn:5")).path(), "--topology");  // K > N - 1
  EXPECT_EQ(error_of(options(5, "line", "knn:2x")).path(), "--topology");
  EXPECT_EQ(error_of(options(5, "line", "mesh")).path(), "--topology");
  EXPECT_EQ(error_of(options(5, "line", "rign")).reason(),
            "unknown topology \"rign\"; did you mean \"ring\"? (known: line, ring, complete, "
            "knn:K), with K a whole number in [1, 4] (N - 1)");
  EXPECT_EQ(error_of(options(5, "line", "knn:5")).reason(),
            "\"knn:5\" is not valid; expected line, ring, complete or knn:K with K a whole number "
            "in [1, 4] (N - 1)");
  EXPECT_EQ(error_of(options(5, "line", "line", -1)).path(), "--zones");
  EXPECT_EQ(error_of(options(5, "line", "line", 0, -1)).path(), "--seed");
  auto o = options(5, "line", "line");
  o.spacing = 0.0;
  EXPECT_EQ(error_of(o).path(), "--spacing");
  o = options(5, "line", "line");
  o.scatter = -1.0;
  EXPECT_EQ(error_of(o).path(), "--scatter");
  // More zones than fit on a small formation's tracks, 2 km apart in a 7 km stretch.
  EXPECT_EQ(error_of(options(3, "line", "line", 40)).path(), "--zones");
}

}  // namespace
