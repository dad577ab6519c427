// etdmpc scale SPEC: the scaling study (bench/scale.hpp): generated formations of growing N flown
// by each controller; a table on stdout, JSON (etdmpc.scale-result/1), optionally a figure
// (tools/plot_scale.py, Python 3 + matplotlib).
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <iostream>

#include <sys/wait.h>

#include "apps/cli_support.hpp"
#include "bench/scale.hpp"
#include "common/atomic_file.hpp"
#include "common/input_error.hpp"
#include "common/number_text.hpp"

namespace etdmpc::apps {
namespace {

namespace fs = std::filesystem;

struct ScaleCommandOptions {
  std::string spec;
  std::string out;
  int threads = 0;
  int max_agents = 0;
  std::string records;
  std::string figure;
  std::string python = "/usr/bin/python3";
  bool force = false;
};

std::string plot_script() { return tool_path("plot_scale.py"); }

/// Before anything is flown: can we draw at all?
void check_figure_tools(const ScaleCommandOptions& o) {
  if (fs::is_directory(o.figure)) {
    throw InputError("--figure", o.figure + " is a folder; expected a file name, e.g. scale.png");
  }
  check_plot_tool("plot_scale.py", o.python, "--figure");
}

void draw_figure(const ScaleCommandOptions& o, const std::string& result_file) {
  const std::string command = shell_quote(o.python) + " " + shell_quote(plot_script()) + " " +
                              shell_quote(result_file) + " --out " + shell_quote(o.figure) +
                              " >/dev/null";  // stderr passes through: errors reach the user
  const int status = std::system(command.c_str());
  if (status == -1 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    throw std::runtime_error("--figure: " + plot_script() + " failed for " + result_file +
                             " (the result itself is written)");
  }
}

void scale(const ScaleCommandOptions& o, const CLI::App& command) {
  if (o.threads != 0) check_threads(o.threads);  // 0: the default
  if (o.max_agents < 0) throw InputError("--max-agents", "expected a whole number >= 2");
  if (command.count("--python") > 0 && o.figure.empty()) {
    warn_no_effect("--python", "without --figure");
  }
  if (!o.figure.empty()) check_figure_tools(o);
  const bench::ScaleSpec spec = bench::read_scale_spec(o.spec);
  if (o.max_agents >= spec.agents.back()) {
    warn_no_effect("--max-agents", "(every N of " + o.spec + " is at most " +
                                       std::to_string(spec.agents.back()) + ")");
  }
  const bool all_centralized =
      std::all_of(spec.controllers.begin(), spec.controllers.end(),
                  [](const auto& c) { return c.controller == mpc::ControllerKind::kCentralized; });
  if (o.threads > 1 && all_centralized) {
    warn_no_effect("--threads",
                   "(every controller of " + o.spec + " is centralized: one problem per instant)");
  }
  // --threads and --max-agents change the result (timings, skipped rows), so the default name
  // carries a hash of them when they are given.
  nlohmann::json identity = nlohmann::json::object();
  if (o.threads > 0) identity["threads"] = o.threads;
  if (o.max_agents > 0) identity["max_agents"] = o.max_agents;
  const std::string out = output_file(
      o.out, "results/scale-" + spec.name +
                 (identity.empty() ? "" : "-" + short_hash(identity)) + ".json");
  check_overwrite(out, "--out", o.force, [&](const nlohmann::json& existing) {
    if (existing.value("schema", "").rfind("etdmpc.scale-result/", 0) != 0) {
      return std::string("not a scale result");
    }
    const nlohmann::json theirs = {{"spec", existing.at("spec")},
                                   {"max_agents", existing.at("max_agents")}};
    const nlohmann::json ours = {
        {"spec", spec.canonical},
        {"max_agents", o.max_agents > 0 ? nlohmann::json(o.max_agents) : nlohmann::json()}};
    return json_difference("its spec", theirs, ours);
  });
  bench::ScaleOptions options;
  options.threads = o.threads;
  options.max_agents = o.max_agents;
  options.records = o.records;
  if (!o.records.empty()) check_output_folder(o.records, "--records");
  options.progress = [](const std::string& line) { std::cerr << line << std::endl; };
  bench::check_scale_options(spec, options);  // bad options end in one line, before the banner
  print_warnings();
  std::cerr << "etdmpc scale " << spec.name << ": N in " << nlohmann::json(spec.agents).dump()
            << ", " << spec.controllers.size() << " controller(s), "
            << (o.threads > 0 ? o.threads : spec.threads) << " thread(s); result goes to " << out
            << '\n';
  const nlohmann::json result = bench::run_scale(spec, options);
  write_file_atomically(out, result.dump(1) + "\n");
  std::cout << bench::format_scale_table(result) << "\nresult: " << out << '\n';
  if (!o.records.empty()) std::cout << "records: " << o.records << "/\n";
  std::cerr << "etdmpc scale: " << result.at("rows").size() << " run(s) in "
            << number_text(result.at("wall_seconds").get<double>()) << " s\n";
  if (o.figure.empty()) return;
  draw_figure(o, out);
  std::cout << "figure: " << o.figure << '\n';
}

}  // namespace

void add_scale_command(CLI::App& app) {
  static ScaleCommandOptions options;
  auto* cmd = app.add_subcommand(
      "scale",
      "The scaling study: generated formations of N UAVs (the spec's list, e.g. 3 to 1000) "
      "flown by the centralized, distributed and event-triggered controllers; prints wall time, "
      "real-time factor, time per agent and instant, solves and formation errors per N, and "
      "writes JSON (docs/scale-format.md)");
  cmd->footer(
      "Each N gets a scenario from the generator (formation, topology, zones, seed of the spec; "
      "a knn:K topology uses K = N - 1 where K > N - 1), flown once per controller up to that "
      "controller's max_agents (larger N are listed as skipped). Every scenario is generated and "
      "checked before the first flight; bad input ends with one line naming the field, exit code "
      "2 and no output file. The result is written (atomically) only when every run succeeded.\n"
      "Per-agent time per instant: per_agent_instant_us = wall x threads used / (N x instants), "
      "the thread time one agent-instant costs; per_agent_instant_wall_us = wall / (N x "
      "instants).\n"
      "Examples:\n"
      "  etdmpc scale data/studies/scaling.json                  # the full study (N up to 1000)\n"
      "  etdmpc scale data/studies/scaling.json --max-agents 100 # a quick look\n"
      "  etdmpc scale data/studies/scaling.json --figure results/scale.png");
  cmd->add_option("SPEC", options.spec,
                  "Study spec (etdmpc.scale/1), e.g. data/studies/scaling.json")
      ->required()
      ->transform(study_spec_file());
  cmd->add_option("--out", options.out,
                  "Result file, etdmpc.scale-result/2 (default results/scale-<name>[-<hash>].json, "
                  "the hash of --threads and --max-agents when given; a folder: that name inside "
                  "it); another study's result is "
                  "refused unless --force");
  cmd->add_flag("--force", options.force, "Replace --out even when it holds another result");
  cmd->add_option("--threads", options.threads,
                  "Agents solved in parallel within an instant (default: the spec's \"threads\")");
  cmd->add_option("--max-agents", options.max_agents,
                  "Skip the rows with N above this (listed as skipped), for a quick look");
  cmd->add_option("--records", options.records,
                  "Also write each run's full record (etdmpc.run/2) into this folder, as "
                  "<name>-N<agents>-<label>.json (large for large N)");
  cmd->add_option("--figure", options.figure,
                  "Also draw the study as one PNG (tools/plot_scale.py; Python 3 with matplotlib, "
                  "checked before flying): wall time against the flight duration, time per agent "
                  "and instant, solves per agent and steady formation errors, against N");
  cmd->add_option("--python", options.python, "Python 3 interpreter for --figure")
      ->capture_default_str();
  cmd->callback([cmd] { scale(options, *cmd); });
}

}  // namespace etdmpc::apps
