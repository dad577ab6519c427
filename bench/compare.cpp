#include "bench/compare.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <tuple>
#include <utility>

#include <glob.h>

#include "bench/machine_info.hpp"
#include "bench/statistics.hpp"
#include "bench/study_spec.hpp"
#include "common/atomic_file.hpp"
#include "common/did_you_mean.hpp"
#include "common/json_reader.hpp"
#include "mpc/run_result.hpp"
#include "problems/fhocp_file.hpp"
#include "problems/fhocp_point.hpp"
#include "solvers/random.hpp"
#include "solvers/registry.hpp"
#include "solvers/solver_spec.hpp"

namespace etdmpc::bench {
namespace {

using nlohmann::json;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr const char* kSchema = "etdmpc.compare/1";

std::vector<CompareBackend> read_backends(const json& value, const std::string& path,
                                          const json& budget) {
  const json& array = expect_array(value, path);
  if (array.empty()) throw InputError(path, "expected at least one backend");
  std::vector<CompareBackend> backends;
  std::set<std::string> labels;
  for (std::size_t k = 0; k < array.size(); ++k) {
    const std::string p = index_path(path, k);
    JsonObjectReader r(array[k], p);
    CompareBackend b;
    b.label = r.string("label");
    if (b.label.empty() || !labels.insert(b.label).second) {
      throw InputError(join_path(p, "label"), "expected a non-empty label used once");
    }
    b.solver = r.value("solver");
    r.finish();
    if (!b.solver.is_object()) throw InputError(join_path(p, "solver"), "expected an object");
    if (b.solver.contains("budget")) {
      throw InputError(join_path(join_path(p, "solver"), "budget"),
                       "the study gives every backend the same budget; set the top-level "
                       "\"budget\" instead");
    }
    b.solver["budget"] = budget;
    solvers::make_solver(b.solver, join_path(p, "solver"));  // validates the spec
    backends.push_back(std::move(b));
  }
  return backends;
}

void read_closed_loop(const json& value, const std::string& path, const std::filesystem::path& base,
                      CompareSpec& spec) {
  JsonObjectReader r(value, path);
  const std::string runs_path = join_path(path, "runs");
  const json& runs = expect_array(r.value("runs"), runs_path);
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const std::string p = index_path(runs_path, k);
    JsonObjectReader run(runs[k], p);
    ClosedLoopRunSpec s;
    s.scenario = resolve_path(base, run.string("scenario"));
    s.variant = run.string_or("variant", "");
    s.label = run.string_or("label", std::filesystem::path(s.scenario).stem().string() +
                                         (s.variant.empty() ? "" : "/" + s.variant));
    run.finish();
    // Read and checked now (the one validation path), so a bad file or variant fails before
    // anything is flown.
    try {
      const problems::Scenario scenario = problems::read_scenario_file(s.scenario);
      mpc::closed_loop_options(
          s.variant.empty() ? scenario : problems::scenario_variant(scenario, s.variant));
    } catch (const InputError& e) {
      if (e.path().rfind(s.scenario, 0) == 0) throw;  // the file's reader named it
      throw InputError(join_path(p, "scenario"), s.scenario + ": " + e.what());
    }
    spec.closed_loop_runs.push_back(std::move(s));
  }
  if (const json* labels = r.optional("backends")) {
    const std::string p = join_path(path, "backends");
    const json& array = expect_array(*labels, p);
    std::vector<std::string> known;
    for (const auto& b : spec.backends) known.push_back(b.label);
    for (std::size_t k = 0; k < array.size(); ++k) {
      const std::string label = expect_string(array[k], index_path(p, k));
      if (std::find(known.begin(), known.end(), label) == known.end()) {
        throw InputError(index_path(p, k), unknown_name("backend label", label, known));
      }
      spec.closed_loop_backends.push_back(label);
    }
  } else {
    for (const auto& b : spec.backends) spec.closed_loop_backends.push_back(b.label);
  }
  r.finish();
}

// ---- measurements ----------------------------------------------------------------------------

struct RunOutcome {
  double cost = kInf;  ///< Result::cost, +inf when not usable
  double violation = 0.0;
  bool feasible = false;
  std::string status;
  std::int64_t evaluations = 0;
  double seconds = 0.0;
  std::vector<solvers::TracePoint> trace;
  Eigen::VectorXd x;
  /// What the backend's own status claims: "success" (converged, target_reached), "failure"
  /// (infeasible, failed) or "budget" (it stopped at a budget: no claim either way).
  std::string claim;
  /// The returned point checked whatever the status says (for the claims table): its cost and
  /// whether it is feasible; +inf / false without a point of the right size.
  double returned_cost = kInf;
  bool returned_feasible = false;
};

std::string claim_of(solvers::Status status) {
  switch (status) {
    case solvers::Status::kConverged:
    case solvers::Status::kTargetReached:
      return "success";
    case solvers::Status::kInfeasible:
    case solvers::Status::kFailed:
      return "failure";
    default:
      return "budget";
  }
}

json optional_json(const std::optional<double>& x) {
  return x ? number_or_null(*x) : json(nullptr);
}

double relative_gap(double cost, double reference) {
  return problems::gap_to_best_known(cost, reference);
}

/// One problem's gaps: the relative one, the normalised one where it is defined, and the one
/// the study measures (the spec's "gap": the normalised gap, or the relative one where the
/// start leaves nothing to improve, or the relative gap throughout).
struct GapScale {
  double reference = 0.0;
  double start_cost = kNaN;
  bool normalised = true;  ///< measure the normalised gap (spec "gap" and f_start allow it)

