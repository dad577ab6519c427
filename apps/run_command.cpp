// etdmpc run SCENARIO: flies one closed loop and writes its run record.
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <limits>

#include <unistd.h>

#include "apps/cli_support.hpp"
#include "bench/statistics.hpp"
#include "bench/study_spec.hpp"
#include "common/atomic_file.hpp"
#include "common/input_error.hpp"
#include "common/json_path.hpp"
#include "common/number_text.hpp"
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
  std::string seeds;  ///< --seeds: "" for one flight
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

/// The scenario as the arguments make it, checked; `seed` (>= 0) replaces the scenario's.
CheckedScenario scenario_from_arguments(const RunOptions& o, std::int64_t seed) {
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
  if (seed >= 0) document["seed"] = seed;
  return checked_scenario(document, o.file);
}

/// One flight to fly: its scenario, its options and where its record goes.
struct Flight {
  CheckedScenario checked;
  std::string out;
};

/// Refuses (unless --force) an output that holds another run's record, before anything flies.
void check_record_file(const Flight& f, bool force) {
  const nlohmann::json flown = problems::to_json(f.checked.scenario);
  check_overwrite(f.out, "--out", force, [&](const nlohmann::json& existing) {
    if (existing.value("schema", "").rfind("etdmpc.run/", 0) != 0)
      return std::string("not a run record");
    return json_difference("its scenario", existing.at("scenario"), flown);
  });
}

/// "12.3", or "-" for a steady window the flight never reached.
std::string steady_text(const mpc::ErrorSummary& e) {
  return e.max_steady ? number_text(*e.max_steady) : "-";
}

