#include "bench/scale.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <limits>
#include <set>
#include <sstream>

#include "bench/machine_info.hpp"
#include "bench/study_spec.hpp"
#include "common/atomic_file.hpp"
#include "common/json_reader.hpp"
#include "mpc/information.hpp"
#include "mpc/run_result.hpp"
#include "problems/scenario_generator.hpp"
#include "solvers/registry.hpp"

namespace etdmpc::bench {
namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;
namespace defaults = problems::generator_defaults;

constexpr const char* kSpecSchema = "etdmpc.scale/1";
constexpr const char* kResultSchema = "etdmpc.scale-result/2";
constexpr int kMaxThreads = 1024;
constexpr double kMaxDuration = 100000.0;  ///< s; a sanity bound (about 28 hours of flight)

/// The generator's option errors name a command-line flag ("--zones"); in a spec they are fields.
InputError as_spec_error(const ScaleSpec& spec, int agents, std::size_t agents_index,
                         const InputError& e) {
  const std::string& flag = e.path();
  std::string field;
  if (flag == "--agents") {
    field = index_path(join_path(spec.file, "agents"), agents_index);
  } else if (flag.rfind("--", 0) == 0) {
    field = join_path(spec.file, flag.substr(2));
  } else {
    field = join_path(spec.file, "agents");
  }
  return InputError(
      field, e.reason() + " (generating the scenario for N = " + std::to_string(agents) + ")");
}

json generated_document(const ScaleSpec& spec, int agents) {
  problems::GeneratorOptions o;
  o.agents = agents;
  o.formation = spec.formation;
  o.topology = topology_for(spec, agents);
  o.zones = spec.zones;
  o.seed = spec.seed;
  return problems::generate_scenario(o);
}

/// The document for one run: the generated scenario with the spec's duration and solver and the
/// controller that flies it.
json run_document(const ScaleSpec& spec, int agents, mpc::ControllerKind controller) {
  json document = generated_document(spec, agents);
  document["timing"]["duration_s"] = spec.duration;
  document["solver"] = spec.solver;
  document["controller"] = mpc::to_string(controller);
  if (controller != mpc::ControllerKind::kEvent) document["trigger"] = {{"policy", "always"}};
  return document;
}

std::vector<int> read_agents(JsonObjectReader& r, const std::string& file) {
  const std::string path = join_path(file, "agents");
  const json& array = expect_array(r.value("agents"), path);
  if (array.empty()) {
    throw InputError(path, "expected a non-empty list of formation sizes N, e.g. [3, 10, 30]");
  }
  std::vector<int> agents;
  for (std::size_t k = 0; k < array.size(); ++k) {
    const std::string p = index_path(path, k);
    const std::int64_t n = expect_integer(array[k], p);
    if (n < 2 || n > defaults::kMaxAgents) {
      throw InputError(p, std::to_string(n) + " UAVs: expected a whole number in [2, " +
                              std::to_string(defaults::kMaxAgents) + "]");
    }
    if (std::find(agents.begin(), agents.end(), static_cast<int>(n)) != agents.end()) {
      throw InputError(p, "N = " + std::to_string(n) + " is listed twice; list each N once");
    }
    agents.push_back(static_cast<int>(n));
  }
  return agents;
}

std::vector<ScaleController> read_controllers(JsonObjectReader& r, const std::string& file) {
  const std::string path = join_path(file, "controllers");
  const json& array = expect_array(r.value("controllers"), path);
  if (array.empty()) {
    throw InputError(path,
                     "expected at least one controller, e.g. "
                     "[{\"label\": \"event\", \"controller\": \"event\", \"max_agents\": 1000}]");
  }
  std::vector<ScaleController> out;
  std::set<std::string> labels;
  for (std::size_t k = 0; k < array.size(); ++k) {
    const std::string p = index_path(path, k);
    JsonObjectReader c(array[k], p);
    ScaleController entry;
    entry.label = c.string("label");
    if (entry.label.empty()) throw InputError(join_path(p, "label"), "expected a non-empty label");
    if (!labels.insert(entry.label).second) {
      throw InputError(join_path(p, "label"),
                       "repeated label \"" + entry.label + "\"; labels must be unique");
    }
    entry.controller =
        mpc::controller_from_string(c.string("controller"), join_path(p, "controller"));
    if (const json* limit = c.optional("max_agents")) {
      const std::int64_t m = expect_integer(*limit, join_path(p, "max_agents"));
      if (m < 2) {
        throw InputError(join_path(p, "max_agents"),
                         std::to_string(m) +
                             ": expected a whole number >= 2 (the largest N "
                             "this controller flies)");
      }
      entry.max_agents = static_cast<int>(std::min<std::int64_t>(m, defaults::kMaxAgents));
    }
    c.finish();
    out.push_back(std::move(entry));
  }
  return out;
}

std::string format_number(double x, int precision) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(precision) << x;
  return out.str();
}