  double relative(double cost) const { return relative_gap(cost, reference); }
  std::optional<double> normalised_gap(double cost) const {
    return problems::normalised_gap(cost, reference, start_cost);
  }
  /// Whether the start leaves enough to improve for the normalised gap to be defined.
  bool defined() const { return normalised_gap(reference).has_value(); }
  double measured(double cost) const {
    if (normalised) {
      if (const auto g = normalised_gap(cost)) return *g;
    }
    return relative(cost);
  }
};

/// Evaluations and seconds until the trace first came within `target` (the measured gap), or
/// nullopt-like (-1) when it never did.
std::pair<std::int64_t, double> time_to_target(const RunOutcome& run, const GapScale& scale,
                                               double target) {
  for (const auto& point : run.trace) {
    if (scale.measured(point.cost) <= target) return {point.evaluations, point.seconds};
  }
  return {-1, kNaN};
}

/// Evaluations until the trace first passed Moré and Wild's convergence test
/// f <= f_ref + tau (f(x0) - f_ref), or -1 when it never did (or f(x0) is unknown).
std::int64_t evaluations_to_convergence(const RunOutcome& run, double reference, double start_cost,
                                        double tau) {
  if (!std::isfinite(start_cost)) return -1;
  const double level = reference + tau * (start_cost - reference);
  for (const auto& point : run.trace) {
    if (point.cost <= level) return point.evaluations;
  }
  return -1;
}

/// Per target, COCO's expected running time over a set of runs, in evaluations and in seconds
/// (bench/statistics.hpp), and how many of the runs reached the target.
json runtime_to_target(const std::vector<const RunOutcome*>& runs,
                       const std::vector<GapScale>& scales, const std::vector<double>& targets) {
  json out = json::array();
  for (double target : targets) {
    std::vector<RunEffort> evaluations, seconds;
    int reached = 0;
    for (std::size_t k = 0; k < runs.size(); ++k) {
      const auto [e, s] = time_to_target(*runs[k], scales[k], target);
      const bool got_there = e >= 0;
      reached += got_there;
      evaluations.push_back({static_cast<double>(got_there ? e : runs[k]->evaluations), got_there});
      seconds.push_back({got_there ? s : runs[k]->seconds, got_there});
    }
    out.push_back({{"target", target},
                   {"reached", reached},
                   {"runs", runs.size()},
                   {"ert_evaluations", number_or_null(expected_running_time(evaluations))},
                   {"ert_seconds", number_or_null(expected_running_time(seconds))}});
  }
  return out;
}

/// Every run of one backend on one problem: its outcome and when it reached each target (null:
/// never), for ECDFs of runtime to target.
json runs_json(const std::vector<RunOutcome>& runs, const std::vector<std::uint64_t>& seeds,
               const GapScale& scale, const std::vector<double>& targets) {
  const double reference = scale.reference, start_cost = scale.start_cost;
  json out = json::array();
  for (std::size_t s = 0; s < runs.size(); ++s) {
    const RunOutcome& o = runs[s];
    json reached = json::array();
    for (double target : targets) {
      const auto [e, t] = time_to_target(o, scale, target);
      reached.push_back(e >= 0 ? json{{"evaluations", e}, {"seconds", t}} : json(nullptr));
    }
    json converged = json::array();
    for (double tau : kDataProfileTolerances) {
      const std::int64_t e = evaluations_to_convergence(o, reference, start_cost, tau);
      converged.push_back(e >= 0 ? json(e) : json(nullptr));
    }
    out.push_back({{"seed", seeds[s]},
                   {"status", o.status},
                   {"cost", number_or_null(o.cost)},
                   {"gap", o.feasible ? json(relative_gap(o.cost, reference)) : json(nullptr)},
                   {"normalised_gap",
                    o.feasible ? optional_json(scale.normalised_gap(o.cost)) : json(nullptr)},
                   {"violation", o.violation},
                   {"evaluations", o.evaluations},
                   {"seconds", o.seconds},
                   {"to_target", reached},
                   {"to_convergence", converged},
                   {"claim", o.claim},
                   {"returned_gap", o.returned_feasible
                                        ? number_or_null(relative_gap(o.returned_cost, reference))
                                        : json(nullptr)},
                   {"returned_normalised_gap",
                    o.returned_feasible ? optional_json(scale.normalised_gap(o.returned_cost))
                                        : json(nullptr)}});
  }
  return out;
}

RunOutcome solve_once(solvers::Solver& solver, const problems::LocalFhocp& problem,
                      const problems::FhocpFile& file, bool warm_start, std::uint64_t seed) {
  solvers::SolveRequest request;
  if (warm_start) request.starts = {file.start};
  request.seed = seed;
  request.record_trace = true;  // every new best feasible cost, for the runtime to target
  solvers::Result result = solver.solve(problem, request);
  RunOutcome out;
  out.status = solvers::to_string(result.status);
  out.evaluations = result.evaluations;
  out.seconds = result.seconds;
  out.trace = std::move(result.trace);
  out.claim = claim_of(result.status);
  if (result.x.size() == problem.dimension() && result.x.allFinite()) {
    out.returned_cost = problem.cost(result.x);
    out.returned_feasible = problem.max_violation(result.x) <= solvers::kFeasibilityTolerance;
  }
  if (solvers::is_usable(result.status) && result.x.size() == problem.dimension()) {
    out.violation = problem.max_violation(result.x);
    out.feasible = out.violation <= solvers::kFeasibilityTolerance;
    out.cost = problem.cost(result.x);
    out.x = result.x;
  }
  return out;
}

struct ProblemEntry {
  std::string path;
  problems::FhocpFile file;
  std::unique_ptr<problems::LocalFhocp> problem;
};

json closed_loop_part(const CompareSpec& spec, const CompareOptions& options) {
  json rows = json::array();
  for (const ClosedLoopRunSpec& run : spec.closed_loop_runs) {
    for (const std::string& label : spec.closed_loop_backends) {
      const auto& backend =
          *std::find_if(spec.backends.begin(), spec.backends.end(),
                        [&](const CompareBackend& b) { return b.label == label; });
      problems::Scenario scenario = problems::read_scenario_file(run.scenario);
      if (!run.variant.empty()) scenario = problems::scenario_variant(scenario, run.variant);
      scenario.solver = backend.solver;
      mpc::ClosedLoopOptions loop = mpc::closed_loop_options(scenario);
      loop.threads = options.threads;
      const mpc::RunSummary summary = mpc::fly(scenario, loop).summary;
      const json summary_json = summary.to_json();
      const std::int64_t solves = summary.total_solves();
      rows.push_back({{"run", run.label},
                      {"backend", label},
                      {"controller", mpc::to_string(loop.controller)},
                      {"solves", summary.solves},
                      {"total_solves", solves},
                      {"failed_solves", summary.failed_solves},
                      {"steady_after_s", summary.steady_after_s},
                      {"centroid_error_m", summary_json.at("centroid_error_m")},
                      {"pairwise_error_m", summary_json.at("pairwise_error_m")},
                      {"min_zone_clearance_m", summary_json.at("min_zone_clearance_m")},
                      {"solver_seconds", summary.solver_seconds},
                      {"evaluations", summary.evaluations},
                      {"wall_seconds", summary.wall_seconds}});
      if (options.progress) {
        std::ostringstream line;
        line << "  closed loop " << run.label << " x " << label << ": " << solves << " solves, "
             << std::setprecision(3) << summary.solver_seconds << " s in the solver";
        options.progress(line.str());
      }
    }
  }
  return rows;
}

bool has_wildcard(const std::string& text) {
  return text.find_first_of("*?[") != std::string::npos;
}

/// The files one entry of "problems" names: a folder's .json files, a file, or a glob pattern's
/// regular .json files.
std::vector<std::string> problem_entry_files(const std::string& entry, const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code error;
  // Errors show the entry resolved, as the program looked for it.
  const std::string shown = fs::absolute(entry, error).lexically_normal().string();
  if (!has_wildcard(entry)) {
    if (fs::is_directory(entry, error)) {
      try {
        return problems::fhocp_files_in(entry);
      } catch (const InputError&) {
        throw InputError(path, "the folder " + shown + " holds no .json files");
      }
    }
    if (!fs::is_regular_file(entry, error)) {
      throw InputError(path, shown +
                                 ": no such file or folder (expected an FHOCP .json file, a "
                                 "folder of them or a glob pattern; paths in a spec are "
                                 "relative to its folder)");
    }
    return {entry};
  }
  glob_t matches{};
  const int rc = ::glob(entry.c_str(), 0, nullptr, &matches);
  std::vector<std::string> files;
  if (rc == 0) {
    for (std::size_t k = 0; k < matches.gl_pathc; ++k) {
      const std::string name = matches.gl_pathv[k];
      if (fs::is_regular_file(name, error) && fs::path(name).extension() == ".json") {
        files.push_back(name);
      }
    }
  }
  ::globfree(&matches);
  if (files.empty()) {
    throw InputError(path, "the pattern " + shown +
                               " matches no .json file (patterns are resolved against the spec's "
                               "folder; check the folder and the name)");
  }
  return files;
}

}  // namespace

