#pragma once
// `etdmpc compare SPEC`: solver backends on identical FHOCPs (the library in data/fhocp/), and in
// closed loop on the paper's examples. The spec (data/studies/backends.json, format in
// docs/compare-format.md) names the backends, the problems folder, the seeds and one budget that
// every backend gets. Per backend and problem it measures, over the seeds:
//   best and median final cost, the gap to the best known cost, relative (f - f_best) / |f_best|
//   and normalised (f - f_best) / (f_start - f_best), the share of the improvable cost left
//   (spec "gap" says which one targets and success measure: normalised by default);
//   runtime to target (COCO's expected running time, ERT): for each target gap, the evaluations
//   and seconds spent by all runs until they reached it or stopped, divided by the number that
//   reached it;
//   success rate (final gap <= success_gap and feasible), constraint violation, and p50/p95/p99
//   of the solve time;
//   qpbenchmark's shifted geometric means of solve time and evaluations per gap tier;
//   how often the backend's own status (converged, infeasible, ...) is right about the point;
//   per run, the evaluations to Moré and Wild's convergence test (for data profiles).
// Problems are ordered by name and numbered from 1 (the IOHprofiler function ids).
// The closed-loop part flies each listed run with each backend: solves, formation errors after
// 40 s, solver seconds, failed solves.
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench/ioh_export.hpp"
#include "solvers/solver.hpp"

namespace etdmpc::bench {

struct CompareBackend {
  std::string label;      ///< e.g. "nlopt-lbfgs"
  nlohmann::json solver;  ///< the spec, with the study's budget put in
};

struct ClosedLoopRunSpec {
  std::string scenario;  ///< scenario file (resolved)
  std::string variant;   ///< "" for the default
  std::string label;     ///< e.g. "ex1 event"
};

struct CompareSpec {
  std::string name;
  std::string description;
  /// What "problems" names, for messages: the folder, or the list of files, folders and glob
  /// patterns as written.
  std::string problems_dir;
  /// The FHOCP files it resolves to (against the spec's folder), sorted, each once.
  std::vector<std::string> problem_files;
  std::vector<std::uint64_t> seeds;
  solvers::Budget budget;  ///< given to every backend
  nlohmann::json budget_json;
  std::vector<double> targets{1e-2, 1e-4, 1e-6};
  double success_gap = 1e-4;
  /// The gap targets, success and the timing tiers measure: (f - f_ref) / (f_start - f_ref)
  /// (spec "gap": "normalised", the default; the relative gap where f_start - f_ref is too small,
  /// problems::normalised_gap), else (f - f_ref) / |f_ref| ("relative").
  bool normalised_gap = true;
  bool warm_start = true;  ///< start from the loop's warm start (the shifted plan), else none
  std::vector<CompareBackend> backends;
  std::vector<ClosedLoopRunSpec> closed_loop_runs;
  std::vector<std::string> closed_loop_backends;  ///< labels (default: every backend)
};

/// The qpbenchmark-style timing: per gap tier, the shifted geometric mean of every run's solve
/// time (shift 10 s, as qpbenchmark) and evaluations (shift 10), a run that misses the tier being
/// charged the time limit (the budget's seconds, else the longest solve of the study) or the
/// evaluation budget.
inline const std::vector<double> kTimingTiers{1e-3, 1e-6, 1e-9};
inline constexpr double kShiftSeconds = 10.0;
inline constexpr double kShiftEvaluations = 10.0;
/// Moré and Wild's convergence tolerances τ for data profiles: a run has converged once its best
/// cost f satisfies f <= f_ref + τ (f(x0) - f_ref).
inline const std::vector<double> kDataProfileTolerances{1e-1, 1e-3, 1e-5, 1e-7};

/// Resolves the spec's "problems": a folder (its .json files), or a list whose entries are files,
/// folders or glob patterns (*, ?, [...]), each relative to `base`. Sorted, each file once.
/// Throws InputError at `path` (or `path`[k]) naming the resolved folder or pattern when it
/// yields no file.
std::vector<std::string> resolve_problem_files(const nlohmann::json& value, const std::string& path,
                                               const std::filesystem::path& base);

/// Reads and checks a spec (every solver spec is built once to validate it). Relative paths are
/// resolved against the spec file's folder. Throws InputError naming the field.
CompareSpec read_compare_spec(const std::string& file);
/// The same from a document already read: `source` names it in errors, relative paths resolve
/// against `base` (the Python module passes a dict and the working folder).
CompareSpec compare_spec_from_json(const nlohmann::json& document, const std::string& source,
                                   const std::filesystem::path& base);

struct CompareOptions {
  int threads = 1;  ///< agents per instant in the closed-loop part (timings: keep 1)
  bool closed_loop = true;
  std::function<void(const std::string&)> progress;
  /// When set, receives every run's best-so-far trace as IOHprofiler data (bench/ioh_export.hpp):
  /// one algorithm per backend, functions by the result's "function_id".
  std::vector<IohAlgorithm>* ioh = nullptr;
};

/// Runs the study; the JSON result (schema "etdmpc.compare/1").
nlohmann::json run_compare(const CompareSpec& spec, const CompareOptions& options);

/// Writes each problem's best point found by the study (result["improved_best_known"]) into its
/// library file as the new best_known, saying how it was found. Returns the files updated.
int update_best_known(const nlohmann::json& result);

/// The per-backend table (and the closed-loop table) as text.
std::string format_compare_tables(const nlohmann::json& result);

}  // namespace etdmpc::bench