/// About three significant digits, never in exponent notation: 1234, 123, 12.3, 1.23, 0.0123.
std::string format_significant(double x) {
  const double a = std::abs(x);
  if (a >= 100.0 || a == 0.0) return format_number(x, 0);
  const int decimals = std::min(9, 2 - static_cast<int>(std::floor(std::log10(a))));
  return format_number(x, decimals);
}

/// A file-name-safe version of a label.
std::string file_stem(const std::string& text) {
  std::string out;
  for (char ch : text) {
    const bool ok =
        std::isalnum(static_cast<unsigned char>(ch)) || ch == '-' || ch == '_' || ch == '.';
    out += ok ? ch : '-';
  }
  return out;
}

std::string solver_text(const json& settings) {
  std::ostringstream text;
  text << settings.value("backend", "?");
  if (settings.contains("particles") && settings.contains("iterations")) {
    text << ' ' << settings.at("particles").get<int>() << 'x'
         << settings.at("iterations").get<int>();
  } else if (settings.contains("algorithm")) {
    text << ' ' << settings.at("algorithm").get<std::string>();
  }
  return text.str();
}

int max_hops_of(const problems::Scenario& scenario) {
  int worst = 0;
  for (const auto& row : mpc::hop_counts(scenario)) {
    for (int h : row) worst = std::max(worst, h);
  }
  return worst;
}