std::vector<std::string> resolve_problem_files(const json& value, const std::string& path,
                                               const std::filesystem::path& base) {
  std::vector<std::string> files;
  if (value.is_string()) {
    files = problem_entry_files(resolve_path(base, value.get<std::string>()), path);
  } else if (value.is_array()) {
    if (value.empty()) {
      throw InputError(path, "expected at least one file, folder or glob pattern");
    }
    for (std::size_t k = 0; k < value.size(); ++k) {
      const std::string p = index_path(path, k);
      const auto more = problem_entry_files(resolve_path(base, expect_string(value[k], p)), p);
      files.insert(files.end(), more.begin(), more.end());
    }
  } else {
    throw InputError(path,
                     "expected a folder, or a list of FHOCP files, folders and glob "
                     "patterns (e.g. [\"../fhocp/paper-example-1-*.json\"])");
  }
  std::sort(files.begin(), files.end());
  files.erase(std::unique(files.begin(), files.end()), files.end());
  return files;
}

CompareSpec read_compare_spec(const std::string& file) {
  return compare_spec_from_json(read_json_file(file), file,
                                std::filesystem::path(file).parent_path());
}

CompareSpec compare_spec_from_json(const json& document, const std::string& file,
                                   const std::filesystem::path& base) {
  JsonObjectReader r(document, file);
  CompareSpec spec;
  const StudyHeader header = read_study_header(r, kSchema);
  spec.name = header.name;
  spec.description = header.description;
  {
    const json& problems = r.value("problems");
    spec.problem_files = resolve_problem_files(problems, join_path(file, "problems"), base);
    spec.problems_dir =
        problems.is_string() ? resolve_path(base, problems.get<std::string>()) : problems.dump();
  }
  // Every library file read now, so a bad one fails before anything is printed or measured.
  for (const std::string& problem : spec.problem_files) problems::read_fhocp_file(problem);
  spec.seeds = read_seeds(r.value("seeds"), join_path(file, "seeds"));
  spec.budget = solvers::read_budget(r);
  if (spec.budget.max_evaluations == 0 && spec.budget.max_seconds == 0.0) {
    throw InputError(join_path(file, "budget"),
                     "expected an evaluation or time budget (\"evaluations\" or \"seconds\"): "
                     "the comparison is at an equal budget");
  }
  spec.budget_json = solvers::budget_to_json(spec.budget);
  if (const json* targets = r.optional("targets")) {
    const std::string p = join_path(file, "targets");
    spec.targets.clear();
    const json& array = expect_array(*targets, p);
    for (std::size_t k = 0; k < array.size(); ++k) {
      const double t = expect_finite_number(array[k], index_path(p, k));
      if (t <= 0.0) throw InputError(index_path(p, k), "expected a gap > 0");
      spec.targets.push_back(t);
    }
    if (spec.targets.empty()) throw InputError(p, "expected at least one target");
  }
  spec.success_gap = r.number_or("success_gap", spec.success_gap);
  if (spec.success_gap <= 0.0) {
    throw InputError(join_path(file, "success_gap"), "expected a gap > 0");
  }
  spec.normalised_gap = read_normalised_gap(r, file);
  const std::string start = r.string_or("start", "warm");
  if (start != "warm" && start != "none") {
    throw InputError(
        join_path(file, "start"),
        "expected \"warm\" (the loop's shifted plan) or \"none\", got \"" + start + "\"");
  }
  spec.warm_start = start == "warm";
  spec.backends = read_backends(r.value("backends"), join_path(file, "backends"), spec.budget_json);
  if (const json* loop = r.optional("closed_loop")) {
    read_closed_loop(*loop, join_path(file, "closed_loop"), base, spec);
  }
  r.finish();
  return spec;
}

