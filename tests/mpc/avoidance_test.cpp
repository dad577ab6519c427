// Zone safety on the plant (mpc/avoidance.hpp): a UAV aimed at the centre of a zone that its
// FHOCP notices too late (d_safe = R for the penalty; a margin-free clearance constraint that the
// 4 s horizon reaches only 524 m ahead) enters it without the escape turn and never with it,
// under both zone models and both per-agent controllers.
#include "mpc/avoidance.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "common/input_error.hpp"
#include "common/json_path.hpp"
#include "common/json_reader.hpp"
#include "mpc/run_result.hpp"

namespace etdmpc::mpc {
namespace {

using nlohmann::json;

/// Example 3 with its zone centred on UAV 1's track in formation (y = -1000 m, the formation
/// flying +x), so that UAV 1 flies straight at its centre, and d_safe = R.
problems::Scenario head_on(const std::string& zone_model, const std::string& controller,
                           bool avoidance) {
  json d = read_json_file(std::string(ETDMPC_SOURCE_DIR) + "/data/scenarios/paper-example-3.json");
  apply_override(d, R"(zones=[{"center": [7500, -1000], "radius": 1000, "d_safe": 1000}])");
  apply_override(d, "zone_model=" + zone_model);
  apply_override(d, "controller=" + controller);
  apply_override(d, R"(solver={"backend":"pso","particles":20,"iterations":20})");
  apply_override(d, "timing.duration_s=60");
  // Without the escape turn this d_safe is refused as unsafe (unsafe_zone_settings) unless the
  // scenario asks to be warned only, as here, to show what happens.
  apply_override(d, avoidance ? R"(safety={"avoidance": "escape-turn"})"
                              : R"(safety={"avoidance": "off", "unsafe_zones": "warn"})");
  d.erase("variants");
  return problems::scenario_from_json(d);
}

TEST(Avoidance, TheEscapeTurnKeepsAHeadOnUavOutOfTheZone) {
  for (const std::string model : {"paper-penalty", "clearance-constraint"}) {
    for (const std::string controller : {"distributed", "event"}) {
      SCOPED_TRACE(model + " " + controller);
      const problems::Scenario without = head_on(model, controller, false);
      ASSERT_EQ(unsafe_zone_settings(without).size(), 1u);  // the check sees it coming
      problems::Scenario refused = without;
      refused.safety.warn_unsafe_zones = false;
      EXPECT_THROW(closed_loop_options(refused), InputError);
      const RunSummary entered = fly(without, closed_loop_options(without)).summary;
      EXPECT_LT(entered.min_zone_clearance_m[0].value(), 0.0);  // the test can fail
      EXPECT_EQ(entered.avoidance_steps[0], 0);

      const problems::Scenario with = head_on(model, controller, true);
      const RunResult run = fly(with, closed_loop_options(with));
      EXPECT_GE(run.summary.least_zone_clearance().value(), 0.0);
      EXPECT_GT(run.summary.avoidance_steps[0], 0);
      // The record says when: the escape's steps are marked and fly the hardest turn.
      int marked = 0;
      for (const StepRecord& step : run.loop.steps[0]) {
        if (!step.avoiding) continue;
        ++marked;
        EXPECT_EQ(std::abs(step.control.omega), with.limits.omega_max);
      }
      EXPECT_EQ(marked, run.summary.avoidance_steps[0]);
    }
  }
}

TEST(Avoidance, ASafePlanIsLeftAloneAndAnUnsafeOneReplaced) {
  const problems::Scenario s = head_on("paper-penalty", "distributed", true);
  const problems::NoFlyZone& zone = s.zones.front();
  // Far from the zone and flying away: the plan stands.
  const problems::UnicycleState<double> away{zone.center.x() - 5000.0, zone.center.y(), 3.14159,
                                             150.0};
  const AvoidanceDecision keep = supervise(s, away, {1.0, 0.02});
  EXPECT_FALSE(keep.avoiding);
  EXPECT_EQ(keep.control.a, 1.0);
  EXPECT_EQ(keep.control.omega, 0.02);
  // 1900 m from the centre heading straight at it, the escape needs sqrt(R^2 + 2 R r) with
  // r = 150 / 0.15 = 1000 m: 1732 m to clear it, less after slowing; flying straight on for
  // another period is still escapable, and flying straight until 1600 m is not.
  const problems::UnicycleState<double> near{zone.center.x() - 1900.0, zone.center.y(), 0.0, 150.0};
  EXPECT_TRUE(escapability(s, near).escapable);
  const problems::UnicycleState<double> too_near{zone.center.x() - 1250.0, zone.center.y(), 0.0,
                                                 150.0};
  EXPECT_FALSE(escapability(s, too_near).escapable);
  const AvoidanceDecision turn =
      supervise(s, {zone.center.x() - 1500.0, zone.center.y(), 0.0, 150.0}, {0.0, 0.0});
  EXPECT_TRUE(turn.avoiding);
  EXPECT_EQ(turn.control.a, -s.limits.a_max);
  EXPECT_EQ(std::abs(turn.control.omega), s.limits.omega_max);
}

}  // namespace
}  // namespace etdmpc::mpc