/// One run, summarised.
json fly_row(const ScaleSpec& spec, int agents, const ScaleController& c, int threads,
             const ScaleOptions& options) {
  const problems::Scenario scenario = scale_scenario(spec, agents, c.controller);
  mpc::ClosedLoopOptions loop = mpc::closed_loop_options(scenario);
  loop.threads = threads;
  const int instants = scenario.timing.instants();
  const std::string who = "N=" + std::to_string(agents) + " " + c.label;
  const auto start = Clock::now();
  auto say = [&](const std::string& line) {
    if (options.progress) options.progress(line);
  };
  say(who + ": flying " + std::to_string(instants) + " instants (" +
      format_number(spec.duration, 1) + " s, " + std::to_string(agents) + " UAVs, " +
      mpc::to_string(c.controller) + ")...");
  // Every 10 % of the instants, but only once a second at most: short runs stay quiet.
  double last_said = 0.0;
  loop.on_instant = [&](int done, int total) {
    if (done >= total || (10 * done) / total == (10 * (done - 1)) / total) return;
    const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
    if (elapsed - last_said < 1.0) return;
    last_said = elapsed;
    say("  " + who + ": " + std::to_string(done) + "/" + std::to_string(total) + " instants (" +
        std::to_string(100 * done / total) + " %), " + format_number(elapsed, 1) + " s");
  };
  const mpc::RunResult run = mpc::fly(scenario, loop);
  const mpc::RunSummary& summary = run.summary;
  const json summary_json = summary.to_json();

  const int threads_used =
      c.controller == mpc::ControllerKind::kCentralized ? 1 : std::min(threads, agents);
  const double wall = summary.wall_seconds;
  const double agent_instants = static_cast<double>(agents) * instants;
  const std::int64_t solves = summary.total_solves();
  const double factor = wall > 0.0 ? spec.duration / wall : 0.0;
  json row = {
      {"agents", agents},
      {"label", c.label},
      {"controller", mpc::to_string(c.controller)},
      {"formation", spec.formation},
      {"topology", topology_for(spec, agents)},
      {"edges", scenario.edges().size()},
      {"max_hops", max_hops_of(scenario)},
      {"instants", instants},
      {"duration_s", spec.duration},
      {"threads_used", threads_used},
      {"wall_seconds", wall},
      {"real_time_factor", factor},
      {"faster_than_real_time", wall < spec.duration},
      {"per_agent_instant_us", wall * threads_used * 1e6 / agent_instants},
      {"per_agent_instant_wall_us", wall * 1e6 / agent_instants},
      // What the thread time holds besides the solver: FHOCP set-up, information exchange,
      // triggers, the plant, and threads waiting on one another.
      {"non_solver_per_agent_instant_us",
       std::max(0.0, wall * threads_used - summary.solver_seconds) * 1e6 / agent_instants},
      {"solves_total", solves},
      // The centralized controller solves one Problem 1 per instant for everyone; the run record
      // marks every agent as solved then, so solves_total is N * instants for it too.
      {"problem_solves", c.controller == mpc::ControllerKind::kCentralized ? instants : solves},
      {"solves_per_agent_mean", static_cast<double>(solves) / agents},
      {"solver_seconds", summary.solver_seconds},
      {"evaluations", summary.evaluations},
      {"messages", summary.messages},
      {"steady_after_s", summary.steady_after_s},
      {"centroid_error_m", summary_json.at("centroid_error_m")},
      {"pairwise_error_m", summary_json.at("pairwise_error_m")},
      {"failed_solves", summary.failed_solves},
  };
  if (!options.records.empty()) {
    const std::string file = (std::filesystem::path(options.records) /
                              (file_stem(spec.name) + "-N" + std::to_string(agents) + "-" +
                               file_stem(c.label) + ".json"))
                                 .string();
    write_file_atomically(file, mpc::run_record(run).dump(1) + "\n");
    row["record"] = file;
  }
  say(who + ": " + format_significant(wall) + " s wall for " + format_number(spec.duration, 1) +
      " s of flight, " + format_significant(factor) + "x real time (" +
      (wall < spec.duration ? "faster" : "slower") + " than real time); " +
      format_significant(row.at("per_agent_instant_us").get<double>()) +
      " us per agent and instant");
  return row;
}

}  // namespace

std::string topology_for(const ScaleSpec& spec, int agents) {
  const std::string prefix = "knn:";
  if (spec.topology.rfind(prefix, 0) != 0) return spec.topology;
  const std::string digits = spec.topology.substr(prefix.size());
  int k = 0;
  const auto [end, error] = std::from_chars(digits.data(), digits.data() + digits.size(), k);
  if (digits.empty() || error != std::errc() || end != digits.data() + digits.size() || k < 1) {
    return spec.topology;  // malformed: the generator says what is expected
  }
  return k > agents - 1 ? prefix + std::to_string(agents - 1) : spec.topology;
}

problems::Scenario scale_scenario(const ScaleSpec& spec, int agents,
                                  mpc::ControllerKind controller) {
  return problems::scenario_from_json(run_document(spec, agents, controller));
}

