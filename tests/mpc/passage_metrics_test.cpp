// Passage metrics (mpc/passage_metrics.hpp) on a flight made by hand: three UAVs that fly their
// planned slots exactly round one zone (errors zero, clearance and separation worked out from the
// plan), then one that lags behind after the exit (the rejoin is when it is back within 30 m),
// and one that overshoots its slot while the formation forms (not the passage's error).
#include "mpc/passage_metrics.hpp"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "mpc/closed_loop.hpp"
#include "mpc/run_summary.hpp"
#include "problems/scenario.hpp"

namespace etdmpc::mpc {
namespace {

using json = nlohmann::json;

problems::Scenario line_abreast_round_one_zone() {
  json agents = json::array();
  for (int k = 0; k < 3; ++k) {
    agents.push_back({{"id", k + 1},
                      {"state", {{"px", 0.0}, {"py", -500.0 + 500.0 * k}, {"theta", 0.0}, {"v", 150.0}}},
                      {"neighbors", k == 1 ? json{1, 3} : json{2}}});
  }
  return problems::scenario_from_json(
      {{"name", "line-abreast"},
       {"agents", agents},
       {"desired_offsets", json::array({{{"i", 1}, {"j", 2}, {"p_ij", {0.0, -500.0}}},
                                        {{"i", 2}, {"j", 3}, {"p_ij", {0.0, -500.0}}}})},
       {"reference", {{"type", "line"}, {"start", {0.0, 0.0}}, {"velocity", {150.0, 0.0}}}},
       {"zones", json::array({{{"center", {15000.0, 0.0}}, {"radius", 800.0}, {"d_safe", 1000.0}}})},
       {"centroid_term", "slot"},
       {"weights", {{"alpha", 1.0}, {"beta", 1.0}, {"mu", 3e10}, {"gamma", 100.0}}},
       {"limits", {{"a_max", 10.0}, {"omega_max", 0.15}, {"v_min", 60.0}, {"v_max", 250.0}}},
       {"timing", {{"prediction_horizon_s", 4.0}, {"update_period_s", 0.5}, {"duration_s", 200.0}}}});
}

// Every UAV exactly on its planned slot at every instant, UAV 1 `lag` m behind it in each
// window [from, to).
struct Lag {
  double from = 0.0, to = 0.0, lag = 0.0;
};
ClosedLoopResult flown(const problems::Scenario& s, const std::vector<Lag>& lags) {
  ClosedLoopResult run;
  run.steps.assign(3, {});
  for (int c = 0; c < s.timing.instants(); ++c) {
    const double t = c * s.timing.update_period;
    for (int i = 0; i < 3; ++i) {
      StepRecord r;
      r.t = t;
      Eigen::Vector2d p = s.formation_center(t) + s.offset_at(s.slots[i], t) + s.slot_shift(i, t);
      for (const Lag& l : lags) {
        if (i == 0 && t >= l.from && t < l.to) p.x() -= l.lag;
      }
      r.state = {p.x(), p.y(), 0.0, 150.0};
      run.steps[i].push_back(r);
    }
  }
  run.min_zone_clearance.assign(3, 0.0);
  return run;
}

TEST(PassageMetrics, AFlightOnThePlanHasNoErrorAndRejoinsAtTheExit) {
  const problems::Scenario s = line_abreast_round_one_zone();
  const ClosedLoopResult run = flown(s, {});
  const std::vector<PassageMetrics> m = passage_metrics(s, run, formation_errors(s, run));
  ASSERT_EQ(m.size(), 1u);
  const problems::ZonePassage& p = s.passage_plan->passages()[0];
  EXPECT_EQ(m[0].entry_s, p.entry_time);
  EXPECT_EQ(m[0].exit_s, p.exit_time);
  EXPECT_EQ(m[0].errors_from_s, p.entry_time);  // formed from the start: read from the entry
  EXPECT_LT(m[0].max_centroid_m, 1e-6);
  EXPECT_LT(m[0].max_pairwise_m, 1e-6);
  ASSERT_TRUE(m[0].rejoin_s.has_value());
  EXPECT_EQ(*m[0].rejoin_s, p.exit_time);
  // The middle slot passes 50 m outside d_safe (1050 m from the centre): 250 m from the edge.
  // At the full push the middle slot is at +1050 m and UAV 3's at 500 + 800 m: their 500 m gap
  // shrunk to half, the plan's bound.
  ASSERT_TRUE(m[0].least_clearance_m.has_value());
  EXPECT_NEAR(*m[0].least_clearance_m, 250.0, 1.0);
  ASSERT_TRUE(m[0].least_separation_m.has_value());
  EXPECT_NEAR(*m[0].least_separation_m, 250.0, 1e-6);
  EXPECT_EQ(m[0].escape_periods, 0);
}

TEST(PassageMetrics, ALagAfterTheExitDelaysTheRejoinToWhenItEnds) {
  const problems::Scenario s = line_abreast_round_one_zone();
  const double exit = s.passage_plan->passages()[0].exit_time;
  // 40 m behind (over the 30 m thresholds) from 10 s before the exit to 20 s after it.
  const ClosedLoopResult run = flown(s, {{exit - 10.0, exit + 20.0, 40.0}});
  const std::vector<PassageMetrics> m = passage_metrics(s, run, formation_errors(s, run));
  ASSERT_EQ(m.size(), 1u);
  EXPECT_NEAR(m[0].max_pairwise_m, 40.0, 1e-6);
  ASSERT_TRUE(m[0].rejoin_s.has_value());
  EXPECT_NEAR(*m[0].rejoin_s, std::ceil((exit + 20.0) / 0.5) * 0.5, 1e-9);  // the first instant back
  // A lag to the end of the flight never rejoins.
  const ClosedLoopResult never = flown(s, {{exit - 10.0, 1e9, 40.0}});
  EXPECT_FALSE(passage_metrics(s, never, formation_errors(s, never))[0].rejoin_s.has_value());
  // The record writes and reads them back.
  const json written = to_json(m);
  const std::vector<PassageMetrics> back = passage_metrics_from_json(written, "passages");
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].rejoin_s, m[0].rejoin_s);
  EXPECT_EQ(back[0].max_pairwise_m, m[0].max_pairwise_m);
}

