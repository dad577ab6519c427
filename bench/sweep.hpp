#pragma once
// `etdmpc sweep SPEC`: the PSO parameter compromise study. The paper says only that "large
// population size and iteration number lead to satisfying optimal results but increase the
// convergence time; a compromise is chosen"; this measures it. A grid over M (particles) x NIT
// (iterations) x w x c1 x c2 (data/studies/pso-compromise.json), each cell measured
//   (a) on the FHOCP library (data/fhocp/): median gaps to the best known cost (relative, and
//       normalised by the warm start's improvable cost) and median solve time over every
//       problem and seed;
//   (b) in closed loop on one or more named loops (bench/sweep_loop.hpp: Examples 1 and 2 under
//       the paper's trigger, a predictive capped one and time-triggered): solves, formation
//       errors after 40 s and solver seconds, medians (and the worst) over seeds.
// Output is JSON Lines, one line per finished cell, kept in a CellStore (bench/cell_store.hpp):
// rerunning the same command skips the cells already in the file (a run killed at any moment
// loses at most the cell in progress; a torn last line is cut off), and never writes a cell
// twice. `--shard i/K` runs the cells with index % K == i; `etdmpc merge` joins shard files,
// refusing mismatched specs and overlapping cells. The summary (bench/sweep_summary.hpp) names
// the compromise and the quality/time Pareto front. Format: docs/sweep-format.md.
//
// Here: the spec and its grid, the measurement of one cell, and the run over a shard's cells.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench/cell_store.hpp"
#include "bench/mpi_cells.hpp"
#include "bench/sweep_loop.hpp"

namespace etdmpc::bench {

struct PsoCell {
  int index = 0;
  int particles = 40;
  int iterations = 100;
  double inertia = 0.7298;
  double cognitive = 1.49618;
  double social = 1.49618;
  std::int64_t evaluations_per_solve() const {
    return static_cast<std::int64_t>(particles) * iterations;
  }
  nlohmann::json settings_json() const;
};

struct SweepSpec {
  std::string name;
  std::string description;
  std::string problems_dir;    ///< resolved against the spec's folder; "" = no library part
  std::vector<PsoCell> cells;  ///< the grid in a fixed order (particles outermost)
  std::vector<std::uint64_t> seeds;
  SweepLoops closed_loops;  ///< no loops = no closed-loop part
  /// What gap_tolerance bounds: the median normalised gap (f - f_best) / (f_start - f_best)
  /// (spec "gap": "normalised", the default), or the median relative gap ("relative").
  bool normalised_gap = true;
  double gap_tolerance = 1e-3;
  std::string digest;  ///< of the spec's canonical JSON: every line carries it
  nlohmann::json canonical;
  /// The digest of each part of `canonical` (and of each named loop): a line carries them, so a
  /// cells file of another spec is refused naming what changed.
  nlohmann::json part_digests;
};

/// The schema of the cells file's lines.
inline constexpr const char* kSweepSchema = "etdmpc.sweep/1";

SweepSpec read_sweep_spec(const std::string& file);

/// The "spec" block every line carries: name, digest, number of cells, the compromise's
/// gap_tolerance and thresholds (one loop's; null for named loops, whose names, labels and
/// thresholds are in "loops"), and the part digests (the summary of merged shards reads them
/// from there).
nlohmann::json sweep_spec_block(const SweepSpec& spec);

struct SweepOptions {
  Shard shard;
  int threads = 1;     ///< cells measured at once (each cell single-threaded)
  int stop_after = 0;  ///< > 0: stop after finishing this many cells (time-limited job slots)
  /// With a world: the ranks measure the cells (bench/mpi_cells.hpp); on a rank other than 0,
  /// run_sweep reads and writes nothing and returns no lines.
  Ranks ranks;
  /// Called after each finished cell with (cells done, cells of this shard, the fraction of this
  /// run's work done): the command prints the progress line. Work is counted in evaluations per
  /// solve (M * NIT), which is what a cell's time is proportional to, so the estimate of the time
  /// remaining does not assume that the large cells at the end cost what the small ones did.
  std::function<void(int, int, double)> progress;
  /// Called once before the first cell is measured, with (cells of this shard already in the
  /// file, cells this run will measure, cells of this shard): the command's resume notice.
  std::function<void(int done, int todo, int total)> starting;
};

/// The fields of a cells line that the summary reads, with their types (measure_cell writes them;
/// bench::check_line_shape): lines without them are refused when read back or merged.
const nlohmann::json& sweep_line_shape();

/// The cells already in `path` (an existing JSONL file of the same spec): their lines. A torn
/// last line (a run killed mid-write) is cut off the file when `repair` is set. Throws InputError
/// when a line comes from another spec.
std::vector<nlohmann::json> read_finished_cells(const std::string& path, const SweepSpec& spec,
                                                bool repair);

/// Runs the shard's unfinished cells, appending one line per cell to `path`.
/// Returns every line of `path` (finished before and now).
std::vector<nlohmann::json> run_sweep(const SweepSpec& spec, const std::string& path,
                                      const SweepOptions& options);

/// Measures one cell (exposed for tests).
nlohmann::json measure_cell(const SweepSpec& spec, const PsoCell& cell);

/// Joins shard files: every line must carry the same digest, no cell may appear twice.
/// Throws InputError naming the file and line otherwise.
std::vector<nlohmann::json> merge_sweep_files(const std::vector<std::string>& files);

}  // namespace etdmpc::bench