ScaleSpec read_scale_spec(const std::string& file) {
  const json document = read_json_file(file);
  JsonObjectReader r(document, file);
  ScaleSpec spec;
  spec.file = file;
  const StudyHeader header = read_study_header(r, kSpecSchema);
  spec.name = header.name;
  spec.description = header.description;
  spec.agents = read_agents(r, file);
  spec.formation = r.string("formation");
  spec.topology = r.string("topology");
  const std::int64_t zones = r.integer_or("zones", 0);
  if (zones < 0 || zones > 10000) {
    throw InputError(join_path(file, "zones"),
                     std::to_string(zones) + ": expected a number of no-fly zones in [0, 10000]");
  }
  spec.zones = static_cast<int>(zones);
  spec.seed = r.integer_or("seed", 1);
  if (spec.seed < 0) throw InputError(join_path(file, "seed"), "expected a seed >= 0");
  if (r.has("duration")) {
    const double d = r.number("duration");
    const double periods = d / defaults::kUpdatePeriodS;
    if (!(d > 0.0) || d > kMaxDuration ||
        std::abs(periods - std::round(periods)) > 1e-9 * std::max(1.0, periods)) {
      std::ostringstream what;
      what << d << " s: expected a positive whole multiple of the update period "
           << defaults::kUpdatePeriodS << " s (at most " << kMaxDuration
           << " s), e.g. 108 for 216 instants";
      throw InputError(join_path(file, "duration"), what.str());
    }
    spec.duration = d;
  } else {
    spec.duration = defaults::kDurationS;
  }
  const std::int64_t threads = r.integer_or("threads", 1);
  if (threads < 1 || threads > kMaxThreads) {
    throw InputError(join_path(file, "threads"), std::to_string(threads) +
                                                     ": expected a whole number in [1, " +
                                                     std::to_string(kMaxThreads) + "]");
  }
  spec.threads = static_cast<int>(threads);
  if (const json* solver = r.optional("solver")) {
    solvers::make_solver(*solver, join_path(file, "solver"));  // rejects a bad spec
    spec.solver = *solver;
  }
  spec.controllers = read_controllers(r, file);
  r.finish();
  const std::vector<int> given_order = spec.agents;  // for the index in error paths
  std::sort(spec.agents.begin(), spec.agents.end());
  bool any = false;
  for (const auto& c : spec.controllers) any = any || c.max_agents >= spec.agents.front();
  if (!any) {
    throw InputError(join_path(file, "controllers"),
                     "every controller's max_agents is below the smallest N = " +
                         std::to_string(spec.agents.front()) + ": nothing would be flown");
  }

  // Every N's scenario, generated and read back once now: a spec that would fail for some N fails
  // before anything is flown. (Cheap: generation and reading are O(N^2) at worst, milliseconds
  // for N = 1000, against minutes of flying.)
  for (int n : spec.agents) {
    const std::size_t index = static_cast<std::size_t>(
        std::find(given_order.begin(), given_order.end(), n) - given_order.begin());
    json generated;
    try {
      generated = generated_document(spec, n);
    } catch (const InputError& e) {
      throw as_spec_error(spec, n, index, e);
    }
    if (spec.solver.is_null()) spec.solver = generated.at("solver");
    for (const auto& c : spec.controllers) {
      if (n > c.max_agents) continue;
      try {
        mpc::closed_loop_options(scale_scenario(spec, n, c.controller));
      } catch (const InputError& e) {
        throw InputError(index_path(join_path(file, "agents"), index),
                         "the generated scenario for N = " + std::to_string(n) +
                             " does not validate: " + e.what());
      }
    }
  }

  json controllers = json::array();
  for (const auto& c : spec.controllers) {
    controllers.push_back(
        {{"label", c.label},
         {"controller", mpc::to_string(c.controller)},
         {"max_agents",
          c.max_agents == std::numeric_limits<int>::max() ? json(nullptr) : json(c.max_agents)}});
  }
  spec.canonical = {
      {"schema", kSpecSchema},   {"name", spec.name},           {"description", spec.description},
      {"agents", spec.agents},   {"formation", spec.formation}, {"topology", spec.topology},
      {"zones", spec.zones},     {"seed", spec.seed},           {"duration", spec.duration},
      {"threads", spec.threads}, {"solver", spec.solver},       {"controllers", controllers}};
  return spec;
}

void check_scale_options(const ScaleSpec& spec, const ScaleOptions& options) {
  if (options.threads < 0 || options.threads > kMaxThreads) {
    throw InputError("--threads",
                     "expected a whole number in [1, " + std::to_string(kMaxThreads) + "]");
  }
  if (options.max_agents < 0) {
    throw InputError("--max-agents", "expected a whole number >= 2 (0: no limit)");
  }
  if (options.max_agents > 0 && options.max_agents < spec.agents.front()) {
    throw InputError("--max-agents",
                     std::to_string(options.max_agents) + " is below the smallest N of the spec (" +
                         std::to_string(spec.agents.front()) + "): nothing would be flown");
  }
  if (!options.records.empty() && std::filesystem::exists(options.records) &&
      !std::filesystem::is_directory(options.records)) {
    throw InputError("--records", options.records + " exists and is not a folder");
  }
}

