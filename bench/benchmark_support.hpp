#pragma once
// Shared set-up of the Google Benchmark suites (bench_kernels, bench_solvers, bench_closed_loop;
// docs/benchmarks.md): files from the repository, and a closed loop stepped to one instant so
// that the kernels run on what the loop really sees there. Set-up only: nothing here is timed.
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mpc/closed_loop.hpp"
#include "mpc/plan.hpp"
#include "mpc/trigger.hpp"
#include "problems/fhocp_file.hpp"
#include "problems/local_fhocp.hpp"
#include "problems/scenario.hpp"

namespace etdmpc::bench {

/// A path inside the source tree (ETDMPC_SOURCE_DIR is set by bench/CMakeLists.txt).
inline std::string source_path(const std::string& relative) {
  return std::string(ETDMPC_SOURCE_DIR) + "/" + relative;
}

/// Whether the command line sets --benchmark_min_time (look before benchmark::Initialize, which
/// removes the flags it knows). A suite's own minimum time or iteration count is a default for
/// when the user gives none; a MinTime() or Iterations() on a benchmark would override the flag.
inline bool min_time_given(int argc, char** argv) {
  for (int k = 1; k < argc; ++k) {
    if (std::string(argv[k]).rfind("--benchmark_min_time", 0) == 0) return true;
  }
  return false;
}

/// One problem of the FHOCP library (data/fhocp/), read and built.
struct LibraryProblem {
  problems::FhocpFile file;
  problems::LocalFhocp problem;
};

/// data/fhocp/<name>.json, read once per process (benchmark functions run several times while
/// Google Benchmark picks an iteration count; parsing is not what is measured).
inline const LibraryProblem& library_problem(const std::string& name) {
  static std::map<std::string, std::unique_ptr<const LibraryProblem>> cache;
  auto& entry = cache[name];
  if (!entry) {
    problems::FhocpFile file =
        problems::read_fhocp_file(source_path("data/fhocp/" + name + ".json"));
    problems::LocalFhocp problem(file.data);
    entry =
        std::make_unique<const LibraryProblem>(LibraryProblem{std::move(file), std::move(problem)});
  }
  return *entry;
}

/// data/scenarios/<name>.json, with a variant applied when one is named.
inline problems::Scenario scenario(const std::string& name, const std::string& variant = "") {
  const problems::Scenario s =
      problems::read_scenario_file(source_path("data/scenarios/" + name + ".json"));
  return variant.empty() ? s : problems::scenario_variant(s, variant);
}

/// A closed loop stepped to just before agents decide at `instant` (one thread, the scenario's
/// own options), with what the loop then decides at `instant` kept beside it (to check that a
/// decision rebuilt from the snapshot matches the loop's).
struct LoopSnapshot {
  std::unique_ptr<mpc::ClosedLoop> loop;
  std::vector<bool> solved_in_loop;  ///< [agent] at `instant`

  const mpc::FlightState& flight() const { return loop->flight(); }
  const problems::Scenario& scenario() const { return loop->scenario(); }
  int instant() const { return loop->instant(); }
  double t() const { return loop->time(); }
};

inline LoopSnapshot loop_snapshot(problems::Scenario s, int instant) {
  s.timing.duration = (instant + 1) * s.timing.update_period;
  const mpc::ClosedLoopOptions options = mpc::closed_loop_options(s);
  // What the loop decides at `instant`, from a second loop flown one instant further.
  mpc::ClosedLoop ahead(s, options);
  for (int c = 0; c <= instant; ++c) ahead.step();
  LoopSnapshot snap{std::make_unique<mpc::ClosedLoop>(s, options), {}};
  for (int c = 0; c < instant; ++c) snap.loop->step();
  for (const auto& agent : ahead.steps()) snap.solved_in_loop.push_back(agent[instant].solved());
  return snap;
}

}  // namespace etdmpc::bench
