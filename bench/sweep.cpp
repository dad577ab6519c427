#include "bench/sweep.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include "bench/statistics.hpp"
#include "bench/study_spec.hpp"
#include "common/did_you_mean.hpp"
#include "common/json_reader.hpp"
#include "mpc/run_result.hpp"
#include "problems/fhocp_file.hpp"
#include "problems/fhocp_point.hpp"
#include "solvers/pso/pso_solver.hpp"
#include "solvers/random.hpp"

namespace etdmpc::bench {
namespace {

using nlohmann::json;

/// No sweep measures more cells than this (each one solves every problem and seed).
constexpr int kMaxCells = 100000;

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

json library_part(const SweepSpec& spec, const PsoCell& cell) {
  if (spec.problems_dir.empty()) return nullptr;
  solvers::PsoSettings settings;
  settings.particles = cell.particles;
  settings.iterations = cell.iterations;
  settings.inertia = cell.inertia;
  settings.cognitive = cell.cognitive;
  settings.social = cell.social;
  solvers::PsoSolver solver(settings);
  std::vector<double> gaps, normalised_gaps, seconds;
  const auto files = problems::fhocp_files_in(spec.problems_dir);
  int below_best_known = 0, without_normalised_gap = 0;
  for (std::size_t p = 0; p < files.size(); ++p) {
    const problems::FhocpFile f = problems::read_fhocp_file(files[p]);
    const problems::LocalFhocp problem(f.data);
    const double best = f.best_known.cost;
    const double start_cost = problem.cost(f.start);
    const bool has_normalised_gap = problems::normalised_gap(best, best, start_cost).has_value();
    without_normalised_gap += !has_normalised_gap;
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
      // The relative gap stands in where the start leaves nothing to improve.
      normalised_gaps.push_back(
          !usable ? gap : problems::normalised_gap(r.cost, best, start_cost).value_or(gap));
      seconds.push_back(r.seconds);
    }
  }
  return {{"problems", files.size()},
          {"seeds", spec.seeds.size()},
          {"median_gap", number_or_null(median(gaps))},
          {"p90_gap", number_or_null(percentile(gaps, 90))},
          {"max_gap", number_or_null(*std::max_element(gaps.begin(), gaps.end()))},
          {"runs_below_best_known", below_best_known},
          {"median_normalised_gap", number_or_null(median(normalised_gaps))},
          {"p90_normalised_gap", number_or_null(percentile(normalised_gaps, 90))},
          {"problems_without_normalised_gap", without_normalised_gap},
          {"median_seconds", median(seconds)},
          {"p95_seconds", percentile(seconds, 95)}};
}

/// The one-object form's part ("closed_loop", as it always was) or the named loops' parts.
void closed_loop_parts(const SweepSpec& spec, const PsoCell& cell, json& line) {
  const SweepLoops& loops = spec.closed_loops;
  if (!loops.named) {
    line["closed_loop"] = loops.loops.empty()
                              ? json(nullptr)
                              : measure_loop(loops.loops[0], cell.settings_json(), false);
    return;
  }
  line["closed_loop"] = nullptr;
  line["closed_loops"] = json::array();
  std::map<std::string, json> flown;  // loops that fly the same flights fly them once
  for (const SweepLoop& loop : loops.loops) {
    const std::string key = flight_key(loop);
    auto it = flown.find(key);
    if (it == flown.end()) {
      it = flown.emplace(key, measure_loop(loop, cell.settings_json(), true)).first;
    }
    json part = it->second;
    part["name"] = loop.name;
    part["scenario"] = loop_scenario(loop).name;
    line["closed_loops"].push_back(part);
  }
}

/// What changed between the spec whose parts are `theirs` (a line's) and `ours`: "grid,
/// closed_loop (loop 'x' added)"; "" if the parts agree (or a line carries none).
std::string changed_parts(const json& theirs, const json& ours) {
  std::vector<std::string> changed;
  std::set<std::string> keys;
  for (const json* parts : {&theirs, &ours}) {
    for (const auto& [key, value] : parts->items()) keys.insert(key);
  }
  for (const std::string& key : keys) {
    if (key == "loops" || theirs.value(key, json()) == ours.value(key, json())) continue;
    std::string what = key == "library_gaps" ? "the gaps a library cell holds" : key;
    if (key == "closed_loop" && theirs.contains("loops") && theirs.at("loops").is_object() &&
        ours.contains("loops")) {
      std::vector<std::string> loops;
      for (const auto& [name, digest] : ours.at("loops").items()) {
        const json theirs_digest = theirs.at("loops").value(name, json());
        if (theirs_digest.is_null())
          loops.push_back("'" + name + "' added");
        else if (theirs_digest != digest)
          loops.push_back("'" + name + "' changed");
      }
      for (const auto& [name, digest] : theirs.at("loops").items()) {
        if (!ours.at("loops").contains(name)) loops.push_back("'" + name + "' removed");
      }
      if (loops.empty()) loops.push_back("the loops' order");
      what += " (" + name_list(loops) + ")";
    }
    changed.push_back(what);
  }
  return name_list(changed);
}

}  // namespace