json run_scale(const ScaleSpec& spec, const ScaleOptions& options) {
  check_scale_options(spec, options);
  const int threads = options.threads > 0 ? options.threads : spec.threads;
  const bool limited = options.max_agents > 0;
  const auto start = Clock::now();
  json rows = json::array();
  json skipped = json::array();
  for (int n : spec.agents) {
    for (const ScaleController& c : spec.controllers) {
      std::string reason;
      if (n > c.max_agents) {
        reason = "N = " + std::to_string(n) + " > max_agents = " + std::to_string(c.max_agents);
      } else if (limited && n > options.max_agents) {
        reason =
            "N = " + std::to_string(n) + " > --max-agents " + std::to_string(options.max_agents);
      }
      if (!reason.empty()) {
        skipped.push_back({{"agents", n},
                           {"label", c.label},
                           {"controller", mpc::to_string(c.controller)},
                           {"reason", reason}});
        continue;
      }
      rows.push_back(fly_row(spec, n, c, threads, options));
    }
  }
  return {{"schema", kResultSchema},
          {"spec_file", spec.file},
          {"spec", spec.canonical},
          {"machine", machine_info()},
          {"threads", threads},
          {"max_agents", limited ? json(options.max_agents) : json(nullptr)},
          {"solver", solvers::make_solver(spec.solver, "solver")->settings()},
          {"rows", rows},
          {"skipped", skipped},
          {"wall_seconds", std::chrono::duration<double>(Clock::now() - start).count()}};
}

std::string format_scale_table(const json& result) {
  std::ostringstream out;
  const json& spec = result.at("spec");
  out << "Scaling study " << spec.at("name").get<std::string>() << ": "
      << spec.at("formation").get<std::string>() << " formation, topology "
      << spec.at("topology").get<std::string>() << ", " << spec.at("zones").get<int>()
      << " zone(s), seed " << spec.at("seed").get<std::int64_t>() << ", "
      << format_number(spec.at("duration").get<double>(), 1) << " s flights, solver "
      << solver_text(result.at("solver")) << ", " << result.at("threads").get<int>()
      << " thread(s); machine: " << result.at("machine").value("cpu", "unknown") << "\n"
      << "per-agent us = wall x threads used / (N x instants); non-solver us: the part of it not "
         "spent in the solver; errors are the maximum over the steady window (from the scenario's "
         "metrics.steady_after_s, 40 s; -: the flight ends before it)\n\n"
      << "| agents | controller | topology | max hops | wall s | x real time | per-agent us per "
         "instant | non-solver us | solves/agent | solver s | centroid err m | pairwise err m |\n"
      << "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const json& row : result.at("rows")) {
    // A flight that ends before its steady window has no steady error (null).
    auto error = [&](const char* key) {
      const json& x = row.at(key).at("max_steady");
      return x.is_null() ? std::string("-") : format_number(x.get<double>(), 1);
    };
    out << "| " << row.at("agents").get<int>() << " | " << row.at("label").get<std::string>()
        << " | " << row.at("topology").get<std::string>() << " | " << row.at("max_hops").get<int>()
        << " | " << format_significant(row.at("wall_seconds").get<double>()) << " | "
        << format_significant(row.at("real_time_factor").get<double>()) << " | "
        << format_significant(row.at("per_agent_instant_us").get<double>()) << " | "
        << format_significant(row.at("non_solver_per_agent_instant_us").get<double>()) << " | "
        << format_number(row.at("solves_per_agent_mean").get<double>(), 1) << " | "
        << format_significant(row.at("solver_seconds").get<double>()) << " | "
        << error("centroid_error_m") << " | " << error("pairwise_error_m") << " |\n";
  }
  if (!result.at("skipped").empty()) {
    out << "\nskipped:";
    for (const json& s : result.at("skipped")) {
      out << "\n  N=" << s.at("agents").get<int>() << " " << s.at("label").get<std::string>()
          << " (" << s.at("reason").get<std::string>() << ")";
    }
    out << "\n";
  }
  return out.str();
}

}  // namespace etdmpc::bench
