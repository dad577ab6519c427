#include "apps/cli_support.hpp"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "bench/cell_store.hpp"
#include "bench/study_spec.hpp"
#include "common/atomic_file.hpp"
#include "common/input_error.hpp"
#include "common/json_path.hpp"
#include "common/json_reader.hpp"
#include "common/number_text.hpp"
#include "common/printable.hpp"
#include "common/resources.hpp"
#include "mpc/avoidance.hpp"

namespace etdmpc::apps {

nlohmann::json json_argument(const std::string& text, const std::string& option) {
  if (!text.empty() && text.front() == '@') return read_json_file(text.substr(1));
  return parse_json_text(text, option);
}

nlohmann::json load_scenario_document(const std::string& file,
                                      const std::vector<std::string>& overrides) {
  nlohmann::json document = read_json_file(find_input_file(file, "data/scenarios"));
  for (const std::string& assignment : overrides) apply_override(document, assignment);
  return document;
}

problems::Scenario scenario_from_document(const nlohmann::json& document, const std::string& file) {
  try {
    return problems::scenario_from_json(document);
  } catch (const InputError& e) {
    throw InputError(file + ": " + e.path(), e.reason());
  }
}

namespace {

/// "max after 40 s 12.3 m, final 4.5 m", or what stands in for a window the flight never reached.
void print_error(const char* what, const mpc::ErrorSummary& e, double steady_after,
                 std::ostream& out) {
  out << "  " << what << " error: ";
  if (e.max_steady) {
    out << "max after " << number_text(steady_after) << " s " << number_text(*e.max_steady) << " m";
  } else {
    out << "no steady window (the flight ends before " << number_text(steady_after) << " s)";
  }
  out << ", final " << number_text(e.final) << " m\n";
}

}  // namespace

CheckedScenario checked_scenario(const nlohmann::json& document, const std::string& file) {
  CheckedScenario checked{scenario_from_document(document, file), {}};
  try {
    checked.options = mpc::closed_loop_options(checked.scenario);
  } catch (const InputError& e) {
    throw InputError(file + ": " + e.path(), e.reason());
  }
  warn_about_unsafe_zones(checked.scenario, file);
  return checked;
}

CheckedScenario load_checked_scenario(const std::string& file,
                                      const std::vector<std::string>& overrides) {
  return checked_scenario(load_scenario_document(file, overrides), file);
}

namespace {
std::vector<std::string>& pending_warnings() {
  static std::vector<std::string> lines;
  return lines;
}
}  // namespace

std::string output_file(const std::string& out, const std::string& default_path) {
  if (out.empty()) return default_path;
  std::error_code error;
  if (out.back() == '/' || std::filesystem::is_directory(out, error)) {
    return (std::filesystem::path(out) / std::filesystem::path(default_path).filename()).string();
  }
  return out;
}

std::string summary_path(const std::string& cells_file) {
  const std::string suffix = ".jsonl";
  const std::size_t n = cells_file.size(), k = suffix.size();
  const bool has = n > k && cells_file.compare(n - k, k, suffix) == 0;
  return (has ? cells_file.substr(0, n - k) : cells_file) + ".summary.json";
}

void warn(const std::string& text) {
  // The same warning twice (a scenario checked once per seed) is said once.
  const std::string line = "warning: " + text;
  auto& lines = pending_warnings();
  if (std::find(lines.begin(), lines.end(), line) == lines.end()) lines.push_back(line);
}

void print_warnings() {
  for (const std::string& line : pending_warnings()) std::cerr << printable(line) << '\n';
  pending_warnings().clear();
}

void drop_warnings() { pending_warnings().clear(); }

void warn_about_unsafe_zones(const problems::Scenario& scenario, const std::string& file) {
  // What the passage plan cannot do (zones that leave no lane, a reference too fast to move
  // sideways): the flight goes ahead, kept out by the penalty and the escape turn.
  if (scenario.passage_plan != nullptr) {
    for (const std::string& w : scenario.passage_plan->warnings()) {
      warn(file + ": passage_plan: " + w);
    }
  }
  if (!scenario.safety.warn_unsafe_zones) return;
  for (const mpc::UnsafeZoneSetting& u : mpc::unsafe_zone_settings(scenario)) {
    warn(file + ": " + index_path("zones", u.zone) + ".d_safe: " + u.reason);
  }
}

void print_run_summary(const mpc::RunResult& run, std::ostream& out) {
  const mpc::RunSummary& s = run.summary;
  out << run.scenario.name << ": " << mpc::to_string(run.controller);
  if (run.trigger.value("policy", "") == "event") {
    std::string names;
    for (const auto& c : run.trigger["conditions"])
      names += (names.empty() ? "" : ",") + c.get<std::string>();
    out << " (" << names << ")";
  }
  out << ", solver " << run.loop.solver_settings.value("backend", "?") << ", seed " << run.seed
      << "; " << number_text(run.scenario.timing.duration) << " s flown in "
      << number_text(s.wall_seconds) << " s\n";
  out << "  solves per UAV:";
  for (std::size_t i = 0; i < s.solves.size(); ++i) {
    out << "  " << run.scenario.agents[i].id << ": " << s.solves[i];
  }
  out << "  (of " << run.loop.steps.front().size() << " instants)\n";
  print_error("centroid", s.centroid_error_m, s.steady_after_s, out);
  print_error("pairwise", s.pairwise_error_m, s.steady_after_s, out);
  if (s.least_zone_clearance()) {
    nlohmann::json clearance = nlohmann::json::array();
    for (const auto& c : s.min_zone_clearance_m)
      clearance.push_back(c ? nlohmann::json(*c) : nullptr);
    out << "  least zone clearance per UAV (m): " << json_text(clearance) << '\n';
  }
  if (s.least_separation) {
    out << "  least separation " << number_text(s.least_separation->m) << " m (UAVs "
        << s.least_separation->first << " and " << s.least_separation->second << " at "
        << number_text(s.least_separation->t_s) << " s)\n";
  }
  out << "  solver time " << number_text(s.solver_seconds) << " s, " << s.evaluations
      << " evaluations, " << s.messages << " messages\n";
}

void add_set_option(CLI::App& command, std::vector<std::string>& overrides) {
  command.add_option("--set", overrides, "Override a scenario field: path=value (repeatable)")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
}

void add_seed_option(CLI::App& command, std::int64_t& seed, const std::string& help) {
  command.add_option_function<std::string>(
      "--seed", [&seed](const std::string& text) { seed = bench::parse_seed(text, "--seed"); },
      help);
}

void add_mpi_flag(CLI::App& command, bool& mpi) {
  command.add_flag("--mpi", mpi,
                   "Run the cells over the ranks of mpirun or srun: rank 0 hands them out, "
                   "largest first, and writes the cells file; --threads per rank "
                   "(docs/cluster.md)");
}

std::unique_ptr<mpi::World> join_world(bool mpi) {
  return mpi ? std::make_unique<mpi::World>() : nullptr;
}

void check_threads(int threads) {
  if (threads < 1 || threads > kMaxThreads) {
    throw InputError("--threads", "expected a whole number in 1.." + std::to_string(kMaxThreads) +
                                      ", got " + std::to_string(threads));
  }
}

void warn_no_effect(const std::string& option, const std::string& why) {
  warn(option + " has no effect " + why);
}

void ProgressLine::update(const std::string& text) {
  if (!terminal_) {
    std::cerr << text << '\n';
    return;
  }
  width_ = std::max(width_, text.size());
  std::cerr << '\r' << text << std::string(width_ - text.size(), ' ') << std::flush;
  open_ = true;
}

void ProgressLine::end() {
  if (!open_) return;
  std::cerr << '\n' << std::flush;
  open_ = false;
}

void print_resume_notice(int done, int todo, int total, const std::string& file, int threads,
                         bool threads_given) {
  if (done > 0) {
    std::cerr << "resuming: " << done << " of " << total << " cells already in " << file << '\n';
  }
  if (threads_given && threads > 1 && todo <= 1) {
    warn_no_effect("--threads",
                   "(" + std::string(todo == 0 ? "no cell" : "one cell") + " left to do)");
  }
}

std::string short_hash(const nlohmann::json& value) {
  return bench::spec_digest(value).substr(0, 8);
}

std::string json_difference(const std::string& what, const nlohmann::json& a,
                            const nlohmann::json& b) {
  if (a == b) return "";
  const nlohmann::json patch = nlohmann::json::diff(a, b);
  const std::string where = patch.empty() ? std::string() : patch.front().value("path", "");
  return what + " differs" + (where.empty() ? std::string() : " at " + where);
}

void check_overwrite(const std::string& path, const std::string& flag, bool force,
                     const SameRunCheck& same_run) {
  check_output_file(path, flag);  // a folder, a device or an unwritable place: before any work
  std::error_code error;
  if (force || !std::filesystem::exists(path, error)) return;
  std::string difference;
  try {
    difference = same_run(read_json_file(path));
  } catch (const std::exception&) {  // not JSON, or not laid out like this command's output
    difference = "it is not an output of this command";
  }
  if (difference.empty()) return;
  throw InputError(flag, path + " holds the output of another run (" + difference +
                             "); give another --out, or --force to replace it");
}

CLI::Validator study_spec_file() {
  return CLI::Validator(
      [](std::string& file) {
        file = find_input_file(file, "data/studies");
        std::error_code error;
        if (std::filesystem::is_regular_file(file, error)) return std::string();
        return "file does not exist: " + file;
      },
      "FILE");
}

void print_json(const nlohmann::json& value) { std::cout << value.dump(2) << '\n'; }

std::string shell_quote(const std::string& text) {
  std::string out = "'";
  for (char ch : text) {
    if (ch == '\'') {
      out += "'\\''";
    } else {
      out += ch;
    }
  }
  out += "'";
  return out;
}

std::string tool_path(const std::string& script) { return resource_path("tools/" + script); }

void check_plot_tool(const std::string& script, const std::string& python,
                     const std::string& flag) {
  if (!std::filesystem::exists(tool_path(script))) {
    throw InputError(flag, "the plotting tool " + tool_path(script) +
                               " is missing (set ETDMPC_DATA_DIR to the folder holding "
                               "etdmpc's data/ and tools/)");
  }
  std::string probe = shell_quote(python);
  probe += " -c 'import matplotlib, numpy' >/dev/null 2>&1";
  if (std::system(probe.c_str()) != 0) {
    std::string why = python;
    why += " cannot import matplotlib and numpy (Debian: apt-get install python3-matplotlib); ";
    why += "give another interpreter with --python PATH";
    throw InputError("--python", why);
  }
}

}  // namespace etdmpc::apps