json run_compare(const CompareSpec& spec, const CompareOptions& options) {
  std::vector<ProblemEntry> entries;
  for (const std::string& name : spec.problem_files) {
    ProblemEntry e{name, problems::read_fhocp_file(name), nullptr};
    e.problem = std::make_unique<problems::LocalFhocp>(e.file.data);
    entries.push_back(std::move(e));
  }
  // Function ids (IOHprofiler data, profiles) follow this order: by name, then file.
  std::stable_sort(entries.begin(), entries.end(),
                   [](const ProblemEntry& a, const ProblemEntry& b) {
                     return std::tie(a.file.name, a.path) < std::tie(b.file.name, b.path);
                   });
  const std::size_t n_problems = entries.size(), n_seeds = spec.seeds.size();

  // outcomes[b][p][s]
  std::vector<std::vector<std::vector<RunOutcome>>> outcomes(spec.backends.size());
  json settings = json::array();
  for (std::size_t b = 0; b < spec.backends.size(); ++b) {
    const auto start = std::chrono::steady_clock::now();
    auto solver = solvers::make_solver(spec.backends[b].solver, "backends");
    settings.push_back(solver->settings());
    outcomes[b].resize(n_problems);
    for (std::size_t p = 0; p < n_problems; ++p) {
      for (std::size_t s = 0; s < n_seeds; ++s) {
        const std::uint64_t seed = solvers::stream_seed(spec.seeds[s], p, 0);
        outcomes[b][p].push_back(
            solve_once(*solver, *entries[p].problem, entries[p].file, spec.warm_start, seed));
      }
    }
    if (options.progress) {
      const double seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      std::ostringstream line;
      line << "  " << spec.backends[b].label << ": " << n_problems << " problems x " << n_seeds
           << " seeds in " << std::setprecision(3) << seconds << " s";
      options.progress(line.str());
    }
  }

  // The reference cost of each problem: the library's best known, or better if a run of this
  // study found a better feasible point (then reported, never hidden).
  std::vector<double> reference(n_problems);
  json improved = json::array();
  for (std::size_t p = 0; p < n_problems; ++p) {
    reference[p] = entries[p].file.best_known.cost;
    for (std::size_t b = 0; b < spec.backends.size(); ++b) {
      for (std::size_t s = 0; s < n_seeds; ++s) {
        const RunOutcome& o = outcomes[b][p][s];
        if (o.feasible && o.cost < reference[p]) {
          reference[p] = o.cost;
          improved.push_back({{"problem", entries[p].file.name},
                              {"backend", spec.backends[b].label},
                              {"seed", spec.seeds[s]},
                              {"cost", o.cost},
                              {"library_best_known", entries[p].file.best_known.cost},
                              {"file", entries[p].path},
                              {"x", std::vector<double>(o.x.data(), o.x.data() + o.x.size())}});
        }
      }
    }
  }

  // f(x0) for Moré and Wild's convergence test: the warm start's cost, or without a common start
  // the worst first feasible cost any run recorded (NaN when no run recorded one).
  std::vector<double> start_cost(n_problems, kNaN);
  for (std::size_t p = 0; p < n_problems; ++p) {
    if (spec.warm_start) {
      start_cost[p] = entries[p].problem->cost(entries[p].file.start);
      continue;
    }
    for (const auto& per_backend : outcomes) {
      for (const RunOutcome& o : per_backend[p]) {
        if (!o.trace.empty() && !(o.trace.front().cost <= start_cost[p])) {
          start_cost[p] = o.trace.front().cost;
        }
      }
    }
  }

  std::vector<GapScale> scales(n_problems);
  for (std::size_t p = 0; p < n_problems; ++p) {
    scales[p].reference = reference[p];
    scales[p].start_cost = start_cost[p];
    scales[p].normalised = spec.normalised_gap && scales[p].defined();
  }

  // The time limit and evaluation budget charged to a run that misses a timing tier: the budget's,
  // else the longest run of the study.
  double time_limit = spec.budget.max_seconds;
  double evaluation_limit = static_cast<double>(spec.budget.max_evaluations);
  const bool time_limit_from_budget = time_limit > 0.0;
  const bool evaluation_limit_from_budget = evaluation_limit > 0.0;
  for (const auto& per_backend : outcomes) {
    for (const auto& per_problem : per_backend) {
      for (const RunOutcome& o : per_problem) {
        if (!time_limit_from_budget) time_limit = std::max(time_limit, o.seconds);
        if (!evaluation_limit_from_budget) {
          evaluation_limit = std::max(evaluation_limit, static_cast<double>(o.evaluations));
        }
      }
    }
  }
  // sgm[b][tier] = {seconds, evaluations, solved}
  struct TierMeans {
    double seconds = kNaN, evaluations = kNaN;
    int solved = 0;
  };
  std::vector<std::vector<TierMeans>> sgm(spec.backends.size(),
                                          std::vector<TierMeans>(kTimingTiers.size()));
  for (std::size_t b = 0; b < spec.backends.size(); ++b) {
    for (std::size_t t = 0; t < kTimingTiers.size(); ++t) {
      std::vector<double> seconds, evaluations;
      for (std::size_t p = 0; p < n_problems; ++p) {
        for (const RunOutcome& o : outcomes[b][p]) {
          const bool solved = o.feasible && scales[p].measured(o.cost) <= kTimingTiers[t];
          sgm[b][t].solved += solved;
          seconds.push_back(solved ? o.seconds : time_limit);
          evaluations.push_back(solved ? static_cast<double>(o.evaluations) : evaluation_limit);
        }
      }
      sgm[b][t].seconds = shifted_geometric_mean(seconds, kShiftSeconds);
      sgm[b][t].evaluations = shifted_geometric_mean(evaluations, kShiftEvaluations);
    }
  }
  const auto relative_to_best = [&](std::size_t b, std::size_t t, double TierMeans::*field) {
    double best = kInf;
    for (const auto& per_backend : sgm) best = std::min(best, per_backend[t].*field);
    return best > 0.0 ? number_or_null(sgm[b][t].*field / best) : json(nullptr);
  };

  if (options.ioh != nullptr) {
    options.ioh->clear();
    for (std::size_t b = 0; b < spec.backends.size(); ++b) {
      IohAlgorithm algorithm{spec.backends[b].label, {}};
      for (std::size_t p = 0; p < n_problems; ++p) {
        IohFunction function{
            static_cast<int>(p + 1), entries[p].file.name, entries[p].problem->dimension(), {}};
        for (std::size_t s = 0; s < n_seeds; ++s) {
          const RunOutcome& o = outcomes[b][p][s];
          IohRun run{spec.seeds[s], o.evaluations, {}};
          for (const auto& point : o.trace) {
            run.best_so_far.emplace_back(point.evaluations, relative_gap(point.cost, reference[p]));
          }
          function.runs.push_back(std::move(run));
        }
        algorithm.functions.push_back(std::move(function));
      }
      options.ioh->push_back(std::move(algorithm));
    }
  }

  json backends = json::array();
  for (std::size_t b = 0; b < spec.backends.size(); ++b) {
    json per_problem = json::array();
    std::vector<const RunOutcome*> all_runs;
    std::vector<GapScale> all_scales;
    std::vector<double> all_seconds, all_gaps, all_normalised_gaps;
    int successes = 0, infeasible = 0;
    double worst_violation = 0.0;
    for (std::size_t p = 0; p < n_problems; ++p) {
      std::vector<const RunOutcome*> runs;
      std::vector<GapScale> refs;
      std::vector<double> costs, gaps, normalised_gaps, seconds, evaluations;
      int problem_successes = 0;
      double violation = 0.0;
      for (const RunOutcome& o : outcomes[b][p]) {
        runs.push_back(&o);
        refs.push_back(scales[p]);
        costs.push_back(o.cost);
        gaps.push_back(o.feasible ? relative_gap(o.cost, reference[p]) : kInf);
        if (const auto g = scales[p].normalised_gap(o.cost)) {
          normalised_gaps.push_back(o.feasible ? *g : kInf);
        }
        const double gap = o.feasible ? scales[p].measured(o.cost) : kInf;
        seconds.push_back(o.seconds);
        evaluations.push_back(static_cast<double>(o.evaluations));
        violation = std::max(violation, o.violation);
        if (gap <= spec.success_gap) ++problem_successes;
        if (!o.feasible) ++infeasible;
      }
      successes += problem_successes;
      worst_violation = std::max(worst_violation, violation);
      all_runs.insert(all_runs.end(), runs.begin(), runs.end());
      all_scales.insert(all_scales.end(), refs.begin(), refs.end());
      all_seconds.insert(all_seconds.end(), seconds.begin(), seconds.end());
      all_gaps.insert(all_gaps.end(), gaps.begin(), gaps.end());
      all_normalised_gaps.insert(all_normalised_gaps.end(), normalised_gaps.begin(),
                                 normalised_gaps.end());
      per_problem.push_back(
          {{"problem", entries[p].file.name},
           {"reference_cost", reference[p]},
           {"best_cost", number_or_null(*std::min_element(costs.begin(), costs.end()))},
           {"median_cost", number_or_null(median(costs))},
           {"median_gap", number_or_null(median(gaps))},
           {"median_normalised_gap",
            normalised_gaps.empty() ? json(nullptr) : number_or_null(median(normalised_gaps))},
           {"success_rate", static_cast<double>(problem_successes) / static_cast<double>(n_seeds)},
           {"max_violation", violation},
           {"median_evaluations", median(evaluations)},
           {"seconds_p50", percentile(seconds, 50)},
           {"seconds_p95", percentile(seconds, 95)},
           {"seconds_p99", percentile(seconds, 99)},
           {"runtime_to_target", runtime_to_target(runs, refs, spec.targets)},
           {"runs", runs_json(outcomes[b][p], spec.seeds, scales[p], spec.targets)},
           {"statuses", [&] {
              json s = json::object();
              for (const RunOutcome& o : outcomes[b][p]) s[o.status] = s.value(o.status, 0) + 1;
              return s;
            }()}});
    }
    const double runs = static_cast<double>(n_problems * n_seeds);
    json timing = json::array();
    for (std::size_t t = 0; t < kTimingTiers.size(); ++t) {
      timing.push_back({{"tier", kTimingTiers[t]},
                        {"solved", sgm[b][t].solved},
                        {"runs", n_problems * n_seeds},
                        {"seconds", number_or_null(sgm[b][t].seconds)},
                        {"seconds_relative", relative_to_best(b, t, &TierMeans::seconds)},
                        {"evaluations", number_or_null(sgm[b][t].evaluations)},
                        {"evaluations_relative", relative_to_best(b, t, &TierMeans::evaluations)}});
    }
    // How often the backend's own status tells the truth, checked on the point it returned.
    json claims = {{"success", {{"runs", 0}, {"succeeded", 0}}},
                   {"budget", {{"runs", 0}, {"succeeded", 0}}},
                   {"failure", {{"runs", 0}, {"succeeded", 0}}}};
    for (std::size_t p = 0; p < n_problems; ++p) {
      for (const RunOutcome& o : outcomes[b][p]) {
        json& c = claims[o.claim];
        c["runs"] = c["runs"].get<int>() + 1;
        const bool succeeded =
            o.returned_feasible && scales[p].measured(o.returned_cost) <= spec.success_gap;
        c["succeeded"] = c["succeeded"].get<int>() + (succeeded ? 1 : 0);
      }
    }
    backends.push_back(
        {{"label", spec.backends[b].label},
         {"solver", settings[b]},
         {"summary",
          {{"runs", n_problems * n_seeds},
           {"success_rate", successes / runs},
           {"infeasible_runs", infeasible},
           {"median_gap", number_or_null(median(all_gaps))},
           {"median_normalised_gap", all_normalised_gaps.empty()
                                         ? json(nullptr)
                                         : number_or_null(median(all_normalised_gaps))},
           {"max_violation", worst_violation},
           {"seconds_p50", percentile(all_seconds, 50)},
           {"seconds_p95", percentile(all_seconds, 95)},
           {"seconds_p99", percentile(all_seconds, 99)},
           {"runtime_to_target", runtime_to_target(all_runs, all_scales, spec.targets)},
           {"shifted_geometric_mean", timing},
           {"claims", claims}}},
         {"problems", per_problem}});
  }

  json problems_json = json::array();
  for (std::size_t p = 0; p < n_problems; ++p) {
    problems_json.push_back({{"name", entries[p].file.name},
                             {"function_id", p + 1},
                             {"file", entries[p].path},
                             {"dimension", entries[p].problem->dimension()},
                             {"start_cost", number_or_null(start_cost[p])},
                             {"normalised_gap_defined", scales[p].defined()},
                             {"library_best_known", entries[p].file.best_known.cost},
                             {"found_by", entries[p].file.best_known.found_by},
                             {"reference_cost", reference[p]}});
  }
  json out = {
      {"schema", kSchema},
      {"name", spec.name},
      {"description", spec.description},
      {"machine", machine_info()},
      {"budget", spec.budget_json},
      {"seeds", spec.seeds},
      {"targets", spec.targets},
      {"success_gap", spec.success_gap},
      {"gap", spec.normalised_gap ? "normalised" : "relative"},
      {"normalised_gap_floor", problems::kNormalisedGapFloor},
      {"start", spec.warm_start ? "warm" : "none"},
      {"problems", problems_json},
      {"timing",
       {{"tiers", kTimingTiers},
        {"shift_seconds", kShiftSeconds},
        {"shift_evaluations", kShiftEvaluations},
        {"time_limit_seconds", time_limit},
        {"time_limit_from", time_limit_from_budget ? "budget" : "longest run"},
        {"evaluation_limit", evaluation_limit},
        {"evaluation_limit_from", evaluation_limit_from_budget ? "budget" : "longest run"}}},
      {"data_profile_tolerances", kDataProfileTolerances},
      {"backends", backends},
      {"improved_best_known", improved}};
  out["closed_loop"] = options.closed_loop ? closed_loop_part(spec, options) : json::array();
  return out;
}

