#include "bench/sweep.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include <fcntl.h>
#include <unistd.h>

#include "bench/compare.hpp"
#include "bench/study_spec.hpp"
#include "common/json_reader.hpp"
#include "mpc/closed_loop.hpp"
#include "mpc/run_record.hpp"
#include "problems/fhocp_file.hpp"
#include "solvers/pso/pso_solver.hpp"
#include "solvers/random.hpp"

namespace etdmpc::bench {
namespace {

using nlohmann::json;
constexpr const char* kSchema = "etdmpc.sweep/1";
constexpr const char* kSummarySchema = "etdmpc.sweep-summary/1";
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// FNV-1a, 64 bits: stable across compilers and runs (std::hash is not).
std::string digest_of(const std::string& text) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char out[17];
  std::snprintf(out, sizeof out, "%016llx", static_cast<unsigned long long>(h));
  return out;
}

template <typename T>
std::vector<T> read_axis(JsonObjectReader& grid, std::string_view key, std::vector<T> fallback,
                         T minimum) {
  const json* value = grid.optional(key);
  if (value == nullptr) return fallback;
  const std::string path = join_path(grid.path(), key);
  const json& array = expect_array(*value, path);
  if (array.empty()) throw InputError(path, "expected at least one value");
  std::vector<T> out;
  for (std::size_t k = 0; k < array.size(); ++k) {
    const std::string p = index_path(path, k);
    T v;
    if constexpr (std::is_integral_v<T>) {
      const std::int64_t i = expect_integer(array[k], p);
      if (i > 1000000) throw InputError(p, "expected at most 1000000");
      v = static_cast<T>(i);
    } else {
      v = expect_finite_number(array[k], p);
    }
    if (v < minimum) {
      std::ostringstream m;
      m << "expected a value >= " << minimum;
      throw InputError(p, m.str());
    }
    if (std::find(out.begin(), out.end(), v) != out.end()) throw InputError(p, "repeated value");
    out.push_back(v);
  }
  return out;
}

double median(std::vector<double> v) { return percentile(std::move(v), 50.0); }

json number_or_null(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

/// Reads a JSONL file into complete lines; `torn_at` gets the byte offset of a torn last line
/// (no newline, or not JSON), or -1.
std::vector<std::string> split_lines(const std::string& path, std::int64_t& torn_at) {
  std::ifstream in(path, std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::string> lines;
  torn_at = -1;
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t end = text.find('\n', start);
    if (end == std::string::npos) {
      torn_at = static_cast<std::int64_t>(start);
      break;
    }
    lines.push_back(text.substr(start, end - start));
    start = end + 1;
  }
  return lines;
}

void append_line(const std::string& path, const std::string& line) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CREAT, 0644);
  if (fd < 0) throw std::runtime_error("cannot open " + path + " for appending");
  const std::string text = line + "\n";
  std::size_t written = 0;
  while (written < text.size()) {
    const ssize_t n = ::write(fd, text.data() + written, text.size() - written);
    if (n <= 0) {
      ::close(fd);
      throw std::runtime_error("cannot write to " + path);
    }
    written += static_cast<std::size_t>(n);
  }
  ::fsync(fd);
  ::close(fd);
}

problems::Scenario closed_loop_scenario(const SweepSpec& spec) {
  json document = read_json_file(spec.scenario);
  problems::apply_overrides(document, spec.overrides, "closed_loop.set");
  problems::Scenario s = problems::scenario_from_json(document);
  return spec.variant.empty() ? s : problems::scenario_variant(s, spec.variant);
}

