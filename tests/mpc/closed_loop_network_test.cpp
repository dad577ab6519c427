// The closed loop in an imperfect world: the network model, wind, sensor noise and faults
// (docs/network.md), each against a case worked by hand.
#include <cmath>

#include <gtest/gtest.h>

#include "common/input_error.hpp"
#include "tests/input_error_support.hpp"
#include "common/json_path.hpp"
#include "common/json_reader.hpp"
#include "mpc/closed_loop.hpp"
#include "closed_loop_support.hpp"
#include "mpc/run_result.hpp"

namespace etdmpc::mpc {
namespace {

using nlohmann::json;

using test_support::without_wall_times;

// Example 1 (three UAVs on a line 1 - 2 - 3) with a cheap PSO and overrides.
problems::Scenario example1(std::vector<std::string> overrides) {
  overrides.insert(overrides.begin(), R"(solver={"backend":"pso","particles":6,"iterations":3})");
  return test_support::example1(overrides);
}

/// Every UAV keeps its t_0 plan (zero controls) and flies straight at its initial speed, so the
/// plant's path is known in closed form.
ClosedLoopOptions straight_flight(const problems::Scenario& scenario) {
  ClosedLoopOptions options = closed_loop_options(scenario);
  options.make_solver = [] { return std::make_unique<test_support::AlwaysFails>(); };
  return options;
}

std::int64_t links(const problems::Scenario& s) {
  std::int64_t n = 0;
  for (const auto& a : s.agents) n += static_cast<std::int64_t>(a.neighbors.size());
  return n;
}

// The per-receiver exchange on an ideal network flies the ideal exchange's record, bit for bit,
// under the time-triggered and the event-triggered scheme, on any thread count.
TEST(ClosedLoopNetwork, PerReceiverExchangeOnAnIdealNetworkFliesTheSameRecord) {
  for (const std::string controller : {"distributed", "event"}) {
    const auto scenario = example1({"timing.duration_s=20", "controller=" + controller});
    ClosedLoopOptions options = closed_loop_options(scenario);
    const json ideal = without_wall_times(run_record(fly(scenario, options)));
    options.per_receiver_information = true;
    options.threads = 2;
    const json per_receiver = without_wall_times(run_record(fly(scenario, options)));
    EXPECT_EQ(ideal, per_receiver) << controller;
    EXPECT_EQ(ideal["summary"]["network"]["sent"],
              links(scenario) * (scenario.timing.instants() - 1));
  }
}

// With every message lost nobody learns anything: the record counts every message as lost and
// the oldest information is the t_0 knowledge, t_c old.
TEST(ClosedLoopNetwork, WithEveryMessageLostOnlyTheT0KnowledgeRemains) {
  const auto scenario = example1({"timing.duration_s=10", "network.loss=1"});
  ClosedLoop loop(scenario, closed_loop_options(scenario));
  for (int c = 0; c < 7; ++c) loop.step();
  EXPECT_DOUBLE_EQ(loop.trigger_context(0).oldest_information_age, loop.time());
  loop.run();
  const RunSummary s = finish(std::move(loop)).summary;
  EXPECT_EQ(s.network.sent, links(scenario) * (scenario.timing.instants() - 1));
  EXPECT_EQ(s.network.lost, s.network.sent);
  EXPECT_EQ(s.network.delivered, 0);
}

// A UAV that goes silent at 5 s stops solving and sending from instant 10 on and flies the plan
// it held; the others fly on; the summary says what happened and when.
TEST(ClosedLoopNetwork, ASilentUavFliesItsLastPlanAndSendsNothing) {
  const auto scenario = example1({"timing.duration_s=15", "controller=distributed",
                                  R"(faults=[{"agent": 2, "at_s": 5, "kind": "silent"}])"});
  const RunResult run = fly(scenario, closed_loop_options(scenario));
  const int silent = scenario.index_of(2);
  const auto& steps = run.loop.steps[silent];
  for (std::size_t c = 0; c < steps.size(); ++c) {
    EXPECT_EQ(steps[c].fault, c >= 10 ? "silent" : "") << c;
    EXPECT_EQ(steps[c].solved(), c < 10) << c;
  }
  // It flies the plan it solved at 4.5 s, shifted and held (19): from instant 9 + K - 1 = 16
  // on, beyond that plan's horizon, its last control held (no zones here to turn from).
  for (std::size_t c = 16; c + 1 < steps.size(); ++c) {
    EXPECT_EQ(steps[c].control.a, steps[c + 1].control.a) << c;
    EXPECT_EQ(steps[c].control.omega, steps[c + 1].control.omega) << c;
  }
  EXPECT_NE(steps[10].control.a, steps[16].control.a);  // before that, the plan's own controls
  for (int i = 0; i < scenario.num_agents(); ++i) {
    if (i != silent) {
      EXPECT_EQ(run.summary.solves[i], scenario.timing.instants()) << i;
    }
  }
  ASSERT_EQ(run.summary.faults.size(), 1u);
  EXPECT_EQ(run.summary.faults[0].agent, 2);
  EXPECT_EQ(run.summary.faults[0].kind, "silent");
  EXPECT_TRUE(run.summary.faults[0].happened);
  EXPECT_DOUBLE_EQ(run.summary.faults[0].from_s, 5.0);
  // UAV 2 (two links) sends nothing from instant 10: instants 10 .. 28 of 0 .. 28 are missing.
  const int instants = scenario.timing.instants();
  EXPECT_EQ(run.summary.network.sent, links(scenario) * (instants - 1) - 2 * (instants - 1 - 10));
}

// A lost UAV stops where it was lost; the formation errors are those of the others, the centre's
// target moved to the reference plus the mean slot of those left.
TEST(ClosedLoopNetwork, ALostUavLeavesTheFormationAndItsErrors) {
  const auto scenario = example1({"timing.duration_s=12", "controller=distributed",
                                  R"(faults=[{"agent": 3, "at_s": 4.2, "kind": "lost"}])"});
  const RunResult run = fly(scenario, closed_loop_options(scenario));
  const int lost = scenario.index_of(3);
  const auto& steps = run.loop.steps[lost];
  for (std::size_t c = 9; c < steps.size(); ++c) {  // 4.5 s: the first instant at or after 4.2
    EXPECT_EQ(steps[c].fault, "lost");
    EXPECT_EQ(steps[c].state.px, steps[9].state.px);
    EXPECT_EQ(steps[c].control.a, 0.0);
  }
  EXPECT_EQ(steps[8].fault, "");
  // The last instant's errors by hand, over UAVs 1 and 2.
  const std::size_t c = steps.size() - 1;
  const double t = run.loop.steps[0][c].t;
  const int a = scenario.index_of(1), b = scenario.index_of(2);
  const auto& za = run.loop.steps[a][c].state;
  const auto& zb = run.loop.steps[b][c].state;
  const Eigen::Vector2d centre = 0.5 * Eigen::Vector2d(za.px + zb.px, za.py + zb.py);
  const Eigen::Vector2d target =
      scenario.reference.position(t) + 0.5 * (scenario.slots[a] + scenario.slots[b]);
  EXPECT_NEAR(run.summary.centroid_error_m.final, (centre - target).norm(), 1e-9);
  const Eigen::Vector2d pair =
      Eigen::Vector2d(za.px - zb.px, za.py - zb.py) - (scenario.slots[a] - scenario.slots[b]);
  EXPECT_NEAR(run.summary.pairwise_error_m.final, pair.norm(), 1e-9);
}

// Rules across fields are part of closed_loop_options (the one check before a flight), not
// found only when the loop is built: `validate` then refuses what `run` would.
TEST(ClosedLoopNetwork, TheCentralizedControllerRefusesFaults) {
  const auto scenario =
      example1({"controller=centralized", R"(faults=[{"agent": 3, "at_s": 4, "kind": "lost"}])"});
  const InputError e = etdmpc::test_support::error_of([&] { closed_loop_options(scenario); });
  EXPECT_EQ(e.path(), "faults");
  // options made by hand are checked by the loop itself
  ClosedLoopOptions by_hand = closed_loop_options(example1({}));
  by_hand.controller = ControllerKind::kCentralized;
  EXPECT_THROW(ClosedLoop(scenario, by_hand), InputError);
}

// A flight that loses every UAV has nothing left to judge (its errors over nobody would read 0 m,
// settled): refused. Losing all but one, or losing the last after the flight ends, is a flight.
TEST(ClosedLoopNetwork, AFlightThatLosesEveryUavIsRefused) {
  const auto lost = [](int agent, double at_s) {
    return json{{"agent", agent}, {"at_s", at_s}, {"kind", "lost"}};
  };
  const json all = {lost(1, 0.0), lost(2, 30.0), lost(3, 50.0)};
  const auto scenario = example1({"faults=" + all.dump()});
  const InputError e = etdmpc::test_support::error_of([&] { closed_loop_options(scenario); });
  EXPECT_EQ(e.path(), "faults");
  EXPECT_NE(e.reason().find("the last at 50 s"), std::string::npos) << e.reason();
  EXPECT_NO_THROW(closed_loop_options(example1({"faults=" + json{lost(1, 0), lost(2, 0)}.dump()})));
  EXPECT_NO_THROW(closed_loop_options(
      example1({"faults=" + json{lost(1, 0), lost(2, 0), lost(3, 500)}.dump()})));  // after 108 s
  const json silent = {lost(1, 0.0), lost(2, 0.0), {{"agent", 3}, {"at_s", 0}, {"kind", "silent"}}};
  EXPECT_NO_THROW(closed_loop_options(example1({"faults=" + silent.dump()})));
}

// Straight flight at constant speed under a constant wind of 10 m/s towards +y: the plant moves
// by v t (cos theta, sin theta) + (0, 10 t), exactly, and the controllers never knew.
TEST(ClosedLoopNetwork, ConstantWindDriftsThePlantByWindTimesTime) {
  const auto scenario =
      example1({"timing.duration_s=10", "wind.speed_mps=10", "wind.direction_deg=90"});
  const RunResult run = fly(scenario, straight_flight(scenario));
  for (int i = 0; i < scenario.num_agents(); ++i) {
    const auto& z0 = scenario.agents[i].initial_state;
    for (const StepRecord& step : run.loop.steps[i]) {
      EXPECT_NEAR(step.state.px, z0.px + z0.v * std::cos(z0.theta) * step.t, 1e-6);
      EXPECT_NEAR(step.state.py, z0.py + z0.v * std::sin(z0.theta) * step.t + 10.0 * step.t, 1e-6);
    }
  }
}

// Measurement noise reaches the controllers only: the plant (and the record) fly the exact
// straight line, while what each UAV measured of itself scatters with the stated spread.
TEST(ClosedLoopNetwork, SensorNoiseIsWhatTheUavsMeasureNotWhereTheyFly) {
  const auto scenario = example1({"timing.duration_s=40", "sensor_noise.position_m=5"});
  ClosedLoop loop(scenario, straight_flight(scenario));
  double squares = 0.0;
  int samples = 0;
  while (!loop.done()) {
    const auto measured = loop.flight().states;
    const int c = loop.instant();
    loop.step();
    for (int i = 0; i < scenario.num_agents(); ++i) {
      const auto& truth = loop.steps()[i][c].state;
      const auto& z0 = scenario.agents[i].initial_state;
      EXPECT_NEAR(truth.px, z0.px + z0.v * std::cos(z0.theta) * c * 0.5, 1e-6);
      squares += std::pow(measured[i].px - truth.px, 2) + std::pow(measured[i].py - truth.py, 2);
      samples += 2;
    }
  }
  // 480 samples: the sample sd is within 20 % of 5 m (about 6 standard errors).
  EXPECT_NEAR(std::sqrt(squares / samples), 5.0, 1.0);
}

// The same seed flies the same imperfect world, whatever the thread count.
TEST(ClosedLoopNetwork, AnImperfectWorldReproducesFromItsSeed) {
  const auto scenario =
      example1({"timing.duration_s=15", "network.loss=0.2", "network.delay_jitter_periods=2",
                "network.bandwidth=1", "wind.gust_mps=3", "sensor_noise.position_m=2"});
  ClosedLoopOptions options = closed_loop_options(scenario);
  const json one = without_wall_times(run_record(fly(scenario, options)));
  options.threads = 3;
  EXPECT_EQ(one, without_wall_times(run_record(fly(scenario, options))));
  options.seed = 2;
  EXPECT_NE(one, without_wall_times(run_record(fly(scenario, options))));
  EXPECT_GT(one["summary"]["network"]["lost"].get<int>(), 0);
  EXPECT_GT(one["summary"]["network"]["dropped"].get<int>(), 0);
}

// Failure detection with a window of 4 periods: UAV 2, the middle of the line, goes silent at
// 5 s (instant 10); its last message, of instant 9, arrives at 10, so both its neighbours declare
// it lost at instant 14 (7 s) and link to each other across it. Nobody else is ever declared;
// the formation errors are over UAVs 1 and 3 from the fault on; the least distance to the
// silent UAV is measured.
TEST(ClosedLoopNetwork, DetectionDeclaresASilentUavAfterTheWindowAndReformsWithoutIt) {
  const auto scenario = example1({"timing.duration_s=15", "controller=distributed",
                                  R"(faults=[{"agent": 2, "at_s": 5, "kind": "silent"}])",
                                  R"(fault_detection={"after_periods": 4})"});
  ClosedLoop loop(scenario, closed_loop_options(scenario));
  const int a = scenario.index_of(1), silent = scenario.index_of(2), b = scenario.index_of(3);
  while (loop.instant() < 14) {
    EXPECT_FALSE(loop.flight().information.considers_lost(a, silent)) << loop.instant();
    loop.step();
  }
  EXPECT_TRUE(loop.flight().information.considers_lost(a, silent));
  EXPECT_TRUE(loop.flight().information.considers_lost(b, silent));
  EXPECT_EQ(loop.flight().information.formation_neighbors(a), std::vector<int>{b});
  // The repaired link's desired offset is the slots' difference; the centre is over 1 and 3.
  const TriggerContext ctx = loop.trigger_context(a);
  ASSERT_EQ(ctx.neighbor_offsets.size(), 1u);
  EXPECT_NEAR((ctx.neighbor_offsets[0] - (scenario.slots[a] - scenario.slots[b])).norm(), 0.0,
              1e-12);
  const Eigen::Vector2d target =
      scenario.reference.position(ctx.t) + 0.5 * (scenario.slots[a] + scenario.slots[b]);
  EXPECT_NEAR((ctx.reference - target).norm(), 0.0, 1e-9);
  loop.run();
  const RunResult run = finish(std::move(loop));
  const RunSummary& s = run.summary;
  // The last instant's errors by hand: over UAVs 1 and 3 and the link between them.
  const std::size_t c = run.loop.steps[a].size() - 1;
  const double t = run.loop.steps[a][c].t;
  const auto& za = run.loop.steps[a][c].state;
  const auto& zb = run.loop.steps[b][c].state;
  const Eigen::Vector2d pair =
      Eigen::Vector2d(za.px - zb.px, za.py - zb.py) - (scenario.slots[a] - scenario.slots[b]);
  EXPECT_NEAR(s.pairwise_error_m.final, pair.norm(), 1e-9);
  const Eigen::Vector2d centre = 0.5 * Eigen::Vector2d(za.px + zb.px, za.py + zb.py);
  EXPECT_NEAR(
      s.centroid_error_m.final,
      (centre - scenario.reference.position(t) - 0.5 * (scenario.slots[a] + scenario.slots[b]))
          .norm(),
      1e-9);
  ASSERT_TRUE(s.fault_detection.has_value());
  ASSERT_EQ(s.fault_detection->declared.size(), 1u);
  EXPECT_EQ(s.fault_detection->declared[0].agent, 2);
  EXPECT_DOUBLE_EQ(*s.fault_detection->declared[0].first_s, 7.0);
  EXPECT_DOUBLE_EQ(*s.fault_detection->declared[0].all_s, 7.0);
  EXPECT_EQ(s.fault_detection->false_declarations, 0);
  ASSERT_TRUE(s.fault_detection->least_separation_to_silent_m.has_value());
  EXPECT_GT(*s.fault_detection->least_separation_to_silent_m, 0.0);
  // The summary's JSON reads back as it was written.
  const RunSummary back = RunSummary::from_json(s.to_json());
  EXPECT_EQ(back.to_json(), s.to_json());
}

// Detection on, but nothing to detect (an ideal network, no fault): the flight is the one without
// it, bit for bit; only the summary's fault_detection block and the scenario say it was on.
TEST(ClosedLoopNetwork, DetectionWithNothingToDetectFliesTheSameRecord) {
  const auto off = example1({"timing.duration_s=10"});
  const auto on = example1({"timing.duration_s=10", R"(fault_detection={"after_periods": 2})"});
  json a = without_wall_times(run_record(fly(off, closed_loop_options(off))));
  json b = without_wall_times(run_record(fly(on, closed_loop_options(on))));
  EXPECT_TRUE(b["summary"]["fault_detection"]["declared"].empty());
  EXPECT_EQ(b["summary"]["fault_detection"]["false_declarations"], 0);
  EXPECT_FALSE(a["summary"].contains("fault_detection"));
  b["summary"].erase("fault_detection");
  b["scenario"].erase("fault_detection");
  EXPECT_EQ(a, b);
}

// With detection a silent UAV leaves the formation too: a fault on every UAV is refused.
TEST(ClosedLoopNetwork, WithDetectionAFaultOnEveryUavIsRefused) {
  const json all = json::array({{{"agent", 1}, {"at_s", 0}, {"kind", "silent"}},
                                {{"agent", 2}, {"at_s", 10}, {"kind", "lost"}},
                                {{"agent", 3}, {"at_s", 20}, {"kind", "silent"}}});
  const auto scenario = example1({"faults=" + all.dump(), R"(fault_detection={"enabled": true})"});
  const InputError e = etdmpc::test_support::error_of([&] { closed_loop_options(scenario); });
  EXPECT_EQ(e.path(), "faults");
  EXPECT_NE(e.reason().find("every UAV has a fault"), std::string::npos) << e.reason();
  EXPECT_NO_THROW(closed_loop_options(example1({"faults=" + all.dump()})));  // without: as before
}

}  // namespace
}  // namespace etdmpc::mpc
