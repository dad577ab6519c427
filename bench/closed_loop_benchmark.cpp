// bench_closed_loop: whole flights of the paper's examples (108 s each) under each controller and
// trigger policy, as `etdmpc run` flies them (the scenario's own solver and seed, one thread).
// One flight per benchmark: a flight is deterministic, so the counters are exact and the time is
// one sample; use --benchmark_repetitions for spread (docs/benchmarks.md).
//
// BM_UpdateInstants: per-agent time of the first update instants of generated formations
// of N = 3 .. 1000 UAVs (grid, knn:4 topology; knn:2 for N = 3) under each controller, on 1 and 2
// threads: whether per-agent time stays flat as N grows (the distributed scheme's promise) and
// what a second thread gives. `paper_pso` solves with the paper's PSO 40 x 100; `no_solve` with a
// 2 x 1 PSO, so that what is left is everything but the optimisation: the information exchange,
// building each local FHOCP (the centroid sum over all N), triggers, the plant.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "bench/benchmark_support.hpp"
#include "mpc/run_result.hpp"
#include "problems/scenario_generator.hpp"

namespace etdmpc::bench {
namespace {

void BM_Flight(benchmark::State& state, const char* scenario_name, const char* variant) {
  const problems::Scenario s = scenario(scenario_name, variant);
  const mpc::ClosedLoopOptions options = mpc::closed_loop_options(s);
  mpc::RunSummary summary;
  for (auto _ : state) {
    summary = mpc::fly(s, options).summary;
    benchmark::DoNotOptimize(summary.solves.data());
  }
  // As in the run record: solves are summed over agents' records, so under the centralised
  // controller each Problem 1 solve counts once per agent (N x 216 solves); its evaluations and
  // seconds are counted once, on the first agent's record.
  state.counters["solves"] = static_cast<double>(summary.total_solves());
  state.counters["failed_solves"] = static_cast<double>(summary.failed_solves);
  state.counters["solver_s"] = summary.solver_seconds;
  state.counters["evaluations"] = static_cast<double>(summary.evaluations);
  if (summary.centroid_error_m.max_steady) {
    state.counters["centroid_err_steady_m"] = *summary.centroid_error_m.max_steady;
    state.counters["pairwise_err_steady_m"] = summary.pairwise_error_m.max_steady.value_or(0.0);
  }
  if (const auto clearance = summary.least_zone_clearance()) {
    state.counters["min_clearance_m"] = *clearance;
  }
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

constexpr int kInstantsFlown = 4;  // 2 s of flight; the first is every agent's initial solve

enum class SolverCase { kPaperPso, kNoSolve };

/// One case of BM_UpdateInstants. Its words, not numbers, make the benchmark's name
/// (BM_UpdateInstants/N:10/controller:event/threads:2/solver:paper_pso), so that the output reads
/// on its own and --benchmark_filter can say controller:event.
struct UpdateCase {
  int agents;
  mpc::ControllerKind controller;
  int threads;
  SolverCase solver;

  std::string name() const {
    return "BM_UpdateInstants/N:" + std::to_string(agents) +
           "/controller:" + mpc::to_string(controller) + "/threads:" + std::to_string(threads) +
           "/solver:" + (solver == SolverCase::kNoSolve ? "no_solve" : "paper_pso");
  }
};

void BM_UpdateInstants(benchmark::State& state, const UpdateCase& c) {
  const int n = c.agents;
  problems::GeneratorOptions g;
  g.agents = n;
  g.formation = "grid";
  g.topology = n > 4 ? "knn:4" : "knn:" + std::to_string(n - 1);
  nlohmann::json document = problems::generate_scenario(g);
  document["timing"]["duration_s"] =
      kInstantsFlown * document["timing"]["update_period_s"].get<double>();
  if (c.solver == SolverCase::kNoSolve)
    document["solver"] = {{"backend", "pso"}, {"particles", 2}, {"iterations", 1}};
  const problems::Scenario s = problems::scenario_from_json(document);
  mpc::ClosedLoopOptions options = mpc::closed_loop_options(s);
  options.controller = c.controller;
  options.threads = c.threads;
  mpc::RunSummary summary;
  for (auto _ : state) {
    summary = mpc::fly(s, options).summary;
    benchmark::DoNotOptimize(summary.solves.data());
  }
  const double agent_instants = static_cast<double>(n) * kInstantsFlown;
  // Microseconds of wall time per agent and instant.
  state.counters["us_per_agent_instant"] =
      benchmark::Counter(agent_instants * 1e-6, benchmark::Counter::kIsIterationInvariantRate |
                                                    benchmark::Counter::kInvert);
  state.counters["solves"] = static_cast<double>(summary.total_solves());
  state.counters["max_hops"] = [&] {
    int hops = 0;
    for (const auto& row : mpc::hop_counts(s))
      hops = std::max(hops, *std::max_element(row.begin(), row.end()));
    return static_cast<double>(hops);
  }();
}

std::vector<UpdateCase> update_instant_cases() {
  using mpc::ControllerKind;
  std::vector<UpdateCase> cases;
  for (SolverCase solver : {SolverCase::kPaperPso, SolverCase::kNoSolve}) {
    for (int n : {3, 10, 30, 100, 300, 1000}) {
      for (int threads : {1, 2}) {
        cases.push_back({n, ControllerKind::kDistributed, threads, solver});
        cases.push_back({n, ControllerKind::kEvent, threads, solver});
      }
      // Problem 1 has 2 K N variables: PSO 40 x 100 on 160 of them (N = 10) is still seconds.
      if (n <= 10) cases.push_back({n, ControllerKind::kCentralized, 1, solver});
    }
  }
  return cases;
}

}  // namespace
}  // namespace etdmpc::bench

int main(int argc, char** argv) {
  using namespace etdmpc::bench;
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  static const std::vector<UpdateCase> cases = update_instant_cases();
  for (const UpdateCase& c : cases) {
    benchmark::RegisterBenchmark(c.name().c_str(),
                                 [&c](benchmark::State& s) { BM_UpdateInstants(s, c); })
        ->Iterations(1)
        ->UseRealTime()
        ->Unit(benchmark::kMillisecond);
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