json library_part(const SweepSpec& spec, const PsoCell& cell) {
  if (spec.problems_dir.empty()) return nullptr;
  solvers::PsoSettings settings;
  settings.particles = cell.particles;
  settings.iterations = cell.iterations;
  settings.inertia = cell.inertia;
  settings.cognitive = cell.cognitive;
  settings.social = cell.social;
  solvers::PsoSolver solver(settings);
  std::vector<double> gaps, seconds;
  const auto files = problems::fhocp_files_in(spec.problems_dir);
  int below_best_known = 0;
  for (std::size_t p = 0; p < files.size(); ++p) {
    const problems::FhocpFile f = problems::read_fhocp_file(files[p]);
    const problems::LocalFhocp problem(f.data);
    const double best = f.best_known.cost;
    for (std::uint64_t seed : spec.seeds) {
      solvers::SolveRequest request;
      request.starts = {f.start};  // the loop's warm start
      request.seed = solvers::stream_seed(seed, p, 0);
      const solvers::Result r = solver.solve(problem, request);
      const bool usable = solvers::is_usable(r.status) &&
                          problem.max_violation(r.x) <= solvers::kFeasibilityTolerance;
      const double gap =
          usable ? (r.cost - best) / std::abs(best) : std::numeric_limits<double>::infinity();
      below_best_known += gap < 0.0;
      gaps.push_back(gap);
      seconds.push_back(r.seconds);
    }
  }
  return {{"problems", files.size()},
          {"seeds", spec.seeds.size()},
          {"median_gap", number_or_null(median(gaps))},
          {"p90_gap", number_or_null(percentile(gaps, 90))},
          {"max_gap", number_or_null(*std::max_element(gaps.begin(), gaps.end()))},
          {"runs_below_best_known", below_best_known},
          {"median_seconds", median(seconds)},
          {"p95_seconds", percentile(seconds, 95)}};
}

json closed_loop_part(const SweepSpec& spec, const PsoCell& cell) {
  if (spec.scenario.empty()) return nullptr;
  const problems::Scenario base = closed_loop_scenario(spec);
  std::vector<double> solves, centroid, pairwise, solver_seconds;
  int within = 0;
  for (std::uint64_t seed : spec.closed_loop_seeds) {
    problems::Scenario scenario = base;
    scenario.solver = cell.settings_json();
    scenario.seed = seed;
    const mpc::ClosedLoopOptions options = mpc::closed_loop_options(scenario);
    const mpc::ClosedLoopResult run = mpc::run_closed_loop(scenario, options);
    const json summary = mpc::run_summary(scenario, run);
    double total = 0;
    for (const auto& n : summary.at("solves")) total += n.get<double>();
    solves.push_back(total);
    const double c = summary.at("centroid_error_m").at("max_after_40s");
    const double p = summary.at("pairwise_error_m").at("max_after_40s");
    centroid.push_back(c);
    pairwise.push_back(p);
    solver_seconds.push_back(summary.at("solver_seconds"));
    within += c <= spec.centroid_threshold_m && p <= spec.pairwise_threshold_m;
  }
  return {{"scenario", base.name},
          {"seeds", spec.closed_loop_seeds.size()},
          {"median_solves", median(solves)},
          {"median_centroid_error_m", median(centroid)},
          {"median_pairwise_error_m", median(pairwise)},
          {"median_solver_seconds", median(solver_seconds)},
          {"within_thresholds",
           static_cast<double>(within) / static_cast<double>(spec.closed_loop_seeds.size())}};
}

int cell_of(const json& line) { return line.at("cell").get<int>(); }

/// Non-dominated cells of (median seconds, median gap), both minimised, sorted by seconds.
std::vector<int> pareto_front(const std::vector<json>& cells) {
  std::vector<int> front;
  for (const json& a : cells) {
    const json& la = a.at("library");
    if (la.is_null() || la.at("median_gap").is_null()) continue;
    const double ta = la.at("median_seconds"), ga = la.at("median_gap");
    bool dominated = false;
    for (const json& b : cells) {
      const json& lb = b.at("library");
      if (&a == &b || lb.is_null() || lb.at("median_gap").is_null()) continue;
      const double tb = lb.at("median_seconds"), gb = lb.at("median_gap");
      if (tb <= ta && gb <= ga && (tb < ta || gb < ga)) dominated = true;
    }
    if (!dominated) front.push_back(cell_of(a));
  }
  std::map<int, double> seconds;
  for (const json& c : cells) {
    if (!c.at("library").is_null()) seconds[cell_of(c)] = c.at("library").at("median_seconds");
  }
  std::sort(front.begin(), front.end(), [&](int x, int y) { return seconds[x] < seconds[y]; });
  return front;
}

