// bench_solvers: one solve of a library FHOCP (data/fhocp/) by every backend of
// data/studies/backends.json, at that study's budget, warm-started from the file's `start` (the
// shifted plan the loop gave its solver) with seed 1: every iteration repeats the same solve, so
// the counters are exact and two builds compare on identical work (docs/benchmarks.md).
// Statistics over seeds and problems are `etdmpc compare`'s business, not this one's.
//
// BM_SolveToQuality: our PSO against pagmo2's closest peer (pso_gen, variant 1, gbest) at equal
// final quality rather than equal evaluations: each runs, for seeds 1..10, until its cost is
// within kQualityGap of the problem's best known cost (Budget::target_cost), or gives up at
// kQualityBudget evaluations; time per solve and evaluations are averaged over the seeds.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "bench/benchmark_support.hpp"
#include "common/json_reader.hpp"
#include "solvers/registry.hpp"

namespace etdmpc::bench {
namespace {

struct Backend {
  std::string label;
  nlohmann::json spec;  ///< with the study's budget
};

/// The study's backends, each given its top-level budget as `etdmpc compare` does; pagmo's are
/// left out of a build without them.
std::vector<Backend> study_backends() {
  const nlohmann::json study = read_json_file(source_path("data/studies/backends.json"));
  std::vector<Backend> backends;
  for (const nlohmann::json& b : study.at("backends")) {
    Backend backend{b.at("label").get<std::string>(), b.at("solver")};
    backend.spec["budget"] = study.at("budget");
#ifndef ETDMPC_WITH_PAGMO
    if (backend.spec.at("backend") == "pagmo") continue;
#endif
    backends.push_back(std::move(backend));
  }
  return backends;
}

/// Benchmark names are matched by --benchmark_filter regexes: no spaces or brackets.
std::string name_part(const std::string& label) {
  std::string out;
  for (char c : label) {
    if (c == '(' || c == ')') continue;
    out += (c == ' ') ? '_' : c;
  }
  return out;
}

// One problem of each kind the loop meets (the library's names say where each came from).
struct Case {
  const char* label;
  const char* file;
};
constexpr Case kCases[] = {
    {"ex1_transient", "paper-example-1-distributed-a2-k001"},  // far from formation, large J
    {"ex1_steady", "paper-example-1-distributed-a2-k160"},     // in formation, J ~ 1e-5
    {"ex3_penalty", "paper-example-3-event-a1-k105"},          // zone penalty (28) active
    {"ex3_clearance",
     "paper-example-3-clearance-distributed-a1-k108"},  // zone as smooth constraints
};

void BM_Solve(benchmark::State& state, const Backend& backend, const LibraryProblem& p) {
  const auto solver = solvers::make_solver(backend.spec);
  solvers::SolveRequest request;
  request.starts = {p.file.start};
  request.seed = 1;
  solvers::Result result;
  double evaluations = 0.0;
  for (auto _ : state) {
    result = solver->solve(p.problem, request);
    evaluations += static_cast<double>(result.evaluations);
    benchmark::DoNotOptimize(result.cost);
  }
  const bool usable = solvers::is_usable(result.status) && result.x.size() == p.problem.dimension();
  const double cost = usable ? p.problem.cost(result.x) : std::numeric_limits<double>::quiet_NaN();
  const double best = p.file.best_known.cost;
  state.counters["evaluations"] =
      benchmark::Counter(evaluations, benchmark::Counter::kAvgIterations);
  state.counters["evals_per_s"] = benchmark::Counter(evaluations, benchmark::Counter::kIsRate);
  state.counters["gap"] = (cost - best) / std::max(std::abs(best), 1e-300);
  state.counters["violation"] =
      usable ? p.problem.max_violation(result.x) : std::numeric_limits<double>::quiet_NaN();
  // The status, and the backend's words when it gave no usable answer.
  state.SetLabel(solvers::to_string(result.status) + (usable ? "" : ": " + result.message));
}

constexpr double kQualityGap = 1e-4;   // etdmpc compare's success gap
constexpr int kQualityBudget = 40000;  // evaluations, 10x the paper's 40 x 100
constexpr int kQualitySeeds = 10;

/// The two swarms of the equal-quality race, each allowed up to kQualityBudget evaluations.
std::vector<Backend> quality_backends() {
  std::vector<Backend> out;
  out.push_back({"pso_40", {{"backend", "pso"}, {"particles", 40}, {"iterations", 1000}}});
#ifdef ETDMPC_WITH_PAGMO
  out.push_back({"pagmo_pso_gen_v1_gbest",
                 {{"backend", "pagmo"},
                  {"algorithm", "pso_gen"},
                  {"variant", 1},
                  {"neighbourhood", "gbest"},
                  {"inertia", 0.7298},
                  {"cognitive", 1.49618},
                  {"social", 1.49618},
                  {"max_velocity", 1}}});
#endif
  return out;
}

void BM_SolveToQuality(benchmark::State& state, const Backend& backend, const LibraryProblem& p) {
  const double best = p.file.best_known.cost;
  nlohmann::json spec = backend.spec;
  spec["budget"] = {{"evaluations", kQualityBudget},
                    {"target", best + kQualityGap * std::abs(best)}};
  const auto solver = solvers::make_solver(spec);
  solvers::SolveRequest request;
  request.starts = {p.file.start};
  double evaluations = 0.0, reached = 0.0, worst_gap = 0.0, seconds = 0.0;
  for (auto _ : state) {
    evaluations = reached = worst_gap = 0.0;
    const auto start = std::chrono::steady_clock::now();
    for (int seed = 1; seed <= kQualitySeeds; ++seed) {
      request.seed = static_cast<std::uint64_t>(seed);
      const solvers::Result result = solver->solve(p.problem, request);
      evaluations += static_cast<double>(result.evaluations);
      const bool usable =
          solvers::is_usable(result.status) && result.x.size() == p.problem.dimension();
      const double gap = usable
                             ? (p.problem.cost(result.x) - best) / std::max(std::abs(best), 1e-300)
                             : std::numeric_limits<double>::infinity();
      reached += gap <= kQualityGap ? 1.0 : 0.0;
      worst_gap = std::max(worst_gap, gap);
    }
    seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  state.counters["ms_per_solve"] = 1e3 * seconds / kQualitySeeds;  // mean over the seeds
  state.counters["evaluations"] = evaluations / kQualitySeeds;
  state.counters["reached"] = reached / kQualitySeeds;  ///< fraction of seeds within the gap
  state.counters["worst_gap"] = worst_gap;
}

}  // namespace
}  // namespace etdmpc::bench

int main(int argc, char** argv) {
  using namespace etdmpc::bench;
  const bool min_time = min_time_given(argc, argv);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  static const std::vector<Backend> backends = study_backends();
  for (const Case& c : kCases) {
    const LibraryProblem& problem = library_problem(c.file);
    for (const Backend& backend : backends) {
      const std::string name = std::string("BM_Solve/") + c.label + "/" + name_part(backend.label);
      // Solves take from a few ms (PSO) to about 1 s (Ipopt at its 4000-evaluation budget):
      // a short minimum time keeps the whole run near a minute and still repeats fast solves,
      // unless --benchmark_min_time says otherwise.
      auto* b = benchmark::RegisterBenchmark(
          name.c_str(),
          [&backend, &problem](benchmark::State& s) { BM_Solve(s, backend, problem); });
      b->Unit(benchmark::kMillisecond);
      if (!min_time) b->MinTime(0.2);
    }
  }
  static const std::vector<Backend> racers = quality_backends();
  for (const Case& c : kCases) {
    const LibraryProblem& problem = library_problem(c.file);
    for (const Backend& backend : racers) {
      const std::string name = std::string("BM_SolveToQuality/") + c.label + "/" + backend.label;
      // One iteration (ten seeds, each up to 40000 evaluations) by default; with
      // --benchmark_min_time, as many as that takes (the counters are those of the last).
      auto* b = benchmark::RegisterBenchmark(
          name.c_str(),
          [&backend, &problem](benchmark::State& s) { BM_SolveToQuality(s, backend, problem); });
      b->UseRealTime()->Unit(benchmark::kMillisecond);
      if (!min_time) b->Iterations(1);
    }
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
