// bench_closed_loop: whole flights of the paper's examples (108 s each) under each controller and
// trigger policy, as `etdmpc run` flies them (the scenario's own solver and seed, one thread).
// One flight per benchmark: a flight is deterministic, so the counters are exact and the time is
// one sample; use --benchmark_repetitions for spread (docs/benchmarks.md).
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <benchmark/benchmark.h>

#include "bench/benchmark_support.hpp"
#include "mpc/run_record.hpp"

namespace etdmpc::bench {
namespace {

void BM_Flight(benchmark::State& state, const char* scenario_name, const char* variant) {
  const problems::Scenario s = scenario(scenario_name, variant);
  const mpc::ClosedLoopOptions options = mpc::closed_loop_options(s);
  mpc::ClosedLoopResult run;
  for (auto _ : state) {
    run = mpc::run_closed_loop(s, options);
    benchmark::DoNotOptimize(run.steps.data());
  }
  const nlohmann::json summary = mpc::run_summary(s, run);
  // As in the run record: solves and solver seconds are summed over agents' records, so under
  // the centralised controller each Problem 1 solve counts once per agent (N x 216 solves, its
  // seconds N times over).
  double solves = 0.0;
  for (const auto& per_agent : summary.at("solves")) solves += per_agent.get<double>();
  double clearance = std::numeric_limits<double>::infinity();  // over agents; inf: no zone
  for (const auto& c : summary.at("min_zone_clearance_m")) {
    if (c.is_number()) clearance = std::min(clearance, c.get<double>());
  }
  state.counters["solves"] = solves;
  state.counters["failed_solves"] = summary.at("failed_solves").get<double>();
  state.counters["solver_s"] = summary.at("solver_seconds").get<double>();
  state.counters["evaluations"] = summary.at("evaluations").get<double>();
  state.counters["centroid_err_40s_m"] =
      summary.at("centroid_error_m").at("max_after_40s").get<double>();
  state.counters["pairwise_err_40s_m"] =
      summary.at("pairwise_error_m").at("max_after_40s").get<double>();
  if (std::isfinite(clearance)) state.counters["min_clearance_m"] = clearance;
  std::string label = mpc::to_string(options.controller);
  if (options.controller == mpc::ControllerKind::kEvent) {
    label += ' ';
    label += options.trigger.spec().at("conditions").dump();
  }
  state.SetLabel(label);
}

// Example 1 (Table 3): event (E3, E4, E6), time-triggered distributed, centralised; Example 2
// (Table 4) and Example 3 (Table 5, no-fly zone) event-triggered as their files say.
BENCHMARK_CAPTURE(BM_Flight, ex1_event, "paper-example-1", "")
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Flight, ex1_distributed, "paper-example-1", "time-triggered")
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Flight, ex1_centralized, "paper-example-1", "centralized")
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Flight, ex2_event, "paper-example-2", "")
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Flight, ex3_event, "paper-example-3", "")
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace etdmpc::bench

BENCHMARK_MAIN();