json summary_of(const json& spec_block, std::vector<json> lines) {
  std::sort(lines.begin(), lines.end(),
            [](const json& a, const json& b) { return cell_of(a) < cell_of(b); });
  const double tolerance = spec_block.at("gap_tolerance");
  const double centroid_limit = spec_block.at("thresholds").at("centroid_m");
  const double pairwise_limit = spec_block.at("thresholds").at("pairwise_m");
  // The cheapest cell (fewest evaluations per solve, then the smaller gap) meeting the criteria.
  auto cheapest = [&](bool need_closed_loop) -> json {
    const json* best = nullptr;
    for (const json& c : lines) {
      const json& lib = c.at("library");
      if (lib.is_null() || lib.at("median_gap").is_null() ||
          lib.at("median_gap").get<double>() > tolerance) {
        continue;
      }
      if (need_closed_loop) {
        const json& loop = c.at("closed_loop");
        if (loop.is_null() || loop.at("median_centroid_error_m").get<double>() > centroid_limit ||
            loop.at("median_pairwise_error_m").get<double>() > pairwise_limit) {
          continue;
        }
      }
      const auto key = [](const json& x) {
        return std::make_pair(x.at("evaluations_per_solve").get<std::int64_t>(),
                              x.at("library").at("median_gap").get<double>());
      };
      if (best == nullptr || key(c) < key(*best)) best = &c;
    }
    return best ? json(cell_of(*best)) : json(nullptr);
  };
  std::set<int> present;
  for (const json& c : lines) present.insert(cell_of(c));
  json missing = json::array();
  for (int k = 0; k < spec_block.at("cells").get<int>(); ++k) {
    if (!present.count(k)) missing.push_back(k);
  }
  const bool has_loop = std::any_of(lines.begin(), lines.end(),
                                    [](const json& c) { return !c.at("closed_loop").is_null(); });
  return {{"schema", kSummarySchema},
          {"name", spec_block.at("name")},
          {"digest", spec_block.at("digest")},
          {"gap_tolerance", tolerance},
          {"thresholds", spec_block.at("thresholds")},
          {"cells", lines},
          {"missing_cells", missing},
          {"pareto_front", pareto_front(lines)},
          {"compromise", has_loop ? cheapest(true) : cheapest(false)},
          {"compromise_library_only", cheapest(false)}};
}

json spec_block(const SweepSpec& spec) {
  return {{"name", spec.name},
          {"digest", spec.digest},
          {"cells", spec.cells.size()},
          {"gap_tolerance", spec.gap_tolerance},
          {"thresholds",
           {{"centroid_m", spec.centroid_threshold_m}, {"pairwise_m", spec.pairwise_threshold_m}}}};
}

}  // namespace

json PsoCell::settings_json() const {
  return {{"backend", "pso"},   {"particles", particles}, {"iterations", iterations},
          {"inertia", inertia}, {"cognitive", cognitive}, {"social", social}};
}

Shard parse_shard(const std::string& text) {
  const auto slash = text.find('/');
  Shard s;
  try {
    if (slash == std::string::npos) throw std::invalid_argument("no slash");
    std::size_t used = 0;
    s.index = std::stoi(text.substr(0, slash), &used);
    if (used != slash) throw std::invalid_argument("index");
    const std::string count = text.substr(slash + 1);
    s.count = std::stoi(count, &used);
    if (used != count.size()) throw std::invalid_argument("count");
  } catch (const std::exception&) {
    throw InputError("--shard", "expected i/K, e.g. 0/4, got \"" + text + "\"");
  }
  if (s.count < 1 || s.index < 0 || s.index >= s.count) {
    throw InputError("--shard", "expected 0 <= i < K in i/K, got \"" + text + "\"");
  }
  return s;
}