TEST(PassageMetrics, AnOvershootWhileFormingIsNotReadAsThePassages) {
  // UAV 1 starts 200 m behind and catches up past the entry: within for one instant (entry +
  // 5 s), then 60 m past its slot for 2 s, as a UAV overshoots when it catches up from a
  // scattered start, then on its slot. The formation has formed when it holds within the
  // thresholds for one prediction horizon (4 s): from entry + 8 s, after the overshoot.
  const problems::Scenario s = line_abreast_round_one_zone();
  const double entry = s.passage_plan->passages()[0].entry_time;
  const double first = std::ceil((entry + 5.0) / 0.5) * 0.5;  // the first instant within
  const ClosedLoopResult run = flown(s, {{0.0, first, 200.0}, {first + 0.5, first + 2.5, -60.0}});
  const std::vector<PassageMetrics> m = passage_metrics(s, run, formation_errors(s, run));
  ASSERT_EQ(m.size(), 1u);
  EXPECT_EQ(m[0].errors_from_s, first + 2.5);
  EXPECT_LT(m[0].max_pairwise_m, 1e-6);
  // An excursion after the formation has held for a horizon is read: 40 m at entry + 20 s.
  const ClosedLoopResult later =
      flown(s, {{0.0, first, 200.0}, {first + 0.5, first + 2.5, -60.0},
                {entry + 20.0, entry + 21.0, 40.0}});
  EXPECT_NEAR(passage_metrics(s, later, formation_errors(s, later))[0].max_pairwise_m, 40.0, 1e-6);
}

}  // namespace
}  // namespace etdmpc::mpc
