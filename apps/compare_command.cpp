// etdmpc compare SPEC: solver backends on the FHOCP library and in closed loop (bench/compare.hpp).
#include <cstdlib>
#include <filesystem>
#include <iostream>

#include <sys/wait.h>

#include "apps/cli_support.hpp"
#include "apps/report_support.hpp"
#include "bench/compare.hpp"
#include "bench/study_report.hpp"
#include "common/atomic_file.hpp"
#include "common/input_error.hpp"

namespace etdmpc::apps {
namespace {

struct CompareCommandOptions {
  std::string spec;
  std::string out;
  int threads = 1;
  bool no_closed_loop = false;
  bool update_best_known = false;
  bool force = false;
  bool no_report = false;
  std::string figures;
  std::string python = "/usr/bin/python3";
};

/// Beside the result: <out without .json>-ioh/ (IOHprofiler folders) and <...>-ioh.csv.
std::string ioh_stem(const std::string& out) {
  std::filesystem::path p(out);
  if (p.extension() == ".json") p.replace_extension();
  return p.string() + "-ioh";
}

/// tools/<script> RESULT --out DIR; stderr passes through so its errors reach the user.
void draw(const CompareCommandOptions& o, const std::string& script, const std::string& result) {
  const std::string command = shell_quote(o.python) + " " + shell_quote(tool_path(script)) + " " +
                              shell_quote(result) + " --out " + shell_quote(o.figures) +
                              " >/dev/null";
  const int status = std::system(command.c_str());
  if (status == -1 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    throw std::runtime_error("--figures: " + tool_path(script) + " failed for " + result +
                             " (the result itself is written)");
  }
}

void compare(const CompareCommandOptions& o, const CLI::App& command) {
  check_threads(o.threads);
  if (!o.figures.empty()) {
    check_output_folder(o.figures, "--figures");
    check_plot_tool("plot_compare.py", o.python, "--figures");
    check_plot_tool("plot_profiles.py", o.python, "--figures");
  }
  const bench::CompareSpec spec = bench::read_compare_spec(o.spec);
  const bool closed_loop = !o.no_closed_loop && !spec.closed_loop_runs.empty();
  if (o.no_closed_loop && spec.closed_loop_runs.empty()) {
    warn_no_effect("--no-closed-loop", "(" + o.spec + " has no closed-loop runs)");
  }
  if (command.count("--threads") > 0 && o.threads > 1 && !closed_loop) {
    warn_no_effect("--threads", "without a closed-loop part (it parallelises only that part)");
  }
  const std::string out = output_file(o.out, "results/compare-" + spec.name + ".json");
  // A result is this comparison's when it was made with the same name, budget, seeds and
  // targets: the fields of the spec that decide what the numbers mean.
  check_overwrite(out, "--out", o.force, [&](const nlohmann::json& existing) {
    if (existing.value("schema", "") != "etdmpc.compare/1") return std::string("not a result");
    const nlohmann::json ours = {{"name", spec.name},
                                 {"budget", spec.budget_json},
                                 {"seeds", spec.seeds},
                                 {"targets", spec.targets},
                                 {"success_gap", spec.success_gap},
                                 {"start", spec.warm_start ? "warm" : "none"}};
    nlohmann::json theirs = nlohmann::json::object();
    for (const auto& [key, value] : ours.items()) theirs[key] = existing.at(key);
    return json_difference("its spec", theirs, ours);
  });
  check_output_folder(ioh_stem(out), "--out");
  if (!o.no_report) {
    bench::check_report_file(bench::report_path(out), "--out",
                             "give another --out, or --no-report");
  }
  check_output_file(ioh_stem(out) + ".csv", "--out");
  bench::CompareOptions options;
  options.threads = o.threads;
  options.closed_loop = !o.no_closed_loop;
  options.progress = [](const std::string& line) { std::cerr << line << std::endl; };
  std::vector<bench::IohAlgorithm> ioh;
  options.ioh = &ioh;
  print_warnings();
  std::cerr << "etdmpc compare " << spec.name << ": " << spec.backends.size() << " backends on "
            << spec.problems_dir << " x " << spec.seeds.size() << " seeds"
            << (options.closed_loop ? ", then " + std::to_string(spec.closed_loop_runs.size()) +
                                          " closed-loop runs per backend"
                                    : std::string())
            << '\n';
  const nlohmann::json result = bench::run_compare(spec, options);
  write_file_atomically(out, result.dump(1) + "\n");
  const std::string ioh_dir = ioh_stem(out);
  bench::write_ioh_folder(ioh, ioh_dir, "etdmpc-fhocp");
  write_file_atomically(ioh_dir + ".csv", bench::ioh_long_csv(ioh));
  std::cout << bench::format_compare_tables(result);
  if (o.update_best_known) {
    std::cout << "updated the best known point of " << bench::update_best_known(result)
              << " library file(s)\n";
  }
  std::cout << "\nresult: " << out << "\nIOHprofiler data: " << ioh_dir << "/ and " << ioh_dir
            << ".csv\n";
  if (!o.no_report) {
    const std::string report_file = bench::report_path(out);
    std::cout << write_study_report(bench::compare_report_data(result, out), report_file) << '\n';
  }
  if (!o.figures.empty()) {
    draw(o, "plot_compare.py", out);
    draw(o, "plot_profiles.py", out);
    std::cout << "figures: " << o.figures << "/\n";
  }
}

}  // namespace

void add_compare_command(CLI::App& app) {
  static CompareCommandOptions options;
  auto* cmd = app.add_subcommand(
      "compare",
      "Compare solver backends on the FHOCP library (equal budget, runtime to target, "
      "percentiles) and in closed loop; prints tables and writes JSON");
  cmd->add_option("SPEC", options.spec, "Study spec, e.g. data/studies/backends.json")
      ->required()
      ->transform(study_spec_file());
  cmd->add_option("--out", options.out,
                  "Result file (default results/compare-<name>.json; a folder: that name inside "
                  "it); a result of another "
                  "comparison (name, budget, seeds, targets) is refused unless --force");
  cmd->add_flag("--force", options.force, "Replace --out even when it holds another result");
  cmd->add_option("--threads", options.threads,
                  "Agents solved in parallel in the closed-loop part (default 1, which keeps "
                  "solver timings free of contention)");
  cmd->add_flag("--no-closed-loop", options.no_closed_loop, "Skip the closed-loop part");
  cmd->add_flag("--no-report", options.no_report,
                "Write only the JSON, not the HTML report beside it (<result>.html: sortable "
                "tables and figures, offline; docs/compare-format.md)");
  cmd->add_flag("--update-best-known", options.update_best_known,
                "Write points that beat the library's best known cost back into its files");
  cmd->add_option("--figures", options.figures,
                  "Also draw the runtime-to-target ECDFs (tools/plot_compare.py) and the "
                  "performance and data profiles (tools/plot_profiles.py) into this folder "
                  "(Python 3 with matplotlib, checked before solving)");
  cmd->add_option("--python", options.python, "Python 3 interpreter for --figures")
      ->capture_default_str();
  cmd->callback([cmd] { compare(options, *cmd); });
}

}  // namespace etdmpc::apps