int update_best_known(const json& result) {
  // The last improvement per file is the best (they are appended in increasing order of quality
  // per problem).
  std::map<std::string, const json*> best;
  for (const json& e : result.at("improved_best_known")) best[e.at("file")] = &e;
  for (const auto& [path, e] : best) {
    problems::FhocpFile f = problems::read_fhocp_file(path);
    const std::vector<double> x = e->at("x");
    f.best_known.x =
        Eigen::Map<const Eigen::VectorXd>(x.data(), static_cast<Eigen::Index>(x.size()));
    f.best_known.cost = problems::LocalFhocp(f.data).cost(f.best_known.x);
    f.best_known.found_by = "etdmpc compare " + result.at("name").get<std::string>() + ": " +
                            e->at("backend").get<std::string>() + ", seed " +
                            std::to_string(e->at("seed").get<std::uint64_t>());
    write_file_atomically(path, problems::to_json(f).dump(1) + "\n");
  }
  return static_cast<int>(best.size());
}

std::string format_compare_tables(const json& result) {
  std::ostringstream out;
  const json& targets = result.at("targets");
  out << "Backends on " << result.at("problems").size() << " FHOCPs x " << result.at("seeds").size()
      << " seeds, budget " << result.at("budget").dump() << ", start "
      << result.at("start").get<std::string>()
      << "; machine: " << result.at("machine").at("cpu").get<std::string>() << "\n";
  // Results written before the normalised gap measured the relative one.
  const bool normalised = result.value("gap", std::string("relative")) == "normalised";
  const std::string measured = normalised ? "norm. gap" : "gap";
  out << "gap = (f - f_ref) / |f_ref|; norm. gap = (f - f_ref) / (f_start - f_ref), the share of "
         "the improvable cost left";
  if (normalised) {
    int undefined = 0;
    for (const json& p : result.at("problems"))
      undefined += !p.value("normalised_gap_defined", true);
    if (undefined > 0) {
      out << " (" << undefined << " problem(s) whose start is already within "
          << problems::kNormalisedGapFloor << " of f_ref measure the relative gap)";
    }
  }
  out << "\nsuccess: feasible and " << measured << " <= " << result.at("success_gap").get<double>()
      << "; ERT = COCO expected running time to reach the " << measured << "\n\n";
  out << "| backend | success | median gap | median norm. gap | ERT evaluations";
  for (const auto& t : targets) out << " " << t.get<double>();
  out << " | ERT ms";
  for (const auto& t : targets) out << " " << t.get<double>();
  out << " | solve ms p50 / p95 / p99 | max violation |\n|---|---|---|---|---|---|---|---|\n";
  auto fixed = [](double x, int digits) {
    std::ostringstream s;
    s << std::fixed << std::setprecision(digits) << x;
    return s.str();
  };
  auto sci = [](const json& x) {
    if (x.is_null()) return std::string("-");
    std::ostringstream s;
    s << std::setprecision(2) << std::scientific << x.get<double>();
    return s.str();
  };
  for (const json& b : result.at("backends")) {
    const json& s = b.at("summary");
    out << "| " << b.at("label").get<std::string>() << " | "
        << fixed(100.0 * s.at("success_rate").get<double>(), 0) << " % | "
        << sci(s.at("median_gap")) << " | " << sci(s.value("median_normalised_gap", json(nullptr)))
        << " |";
    for (const json& e : s.at("runtime_to_target")) {
      out << " "
          << (e.at("ert_evaluations").is_null() ? std::string("-")
                                                : fixed(e.at("ert_evaluations").get<double>(), 0));
    }
    out << " |";
    for (const json& e : s.at("runtime_to_target")) {
      out << " "
          << (e.at("ert_seconds").is_null() ? std::string("-")
                                            : fixed(1e3 * e.at("ert_seconds").get<double>(), 2));
    }
    out << " | " << fixed(1e3 * s.at("seconds_p50").get<double>(), 2) << " / "
        << fixed(1e3 * s.at("seconds_p95").get<double>(), 2) << " / "
        << fixed(1e3 * s.at("seconds_p99").get<double>(), 2) << " | " << sci(s.at("max_violation"))
        << " |\n";
  }
  if (result.contains("timing")) {
    const json& timing = result.at("timing");
    const json& tiers = timing.at("tiers");
    out << "\nShifted geometric means per " << measured
        << " tier (qpbenchmark: sgm = exp(mean(log(t + sh))) - "
           "sh; "
           "solve time in s with sh = "
        << timing.at("shift_seconds").get<double>() << ", a run missing the tier charged "
        << timing.at("time_limit_seconds").get<double>() << " s ("
        << timing.at("time_limit_from").get<std::string>()
        << "); evaluations with sh = " << timing.at("shift_evaluations").get<double>()
        << ", charged " << timing.at("evaluation_limit").get<double>()
        << "); in brackets relative to the best "
        << "backend (1.00 = best):\n\n| backend | solved";
    for (const auto& t : tiers) out << " " << t.get<double>();
    out << " |";
    for (const auto& t : tiers) out << " time s " << t.get<double>() << " |";
    for (const auto& t : tiers) out << " evaluations " << t.get<double>() << " |";
    out << "\n|---|---|";
    for (std::size_t k = 0; k < 2 * tiers.size(); ++k) out << "---|";
    out << "\n";
    const auto with_ratio = [&](const json& value, const json& ratio, bool seconds) {
      if (value.is_null()) return std::string("-");
      std::ostringstream cell;
      if (seconds) {
        cell << std::setprecision(3) << value.get<double>();
      } else {
        cell << std::fixed << std::setprecision(0) << value.get<double>();
      }
      cell << " (" << (ratio.is_null() ? std::string("-") : fixed(ratio.get<double>(), 2)) << ")";
      return cell.str();
    };
    for (const json& b : result.at("backends")) {
      const json& means = b.at("summary").at("shifted_geometric_mean");
      out << "| " << b.at("label").get<std::string>() << " |";
      for (const json& m : means) {
        out << " " << m.at("solved").get<int>() << "/" << m.at("runs").get<int>();
      }
      out << " |";
      for (const json& m : means) {
        out << " " << with_ratio(m.at("seconds"), m.at("seconds_relative"), true) << " |";
      }
      for (const json& m : means) {
        out << " " << with_ratio(m.at("evaluations"), m.at("evaluations_relative"), false) << " |";
      }
      out << "\n";
    }
    out << "\nClaimed and checked (the backend's status against the point it returned: success = "
           "feasible and "
        << measured << " <= " << result.at("success_gap").get<double>()
        << "; claims success: converged or target_reached; claims failure: infeasible or "
           "failed; budget end: max_iterations, max_evaluations, max_time):\n\n"
        << "| backend | claims success | of which hold | claims failure | of which succeed | "
           "budget end | of which succeed |\n|---|---|---|---|---|---|---|\n";
    const auto share = [&](const json& c) {
      const int runs = c.at("runs").get<int>(), ok = c.at("succeeded").get<int>();
      if (runs == 0) return std::string("-");
      return std::to_string(ok) + " (" + fixed(100.0 * ok / runs, 0) + " %)";
    };
    for (const json& b : result.at("backends")) {
      const json& c = b.at("summary").at("claims");
      out << "| " << b.at("label").get<std::string>() << " | "
          << c.at("success").at("runs").get<int>() << " | " << share(c.at("success")) << " | "
          << c.at("failure").at("runs").get<int>() << " | " << share(c.at("failure")) << " | "
          << c.at("budget").at("runs").get<int>() << " | " << share(c.at("budget")) << " |\n";
    }
  }
  if (!result.at("improved_best_known").empty()) {
    out << "\n"
        << result.at("improved_best_known").size()
        << " run(s) beat the library's best known cost (see \"improved_best_known\"); their cost "
           "is the reference for the gaps above.\n";
  }
  const json& loop = result.at("closed_loop");
  if (!loop.empty()) {
    // The steady maximum, or "-" for a flight that ends before its steady window.
    const auto steady = [&fixed](const json& error) {
      const json& x = error.at("max_steady");
      return x.is_null() ? std::string("-") : fixed(x.get<double>(), 1);
    };
    out << "\nClosed loop (errors: the maximum over each run's steady window, from its "
           "scenario's metrics.steady_after_s to the end; -: the flight ends before it):\n\n"
        << "| run | backend | solves per UAV | failed | centroid err m | pairwise err m | "
           "solver s |\n|---|---|---|---|---|---|---|\n";
    for (const json& row : loop) {
      std::string solves;
      for (const auto& n : row.at("solves")) {
        solves += solves.empty() ? "" : "/";
        solves += std::to_string(n.get<int>());
      }
      out << "| " << row.at("run").get<std::string>() << " | "
          << row.at("backend").get<std::string>() << " | " << solves << " | "
          << row.at("failed_solves").get<int>() << " | " << steady(row.at("centroid_error_m"))
          << " | " << steady(row.at("pairwise_error_m")) << " | "
          << fixed(row.at("solver_seconds").get<double>(), 2) << " |\n";
    }
  }
  return out.str();
}

}  // namespace etdmpc::bench
