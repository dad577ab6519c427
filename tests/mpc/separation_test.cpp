// The least separation between UAVs (problems/separation.hpp): the sweep against every pair on
// random formations, and a flight's reading against its recorded states.
#include "problems/separation.hpp"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "closed_loop_support.hpp"
#include "mpc/closed_loop.hpp"
#include "mpc/run_result.hpp"

namespace etdmpc::mpc {
namespace {

TEST(SeparationMonitor, TheSweepFindsTheClosestPairThatEveryPairWouldFind) {
  std::mt19937_64 random(7);
  std::uniform_real_distribution<double> coordinate(-5000.0, 5000.0);
  problems::SeparationMonitor monitor;
  double brute = std::numeric_limits<double>::infinity();
  int first = -1, second = -1;
  for (int look = 0; look < 20; ++look) {
    std::vector<Eigen::Vector2d> positions(40);
    for (auto& p : positions) p = {coordinate(random), coordinate(random)};
    std::vector<char> flying(positions.size(), 1);
    flying[3] = 0;  // a lost UAV is not looked at
    for (std::size_t i = 0; i < positions.size(); ++i) {
      for (std::size_t j = i + 1; j < positions.size(); ++j) {
        if (!flying[i] || !flying[j]) continue;
        const double d = (positions[i] - positions[j]).norm();
        if (d < brute) brute = d, first = static_cast<int>(i), second = static_cast<int>(j);
      }
    }
    monitor.observe(positions, flying, look);
    EXPECT_EQ(monitor.least().distance, brute) << look;
    EXPECT_EQ(monitor.least().first, first);
    EXPECT_EQ(monitor.least().second, second);
  }
}

TEST(SeparationMonitor, OneUavHasNoSeparation) {
  problems::SeparationMonitor monitor;
  monitor.observe({{0.0, 0.0}}, {1}, 0.0);
  EXPECT_TRUE(std::isinf(monitor.least().distance));
}

TEST(SeparationMonitor, AFlightSeesAtLeastAsCloseAsItsRecordedInstants) {
  // Every recorded state is a plant sub-step: the flight's least separation can only be
  // smaller (the plant is also looked at between instants), and is reported by id.
  const problems::Scenario scenario = test_support::example1({"timing.duration_s=20"});
  const RunResult run = fly(scenario, closed_loop_options(scenario));
  double at_instants = std::numeric_limits<double>::infinity();
  for (std::size_t c = 0; c < run.loop.steps.front().size(); ++c) {
    for (std::size_t i = 0; i < run.loop.steps.size(); ++i) {
      for (std::size_t j = i + 1; j < run.loop.steps.size(); ++j) {
        const auto& a = run.loop.steps[i][c].state;
        const auto& b = run.loop.steps[j][c].state;
        at_instants = std::min(at_instants, std::hypot(a.px - b.px, a.py - b.py));
      }
    }
  }
  ASSERT_TRUE(run.summary.least_separation.has_value());
  EXPECT_LE(run.summary.least_separation->m, at_instants);
  EXPECT_GT(run.summary.least_separation->m, 0.5 * at_instants);  // 0.1 s apart, not far off
  EXPECT_LT(run.summary.least_separation->first, run.summary.least_separation->second);
  // The record writes it and reads it back.
  const RunSummary back = RunSummary::from_json(run.summary.to_json());
  ASSERT_TRUE(back.least_separation.has_value());
  EXPECT_EQ(back.least_separation->m, run.summary.least_separation->m);
  EXPECT_EQ(back.least_separation->first, run.summary.least_separation->first);
}

}  // namespace
}  // namespace etdmpc::mpc