SweepSpec read_sweep_spec(const std::string& file) {
  const json document = read_json_file(file);
  const std::filesystem::path base = std::filesystem::path(file).parent_path();
  JsonObjectReader r(document, file);
  check_schema(r, kSchema);
  SweepSpec spec;
  spec.name = r.string("name");
  if (spec.name.empty()) throw InputError(join_path(file, "name"), "expected a non-empty name");
  spec.description = r.string_or("description", "");
  if (const json* problems_dir = r.optional("problems")) {
    spec.problems_dir =
        resolve_path(base, expect_string(*problems_dir, join_path(file, "problems")));
    problems::fhocp_files_in(spec.problems_dir);
  }
  {
    JsonObjectReader grid(r.value("grid"), join_path(file, "grid"));
    const auto particles = read_axis<int>(grid, "particles", {40}, 1);
    const auto iterations = read_axis<int>(grid, "iterations", {100}, 1);
    const auto inertia = read_axis<double>(grid, "inertia", {0.7298}, -10.0);
    const auto cognitive = read_axis<double>(grid, "cognitive", {1.49618}, 0.0);
    const auto social = read_axis<double>(grid, "social", {1.49618}, 0.0);
    grid.finish();
    for (int m : particles)
      for (int nit : iterations)
        for (double w : inertia)
          for (double c1 : cognitive)
            for (double c2 : social) {
              spec.cells.push_back({static_cast<int>(spec.cells.size()), m, nit, w, c1, c2});
            }
  }
  spec.seeds = read_seeds(r.value("seeds"), join_path(file, "seeds"));
  if (const json* loop = r.optional("closed_loop")) {
    const std::string path = join_path(file, "closed_loop");
    JsonObjectReader l(*loop, path);
    spec.scenario = resolve_path(base, l.string("scenario"));
    spec.variant = l.string_or("variant", "");
    if (const json* set = l.optional("set")) {
      if (!set->is_object()) throw InputError(join_path(path, "set"), "expected {\"path\": value}");
      spec.overrides = *set;
    }
    spec.closed_loop_seeds =
        l.has("seeds") ? read_seeds(l.value("seeds"), join_path(path, "seeds")) : spec.seeds;
    l.finish();
    const problems::Scenario s = closed_loop_scenario(spec);
    // The thresholds default to the scenario's own trigger thresholds (the paper's eps_O, eps_p).
    if (s.trigger.contains("eps_o")) spec.centroid_threshold_m = s.trigger.at("eps_o");
    if (s.trigger.contains("eps_p")) spec.pairwise_threshold_m = s.trigger.at("eps_p");
  }
  if (spec.problems_dir.empty() && spec.scenario.empty()) {
    throw InputError(file, "expected \"problems\" and/or \"closed_loop\": nothing to measure");
  }
  spec.gap_tolerance = r.number_or("gap_tolerance", spec.gap_tolerance);
  if (spec.gap_tolerance <= 0.0) {
    throw InputError(join_path(file, "gap_tolerance"), "expected a relative gap > 0");
  }
  if (const json* t = r.optional("thresholds")) {
    JsonObjectReader th(*t, join_path(file, "thresholds"));
    spec.centroid_threshold_m = th.number_or("centroid_m", spec.centroid_threshold_m);
    spec.pairwise_threshold_m = th.number_or("pairwise_m", spec.pairwise_threshold_m);
    th.finish();
  }
  r.finish();
  // The digest covers what a cell's measurement depends on (problems, grid, seeds, closed loop),
  // not the name, description, tolerance or thresholds: changing how the compromise is chosen
  // keeps the measured cells.
  spec.canonical = json::object();
  for (const char* key : {"problems", "grid", "seeds", "closed_loop"}) {
    if (document.contains(key)) spec.canonical[key] = document.at(key);
  }
  spec.digest = digest_of(spec.canonical.dump());
  return spec;
}

json measure_cell(const SweepSpec& spec, const PsoCell& cell) {
  const auto start = std::chrono::steady_clock::now();
  json line = {{"schema", kSchema},
               {"spec", spec_block(spec)},
               {"cell", cell.index},
               {"settings", cell.settings_json()},
               {"evaluations_per_solve", cell.evaluations_per_solve()}};
  line["library"] = library_part(spec, cell);
  line["closed_loop"] = closed_loop_part(spec, cell);
  line["wall_seconds"] =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return line;
}

std::vector<json> read_finished_cells(const std::string& path, const SweepSpec& spec, bool repair) {
  std::vector<json> lines;
  if (!std::filesystem::exists(path)) return lines;
  std::int64_t torn_at = -1;
  const std::vector<std::string> text = split_lines(path, torn_at);
  std::set<int> seen;
  for (std::size_t k = 0; k < text.size(); ++k) {
    const std::string where = path + ":" + std::to_string(k + 1);
    json line;
    try {
      line = json::parse(text[k]);
    } catch (const json::parse_error&) {
      throw InputError(where, "not a JSON line; is this file a sweep output?");
    }
    if (!line.is_object() || line.value("schema", "") != kSchema || !line.contains("spec")) {
      throw InputError(where, "not an etdmpc.sweep/1 cell line");
    }
    if (line.at("spec").at("digest") != spec.digest) {
      throw InputError(where, "written by a different spec (digest " +
                                  line.at("spec").at("digest").get<std::string>() + ", this spec " +
                                  spec.digest + "); use another --out or the original spec");
    }
    if (!seen.insert(cell_of(line)).second) {
      throw InputError(where, "cell " + std::to_string(cell_of(line)) + " appears twice");
    }
    lines.push_back(std::move(line));
  }
  if (torn_at >= 0 && repair)
    std::filesystem::resize_file(path, static_cast<std::uintmax_t>(torn_at));
  return lines;
}