/// Median and range over the seeds' flights, one line per measure.
void print_spread(const std::vector<mpc::RunSummary>& runs, std::ostream& out) {
  const auto line = [&](const char* what, const auto& of) {
    std::vector<double> values;
    for (const auto& s : runs) values.push_back(of(s));
    const bench::Spread sp = bench::spread(values);
    out << "  " << what << ": ";
    if (sp.count == 0) {
      out << "-\n";
      return;
    }
    out << number_text(sp.median) << " [" << number_text(sp.min) << "-" << number_text(sp.max)
        << "]";
    if (sp.missing > 0) out << " (" << sp.missing << " of " << values.size() << " -)";
    out << '\n';
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  out << "over " << runs.size() << " seeds, median [min-max]:\n";
  line("solves (all UAVs)", [](const mpc::RunSummary& s) {
    double total = 0.0;
    for (int n : s.solves) total += n;
    return total;
  });
  line("centroid error after the steady start (m)", [&](const mpc::RunSummary& s) {
    return s.centroid_error_m.max_steady ? *s.centroid_error_m.max_steady : nan;
  });
  line("pairwise error after the steady start (m)", [&](const mpc::RunSummary& s) {
    return s.pairwise_error_m.max_steady ? *s.pairwise_error_m.max_steady : nan;
  });
  line("least zone clearance (m)", [&](const mpc::RunSummary& s) {
    const auto least = s.least_zone_clearance();
    return least ? *least : nan;
  });
  line("failed solves",
       [](const mpc::RunSummary& s) { return static_cast<double>(s.failed_solves); });
}

void run(const RunOptions& o, const CLI::App& command) {
  check_threads(o.threads);
  std::vector<std::uint64_t> seeds;
  if (command.count("--seeds") > 0) {  // an empty list is refused, as an empty --seed is
    if (o.seed >= 0) throw InputError("--seeds", "give --seed or --seeds, not both");
    if (!o.capture.empty()) {
      throw InputError("--seeds", "--capture saves one flight's problems; capture one seed");
    }
    seeds = bench::parse_seed_list(o.seeds, "--seeds");
  }
  CheckedScenario checked = scenario_from_arguments(o, o.seed);
  const problems::Scenario& scenario = checked.scenario;
  mpc::ClosedLoopOptions& options = checked.options;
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
  // settings never lands on (or is refused by) another's record. Over --seeds, each record
  // ends in -s<seed> (an --out name too).
  std::string stem = scenario.name;  // a variant is named "<scenario>/<variant>"
  std::replace(stem.begin(), stem.end(), '/', '-');
  const nlohmann::json identity = argument_identity(o);
  const std::string out = output_file(
      o.out, "results/" + stem + "-" + controller +
                 (identity.is_null() ? "" : "-" + short_hash(identity)) + ".json");
  std::vector<Flight> flights;
  if (seeds.empty()) {
    flights.push_back({checked, out});
  } else {
    const std::string base = out.size() > 5 && out.substr(out.size() - 5) == ".json"
                                 ? out.substr(0, out.size() - 5)
                                 : out;
    for (std::uint64_t seed : seeds) {
      flights.push_back({scenario_from_arguments(o, static_cast<std::int64_t>(seed)),
                         base + "-s" + std::to_string(seed) + ".json"});
    }
  }
  for (const Flight& f : flights) check_record_file(f, o.force);
  if (o.capture_every < 1) throw InputError("--capture-every", "expected a whole number >= 1");
  if (!o.capture.empty()) {
    check_output_folder(o.capture, "--capture");
    if (options.controller == mpc::ControllerKind::kCentralized) {
      throw InputError("--capture",
                       "captures local FHOCPs (Problem 2); the centralized "
                       "controller solves none (use distributed or event)");
    }
  }
  print_warnings();  // every check is through
  options.threads = o.threads;
  if (isatty(STDERR_FILENO)) {
    options.on_instant = [](int done, int total) {
      std::fprintf(stderr, "\r  instant %d/%d", done, total);
      if (done == total) std::fprintf(stderr, "\r%*s\r", 24, "");
    };
  }
  if (!o.capture.empty()) {
    options.on_local_solve =
        mpc::capture_callback(scenario, options.controller, options.make_solver()->settings(),
                              scenario.seed, o.capture, o.capture_every);
  }
  std::vector<mpc::RunSummary> summaries;
  for (const Flight& f : flights) {
    mpc::ClosedLoopOptions flight_options = f.checked.options;
    flight_options.threads = options.threads;
    flight_options.on_instant = options.on_instant;
    flight_options.on_local_solve = options.on_local_solve;
    const mpc::RunResult result = mpc::fly(f.checked.scenario, flight_options);
    write_file_atomically(f.out, mpc::run_record(result).dump(1) + "\n");
    for (const std::string& warning : result.summary.warnings()) {
      std::cerr << "warning: " << f.out << ": " << warning << '\n';
    }
    if (seeds.empty()) {
      print_run_summary(result, std::cout);
      std::cout << "record: " << f.out << '\n';
    } else {
      const mpc::RunSummary& s = result.summary;
      int total = 0;
      for (int n : s.solves) total += n;
      std::cout << "seed " << f.checked.scenario.seed << ": " << total << " solves, centroid "
                << steady_text(s.centroid_error_m) << " m, pairwise "
                << steady_text(s.pairwise_error_m) << " m after " << number_text(s.steady_after_s)
                << " s; record " << f.out << '\n';
    }
    summaries.push_back(result.summary);
  }
  if (!seeds.empty()) print_spread(summaries, std::cout);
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
  add_seed_option(*cmd, options.seed, "Seed, 0..2^63-1 (default: the scenario's)");
  cmd->add_option("--seeds", options.seeds,
                  "Fly once per seed, e.g. 1-10 or 1,4,9: one record per seed (ending in "
                  "-s<seed>), then the median and range of the solves and errors");
  add_set_option(*cmd, options.overrides);
  cmd->add_option("--threads", options.threads,
                  "Agents solved in parallel per instant (default 1)");
  cmd->add_option("--out", options.out,
                  "Record file (default results/<scenario>[-<variant>]-<controller>[-<hash>].json, "
                  "the hash of --set, --trigger, --solver and --seed when any is given; a "
                  "folder: that name inside it); a file holding another run's record is refused "
                  "unless --force");
  cmd->add_flag("--force", options.force, "Replace --out even when it holds another run's record");
  cmd->add_option("--capture", options.capture,
                  "Save the local FHOCPs the loop solves into this folder (etdmpc.fhocp/1 JSON, "
                  "see docs/fhocp-format.md)");
  cmd->add_option("--capture-every", options.capture_every,
                  "With --capture: only the solves of every k-th instant (default 1: all)");
  cmd->callback([cmd] { run(options, *cmd); });
}

}  // namespace etdmpc::apps
