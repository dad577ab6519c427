#include "bench/sweep_loop.hpp"

#include <algorithm>
#include <set>

#include "bench/statistics.hpp"
#include "bench/study_spec.hpp"
#include "common/did_you_mean.hpp"
#include "common/input_error.hpp"
#include "common/json_path.hpp"
#include "common/json_reader.hpp"
#include "mpc/closed_loop.hpp"
#include "mpc/run_result.hpp"

namespace etdmpc::bench {
namespace {

using nlohmann::json;

/// No spec flies more loops per cell than this (each one flies every seed).
constexpr std::size_t kMaxLoops = 100;

/// A loop's name heads its table and its compromise line: short, and plain.
void check_loop_name(const std::string& name, const std::string& path) {
  const bool plain = std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '-' ||
           c == '_' || c == '.';
  });
  if (name.empty() || name.size() > 64 || !plain) {
    throw InputError(path,
                     "expected a name of 1 to 64 letters, digits, '-', '_' or '.', e.g. "
                     "\"example-1-paper\"");
  }
}

/// Builds the loop's scenario once and checks that it can fly and be judged, naming `path`.
problems::Scenario checked_scenario(const SweepLoop& loop, const std::string& path) {
  read_spec_path(join_path(path, "scenario"), loop.scenario,
                 [&] { read_json_file(loop.scenario); });
  const problems::Scenario s = loop_scenario(loop);
  try {
    mpc::closed_loop_options(s);  // the one validation path, before anything flies
  } catch (const InputError& e) {
    throw InputError(join_path(path, "scenario"), loop.scenario + ": " + e.what());
  }
  const double last_instant = (s.timing.instants() - 1) * s.timing.update_period;
  if (last_instant < s.metrics.steady_after - 1e-9) {
    throw InputError(join_path(path, "scenario"),
                     "the flight (" + json(s.timing.duration).dump() +
                         " s) ends before its steady window (metrics.steady_after_s = " +
                         json(s.metrics.steady_after).dump() +
                         " s), so its errors could not be judged; fly longer or start the "
                         "window earlier");
  }
  return s;
}

/// The loop's fields common to both forms: scenario, variant, set, seeds.
SweepLoop read_loop_fields(JsonObjectReader& l, const std::filesystem::path& base,
                           const std::vector<std::uint64_t>& seeds) {
  SweepLoop loop;
  loop.scenario = resolve_path(base, l.string("scenario"));
  loop.variant = l.string_or("variant", "");
  if (const json* set = l.optional("set")) {
    if (!set->is_object()) {
      throw InputError(join_path(l.path(), "set"), "expected {\"path\": value}");
    }
    loop.overrides = *set;
  }
  loop.seeds = l.has("seeds") ? read_seeds(l.value("seeds"), join_path(l.path(), "seeds")) : seeds;
  return loop;
}

/// The thresholds default to the loop's own trigger thresholds (the paper's eps_O, eps_p), and
/// to the paper's 20 m / 30 m where its trigger has none (Example 2's, the time-triggered one).
void default_thresholds(SweepLoop& loop, const problems::Scenario& s) {
  if (s.trigger.contains("eps_o")) loop.centroid_threshold_m = s.trigger.at("eps_o");
  if (s.trigger.contains("eps_p")) loop.pairwise_threshold_m = s.trigger.at("eps_p");
}

void read_thresholds(JsonObjectReader& l, SweepLoop& loop) {
  const json* t = l.optional("thresholds");
  if (t == nullptr) return;
  JsonObjectReader th(*t, join_path(l.path(), "thresholds"));
  loop.centroid_threshold_m = th.number_or("centroid_m", loop.centroid_threshold_m);
  loop.pairwise_threshold_m = th.number_or("pairwise_m", loop.pairwise_threshold_m);
  th.finish();
  for (const auto& [key, value] : {std::pair{"centroid_m", loop.centroid_threshold_m},
                                   std::pair{"pairwise_m", loop.pairwise_threshold_m}}) {
    if (!(value > 0.0)) throw InputError(join_path(th.path(), key), "expected a distance > 0 m");
  }
}

SweepLoop read_named_loop(const json& value, const std::string& path,
                          const std::filesystem::path& base,
                          const std::vector<std::uint64_t>& seeds) {
  JsonObjectReader l = open_object(
      value, path, {"name", "scenario", "variant", "set", "controller", "seeds", "thresholds"});
  const std::string name = l.string("name");
  check_loop_name(name, join_path(path, "name"));
  SweepLoop loop = read_loop_fields(l, base, seeds);
  loop.name = name;
  loop.controller = l.string_or("controller", "");
  const auto& known = sweep_loop_controllers();
  if (l.has("controller") &&
      std::find(known.begin(), known.end(), loop.controller) == known.end()) {
    throw InputError(join_path(path, "controller"),
                     unknown_name("controller", loop.controller, known) +
                         " (\"distributed\" is the time-triggered one)");
  }
  const problems::Scenario s = checked_scenario(loop, path);
  if (std::find(known.begin(), known.end(), s.controller) == known.end()) {
    throw InputError(join_path(path, "controller"),
                     "the scenario flies the \"" + s.controller +
                         "\" controller; a loop flies \"event\" or \"distributed\": name one");
  }
  default_thresholds(loop, s);
  read_thresholds(l, loop);
  l.finish();
  loop.label = s.name + ", " + s.controller;
  return loop;
}

}  // namespace