std::vector<json> run_sweep(const SweepSpec& spec, const std::string& path,
                            const SweepOptions& options) {
  if (const auto parent = std::filesystem::path(path).parent_path(); !parent.empty()) {
    std::filesystem::create_directories(parent);
  }
  std::vector<json> lines = read_finished_cells(path, spec, true);
  std::set<int> done;
  for (const json& l : lines) done.insert(cell_of(l));
  std::vector<const PsoCell*> todo;
  int in_shard = 0, skipped = 0;
  for (const PsoCell& c : spec.cells) {
    if (!options.shard.contains(c.index)) continue;
    ++in_shard;
    if (done.count(c.index)) {
      ++skipped;
    } else {
      todo.push_back(&c);
    }
  }
  if (options.stop_after > 0 && static_cast<int>(todo.size()) > options.stop_after) {
    todo.resize(static_cast<std::size_t>(options.stop_after));
  }
  double work_total = 0.0, work_done = 0.0;
  for (const PsoCell* c : todo) work_total += static_cast<double>(c->evaluations_per_solve());
  std::mutex mutex;
  std::atomic<std::size_t> next{0};
  int finished = skipped;
  std::exception_ptr failure;
  auto worker = [&] {
    while (true) {
      const std::size_t k = next.fetch_add(1);
      if (k >= todo.size()) return;
      try {
        json line = measure_cell(spec, *todo[k]);
        const std::lock_guard lock(mutex);
        append_line(path, line.dump());
        lines.push_back(std::move(line));
        ++finished;
        work_done += static_cast<double>(todo[k]->evaluations_per_solve());
        if (options.progress) options.progress(finished, in_shard, work_done / work_total);
      } catch (...) {
        const std::lock_guard lock(mutex);
        if (!failure) failure = std::current_exception();
        next = todo.size();
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < options.threads; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
  return lines;
}

json sweep_summary(const SweepSpec& spec, const std::vector<json>& lines) {
  return summary_of(spec_block(spec), lines);
}

json sweep_summary_from_lines(const std::vector<json>& lines) {
  if (lines.empty()) throw InputError("merge", "no cells to summarise");
  return summary_of(lines.front().at("spec"), lines);
}

std::vector<json> merge_sweep_files(const std::vector<std::string>& files) {
  std::vector<json> merged;
  std::map<int, std::string> origin;
  std::string digest, first_file;
  for (const std::string& file : files) {
    if (!std::filesystem::exists(file)) throw InputError(file, "no such file");
    std::int64_t torn_at = -1;
    const std::vector<std::string> text = split_lines(file, torn_at);
    if (torn_at >= 0) {
      throw InputError(file,
                       "ends in a torn line (a run was killed while writing); rerun that "
                       "shard's sweep command to repair and finish it");
    }
    for (std::size_t k = 0; k < text.size(); ++k) {
      const std::string where = file + ":" + std::to_string(k + 1);
      json line;
      try {
        line = json::parse(text[k]);
      } catch (const json::parse_error&) {
        throw InputError(where, "not a JSON line");
      }
      if (!line.is_object() || line.value("schema", "") != kSchema || !line.contains("spec")) {
        throw InputError(where, "not an etdmpc.sweep/1 cell line");
      }
      const std::string d = line.at("spec").at("digest");
      if (digest.empty()) {
        digest = d;
        first_file = file;
      } else if (d != digest) {
        throw InputError(where, "from a different spec (digest " + d + ") than " + first_file +
                                    " (digest " + digest + "); shards of one study only");
      }
      const int cell = cell_of(line);
      if (const auto it = origin.find(cell); it != origin.end()) {
        throw InputError(where, "cell " + std::to_string(cell) + " is also in " + it->second +
                                    "; shards must not overlap");
      }
      origin[cell] = where;
      merged.push_back(std::move(line));
    }
  }
  std::sort(merged.begin(), merged.end(),
            [](const json& a, const json& b) { return cell_of(a) < cell_of(b); });
  return merged;
}

std::string format_sweep_summary(const json& summary) {
  std::ostringstream out;
  std::map<int, const json*> by_cell;
  for (const json& c : summary.at("cells")) by_cell[cell_of(c)] = &c;
  auto describe = [&](const json& id) {
    if (id.is_null()) return std::string("none");
    const json& s = by_cell.at(id.get<int>())->at("settings");
    std::ostringstream d;
    d << "M = " << s.at("particles").get<int>() << ", NIT = " << s.at("iterations").get<int>()
      << ", w = " << s.at("inertia").get<double>() << ", c1 = " << s.at("cognitive").get<double>()
      << ", c2 = " << s.at("social").get<double>() << " (cell " << id.get<int>() << ")";
    return d.str();
  };
  const json& th = summary.at("thresholds");
  out << "Quality/time Pareto front (library: median gap to the best known cost, median solve "
         "time; closed loop: medians over seeds, errors after 40 s):\n\n"
      << "| M | NIT | evaluations | median gap | median solve ms | solves | centroid err m | "
         "pairwise err m | loop solver s |\n|---|---|---|---|---|---|---|---|---|\n";
  for (const json& id : summary.at("pareto_front")) {
    const json& c = *by_cell.at(id.get<int>());
    const json& lib = c.at("library");
    const json& loop = c.at("closed_loop");
    out << "| " << c.at("settings").at("particles").get<int>() << " | "
        << c.at("settings").at("iterations").get<int>() << " | "
        << c.at("evaluations_per_solve").get<std::int64_t>() << " | " << std::scientific
        << std::setprecision(2) << lib.at("median_gap").get<double>() << " | " << std::fixed
        << std::setprecision(2) << 1e3 * lib.at("median_seconds").get<double>() << " | ";
    if (loop.is_null()) {
      out << "- | - | - | - |\n";
    } else {
      out << std::setprecision(0) << loop.at("median_solves").get<double>() << " | "
          << std::setprecision(1) << loop.at("median_centroid_error_m").get<double>() << " | "
          << loop.at("median_pairwise_error_m").get<double>() << " | " << std::setprecision(2)
          << loop.at("median_solver_seconds").get<double>() << " |\n";
    }
  }
  out << std::defaultfloat << "\nCompromise (fewest evaluations with median gap <= "
      << summary.at("gap_tolerance").get<double>() << " and closed-loop errors within "
      << th.at("centroid_m").get<double>() << " m / " << th.at("pairwise_m").get<double>()
      << " m): " << describe(summary.at("compromise")) << "\n";
  if (summary.at("compromise").is_null()) {
    // Say how close the closed loop came, so a reader sees whether thresholds or gap decided.
    const json* closest = nullptr;
    double closest_ratio = std::numeric_limits<double>::infinity();
    for (const json& c : summary.at("cells")) {
      const json& loop = c.at("closed_loop");
      if (loop.is_null()) continue;
      const double ratio = std::max(
          loop.at("median_centroid_error_m").get<double>() / th.at("centroid_m").get<double>(),
          loop.at("median_pairwise_error_m").get<double>() / th.at("pairwise_m").get<double>());
      if (ratio < closest_ratio) {
        closest_ratio = ratio;
        closest = &c;
      }
    }
    if (closest != nullptr) {
      out << std::setprecision(3)
          << "  No cell keeps the closed-loop errors within the thresholds; the closest is "
          << describe(closest->at("cell")) << ": centroid "
          << closest->at("closed_loop").at("median_centroid_error_m").get<double>()
          << " m, pairwise "
          << closest->at("closed_loop").at("median_pairwise_error_m").get<double>() << " m.\n";
    }
  }
  out << "By the library gap alone: " << describe(summary.at("compromise_library_only")) << "\n";
  if (!summary.at("missing_cells").empty()) {
    out << "Incomplete: " << summary.at("missing_cells").size() << " cells missing "
        << summary.at("missing_cells").dump() << "\n";
  }
  return out.str();
}

}  // namespace etdmpc::bench
