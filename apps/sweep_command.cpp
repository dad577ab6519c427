// etdmpc sweep SPEC and etdmpc merge SHARDS...: the PSO parameter compromise study
// (bench/sweep.hpp): resumable JSON Lines, shardable over a cluster job array.
#include <chrono>
#include <cstdio>
#include <iostream>

#include <unistd.h>

#include "apps/cli_support.hpp"
#include "apps/report_support.hpp"
#include "bench/study_report.hpp"
#include "bench/sweep.hpp"
#include "bench/sweep_summary.hpp"
#include "common/atomic_file.hpp"
#include "common/input_error.hpp"

namespace etdmpc::apps {
namespace {

struct SweepCommandOptions {
  std::string spec;
  std::string out;
  std::string shard = "0/1";
  int threads = 1;
  int stop_after = 0;
  int progress_every = 5;
  bool no_report = false;
  bool mpi = false;
};

struct MergeCommandOptions {
  std::vector<std::string> files;
  std::string out;
  bool no_report = false;
};

/// The report beside a sweep's summary (bench/study_report.hpp), unless --no-report.
void check_sweep_report(const std::string& summary_file, bool no_report) {
  if (no_report) return;
  bench::check_report_file(bench::report_path(summary_file), "--out",
                           "give another --out, or --no-report");
}
void write_sweep_report(const nlohmann::json& summary, const std::string& summary_file,
                        bool no_report) {
  if (no_report) return;
  std::cout << write_study_report(bench::sweep_report_data(summary, summary_file),
                                  bench::report_path(summary_file))
            << '\n';
}

std::string duration_text(double seconds) {
  char text[32];
  const int s = static_cast<int>(seconds + 0.5);
  std::snprintf(text, sizeof text, "%d:%02d:%02d", s / 3600, s / 60 % 60, s % 60);
  return text;
}

void sweep(const SweepCommandOptions& o, const CLI::App& command) {
  const std::unique_ptr<mpi::World> world = join_world(o.mpi);
  check_threads(o.threads);
  if (o.stop_after < 0) throw InputError("--stop-after", "expected a whole number >= 0");
  if (o.progress_every < 1) throw InputError("--progress-every", "expected a whole number >= 1");
  const bench::SweepSpec spec = bench::read_sweep_spec(o.spec);
  bench::SweepOptions options;
  options.shard = bench::parse_shard(o.shard);
  options.threads = o.threads;
  options.stop_after = o.stop_after;
  options.ranks.world = world.get();
  options.ranks.done = [](const std::vector<bench::RankShare>& shares) {
    std::cerr << "ranks: " << bench::format_rank_shares(shares) << '\n';
  };
  const std::string out = output_file(
      o.out, "results/sweep-" + spec.name +
                 (options.shard.count > 1 ? "-shard" + std::to_string(options.shard.index)
                                          : std::string()) +
                 ".jsonl");
  check_output_file(out, "--out");
  if (options.shard.count == 1) check_output_file(summary_path(out), "--out");
  if (options.shard.count == 1) check_sweep_report(summary_path(out), o.no_report);
  const bool terminal = isatty(STDERR_FILENO);
  if (command.count("--progress-every") > 0 && terminal) {
    warn_no_effect("--progress-every", "when stderr is a terminal (the progress line is redrawn)");
  }
  const auto start = std::chrono::steady_clock::now();
  int measured = 0;
  ProgressLine line(terminal);
  options.progress = [&](int done, int total, double work_fraction) {
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    ++measured;
    const double remaining = work_fraction > 0 ? elapsed * (1.0 / work_fraction - 1.0) : 0.0;
    if (terminal || measured % o.progress_every == 0 || done == total) {
      line.update("  cells " + std::to_string(done) + "/" + std::to_string(total) + ", elapsed " +
                  duration_text(elapsed) + ", remaining ~" + duration_text(remaining));
    }
  };
  // The banner waits until the cells file is read (a malformed one is an error of one line).
  options.starting = [&](int done, int todo, int total) {
    print_warnings();
    std::cerr << "etdmpc sweep " << spec.name << ": " << spec.cells.size() << " cells (shard "
              << o.shard << "), " << spec.seeds.size() << " seeds; appending to " << out << '\n';
    print_resume_notice(done, todo, total, out, o.threads, command.count("--threads") > 0);
  };
  const auto lines = bench::run_sweep(spec, out, options);
  if (world && !world->root()) {  // rank 0 reports for all, its warnings too
    drop_warnings();
    return;
  }
  line.end();
  const nlohmann::json summary = bench::sweep_summary(spec, lines);
  if (options.shard.count > 1) {
    std::cout << "shard " << o.shard << " done: " << lines.size() << " cells in " << out
              << "; join the shards with `etdmpc merge`\n";
    return;
  }
  const std::string summary_file = summary_path(out);
  write_file_atomically(summary_file, summary.dump(1) + "\n");
  std::cout << bench::format_sweep_summary(summary) << "\ncells: " << out
            << "\nsummary: " << summary_file << '\n';
  write_sweep_report(summary, summary_file, o.no_report);
}

void merge(const MergeCommandOptions& o) {
  const std::string out = output_file(o.out, "merged.jsonl");
  const std::string summary_file = summary_path(out);
  check_output_file(out, "--out");
  check_output_file(summary_file, "--out");
  check_sweep_report(summary_file, o.no_report);
  const auto lines = bench::merge_sweep_files(o.files);
  std::string text;
  for (const auto& line : lines) text += line.dump() + "\n";
  // Everything is worked out before the first file is written: a failure leaves neither.
  const nlohmann::json summary = bench::sweep_summary_from_lines(lines);
  const std::string table = bench::format_sweep_summary(summary);
  write_file_atomically(out, text);
  write_file_atomically(summary_file, summary.dump(1) + "\n");
  std::cout << table << "\ncells: " << out << "\nsummary: " << summary_file << '\n';
  write_sweep_report(summary, summary_file, o.no_report);
}

}  // namespace

void add_sweep_commands(CLI::App& app) {
  static SweepCommandOptions sweep_options;
  auto* cmd = app.add_subcommand(
      "sweep",
      "The PSO parameter compromise study: a grid of M x NIT (x w, c1, c2) measured on the FHOCP "
      "library and in closed loop; resumable JSON Lines, shardable");
  cmd->add_option("SPEC", sweep_options.spec, "Study spec, e.g. data/studies/pso-compromise.json")
      ->required()
      ->transform(study_spec_file());
  cmd->add_option("--out", sweep_options.out,
                  "Cells file, appended to and resumed (default results/sweep-<name>[-shard<i>]"
                  ".jsonl; a folder: that name inside it; the summary goes beside it as "
                  ".summary.json)");
  cmd->add_option("--shard", sweep_options.shard,
                  "i/K: run only the cells with index % K == i (e.g. a Slurm array task)")
      ->capture_default_str();
  cmd->add_option("--threads", sweep_options.threads,
                  "Cells measured at once (default 1: timings free of contention)");
  cmd->add_option("--stop-after", sweep_options.stop_after,
                  "Stop after this many cells (0: all); rerun to continue");
  cmd->add_option("--progress-every", sweep_options.progress_every,
                  "When stderr is not a terminal, print progress every N cells")
      ->capture_default_str();
  cmd->add_flag("--no-report", sweep_options.no_report,
                "Write only the JSON, not the HTML report beside the summary (.summary.html; "
                "docs/sweep-format.md)");
  add_mpi_flag(*cmd, sweep_options.mpi);
  cmd->callback([cmd] { sweep(sweep_options, *cmd); });

  static MergeCommandOptions merge_options;
  auto* merge_cmd = app.add_subcommand(
      "merge", "Join the shard files of one sweep into one cells file and its summary");
  merge_cmd->add_option("SHARDS", merge_options.files, "Shard cells files (.jsonl)")->required();
  merge_cmd->add_option("--out", merge_options.out,
                        "Merged cells file (a folder: merged.jsonl inside it; the summary goes "
                        "beside it as .summary.json)")
      ->required();
  merge_cmd->add_flag("--no-report", merge_options.no_report,
                      "Write only the JSON, not the HTML report beside the summary");
  merge_cmd->callback([] { merge(merge_options); });
}

}  // namespace etdmpc::apps
