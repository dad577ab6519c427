// etdmpc suite SPEC: the formation suite (bench/suite.hpp): a family of formations flown under
// each configuration and controller; resumable JSON Lines, shardable.
#include <algorithm>
#include <chrono>
#include <iostream>

#include <unistd.h>

#include "apps/cli_support.hpp"
#include "apps/report_support.hpp"
#include "bench/study_report.hpp"
#include "bench/suite.hpp"
#include "common/atomic_file.hpp"
#include "common/input_error.hpp"

namespace etdmpc::apps {
namespace {

struct SuiteCommandOptions {
  std::string spec;
  std::string out;
  std::string shard = "0/1";
  int threads = 1;
  int stop_after = 0;
  std::string records;
  bool no_report = false;
  bool mpi = false;
};

void suite(const SuiteCommandOptions& o, const CLI::App& command) {
  const std::unique_ptr<mpi::World> world = join_world(o.mpi);
  check_threads(o.threads);
  if (o.stop_after < 0) throw InputError("--stop-after", "expected a whole number >= 0");
  const bench::SuiteSpec spec = bench::read_suite_spec(o.spec);
  bench::SuiteOptions options;
  options.shard = bench::parse_shard(o.shard);
  options.threads = o.threads;
  options.stop_after = o.stop_after;
  const std::string out = output_file(
      o.out, "results/suite-" + spec.name +
                 (options.shard.count > 1 ? "-shard" + std::to_string(options.shard.index)
                                          : std::string()) +
                 ".jsonl");
  check_output_file(out, "--out");
  const bool report = !o.no_report && options.shard.count == 1;
  if (options.shard.count == 1) check_output_file(summary_path(out), "--out");
  if (report) {
    bench::check_report_file(bench::report_path(summary_path(out)), "--out",
                             "give another --out, or --no-report");
  }
  if (!o.records.empty()) check_output_folder(o.records, "--records");
  options.records = o.records;
  options.ranks.world = world.get();
  options.ranks.done = [](const std::vector<bench::RankShare>& shares) {
    std::cerr << "ranks: " << bench::format_rank_shares(shares) << '\n';
  };
  const auto start = std::chrono::steady_clock::now();
  ProgressLine line(isatty(STDERR_FILENO));
  options.progress = [&](int done, int total) {
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (line.terminal() || done == total || done % std::max(1, total / 20) == 0) {  // every 5 %
      line.update("  cells " + std::to_string(done) + "/" + std::to_string(total) + ", " +
                  std::to_string(static_cast<long>(elapsed + 0.5)) + " s");
    }
  };
  std::size_t flights = 0;  // configuration x controller pairs (a configuration may name its own)
  for (const auto& c : spec.configurations) flights += bench::controllers_of(spec, c).size();
  // The banner waits until the cells file is read (a malformed one is an error of one line).
  options.starting = [&](int done, int todo, int total) {
    print_warnings();
    std::cerr << "etdmpc suite " << spec.name << ": " << spec.scenarios.size() << " scenarios x "
              << flights << " configuration/controller pairs x " << spec.seeds.size()
              << " seeds = " << spec.cells.size() << " cells (shard " << o.shard
              << "); appending to " << out << '\n';
    print_resume_notice(done, todo, total, out, o.threads, command.count("--threads") > 0);
  };
  const auto lines = bench::run_suite(spec, out, options);
  if (world && !world->root()) {  // rank 0 reports for all, its warnings too
    drop_warnings();
    return;
  }
  line.end();
  if (options.shard.count > 1) {
    std::cout << "shard " << o.shard << " done: " << lines.size() << " cells in " << out << '\n';
    return;
  }
  const nlohmann::json summary = bench::suite_summary(spec, lines);
  const std::string summary_file = summary_path(out);
  write_file_atomically(summary_file, summary.dump(1) + "\n");
  std::cout << bench::format_suite_summary(summary) << "\ncells: " << out
            << "\nsummary: " << summary_file << '\n';
  if (!o.records.empty()) std::cout << "records: " << o.records << "/\n";
  if (report) {
    const std::string report_file = bench::report_path(summary_file);
    std::cout << write_study_report(
                     bench::suite_report_data(summary, lines, summary_file, report_file, o.records),
                     report_file)
              << '\n';
  }
}

}  // namespace

void add_suite_command(CLI::App& app) {
  static SuiteCommandOptions options;
  auto* cmd = app.add_subcommand(
      "suite",
      "The formation suite: scenario files and generated formations (N x formation x topology x "
      "zones x seed) flown under each configuration and controller; settle time, steady errors, "
      "solves, zone clearance on the plant, chattering; resumable JSON Lines, shardable "
      "(docs/suite-format.md)");
  cmd->add_option("SPEC", options.spec, "Suite spec, e.g. data/studies/formations.json")
      ->required()
      ->transform(study_spec_file());
  cmd->add_option("--out", options.out,
                  "Cells file, appended to and resumed (default results/suite-<name>[-shard<i>]"
                  ".jsonl; a folder: that name inside it; the summary goes beside it as "
                  ".summary.json)");
  cmd->add_option("--shard", options.shard, "i/K: only the cells with index % K == i")
      ->capture_default_str();
  cmd->add_option("--threads", options.threads, "Cells flown at once (default 1)");
  cmd->add_option("--stop-after", options.stop_after,
                  "Stop after this many cells (0: all); rerun to continue");
  cmd->add_option("--records", options.records,
                  "Also keep each cell flown now as a full run record (etdmpc.run/2) in this "
                  "folder, cell<k>-<scenario>-<configuration>-<controller>-s<seed>.json; the "
                  "report links each run to its replay page (<record>.html, written beside it)");
  cmd->add_flag("--no-report", options.no_report,
                "Write only the JSON, not the HTML report beside the summary (.summary.html: "
                "sortable tables and figures, offline; docs/suite-format.md)");
  add_mpi_flag(*cmd, options.mpi);
  cmd->callback([cmd] { suite(options, *cmd); });
}

}  // namespace etdmpc::apps