json PsoCell::settings_json() const {
  return {{"backend", "pso"},   {"particles", particles}, {"iterations", iterations},
          {"inertia", inertia}, {"cognitive", cognitive}, {"social", social}};
}

SweepSpec read_sweep_spec(const std::string& file) {
  const json document = read_json_file(file);
  const std::filesystem::path base = std::filesystem::path(file).parent_path();
  JsonObjectReader r(document, file);
  SweepSpec spec;
  const StudyHeader header = read_study_header(r, kSweepSchema);
  spec.name = header.name;
  spec.description = header.description;
  if (const json* problems_dir = r.optional("problems")) {
    spec.problems_dir =
        resolve_path(base, expect_string(*problems_dir, join_path(file, "problems")));
    // Every library file read now, so a bad one fails before anything is printed or measured.
    read_spec_path(join_path(file, "problems"), spec.problems_dir, [&] {
      for (const std::string& f : problems::fhocp_files_in(spec.problems_dir)) {
        problems::read_fhocp_file(f);
      }
    });
  }
  {
    JsonObjectReader grid(r.value("grid"), join_path(file, "grid"));
    const auto particles = read_axis<int>(grid, "particles", {40}, 1);
    const auto iterations = read_axis<int>(grid, "iterations", {100}, 1);
    const auto inertia = read_axis<double>(grid, "inertia", {0.7298}, -10.0);
    const auto cognitive = read_axis<double>(grid, "cognitive", {1.49618}, 0.0);
    const auto social = read_axis<double>(grid, "social", {1.49618}, 0.0);
    grid.finish();
    // The product is refused before it is built: five lists of 150 values (a 3 KB spec) made
    // 7.6e10 cells, and reading the spec ran out of memory.
    double count = 1.0;
    for (std::size_t n :
         {particles.size(), iterations.size(), inertia.size(), cognitive.size(), social.size()}) {
      count *= static_cast<double>(n);
    }
    if (count > kMaxCells) {
      std::ostringstream m;
      m << "the grid has " << count << " cells; expected at most " << kMaxCells;
      throw InputError(join_path(file, "grid"), m.str());
    }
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
    spec.closed_loops = read_sweep_loops(*loop, join_path(file, "closed_loop"), base, spec.seeds);
  }
  if (spec.problems_dir.empty() && spec.closed_loops.loops.empty()) {
    throw InputError(file, "expected \"problems\" and/or \"closed_loop\": nothing to measure");
  }
  spec.normalised_gap = read_normalised_gap(r, file);
  spec.gap_tolerance = r.number_or("gap_tolerance", spec.gap_tolerance);
  if (spec.gap_tolerance <= 0.0) {
    throw InputError(join_path(file, "gap_tolerance"), "expected a gap > 0");
  }
  if (const json* t = r.optional("thresholds")) {
    if (spec.closed_loops.named) {
      throw InputError(join_path(file, "thresholds"),
                       "named loops carry their own: move it into each closed_loop[k].thresholds");
    }
    // The one-object form's loop: judged by the spec's thresholds, defaulting to its trigger's.
    SweepLoop fallback;
    SweepLoop& loop = spec.closed_loops.loops.empty() ? fallback : spec.closed_loops.loops[0];
    JsonObjectReader th(*t, join_path(file, "thresholds"));
    loop.centroid_threshold_m = th.number_or("centroid_m", loop.centroid_threshold_m);
    loop.pairwise_threshold_m = th.number_or("pairwise_m", loop.pairwise_threshold_m);
    th.finish();
  }
  r.finish();
  // The digest covers what a cell's measurement depends on (problems, grid, seeds, closed loop),
  // not the name, description, tolerance or thresholds: changing how the compromise is chosen
  // keeps the measured cells.
  spec.canonical = json::object();
  for (const char* key : {"problems", "grid", "seeds"}) {
    if (document.contains(key)) spec.canonical[key] = document.at(key);
  }
  // A named loop's thresholds are left out as the top-level ones are (the one-object form's
  // canonical is the field as given, so its digest, and its cells files, stay what they were).
  if (!spec.closed_loops.loops.empty()) spec.canonical["closed_loop"] = spec.closed_loops.canonical;
  // What a library cell holds: cells measured before the normalised gap lack it, so they are
  // another spec's.
  if (!spec.problems_dir.empty()) spec.canonical["library_gaps"] = "relative, normalised";
  spec.digest = spec_digest(spec.canonical);
  spec.part_digests = json::object();
  for (const auto& [key, value] : spec.canonical.items()) {
    spec.part_digests[key] = spec_digest(value);
  }
  if (spec.closed_loops.named) {
    json& loops = spec.part_digests["loops"] = json::object();
    for (std::size_t k = 0; k < spec.closed_loops.loops.size(); ++k) {
      loops[spec.closed_loops.loops[k].name] = spec_digest(spec.closed_loops.canonical[k]);
    }
  }
  return spec;
}

