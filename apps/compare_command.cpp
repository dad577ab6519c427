// etdmpc compare SPEC: solver backends on the FHOCP library and in closed loop (bench/compare.hpp).
#include <filesystem>
#include <iostream>

#include "apps/cli_support.hpp"
#include "bench/compare.hpp"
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
};

void compare(const CompareCommandOptions& o, const CLI::App& command) {
  if (o.threads < 1) throw InputError("--threads", "expected a whole number >= 1");
  const bench::CompareSpec spec = bench::read_compare_spec(o.spec);
  const bool closed_loop = !o.no_closed_loop && !spec.closed_loop_runs.empty();
  if (o.no_closed_loop && spec.closed_loop_runs.empty()) {
    warn_no_effect("--no-closed-loop", "(" + o.spec + " has no closed-loop runs)");
  }
  if (command.count("--threads") > 0 && o.threads > 1 && !closed_loop) {
    warn_no_effect("--threads", "without a closed-loop part (it parallelises only that part)");
  }
  const std::string out = o.out.empty() ? "results/compare-" + spec.name + ".json" : o.out;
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
  bench::CompareOptions options;
  options.threads = o.threads;
  options.closed_loop = !o.no_closed_loop;
  options.progress = [](const std::string& line) { std::cerr << line << std::endl; };
  std::cerr << "etdmpc compare " << spec.name << ": " << spec.backends.size() << " backends on "
            << spec.problems_dir << " x " << spec.seeds.size() << " seeds"
            << (options.closed_loop ? ", then " + std::to_string(spec.closed_loop_runs.size()) +
                                          " closed-loop runs per backend"
                                    : std::string())
            << '\n';
  const nlohmann::json result = bench::run_compare(spec, options);
  write_file_atomically(out, result.dump(1) + "\n");
  std::cout << bench::format_compare_tables(result);
  if (o.update_best_known) {
    std::cout << "updated the best known point of " << bench::update_best_known(result)
              << " library file(s)\n";
  }
  std::cout << "\nresult: " << out << '\n';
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
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", options.out,
                  "Result file (default results/compare-<name>.json); a result of another "
                  "comparison (name, budget, seeds, targets) is refused unless --force");
  cmd->add_flag("--force", options.force, "Replace --out even when it holds another result");
  cmd->add_option("--threads", options.threads,
                  "Agents solved in parallel in the closed-loop part (default 1, which keeps "
                  "solver timings free of contention)");
  cmd->add_flag("--no-closed-loop", options.no_closed_loop, "Skip the closed-loop part");
  cmd->add_flag("--update-best-known", options.update_best_known,
                "Write points that beat the library's best known cost back into its files");
  cmd->callback([cmd] { compare(options, *cmd); });
}

}  // namespace etdmpc::apps
