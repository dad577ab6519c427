#pragma once
// `etdmpc reproduce`: every variant of the paper's Tables 3-5 plus the time-triggered and
// centralised baselines, flown and tabulated beside the paper's printed numbers
// (data/reference/paper-tables.json, which says which runs make up each table).
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mpc/run_summary.hpp"

namespace etdmpc::bench {

struct ReproductionRun {
  std::string table;        ///< e.g. "table3"
  std::string label;        ///< the column, e.g. "eO=20 ep=30"
  std::string scenario;     ///< scenario file
  std::string variant;      ///< "" for the scenario's default
  mpc::RunSummary summary;  ///< of the first seed's flight; its whole record is in record_file
  int agents = 0;
  std::string record_file;
  /// One per seed flown (ReproductionOptions::seeds, or the scenario's own seed), in order.
  std::vector<std::uint64_t> seeds;
  std::vector<mpc::RunSummary> summaries;
  std::vector<std::string> record_files;
};

struct ReproductionOptions {
  std::string scenarios_dir = "data/scenarios";
  std::string reference_file = "data/reference/paper-tables.json";
  std::string out_dir = "results/reproduce";
  /// Every run flown once per seed; empty: once, with the scenario's own seed. With several seeds
  /// the tables show the median and the range over them.
  std::vector<std::uint64_t> seeds;
  int threads = 2;                                   ///< runs flown in parallel
  std::function<void(const std::string&)> progress;  ///< one line per finished run
};

/// Flies every run the reference file lists and writes each record to out_dir.
std::vector<ReproductionRun> reproduce_paper(const ReproductionOptions& options,
                                             const nlohmann::json& reference);

/// The tables as text: ours beside the paper's, "ours (paper)"; over several seeds each of our
/// numbers is "median [min-max]".
std::string format_tables(const std::vector<ReproductionRun>& runs,
                          const nlohmann::json& reference);

/// The summary JSON: per table and column, our solves (per condition for Table 5), errors and
/// clearances, and the paper's numbers beside them; over several seeds also every seed's summary
/// and the spread (median, min, max) of the solves and errors.
nlohmann::json reproduction_summary(const std::vector<ReproductionRun>& runs,
                                    const nlohmann::json& reference);

}  // namespace etdmpc::bench