json sweep_spec_block(const SweepSpec& spec) {
  json block = {{"name", spec.name},
                {"digest", spec.digest},
                {"cells", spec.cells.size()},
                {"gap", spec.normalised_gap ? "normalised" : "relative"},
                {"gap_tolerance", spec.gap_tolerance},
                {"parts", spec.part_digests}};
  const SweepLoops& loops = spec.closed_loops;
  if (loops.named) {
    block["thresholds"] = nullptr;
    block["loops"] = loops_block(loops);
  } else {
    const SweepLoop loop = loops.loops.empty() ? SweepLoop{} : loops.loops[0];
    block["thresholds"] = {{"centroid_m", loop.centroid_threshold_m},
                           {"pairwise_m", loop.pairwise_threshold_m}};
  }
  return block;
}

json measure_cell(const SweepSpec& spec, const PsoCell& cell) {
  const auto start = std::chrono::steady_clock::now();
  json line = {{"schema", kSweepSchema},
               {"spec", sweep_spec_block(spec)},
               {"cell", cell.index},
               {"settings", cell.settings_json()},
               {"evaluations_per_solve", cell.evaluations_per_solve()}};
  line["library"] = library_part(spec, cell);
  closed_loop_parts(spec, cell, line);
  line["wall_seconds"] =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return line;
}

const json& sweep_line_shape() {
  static const json shape = {
      {"spec",
       {{"name", "string"},
        {"cells", "integer"},
        {"gap", "string"},
        {"gap_tolerance", "number"},
        {"thresholds", {{"?", true}, {"centroid_m", "number"}, {"pairwise_m", "number"}}}}},
      {"settings",
       {{"particles", "integer"},
        {"iterations", "integer"},
        {"inertia", "number"},
        {"cognitive", "number"},
        {"social", "number"}}},
      {"evaluations_per_solve", "integer"},
      {"library",
       {{"?", true},
        {"median_gap", "number?"},
        {"median_normalised_gap", "number?"},
        {"median_seconds", "number"}}},
      {"closed_loop",
       {{"?", true},
        {"median_solves", "number"},
        {"median_centroid_error_m", "number"},
        {"median_pairwise_error_m", "number"},
        {"median_solver_seconds", "number"}}}};
  return shape;
}