problems::Scenario loop_scenario(const SweepLoop& loop) {
  json document = read_json_file(loop.scenario);
  apply_overrides(document, loop.overrides, "closed_loop.set");
  problems::Scenario s = problems::scenario_from_json(document);
  if (!loop.variant.empty()) s = problems::scenario_variant(s, loop.variant);
  if (!loop.controller.empty()) s.controller = loop.controller;
  return s;
}

SweepLoops read_sweep_loops(const json& value, const std::string& path,
                            const std::filesystem::path& base,
                            const std::vector<std::uint64_t>& seeds) {
  SweepLoops out;
  out.canonical = value;
  if (value.is_object()) {  // the one-object form, read as it always was
    JsonObjectReader l(value, path);
    SweepLoop loop = read_loop_fields(l, base, seeds);
    l.finish();
    const problems::Scenario s = checked_scenario(loop, path);
    default_thresholds(loop, s);
    loop.label = s.name + ", " + s.controller;
    out.loops.push_back(std::move(loop));
    return out;
  }
  if (!value.is_array()) {
    throw InputError(path,
                     "expected a list of named loops [{\"name\", \"scenario\", ...}] (or one "
                     "loop object, the older form); got " +
                         describe_type(value));
  }
  if (value.empty() || value.size() > kMaxLoops) {
    throw InputError(path, "expected 1 to " + std::to_string(kMaxLoops) + " loops");
  }
  out.named = true;
  std::set<std::string> names;
  for (std::size_t k = 0; k < value.size(); ++k) {
    const std::string at = index_path(path, k);
    SweepLoop loop = read_named_loop(value[k], at, base, seeds);
    if (!names.insert(loop.name).second) {
      throw InputError(join_path(at, "name"), "\"" + loop.name +
                                                  "\" names an earlier loop too; give each "
                                                  "loop its own name");
    }
    out.canonical[k].erase("thresholds");
    out.loops.push_back(std::move(loop));
  }
  return out;
}

json measure_loop(const SweepLoop& loop, const json& settings, bool named) {
  const problems::Scenario base = loop_scenario(loop);
  std::vector<double> solves, centroid, pairwise, solver_seconds;
  int within = 0;
  for (std::uint64_t seed : loop.seeds) {
    problems::Scenario scenario = base;
    scenario.solver = settings;
    scenario.seed = seed;
    const mpc::RunSummary summary = mpc::fly(scenario, mpc::closed_loop_options(scenario)).summary;
    solves.push_back(static_cast<double>(summary.total_solves()));
    // The spec reader refused flights that end before their steady window.
    const double c = summary.centroid_error_m.max_steady.value();
    const double p = summary.pairwise_error_m.max_steady.value();
    centroid.push_back(c);
    pairwise.push_back(p);
    solver_seconds.push_back(summary.solver_seconds);
    within += c <= loop.centroid_threshold_m && p <= loop.pairwise_threshold_m;
  }
  json part = {
      {"scenario", base.name},
      {"seeds", loop.seeds.size()},
      {"median_solves", median(solves)},
      {"median_centroid_error_m", median(centroid)},
      {"median_pairwise_error_m", median(pairwise)},
      {"median_solver_seconds", median(solver_seconds)},
      {"within_thresholds", static_cast<double>(within) / static_cast<double>(loop.seeds.size())}};
  if (named) {
    part["name"] = loop.name;
    part["controller"] = base.controller;
    part["worst_centroid_error_m"] = *std::max_element(centroid.begin(), centroid.end());
    part["worst_pairwise_error_m"] = *std::max_element(pairwise.begin(), pairwise.end());
    // Solves as a share of the time-triggered controller's (every UAV at every instant).
    part["median_solve_fraction"] =
        median(solves) / (static_cast<double>(base.num_agents()) * base.timing.instants());
    part["by_seed"] = {{"seeds", loop.seeds},
                       {"solves", solves},
                       {"centroid_error_m", centroid},
                       {"pairwise_error_m", pairwise}};
  }
  return part;
}

std::string flight_key(const SweepLoop& loop) {
  json key = problems::to_json(loop_scenario(loop));
  for (const char* label : {"name", "description", "variants"}) key.erase(label);
  return json::array({key, loop.seeds, loop.centroid_threshold_m, loop.pairwise_threshold_m})
      .dump();
}

const json& named_loop_shape() {
  static const json shape = {{"name", "string"},
                             {"median_solves", "number"},
                             {"median_centroid_error_m", "number"},
                             {"median_pairwise_error_m", "number"},
                             {"worst_centroid_error_m", "number"},
                             {"worst_pairwise_error_m", "number"},
                             {"median_solver_seconds", "number"}};
  return shape;
}

json loops_block(const SweepLoops& loops) {
  json block = json::array();
  for (const SweepLoop& l : loops.loops) {
    block.push_back(
        {{"name", l.name},
         {"label", l.label},
         {"thresholds",
          {{"centroid_m", l.centroid_threshold_m}, {"pairwise_m", l.pairwise_threshold_m}}}});
  }
  return block;
}

}  // namespace etdmpc::bench
