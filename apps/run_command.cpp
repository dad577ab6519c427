// etdmpc run SCENARIO: flies one closed loop and writes its run record.
#include <algorithm>
#include <cstdio>
#include <iostream>

#include <unistd.h>

#include "apps/cli_support.hpp"
#include "common/atomic_file.hpp"
#include "common/input_error.hpp"
#include "common/json_path.hpp"
#include "mpc/closed_loop.hpp"
#include "mpc/fhocp_capture.hpp"
#include "mpc/run_result.hpp"

namespace etdmpc::apps {
namespace {

struct RunOptions {
  std::string file;
  std::string variant;
  std::string controller;
  std::string trigger;
  std::string solver;
  std::int64_t seed = -1;
  std::vector<std::string> overrides;
  int threads = 1;
  std::string out;
  std::string capture;
  int capture_every = 1;
  bool force = false;
};

/// What the arguments change beyond the scenario file and its variant, for the default record
/// name: null when nothing is overridden (the name is then the plain one).
nlohmann::json argument_identity(const RunOptions& o) {
  nlohmann::json id = nlohmann::json::object();
  if (!o.overrides.empty()) id["set"] = o.overrides;
  if (!o.trigger.empty()) id["trigger"] = json_argument(o.trigger, "--trigger");
  if (!o.solver.empty()) id["solver"] = json_argument(o.solver, "--solver");
  if (o.seed >= 0) id["seed"] = o.seed;
  return id.empty() ? nlohmann::json() : id;
}

void run(const RunOptions& o, const CLI::App& command) {
  nlohmann::json document = load_scenario_document(o.file, {});
  if (!o.variant.empty()) {
    try {
      document = problems::to_json(
          problems::scenario_variant(problems::scenario_from_json(document), o.variant));
    } catch (const InputError& e) {
      throw InputError(o.file + ": " + e.path(), e.reason() + " (from --variant)");
    }
  }
  for (const auto& assignment : o.overrides) apply_override(document, assignment);
  // Flags are overrides of the scenario's own fields, so the record's scenario says what ran.
  if (!o.controller.empty()) document["controller"] = o.controller;
  if (!o.trigger.empty()) document["trigger"] = json_argument(o.trigger, "--trigger");
  if (!o.solver.empty()) document["solver"] = json_argument(o.solver, "--solver");
  if (o.seed < -1) throw InputError("--seed", "expected a non-negative integer");
  if (o.seed >= 0) document["seed"] = o.seed;
  if (o.threads < 1) throw InputError("--threads", "expected a whole number >= 1");
  const problems::Scenario scenario = scenario_from_document(document, o.file);
  mpc::ClosedLoopOptions options = mpc::closed_loop_options(scenario);
  warn_about_unsafe_zones(scenario, o.file);
  const std::string controller = mpc::to_string(options.controller);
  if (command.count("--trigger") > 0 && options.controller != mpc::ControllerKind::kEvent) {
    warn_no_effect("--trigger", "with the " + controller +
                                    " controller (only the event controller has a trigger)");
  }
  if (command.count("--threads") > 0 && o.threads > 1 &&
      options.controller == mpc::ControllerKind::kCentralized) {
    warn_no_effect("--threads",
                   "with the centralized controller (it solves one problem per instant)");
  }
  if (command.count("--capture-every") > 0 && o.capture.empty()) {
    warn_no_effect("--capture-every", "without --capture");
  }
  // The default name tells runs apart: the variant is in the scenario's name and the controller
  // is named; anything else overridden adds a hash of the arguments, so that a run with other
  // settings never lands on (or is refused by) another's record.
  std::string stem = scenario.name;  // a variant is named "<scenario>/<variant>"
  std::replace(stem.begin(), stem.end(), '/', '-');
  const nlohmann::json identity = argument_identity(o);
  const std::string out = o.out.empty()
                              ? "results/" + stem + "-" + controller +
                                    (identity.is_null() ? "" : "-" + short_hash(identity)) + ".json"
                              : o.out;
  const nlohmann::json flown = problems::to_json(scenario);
  check_overwrite(out, "--out", o.force, [&](const nlohmann::json& existing) {
    if (existing.value("schema", "").rfind("etdmpc.run/", 0) != 0)
      return std::string("not a run record");
    return json_difference("its scenario", existing.at("scenario"), flown);
  });
  options.threads = o.threads;
  if (isatty(STDERR_FILENO)) {
    options.on_instant = [](int done, int total) {
      std::fprintf(stderr, "\r  instant %d/%d", done, total);
      if (done == total) std::fprintf(stderr, "\r%*s\r", 24, "");
    };
  }
  if (o.capture_every < 1) throw InputError("--capture-every", "expected a whole number >= 1");
  if (!o.capture.empty()) {
    if (options.controller == mpc::ControllerKind::kCentralized) {
      throw InputError("--capture",
                       "captures local FHOCPs (Problem 2); the centralized "
                       "controller solves none (use distributed or event)");
    }
    options.on_local_solve =
        mpc::capture_callback(scenario, options.controller, options.make_solver()->settings(),
                              scenario.seed, o.capture, o.capture_every);
  }
  const mpc::RunResult result = mpc::fly(scenario, options);
  const nlohmann::json record = mpc::run_record(result);
  write_file_atomically(out, record.dump(1) + "\n");
  print_run_summary(result, std::cout);
  std::cout << "record: " << out << '\n';
}

}  // namespace

void add_run_command(CLI::App& app) {
  static RunOptions options;
  auto* cmd = app.add_subcommand(
      "run",
      "Fly one closed loop (centralized, distributed or event-triggered MPC) and write its "
      "JSON run record");
  cmd->add_option("SCENARIO", options.file, "Scenario JSON file")->required();
  cmd->add_option("--variant", options.variant,
                  "One of the scenario's named variants (see its \"variants\"), applied first");
  cmd->add_option("--controller", options.controller,
                  "centralized | distributed | event (default: the scenario's)");
  cmd->add_option(
      "--trigger", options.trigger,
      "Trigger policy, JSON or @file, e.g. "
      "'{\"policy\":\"event\",\"conditions\":[\"E3\",\"E4\",\"E6\"],\"eps_p\":30,\"eps_o\":20}'");
  cmd->add_option("--solver", options.solver,
                  "Solver spec, JSON or @file (default: the scenario's)");
  cmd->add_option("--seed", options.seed, "Seed (default: the scenario's)");
  add_set_option(*cmd, options.overrides);
  cmd->add_option("--threads", options.threads,
                  "Agents solved in parallel per instant (default 1)");
  cmd->add_option("--out", options.out,
                  "Record file (default results/<scenario>[-<variant>]-<controller>[-<hash>].json, "
                  "the hash of --set, --trigger, --solver and --seed when any is given); a file "
                  "holding another run's record is refused unless --force");
  cmd->add_flag("--force", options.force, "Replace --out even when it holds another run's record");
  cmd->add_option("--capture", options.capture,
                  "Save the local FHOCPs the loop solves into this folder (etdmpc.fhocp/1 JSON, "
                  "see docs/fhocp-format.md)");
  cmd->add_option("--capture-every", options.capture_every,
                  "With --capture: only the solves of every k-th instant (default 1: all)");
  cmd->callback([cmd] { run(options, *cmd); });
}

}  // namespace etdmpc::apps
