#include "bench/suite.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <tuple>

#include "bench/statistics.hpp"
#include "bench/study_report.hpp"
#include "bench/study_spec.hpp"
#include "common/atomic_file.hpp"
#include "common/did_you_mean.hpp"
#include "common/json_path.hpp"
#include "common/json_reader.hpp"
#include "mpc/run_result.hpp"
#include "problems/scenario_generator.hpp"

namespace etdmpc::bench {
namespace {

using nlohmann::json;
constexpr const char* kSpecSchema = "etdmpc.suite/1";
constexpr const char* kLineSchema = "etdmpc.suite/1";
constexpr const char* kSummarySchema = "etdmpc.suite-summary/1";
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
/// Scenarios one "generate" entry may make (each is generated and checked when the spec is read).
constexpr int kMaxGenerated = 10000;

/// An axis of the generated family: one value or a non-empty list of distinct values.
std::vector<json> axis(const json& value, const std::string& path) {
  if (!value.is_array()) return {value};
  if (value.empty()) throw InputError(path, "expected at least one value");
  std::vector<json> out;
  for (std::size_t k = 0; k < value.size(); ++k) {
    if (std::find(out.begin(), out.end(), value[k]) != out.end()) {
      throw InputError(index_path(path, k), "repeated value " + value[k].dump());
    }
    out.push_back(value[k]);
  }
  return out;
}

std::string topology_label(std::string topology) {
  std::replace(topology.begin(), topology.end(), ':', '-');
  return topology;
}

/// Every combination of the axes' values, the first axis outermost.
std::vector<std::vector<json>> combinations(const std::vector<std::vector<json>>& axes) {
  std::vector<std::vector<json>> out{{}};
  for (const std::vector<json>& values : axes) {
    std::vector<std::vector<json>> longer;
    for (const std::vector<json>& prefix : out) {
      for (const json& value : values) {
        longer.push_back(prefix);
        longer.back().push_back(value);
      }
    }
    out = std::move(longer);
  }
  return out;
}

/// The generated scenarios of one "generate" entry: every combination, formation outermost.
void read_generated(const json& value, const std::string& path, std::vector<SuiteScenario>& out) {
  JsonObjectReader r(value, path);
  // The axes in loop order, each with its default when absent.
  const std::vector<std::pair<const char*, json>> fields = {
      {"formation", json()},
      {"agents", json()},
      {"zones", json(0)},
      {"zone_placement", "on-track"},
      {"reference", "straight"},
      {"offsets_frame", "world"},
      {"topology", json()},
      {"seed", json(1)},
      {"scatter", json(problems::generator_defaults::kScatter)}};
  std::vector<std::vector<json>> axes;
  for (const auto& [field, fallback] : fields) {
    if (fallback.is_null() || r.has(field)) {
      axes.push_back(axis(r.value(field), join_path(path, field)));
    } else {
      axes.push_back({fallback});
    }
    r.allow(field);
  }
  r.finish();
  const auto at = [&](const char* field) { return join_path(path, field); };
  // Refused before the combinations are made: nine lists of ten values (a 300-byte entry) are
  // 10^9 scenarios, and reading the spec ran out of memory.
  double count = 1.0;
  for (const std::vector<json>& values : axes) count *= static_cast<double>(values.size());
  if (count > kMaxGenerated) {
    std::ostringstream m;
    m << "the combinations of these lists make " << count << " scenarios; expected at most "
      << kMaxGenerated;
    throw InputError(path, m.str());
  }
  for (const std::vector<json>& c : combinations(axes)) {
    // Without zones, where they would be placed makes no difference, nor does the frame of the
    // offsets on a straight reference: fly each such scenario once.
    if (c[2] == json(0) && c[3] != axes[3].front()) continue;
    if (c[4] == json("straight") && c[5] != axes[5].front()) continue;
    problems::GeneratorOptions o;
    o.formation = expect_string(c[0], at("formation"));
    o.agents = static_cast<int>(expect_integer(c[1], at("agents")));
    o.zones = static_cast<int>(expect_integer(c[2], at("zones")));
    o.zone_placement = expect_string(c[3], at("zone_placement"));
    o.reference = expect_string(c[4], at("reference"));
    o.offsets_frame = expect_string(c[5], at("offsets_frame"));
    o.topology = expect_string(c[6], at("topology"));
    o.seed = expect_integer(c[7], at("seed"));
    o.scatter = expect_finite_number(c[8], at("scatter"));
    const bool default_scatter = o.scatter == problems::generator_defaults::kScatter;
    SuiteScenario s;
    try {
      s.document = problems::generate_scenario(o);
    } catch (const InputError& e) {
      // The generator names its command-line flag ("--offsets-frame"); here it is a field.
      std::string field = e.path().rfind("--", 0) == 0 ? e.path().substr(2) : "";
      std::replace(field.begin(), field.end(), '-', '_');
      throw InputError(join_path(path, field), e.reason());
    }
    const bool turning = o.reference == "turning";
    const std::string where = o.zones == 0 ? "" : "-" + o.zone_placement;
    const std::string shape =
        std::string(turning ? "-turning" : "") + (o.offsets_frame == "path" ? "-path" : "");
    s.label = o.formation + "-" + std::to_string(o.agents) + "-" + topology_label(o.topology) +
              "-z" + std::to_string(o.zones) + where + shape +
              (default_scatter ? "" : "-scatter" + std::to_string(std::lround(o.scatter))) + "-s" +
              std::to_string(o.seed);
    s.family = o.formation + " N=" + std::to_string(o.agents) +
               " zones=" + std::to_string(o.zones) + (o.zones == 0 ? "" : " " + o.zone_placement) +
               (turning ? " turning" : "") + (o.offsets_frame == "path" ? " path" : "");
    s.description = {{"generated",
                      {{"formation", o.formation},
                       {"agents", o.agents},
                       {"topology", o.topology},
                       {"zones", o.zones},
                       {"zone_placement", o.zone_placement},
                       {"reference", o.reference},
                       {"offsets_frame", o.offsets_frame},
                       {"scatter", o.scatter},
                       {"seed", o.seed}}}};
    out.push_back(std::move(s));
  }
}

void read_file_entry(const json& value, const std::string& path, const std::filesystem::path& base,
                     std::vector<SuiteScenario>& out) {
  JsonObjectReader r(value, path);
  const std::string file = resolve_path(base, r.string("file"));
  const std::string variant = r.string_or("variant", "");
  SuiteScenario s;
  s.family = r.string_or("family", "files");
  r.finish();
  problems::Scenario scenario;
  read_spec_path(join_path(path, "file"), file,
                 [&] { scenario = problems::read_scenario_file(file); });
  const problems::Scenario flown =
      variant.empty() ? scenario : problems::scenario_variant(scenario, variant);
  s.document = problems::to_json(flown);
  s.document.erase("variants");
  s.label = std::filesystem::path(file).stem().string() + (variant.empty() ? "" : "/" + variant);
  s.description = {{"file", file}, {"variant", variant}};
  out.push_back(std::move(s));
}

/// A configuration's "vary": {"path": [v1, v2, ...], ...}, lists of one length, zipped: one
/// configuration per position, labelled "<label> [path=v, ...]" (the last part of each path).
std::vector<SuiteConfiguration> expand_vary(const SuiteConfiguration& base, const json& vary,
                                            const std::string& path) {
  if (!vary.is_object() || vary.empty()) {
    throw InputError(path,
                     "expected {\"path\": [values...]}, e.g. {\"trigger.eps_o\": [10, 20, 40]}");
  }
  std::size_t count = 0;
  for (const auto& [key, values] : vary.items()) {
    const std::string p = join_path(path, key);
    if (!values.is_array() || values.empty()) {
      throw InputError(p, "expected a non-empty list of values, one configuration each");
    }
    if (count != 0 && values.size() != count) {
      throw InputError(p, "has " + std::to_string(values.size()) + " values, the other paths " +
                              std::to_string(count) +
                              "; the lists are zipped: give each the same length");
    }
    count = values.size();
  }
  std::vector<SuiteConfiguration> out;
  for (std::size_t k = 0; k < count; ++k) {
    SuiteConfiguration c = base;
    c.group = base.label;
    std::string values;
    for (const auto& [key, list] : vary.items()) {
      c.varied[key] = list[k];
      const std::size_t dot = key.rfind('.');
      values += (values.empty() ? "" : ", ") + key.substr(dot == std::string::npos ? 0 : dot + 1) +
                "=" + list[k].dump();
    }
    c.label = base.label + " [" + values + "]";
    out.push_back(std::move(c));
  }
  return out;
}

std::vector<std::string> read_controllers(const json* value, const std::string& path) {
  if (value == nullptr) return {"event"};
  const json& array = expect_array(*value, path);
  if (array.empty()) throw InputError(path, "expected at least one controller");
  std::vector<std::string> out;
  for (std::size_t k = 0; k < array.size(); ++k) {
    const std::string name = expect_string(array[k], index_path(path, k));
    mpc::controller_from_string(name, index_path(path, k));  // a known name
    if (std::find(out.begin(), out.end(), name) != out.end()) {
      throw InputError(index_path(path, k), "\"" + name + "\" is listed twice");
    }
    out.push_back(name);
  }
  return out;
}

std::vector<SuiteConfiguration> read_configurations(const json* value, const std::string& path) {
  if (value == nullptr) return {{"as-given", json::object(), "", json::object(), {}}};
  const json& array = expect_array(*value, path);
  if (array.empty()) throw InputError(path, "expected at least one configuration");
  std::vector<SuiteConfiguration> out;
  std::set<std::string> labels;
  for (std::size_t k = 0; k < array.size(); ++k) {
    const std::string p = index_path(path, k);
    JsonObjectReader r(array[k], p);
    SuiteConfiguration c;
    c.label = r.string("label");
    if (c.label.empty()) throw InputError(join_path(p, "label"), "expected a non-empty label");
    if (const json* set = r.optional("set")) {
      if (!set->is_object()) throw InputError(join_path(p, "set"), "expected {\"path\": value}");
      c.set = *set;
    }
    if (const json* controllers = r.optional("controllers")) {
      c.controllers = read_controllers(controllers, join_path(p, "controllers"));
    }
    std::vector<SuiteConfiguration> expanded{c};
    if (const json* vary = r.optional("vary"))
      expanded = expand_vary(c, *vary, join_path(p, "vary"));
    r.finish();
    for (SuiteConfiguration& e : expanded) {
      if (!labels.insert(e.label).second) {
        throw InputError(join_path(p, "label"), "\"" + e.label +
                                                    "\" is used twice; give each "
                                                    "configuration its own label");
      }
      out.push_back(std::move(e));
    }
  }
  return out;
}

/// The document a cell flies: the scenario with the configuration's overrides, the controller and
/// the run seed.
json cell_document(const SuiteSpec& spec, const SuiteCell& cell, const std::string& where) {
  json document = spec.scenarios[static_cast<std::size_t>(cell.scenario)].document;
  const SuiteConfiguration& configuration =
      spec.configurations[static_cast<std::size_t>(cell.configuration)];
  apply_overrides(document, configuration.set, where);
  apply_overrides(document, configuration.varied, where);
  document["controller"] = cell.controller;
  document["seed"] = cell.seed;
  return document;
}

json optional_json(const std::optional<double>& x) { return x ? json(*x) : json(nullptr); }

/// The flight's solves per deciding condition, summed over agents.
json solves_by_condition(const mpc::RunSummary& s) {
  json out = json::object();
  for (const auto& [name, per_agent] : s.solves_by_condition) {
    std::int64_t total = 0;
    for (int k : per_agent) total += k;
    out[name] = total;
  }
  return out;
}

double number_or_nan(const json& x) { return x.is_number() ? x.get<double>() : kNaN; }

/// The median of values where NaN stands for "never" (larger than every number), or NaN when
/// half or more never happened.
double median_never_last(std::vector<double> values) {
  for (double& v : values) {
    if (std::isnan(v)) v = std::numeric_limits<double>::infinity();
  }
  const double m = median(values);
  return std::isfinite(m) ? m : kNaN;
}

struct Group {
  int runs = 0;
  int settled = 0;  ///< settled by settle_by_s and within the thresholds in the steady window
  int chattering = 0;
  int zone_entries = 0;
  std::int64_t failed_solves = 0;
  std::int64_t escape_turns = 0;
  int escaping_runs = 0;  ///< runs in which the escape turn acted at least once
  double worst_chattering = 0.0;
  double least_separation = std::numeric_limits<double>::infinity();
  int passage_runs = 0;      ///< runs with a zone passage planned
  int passages_within = 0;   ///< ... whose errors stayed within the thresholds in every passage
  int rejoined = 0;          ///< ... back within the thresholds after the last exit, for good
  std::vector<double> rejoin_after_exit;  ///< s, per passage run (NaN: never)
  double least_clearance = std::numeric_limits<double>::infinity();
  std::vector<double> settle, centroid, pairwise, fraction;
};

void add_to(Group& g, const json& line) {
  const json& r = line.at("result");
  ++g.runs;
  const double settle = number_or_nan(r.at("settle_time_s"));
  const double c = number_or_nan(r.at("centroid_error_m").at("max_steady"));
  const double p = number_or_nan(r.at("pairwise_error_m").at("max_steady"));
  const bool within = c <= r.at("thresholds_m").at("centroid").get<double>() &&
                      p <= r.at("thresholds_m").at("pairwise").get<double>();
  g.settled += settle <= line.at("settle_by_s").get<double>() && within;
  g.settle.push_back(settle);
  g.centroid.push_back(c);
  g.pairwise.push_back(p);
  g.fraction.push_back(r.at("solve_fraction").get<double>());
  const double chat = number_or_nan(r.at("chattering_index"));
  if (!std::isnan(chat)) {
    g.worst_chattering = std::max(g.worst_chattering, chat);
    g.chattering += chat >= line.at("chattering_limit").get<double>();
  }
  if (r.at("least_zone_clearance_m").is_number()) {
    const double clear = r.at("least_zone_clearance_m").get<double>();
    g.least_clearance = std::min(g.least_clearance, clear);
    g.zone_entries += clear < 0.0;
  }
  g.failed_solves += r.at("failed_solves").get<std::int64_t>();
  const std::int64_t escapes = r.at("escape_turns").get<std::int64_t>();
  g.escape_turns += escapes;
  g.escaping_runs += escapes > 0;
  // Lines written before the separation and the passages were measured have neither.
  if (const auto sep = r.find("least_separation_m"); sep != r.end() && sep->is_number()) {
    g.least_separation = std::min(g.least_separation, sep->get<double>());
  }
  if (const auto passages = r.find("passages");
      passages != r.end() && passages->is_object() && passages->value("count", 0) > 0) {
    ++g.passage_runs;
    const double in_centroid = number_or_nan(passages->at("max_centroid_error_m"));
    const double in_pairwise = number_or_nan(passages->at("max_pairwise_error_m"));
    g.passages_within += in_centroid <= r.at("thresholds_m").at("centroid").get<double>() &&
                         in_pairwise <= r.at("thresholds_m").at("pairwise").get<double>();
    const double rejoin = number_or_nan(passages->at("rejoin_after_last_exit_s"));
    g.rejoined += !std::isnan(rejoin);
    g.rejoin_after_exit.push_back(rejoin);
  }
}

/// A cell's passage readings: how many, the largest errors in any, the rejoin after the last.
json passages_json(const std::vector<mpc::PassageMetrics>& passages) {
  double centroid = 0.0, pairwise = 0.0;
  int escapes = 0;
  for (const mpc::PassageMetrics& m : passages) {
    centroid = std::max(centroid, m.max_centroid_m);
    pairwise = std::max(pairwise, m.max_pairwise_m);
    escapes += m.escape_periods;
  }
  json rejoin = nullptr;
  if (!passages.empty() && passages.back().rejoin_s) {
    rejoin = *passages.back().rejoin_s - passages.back().exit_s;
  }
  return {{"count", passages.size()},
          {"max_centroid_error_m", centroid},
          {"max_pairwise_error_m", pairwise},
          {"rejoin_after_last_exit_s", rejoin},
          {"escape_periods", escapes}};
}

/// [min, max] of the finite values (runs that never settled are left out), or null.
json range_json(const std::vector<double>& values) {
  const Spread s = spread(values);
  if (s.count == 0) return nullptr;
  return json::array({s.min, s.max});
}

json group_json(const Group& g) {
  return {{"runs", g.runs},
          {"settled", g.settled},
          {"settled_share", g.runs > 0 ? static_cast<double>(g.settled) / g.runs : 0.0},
          {"median_settle_time_s", number_or_null(median_never_last(g.settle))},
          {"median_centroid_error_m", number_or_null(median_never_last(g.centroid))},
          {"median_pairwise_error_m", number_or_null(median_never_last(g.pairwise))},
          {"range_settle_time_s", range_json(g.settle)},
          {"range_centroid_error_m", range_json(g.centroid)},
          {"range_pairwise_error_m", range_json(g.pairwise)},
          {"median_solve_fraction", number_or_null(median(g.fraction))},
          {"worst_chattering_index", g.worst_chattering},
          {"chattering_runs", g.chattering},
          {"zone_entries", g.zone_entries},
          {"least_zone_clearance_m", number_or_null(g.least_clearance)},
          {"failed_solves", g.failed_solves},
          {"escape_turns", g.escape_turns},
          {"escaping_runs", g.escaping_runs},
          {"least_separation_m", number_or_null(g.least_separation)},
          {"passage_runs", g.passage_runs},
          {"passages_within_thresholds", g.passages_within},
          {"rejoined", g.rejoined},
          {"median_rejoin_after_last_exit_s", number_or_null(median_never_last(g.rejoin_after_exit))}};
}

std::string fixed(const json& x, int digits) {
  if (!x.is_number()) return "-";
  std::ostringstream out;
  out << std::fixed << std::setprecision(digits) << x.get<double>();
  return out.str();
}

/// "12.3 [4.5-67.8]": the median and the range of the runs that have a value.
std::string median_and_range(const json& row, const std::string& what, int digits) {
  std::string text = fixed(row.at("median_" + what), digits);
  const json& range = row.at("range_" + what);
  if (range.is_array())
    text += " [" + fixed(range[0], digits) + "-" + fixed(range[1], digits) + "]";
  return text;
}

}  // namespace

SuiteSpec read_suite_spec(const std::string& file) {
  const json document = read_json_file(file);
  const std::filesystem::path base = std::filesystem::path(file).parent_path();
  JsonObjectReader r(document, file);
  const StudyHeader header = read_study_header(r, kSpecSchema);
  SuiteSpec spec;
  spec.file = file;
  spec.name = header.name;
  spec.description = header.description;
  {
    const std::string path = join_path(file, "scenarios");
    const json& entries = expect_array(r.value("scenarios"), path);
    if (entries.empty()) throw InputError(path, "expected at least one scenario entry");
    for (std::size_t k = 0; k < entries.size(); ++k) {
      const std::string p = index_path(path, k);
      if (!entries[k].is_object())
        throw InputError(p, "expected {\"file\": ...} or {\"generate\": ...}");
      if (entries[k].contains("generate")) {
        JsonObjectReader e(entries[k], p);
        read_generated(e.value("generate"), join_path(p, "generate"), spec.scenarios);
        e.finish();
      } else {
        read_file_entry(entries[k], p, base, spec.scenarios);
      }
    }
  }
  json common = json::object();
  if (const json* set = r.optional("set")) {
    if (!set->is_object()) throw InputError(join_path(file, "set"), "expected {\"path\": value}");
    common = *set;
    for (SuiteScenario& s : spec.scenarios) {
      apply_overrides(s.document, common, join_path(file, "set"));
    }
  }
  spec.configurations =
      read_configurations(r.optional("configurations"), join_path(file, "configurations"));
  spec.controllers = read_controllers(r.optional("controllers"), join_path(file, "controllers"));
  spec.seeds = r.has("seeds") ? read_seeds(r.value("seeds"), join_path(file, "seeds"))
                              : std::vector<std::uint64_t>{1};
  r.allow("seeds");
  spec.settle_by_s = r.number_or("settle_by_s", spec.settle_by_s);
  if (!(spec.settle_by_s > 0.0)) {
    throw InputError(join_path(file, "settle_by_s"), "expected a time > 0 s");
  }
  spec.chattering_limit = r.number_or("chattering_limit", spec.chattering_limit);
  if (!(spec.chattering_limit > 0.0) || spec.chattering_limit > 1.0) {
    throw InputError(join_path(file, "chattering_limit"), "expected a fraction in (0, 1]");
  }
  r.finish();

  for (std::size_t s = 0; s < spec.scenarios.size(); ++s) {
    for (std::size_t c = 0; c < spec.configurations.size(); ++c) {
      for (const std::string& controller : controllers_of(spec, spec.configurations[c])) {
        for (std::uint64_t seed : spec.seeds) {
          spec.cells.push_back({static_cast<int>(spec.cells.size()), static_cast<int>(s),
                                static_cast<int>(c), controller, seed});
        }
      }
    }
  }
  // Everything must fly before anything does: each scenario under each configuration and
  // controller goes through the one validation path (mpc::closed_loop_options) as its cells fly
  // it (the seeds change nothing of that; a cell flies no variant of its scenario).
  std::map<std::tuple<int, int, std::string>, double> costs;  // the seeds' cells cost the same
  for (const SuiteCell& cell : spec.cells) {
    if (cell.seed != spec.seeds.front()) continue;
    const std::string where =
        join_path(join_path(file, "configurations"),
                  spec.configurations[static_cast<std::size_t>(cell.configuration)].label);
    try {
      const problems::Scenario scenario =
          problems::scenario_from_json(cell_document(spec, cell, where + ".set"));
      mpc::closed_loop_options(scenario);
      const double agents = scenario.num_agents();
      costs[{cell.scenario, cell.configuration, cell.controller}] =
          agents * scenario.timing.instants() * (cell.controller == "centralized" ? agents : 1.0);
    } catch (const InputError& e) {
      throw InputError(join_path(file, "scenarios"),
                       spec.scenarios[static_cast<std::size_t>(cell.scenario)].label + " under " +
                           spec.configurations[static_cast<std::size_t>(cell.configuration)].label +
                           " (" + cell.controller + "): " + e.what());
    }
  }
  for (SuiteCell& cell : spec.cells) {
    cell.expected_cost = costs.at({cell.scenario, cell.configuration, cell.controller});
  }
  // The digest covers what a cell's measurement depends on, not the name or the targets.
  spec.canonical = json::object();
  for (const char* key : {"scenarios", "set", "configurations", "controllers", "seeds"}) {
    if (document.contains(key)) spec.canonical[key] = document.at(key);
  }
  spec.digest = spec_digest(spec.canonical);
  return spec;
}

const std::vector<std::string>& controllers_of(const SuiteSpec& spec, const SuiteConfiguration& c) {
  return c.controllers.empty() ? spec.controllers : c.controllers;
}

json measure_suite_cell(const SuiteSpec& spec, const SuiteCell& cell,
                        const std::string& records_dir) {
  const auto started = std::chrono::steady_clock::now();
  const SuiteScenario& family = spec.scenarios[static_cast<std::size_t>(cell.scenario)];
  const problems::Scenario scenario =
      problems::scenario_from_json(cell_document(spec, cell, "configurations.set"));
  const mpc::RunResult run = mpc::fly(scenario, mpc::closed_loop_options(scenario));
  const mpc::RunSummary& s = run.summary;
  const int agents = scenario.num_agents();
  const int instants = scenario.timing.instants();
  std::int64_t escapes = 0;
  for (int e : s.avoidance_steps) escapes += e;
  const json summary = s.to_json();
  json result = {
      {"settle_time_s", optional_json(s.settle_time_s)},
      {"thresholds_m",
       {{"centroid", scenario.metrics.centroid_threshold},
        {"pairwise", scenario.metrics.pairwise_threshold}}},
      {"steady_after_s", s.steady_after_s},
      {"centroid_error_m", summary.at("centroid_error_m")},
      {"pairwise_error_m", summary.at("pairwise_error_m")},
      {"solves", s.total_solves()},
      // The centralized controller solves one problem for all: every agent counts as solving.
      {"solve_fraction", static_cast<double>(s.total_solves()) / (agents * instants)},
      {"solves_by_condition", solves_by_condition(s)},
      {"inter_solve_periods", s.inter_solve_periods},
      {"deferred_decisions", s.deferred_decisions},
      {"messages", s.messages},
      {"network", summary.at("network")},
      {"faults", summary.at("faults")},
      {"least_zone_clearance_m", optional_json(s.least_zone_clearance())},
      {"least_separation_m",
       s.least_separation ? json(s.least_separation->m) : json(nullptr)},
      {"passages", passages_json(s.passages)},
      {"chattering_index", optional_json(s.chattering_index)},
      {"failed_solves", s.failed_solves},
      {"escape_turns", escapes},
      {"solver_seconds", s.solver_seconds}};
  // Only with failure detection on: a cell without it reads as before it existed.
  if (summary.contains("fault_detection"))
    result["fault_detection"] = summary.at("fault_detection");
  const SuiteConfiguration& configuration =
      spec.configurations[static_cast<std::size_t>(cell.configuration)];
  json line = {{"schema", kLineSchema},
               {"spec", {{"digest", spec.digest}, {"name", spec.name}}},
               {"cell", cell.index},
               {"scenario", family.label},
               {"family", family.family},
               {"agents", agents},
               {"instants", instants},
               {"configuration", configuration.label},
               {"controller", cell.controller},
               {"seed", cell.seed},
               {"settle_by_s", spec.settle_by_s},
               {"chattering_limit", spec.chattering_limit},
               {"result", result},
               {"wall_seconds",
                std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count()}};
  if (!configuration.group.empty()) {
    line["configuration_group"] = configuration.group;
    line["varied"] = configuration.varied;
  }
  // The record is written after the line is made, so keeping it cannot change the line.
  if (!records_dir.empty()) {
    write_file_atomically(suite_record_file(records_dir, line),
                          mpc::run_record(run).dump(1) + "\n");
  }
  return line;
}

/// The fields of a line that suite_summary reads (measure_suite_cell writes them).
const json& suite_line_shape() {
  static const json shape = {{"family", "string"},
                             {"configuration", "string"},
                             {"controller", "string"},
                             {"settle_by_s", "number"},
                             {"chattering_limit", "number"},
                             {"result",
                              {{"settle_time_s", "number?"},
                               {"centroid_error_m", {{"max_steady", "number?"}}},
                               {"pairwise_error_m", {{"max_steady", "number?"}}},
                               {"thresholds_m", {{"centroid", "number"}, {"pairwise", "number"}}},
                               {"solve_fraction", "number"},
                               {"chattering_index", "number?"},
                               {"least_zone_clearance_m", "number?"},
                               {"failed_solves", "integer"},
                               {"escape_turns", "integer"}}}};
  return shape;
}

std::vector<json> run_suite(const SuiteSpec& spec, const std::string& path,
                            const SuiteOptions& options) {
  const CellStore store(path, kLineSchema, spec.digest, static_cast<int>(spec.cells.size()),
                        suite_line_shape());
  const auto measure = [&](int cell) {
    return measure_suite_cell(spec, spec.cells[static_cast<std::size_t>(cell)], options.records);
  };
  const mpi::World* world = options.ranks.world;
  if (serve_cells(world, store, options.threads, measure)) return {};
  std::vector<json> lines = read_or_dismiss(world, [&] { return store.read(true); });
  std::set<int> done;
  for (const json& l : lines) done.insert(cell_index(l));
  std::vector<int> todo;
  int in_shard = 0, finished = 0;
  for (const SuiteCell& c : spec.cells) {
    if (!options.shard.contains(c.index)) continue;
    ++in_shard;
    if (done.count(c.index) != 0) {
      ++finished;
    } else {
      todo.push_back(c.index);
    }
  }
  if (options.stop_after > 0 && static_cast<int>(todo.size()) > options.stop_after) {
    todo.resize(static_cast<std::size_t>(options.stop_after));
  }
  if (options.starting) options.starting(finished, static_cast<int>(todo.size()), in_shard);
  const auto keep = [&](int, const json& line) {
    lines.push_back(line);
    ++finished;
    if (options.progress) options.progress(finished, in_shard);
  };
  if (world == nullptr) {
    measure_cells(store, todo, options.threads, measure, keep);
    return lines;
  }
  const auto cost = [&](int cell) {
    return spec.cells[static_cast<std::size_t>(cell)].expected_cost;
  };
  const std::vector<RankShare> shares =
      measure_cells_mpi(*world, store, todo, cost, options.threads, measure, keep);
  if (options.ranks.done) options.ranks.done(shares);
  return lines;
}

json suite_summary(const SuiteSpec& spec, const std::vector<json>& lines) {
  std::map<std::string, std::map<std::string, Group>> by_family;  // family -> "config / controller"
  std::map<std::string, Group> overall;
  std::vector<std::string> family_order;
  for (const SuiteScenario& s : spec.scenarios) {
    if (std::find(family_order.begin(), family_order.end(), s.family) == family_order.end()) {
      family_order.push_back(s.family);
    }
  }
  std::set<int> present;
  for (const json& line : lines) {
    present.insert(cell_index(line));
    const std::string key = line.at("configuration").get<std::string>() + " / " +
                            line.at("controller").get<std::string>();
    add_to(by_family[line.at("family").get<std::string>()][key], line);
    add_to(overall[key], line);
  }
  std::vector<std::string> keys;
  for (const SuiteConfiguration& c : spec.configurations) {
    for (const std::string& controller : controllers_of(spec, c))
      keys.push_back(c.label + " / " + controller);
  }
  json families = json::array();
  for (const std::string& family : family_order) {
    json rows = json::array();
    for (const std::string& key : keys) {
      const auto it = by_family[family].find(key);
      if (it == by_family[family].end()) continue;
      json row = group_json(it->second);
      row["configuration"] = key;
      rows.push_back(std::move(row));
    }
    families.push_back({{"family", family}, {"rows", rows}});
  }
  json totals = json::array();
  for (const std::string& key : keys) {
    const auto it = overall.find(key);
    if (it == overall.end()) continue;
    json row = group_json(it->second);
    row["configuration"] = key;
    totals.push_back(std::move(row));
  }
  json missing = json::array();
  for (const SuiteCell& c : spec.cells) {
    if (present.count(c.index) == 0) missing.push_back(c.index);
  }
  return {{"schema", kSummarySchema},
          {"name", spec.name},
          {"digest", spec.digest},
          {"cells", spec.cells.size()},
          {"settle_by_s", spec.settle_by_s},
          {"chattering_limit", spec.chattering_limit},
          {"overall", totals},
          {"families", families},
          {"missing_cells", missing}};
}

std::string format_suite_summary(const json& summary) {
  std::ostringstream out;
  const auto table = [&](const json& rows) {
    out << "| configuration / controller | runs | settled | median settle s | steady centroid m "
           "| steady pairwise m | solve fraction | worst chattering | zone entries | least "
           "clearance m | failed | escape turns (runs) | least separation m | passages: within "
           "thresholds / rejoined, of runs; median rejoin s after the last "
           "|\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const json& r : rows) {
      out << "| " << r.at("configuration").get<std::string>() << " | " << r.at("runs").get<int>()
          << " | " << fixed(r.at("settled_share").get<double>() * 100.0, 0) << " % | "
          << median_and_range(r, "settle_time_s", 1) << " | "
          << median_and_range(r, "centroid_error_m", 1) << " | "
          << median_and_range(r, "pairwise_error_m", 1) << " | "
          << fixed(r.at("median_solve_fraction"), 2) << " | "
          << fixed(r.at("worst_chattering_index"), 3) << " | " << r.at("zone_entries").get<int>()
          << " | " << fixed(r.at("least_zone_clearance_m"), 0) << " | "
          << r.at("failed_solves").get<std::int64_t>() << " | "
          << r.at("escape_turns").get<std::int64_t>() << " (" << r.at("escaping_runs").get<int>()
          << ") | " << fixed(r.at("least_separation_m"), 0) << " | ";
      if (r.at("passage_runs").get<int>() > 0) {
        out << r.at("passages_within_thresholds").get<int>() << " / " << r.at("rejoined").get<int>()
            << ", of " << r.at("passage_runs").get<int>() << "; "
            << fixed(r.at("median_rejoin_after_last_exit_s"), 1);
      } else {
        out << "-";
      }
      out << " |\n";
    }
  };
  out << "Formation suite " << summary.at("name").get<std::string>()
      << ": settled = settle time <= " << summary.at("settle_by_s").get<double>()
      << " s and steady maxima within the scenario's thresholds; medians over runs (- : half or "
         "more never settled) [and the range of the runs with a value]; solve fraction: solves / "
         "(N x instants), 1 for time-triggered; "
         "zone entries: runs with a UAV inside a zone on the plant\n\nAll scenarios:\n\n";
  table(summary.at("overall"));
  for (const json& f : summary.at("families")) {
    out << "\n" << f.at("family").get<std::string>() << ":\n\n";
    table(f.at("rows"));
  }
  if (!summary.at("missing_cells").empty()) {
    out << "\nIncomplete: " << summary.at("missing_cells").size() << " cells missing\n";
  }
  return out.str();
}

}  // namespace etdmpc::bench