namespace {

/// What a line of another spec changed, for the store's refusal.
std::string what_changed(const json& line, const SweepSpec& spec) {
  const json& block = line.at("spec");
  if (const auto parts = block.find("parts"); parts != block.end() && parts->is_object()) {
    const std::string changed = changed_parts(*parts, spec.part_digests);
    return changed.empty() ? std::string() : "changed: " + changed;
  }
  if (spec.closed_loops.named && line.contains("closed_loop") && line["closed_loop"].is_object()) {
    return "its cells hold the one closed loop of a one-object \"closed_loop\", this spec lists " +
           std::to_string(spec.closed_loops.loops.size()) + " named loops";
  }
  return "the line predates the part digests, so what changed is not recorded";
}

/// The named loops' fields, which the line shape cannot express (a list of objects): the spec
/// block's "loops" and the line's "closed_loops", one per loop, in the same order.
void check_named_loops(const json& line, const std::string& where) {
  const json& block = line.at("spec");
  const auto loops = block.find("loops");
  if (loops == block.end()) {
    check_line_shape(block, {{"thresholds", {{"centroid_m", "number"}, {"pairwise_m", "number"}}}},
                     where + " (spec)");
    return;
  }
  const auto refuse = [&](const std::string& what) {
    throw InputError(where, what +
                                "; this line was not written by this version of etdmpc, or "
                                "was edited: remove it and rerun to measure that cell again");
  };
  const auto parts = line.find("closed_loops");
  if (!loops->is_array() || parts == line.end() || !parts->is_array() ||
      parts->size() != loops->size() || loops->empty()) {
    refuse("field spec.loops or closed_loops is not a list of one entry per loop");
  }
  static const json loop_block_shape = {
      {"name", "string"},
      {"label", "string"},
      {"thresholds", {{"centroid_m", "number"}, {"pairwise_m", "number"}}}};
  for (std::size_t k = 0; k < loops->size(); ++k) {
    check_line_shape((*loops)[k], loop_block_shape,
                     where + " (spec.loops[" + std::to_string(k) + "])");
    check_line_shape((*parts)[k], named_loop_shape(),
                     where + " (closed_loops[" + std::to_string(k) + "])");
    if ((*parts)[k].at("name") != (*loops)[k].at("name")) {
      refuse("closed_loops[" + std::to_string(k) + "] is not the loop spec.loops names there");
    }
  }
}

CellStore sweep_store(const std::string& path, const SweepSpec& spec) {
  CellStore store(path, kSweepSchema, spec.digest, static_cast<int>(spec.cells.size()),
                  sweep_line_shape());
  store.explain_other_specs([&spec](const json& line) { return what_changed(line, spec); });
  return store;
}

/// The store's lines, each checked for its named loops too (file order: line k is k + 1).
std::vector<json> read_checked(const CellStore& store, bool repair) {
  std::vector<json> lines = store.read(repair);
  for (std::size_t k = 0; k < lines.size(); ++k) {
    check_named_loops(lines[k], store.path() + ":" + std::to_string(k + 1));
  }
  return lines;
}

}  // namespace

std::vector<json> read_finished_cells(const std::string& path, const SweepSpec& spec, bool repair) {
  return read_checked(sweep_store(path, spec), repair);
}

std::vector<json> merge_sweep_files(const std::vector<std::string>& files) {
  std::vector<json> lines = merge_cell_files(files, kSweepSchema, sweep_line_shape());
  // The summary lists the missing cells of 0 .. spec.cells - 1: a grid's size, never more.
  for (const json& line : lines) {
    check_named_loops(line, "merge: cell " + std::to_string(cell_index(line)));
    if (const auto cells = line.at("spec").at("cells").get<std::int64_t>();
        cells < 1 || cells > kMaxCells) {
      throw InputError("merge", "cell " + std::to_string(cell_index(line)) +
                                    " says its sweep has " + std::to_string(cells) +
                                    " cells; a sweep has 1 to " + std::to_string(kMaxCells));
    }
  }
  return lines;
}

std::vector<json> run_sweep(const SweepSpec& spec, const std::string& path,
                            const SweepOptions& options) {
  const CellStore store = sweep_store(path, spec);
  const auto measure = [&](int cell) {
    return measure_cell(spec, spec.cells[static_cast<std::size_t>(cell)]);
  };
  const mpi::World* world = options.ranks.world;
  if (serve_cells(world, store, options.threads, measure)) return {};
  // A torn last line is cut off first.
  std::vector<json> lines = read_or_dismiss(world, [&] { return read_checked(store, true); });
  std::set<int> done;
  for (const json& l : lines) done.insert(cell_index(l));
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
  if (options.starting) options.starting(skipped, static_cast<int>(todo.size()), in_shard);
  // A cell's time is proportional to its evaluations per solve (M * NIT).
  const auto cost = [&](int cell) {
    return static_cast<double>(spec.cells[static_cast<std::size_t>(cell)].evaluations_per_solve());
  };
  double work_total = 0.0, work_done = 0.0;
  for (const PsoCell* c : todo) work_total += cost(c->index);
  std::vector<int> cells;
  for (const PsoCell* c : todo) cells.push_back(c->index);
  int finished = skipped;
  const auto keep = [&](int cell, const json& line) {
    lines.push_back(line);
    ++finished;
    work_done += cost(cell);
    if (options.progress) options.progress(finished, in_shard, work_done / work_total);
  };
  if (world == nullptr) {
    measure_cells(store, cells, options.threads, measure, keep);
    return lines;
  }
  const std::vector<RankShare> shares =
      measure_cells_mpi(*world, store, cells, cost, options.threads, measure, keep);
  if (options.ranks.done) options.ranks.done(shares);
  return lines;
}

}  // namespace etdmpc::bench
