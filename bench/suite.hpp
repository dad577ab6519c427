#pragma once
// `etdmpc suite SPEC`: the formation suite. Does a controller that works on the paper's three
// examples work on formations nobody tuned it for? A family of scenarios (scenario files, and
// formations generated over N x formation x topology x zones x seed) is flown under each
// configuration (a set of scenario overrides: a centroid term, a weight, a trigger ...) and each
// controller, for each run seed; every flight is one cell. Per cell it records what the run
// summary says (mpc/run_summary.hpp): settle time, steady max and RMS errors, final errors,
// solves and their fraction of a time-triggered flight's, messages, the least zone clearance on
// the plant (sampled at every sub-step), the chattering index, failed solves, escape turns, solver
// seconds. Cells are kept in a resumable, shardable cells file (bench/cell_store.hpp). The summary
// groups them by scenario class (formation, N, zones) and configuration x controller, with the
// targets a sound controller must meet. Format: docs/suite-format.md.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench/cell_store.hpp"
#include "bench/mpi_cells.hpp"

namespace etdmpc::bench {

/// One scenario of the family, as a document ready to fly (before the configuration's overrides).
struct SuiteScenario {
  std::string label;   ///< e.g. "paper-example-1" or "ring-6-ring-z2-s1"
  std::string family;  ///< the class it is summarised in, e.g. "paper" or "ring N=6 zones=2"
  nlohmann::json document;
  nlohmann::json description;  ///< what it is: {"source": ...} or the generator's options
};

struct SuiteConfiguration {
  std::string label;                              ///< e.g. "paper", "slot", "E3/E4/E6 [eps_o=10]"
  nlohmann::json set = nlohmann::json::object();  ///< overrides {"path": value}
  /// For one value of a "vary" entry: the entry's label, and its overrides at this value
  /// ({"trigger.eps_o": 10}), applied after `set`; empty otherwise.
  std::string group;
  nlohmann::json varied = nlohmann::json::object();
  /// The controllers it is flown under; empty: the spec's.
  std::vector<std::string> controllers;
};

struct SuiteCell {
  int index = 0;
  int scenario = 0;       ///< into SuiteSpec::scenarios
  int configuration = 0;  ///< into SuiteSpec::configurations
  std::string controller;
  std::uint64_t seed = 1;
  /// What a flight's time is roughly proportional to, for handing out the largest cells first
  /// (bench/mpi_cells.hpp): agents x instants, x agents again for the centralized controller
  /// (its one problem grows with N). Only the order of the hand-out depends on it.
  double expected_cost = 1.0;
};

struct SuiteSpec {
  std::string file;
  std::string name;
  std::string description;
  std::vector<SuiteScenario> scenarios;
  std::vector<SuiteConfiguration> configurations;
  std::vector<std::string> controllers;  ///< "distributed", "event", "centralized"
  std::vector<std::uint64_t> seeds;      ///< run seeds (each flight's PSO streams)
  double settle_by_s = 45.0;             ///< a run "settles" when its settle time is at most this
  double chattering_limit = 0.05;        ///< a run "chatters" when its index is at least this
  std::vector<SuiteCell> cells;  ///< scenario outermost, then configuration, controller, seed
  std::string digest;
  nlohmann::json canonical;
};

/// Reads and checks a spec: every scenario of the family is generated or read, and flown through
/// closed_loop_options under every configuration and controller, so that nothing can fail for bad
/// input once flying has begun. Throws InputError naming the field.
SuiteSpec read_suite_spec(const std::string& file);

/// The controllers configuration `c` is flown under (its own, or the spec's).
const std::vector<std::string>& controllers_of(const SuiteSpec& spec, const SuiteConfiguration& c);

/// One cell's line (schema etdmpc.suite/1): the run summary's readings of one flight. With
/// `records_dir`, the flight's full record (etdmpc.run/2) is also written there, as
/// suite_record_file(records_dir, line) (bench/study_report.hpp); the line is the same either way.
nlohmann::json measure_suite_cell(const SuiteSpec& spec, const SuiteCell& cell,
                                  const std::string& records_dir = "");

struct SuiteOptions {
  Shard shard;
  int threads = 1;     ///< cells flown at once
  int stop_after = 0;  ///< > 0: stop after this many cells
  std::string records;  ///< "" or a folder: each cell flown now keeps its full record there
  /// With a world: the ranks fly the cells (bench/mpi_cells.hpp); on a rank other than 0,
  /// run_suite reads and writes nothing and returns no lines.
  Ranks ranks;
  std::function<void(int done, int total)> progress;
  /// Called once before the first cell is flown, with (cells of this shard already in the file,
  /// cells this run will fly, cells of this shard): the command's resume notice.
  std::function<void(int done, int todo, int total)> starting;
};

/// Flies the shard's unfinished cells, appending to `path`; returns every line of `path`.
std::vector<nlohmann::json> run_suite(const SuiteSpec& spec, const std::string& path,
                                      const SuiteOptions& options);

/// The summary (schema etdmpc.suite-summary/1): per scenario family and configuration x
/// controller, and overall per configuration x controller, the share of runs that settle by
/// settle_by_s and stay within their thresholds in the steady window, the median settle time,
/// the median steady errors, the largest chattering index, runs that entered a zone, the median
/// solve fraction, failed solves; and the cells missing.
nlohmann::json suite_summary(const SuiteSpec& spec, const std::vector<nlohmann::json>& lines);

/// The summary as markdown tables.
std::string format_suite_summary(const nlohmann::json& summary);

}  // namespace etdmpc::bench
