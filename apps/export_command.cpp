// etdmpc export FILE --csv OUT.csv: a run record, a cells file or a comparison as one flat CSV
// table (bench/csv_export.hpp).
#include <filesystem>
#include <iostream>

#include "apps/cli_support.hpp"
#include "bench/csv_export.hpp"
#include "common/atomic_file.hpp"
#include "common/input_error.hpp"

namespace etdmpc::apps {
namespace {

struct ExportCommandOptions {
  std::string file;
  std::string csv;
};

void export_file(const ExportCommandOptions& o) {
  check_output_file(o.csv, "--csv");
  const bench::CsvExport table = bench::export_csv(o.file);
  write_file_atomically(o.csv, bench::csv_text(table.rows));
  std::cout << o.csv << ": " << table.rows.size() << " row(s) from " << table.kind << " " << o.file
            << '\n';
}

}  // namespace

void add_export_command(CLI::App& app) {
  static ExportCommandOptions options;
  auto* cmd = app.add_subcommand(
      "export",
      "Flatten a result file into one CSV table for pandas or a spreadsheet: a run record (one "
      "row per instant and agent), a suite or sweep cells file (one row per cell) or a "
      "comparison (one row per backend, problem and seed); the kind is read from its schema");
  cmd->footer(
      "Nested fields become dotted columns (solver.status), arrays of numbers one column per "
      "entry (state.0), other arrays their JSON text; quoting as RFC 4180 "
      "(docs/compare-format.md, \"Flat CSV export\").\n"
      "Example:\n"
      "  etdmpc export results/compare-backends.json --csv results/compare-backends.csv");
  cmd->add_option("FILE", options.file, "etdmpc.run/2 record, cells .jsonl or etdmpc.compare/1")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--csv", options.csv, "The CSV file to write")->required();
  cmd->callback([] { export_file(options); });
}

}  // namespace etdmpc::apps
