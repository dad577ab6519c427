// etdmpc export FILE --csv OUT.csv: a run record, a cells file or a comparison as one flat CSV
// table (bench/csv_export.hpp); etdmpc export RECORD --mcap OUT.mcap: a run record as an MCAP
// recording for Foxglove and the other robotics tools (bench/mcap_export.hpp, docs/mcap.md).
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "apps/cli_support.hpp"
#include "bench/csv_export.hpp"
#include "bench/mcap_export.hpp"
#include "bench/mcap_writer.hpp"
#include "common/atomic_file.hpp"
#include "common/input_error.hpp"
#include "common/number_text.hpp"

namespace etdmpc::apps {
namespace {

struct ExportCommandOptions {
  std::string file;
  std::string csv;
  std::string mcap;
  bool force = false;
};

/// Refuses (InputError at --mcap) to replace a file that is not an export of a record of this
/// name, unless --force: as `view` treats its pages, since a recording is cheap to write again
/// and the file in the way may be anything, the record itself included.
void check_mcap_file(const ExportCommandOptions& o) {
  check_output_file(o.mcap, "--mcap");  // a folder, a device or an unwritable place
  std::error_code error;
  if (o.force || !std::filesystem::exists(o.mcap, error)) return;
  std::ifstream in(o.mcap, std::ios::binary);
  std::string head(4096, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(in.gcount()));
  if (head.rfind(bench::kMcapMagic, 0) == 0 &&
      head.find(bench::mcap_source_marker(o.file)) != std::string::npos) {
    return;
  }
  throw InputError("--mcap", o.mcap + " is not an MCAP export of " +
                                 std::filesystem::path(o.file).filename().string() +
                                 "; give another --mcap, or --force to replace it");
}

void export_mcap_file(const ExportCommandOptions& o) {
  check_mcap_file(o);
  const bench::McapExport recording = bench::export_mcap(o.file);
  write_file_atomically(o.mcap, recording.bytes);
  std::uint64_t messages = 0;
  for (const auto& [topic, count] : recording.messages) messages += count;
  std::cout << o.mcap << ": " << messages << " message(s) on " << recording.messages.size()
            << " topics, " << recording.uavs << " UAV(s) over " << recording.instants
            << " instants (" << number_text(static_cast<double>(recording.bytes.size()) / 1e6)
            << " MB) from " << o.file << '\n';
}

void export_file(const ExportCommandOptions& o) {
  // One output a call: the two read different kinds of file, and a failure of one would
  // otherwise leave the other half done.
  if (!o.csv.empty() && !o.mcap.empty()) {
    throw InputError("--mcap", "cannot go with --csv: export writes one file a call");
  }
  if (o.csv.empty() && o.mcap.empty()) {
    throw InputError("--csv", "missing: give --csv FILE.csv or --mcap FILE.mcap");
  }
  if (!o.mcap.empty()) return export_mcap_file(o);
  if (o.force) warn_no_effect("--force", "with --csv (a CSV file is always replaced)");
  check_output_file(o.csv, "--csv");
  std::error_code error;
  if (std::filesystem::equivalent(o.csv, o.file, error)) {  // the table would replace its source
    throw InputError("--csv", o.csv + " is the file being exported; give another --csv");
  }
  const bench::CsvExport table = bench::export_csv(o.file);
  print_warnings();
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
      "comparison (one row per backend, problem and seed); the kind is read from its schema. "
      "Or write a run record as an MCAP recording (--mcap) for Foxglove, Lichtblick or "
      "PlotJuggler");
  cmd->footer(
      "Nested fields become dotted columns (solver.status), arrays of numbers one column per "
      "entry (state.0), other arrays their JSON text; quoting as RFC 4180 "
      "(docs/compare-format.md, \"Flat CSV export\").\n"
      "--mcap: the UAVs, their planned slots, the zones and the reference as foxglove.SceneUpdate, "
      "the poses as foxglove.PosesInFrame and the viewer's series on /metrics, JSON-encoded, "
      "one message per topic and update instant at its flight time (docs/mcap.md).\n"
      "Examples:\n"
      "  etdmpc export results/compare-backends.json --csv results/compare-backends.csv\n"
      "  etdmpc export results/paper-example-3-event.json --mcap example-3.mcap");
  cmd->add_option("FILE", options.file, "etdmpc.run/2 record, cells .jsonl or etdmpc.compare/1")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--csv", options.csv, "The CSV file to write");
  cmd->add_option("--mcap", options.mcap,
                  "The MCAP file to write, from a run record (instead of --csv)");
  cmd->add_flag("--force", options.force,
                "Replace --mcap whatever it holds (without it, only an MCAP export of a record "
                "of the same name is replaced)");
  cmd->callback([] { export_file(options); });
}

}  // namespace etdmpc::apps
