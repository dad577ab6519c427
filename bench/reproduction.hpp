#pragma once
// `etdmpc reproduce`: every variant of the paper's Tables 3-5 plus the time-triggered and
// centralised baselines, flown and tabulated beside the paper's printed numbers
// (data/reference/paper-tables.json, which says which runs make up each table).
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
  mpc::RunSummary summary;  ///< of the flight; its whole record is in record_file
  int agents = 0;
  std::string record_file;
};

struct ReproductionOptions {
  std::string scenarios_dir = "data/scenarios";
  std::string reference_file = "data/reference/paper-tables.json";
  std::string out_dir = "results/reproduce";
  int threads = 2;                                   ///< runs flown in parallel
  std::function<void(const std::string&)> progress;  ///< one line per finished run
};

/// Flies every run the reference file lists and writes each record to out_dir.
std::vector<ReproductionRun> reproduce_paper(const ReproductionOptions& options,
                                             const nlohmann::json& reference);

/// The tables as text: ours beside the paper's, "ours (paper)".
std::string format_tables(const std::vector<ReproductionRun>& runs,
                          const nlohmann::json& reference);

/// The summary JSON: per table and column, our solves (per condition for Table 5), errors and
/// clearances, and the paper's numbers beside them.
nlohmann::json reproduction_summary(const std::vector<ReproductionRun>& runs,
                                    const nlohmann::json& reference);

}  // namespace etdmpc::bench
