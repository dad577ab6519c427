#include "mpc/run_summary.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/json_reader.hpp"
#include "mpc/topology_repair.hpp"

namespace etdmpc::mpc {
namespace {

using nlohmann::json;

/// Whether instant time t is in the steady window (the same instant as steady_after even when
/// t_c = c * delta rounds a hair below it).
bool in_window(double t, double steady_after) { return t >= steady_after - 1e-9; }

ErrorSummary error_summary(const std::vector<double>& t, const std::vector<double>& e,
                           double steady_after) {
  ErrorSummary s;
  double squares = 0.0;
  int count = 0;
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (!in_window(t[k], steady_after)) continue;
    s.max_steady = std::max(s.max_steady.value_or(0.0), e[k]);
    squares += e[k] * e[k];
    ++count;
  }
  if (count > 0) s.rms_steady = std::sqrt(squares / count);
  s.final = e.empty() ? 0.0 : e.back();
  return s;
}

std::optional<double> settle_time(const FormationErrors& f, double centroid_threshold,
                                  double pairwise_threshold) {
  std::size_t k = f.t.size();
  while (k > 0 && f.centroid[k - 1] < centroid_threshold &&
         f.pairwise[k - 1] < pairwise_threshold) {
    --k;
  }
  if (k == f.t.size()) return std::nullopt;  // above a threshold at the last instant
  return f.t[k];
}

std::optional<double> chattering_index(const ClosedLoopResult& run,
                                       const problems::UnicycleLimits& limits,
                                       double steady_after) {
  int jumps = 0, pairs = 0;
  for (const auto& agent : run.steps) {
    for (std::size_t c = 1; c < agent.size(); ++c) {
      if (!in_window(agent[c - 1].t, steady_after) || agent[c].fault == "lost") continue;
      ++pairs;
      const double da = std::abs(agent[c].control.a - agent[c - 1].control.a);
      const double dw = std::abs(agent[c].control.omega - agent[c - 1].control.omega);
      jumps += da >= 1.5 * limits.a_max || dw >= 1.5 * limits.omega_max;
    }
  }
  if (pairs == 0) return std::nullopt;
  return static_cast<double>(jumps) / pairs;
}

json optional_json(const std::optional<double>& x) { return x ? json(*x) : json(nullptr); }

std::optional<double> optional_number(const json& value, const std::string& path) {
  if (value.is_null()) return std::nullopt;
  return expect_finite_number(value, path);
}

json error_json(const ErrorSummary& e) {
  return {{"max_steady", optional_json(e.max_steady)},
          {"rms_steady", optional_json(e.rms_steady)},
          {"final", e.final}};
}

ErrorSummary error_from_json(const json& value, const std::string& path) {
  JsonObjectReader r(value, path);
  ErrorSummary e;
  e.max_steady = optional_number(r.value("max_steady"), join_path(path, "max_steady"));
  e.rms_steady = optional_number(r.value("rms_steady"), join_path(path, "rms_steady"));
  e.final = r.number("final");
  r.finish();
  return e;
}

std::vector<int> int_list(const json& value, const std::string& path) {
  std::vector<int> out;
  const json& array = expect_array(value, path);
  for (std::size_t k = 0; k < array.size(); ++k) {
    out.push_back(static_cast<int>(expect_integer(array[k], index_path(path, k))));
  }
  return out;
}

json network_json(const NetworkCounts& n) {
  return {{"sent", n.sent},
          {"delivered", n.delivered},
          {"lost", n.lost},
          {"dropped", n.dropped},
          {"bytes", n.bytes}};
}

NetworkCounts network_from_json(const json& value, const std::string& path) {
  JsonObjectReader r(value, path);
  NetworkCounts n{r.integer("sent"), r.integer("delivered"), r.integer("lost"),
                  r.integer("dropped"), r.integer("bytes")};
  r.finish();
  return n;
}

json faults_json(const std::vector<RunSummary::FaultEvent>& faults) {
  json out = json::array();
  for (const auto& f : faults) {
    out.push_back(
        {{"agent", f.agent}, {"kind", f.kind}, {"from_s", f.from_s}, {"happened", f.happened}});
  }
  return out;
}

std::vector<RunSummary::FaultEvent> faults_from_json(const json& value, const std::string& path) {
  std::vector<RunSummary::FaultEvent> faults;
  const json& array = expect_array(value, path);
  for (std::size_t k = 0; k < array.size(); ++k) {
    JsonObjectReader r(array[k], index_path(path, k));
    RunSummary::FaultEvent f;
    f.agent = static_cast<int>(r.integer("agent"));
    f.kind = r.string("kind");
    f.from_s = r.number("from_s");
    f.happened = r.boolean("happened");
    r.finish();
    faults.push_back(f);
  }
  return faults;
}

RunSummary::Detection detection_summary(const problems::Scenario& scenario,
                                        const ClosedLoopResult& run, const FormationErrors& f) {
  RunSummary::Detection d;
  const auto seen = [](double t) {
    return std::isnan(t) ? std::nullopt : std::optional<double>(t);
  };
  for (std::size_t g = 0; g < run.first_declared_s.size(); ++g) {
    if (std::isnan(run.first_declared_s[g])) continue;
    d.declared.push_back(
        {scenario.agents[g].id, seen(run.first_declared_s[g]), seen(run.all_declared_s[g])});
  }
  d.false_declarations = run.false_declarations;
  double declared = std::numeric_limits<double>::infinity();
  for (const problems::Fault& fault : scenario.faults) {
    const double t = run.first_declared_s[fault.agent];
    if (!std::isnan(t)) declared = std::min(declared, t);
  }
  if (std::isfinite(declared)) {
    std::size_t k = f.t.size();
    while (k > 0 && f.t[k - 1] >= declared &&
           f.centroid[k - 1] <= 2.0 * scenario.metrics.centroid_threshold &&
           f.pairwise[k - 1] <= 2.0 * scenario.metrics.pairwise_threshold) {
      --k;
    }
    if (k < f.t.size()) d.reformed_after_s = f.t[k] - declared;
  }
  if (std::isfinite(run.least_separation_to_silent)) {
    d.least_separation_to_silent_m = run.least_separation_to_silent;
  }
  return d;
}

json detection_json(const RunSummary::Detection& d) {
  json declared = json::array();
  for (const auto& e : d.declared) {
    declared.push_back({{"agent", e.agent},
                        {"first_s", optional_json(e.first_s)},
                        {"all_s", optional_json(e.all_s)}});
  }
  return {{"declared", declared},
          {"false_declarations", d.false_declarations},
          {"reformed_after_s", optional_json(d.reformed_after_s)},
          {"least_separation_to_silent_m", optional_json(d.least_separation_to_silent_m)}};
}

RunSummary::Detection detection_from_json(const json& value, const std::string& path) {
  JsonObjectReader r(value, path);
  RunSummary::Detection d;
  const std::string p = join_path(path, "declared");
  const json& array = expect_array(r.value("declared"), p);
  for (std::size_t k = 0; k < array.size(); ++k) {
    const std::string q = index_path(p, k);
    JsonObjectReader e(array[k], q);
    RunSummary::Detection::Declared entry;
    entry.agent = static_cast<int>(e.integer("agent"));
    entry.first_s = optional_number(e.value("first_s"), join_path(q, "first_s"));
    entry.all_s = optional_number(e.value("all_s"), join_path(q, "all_s"));
    e.finish();
    d.declared.push_back(entry);
  }
  d.false_declarations = r.integer("false_declarations");
  d.reformed_after_s =
      optional_number(r.value("reformed_after_s"), join_path(path, "reformed_after_s"));
  d.least_separation_to_silent_m = optional_number(r.value("least_separation_to_silent_m"),
                                                   join_path(path, "least_separation_to_silent_m"));
  r.finish();
  return d;
}

}  // namespace

FormationErrors formation_errors(const problems::Scenario& scenario, const ClosedLoopResult& run) {
  FormationErrors f;
  const std::size_t instants = run.steps.empty() ? 0 : run.steps.front().size();
  const auto edges = scenario.edges();
  const bool silent_leaves = scenario.fault_detection.enabled;
  std::vector<std::vector<int>> neighbors;
  for (const auto& a : scenario.agents) neighbors.push_back(a.neighbors);
  const auto in_formation = [&](std::size_t i, std::size_t c) {
    const std::string& fault = run.steps[i][c].fault;
    return fault != "lost" && !(silent_leaves && fault == "silent");
  };
  for (std::size_t c = 0; c < instants; ++c) {
    const double t = run.steps.front()[c].t;
    Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
    Eigen::Vector2d slot_sum = Eigen::Vector2d::Zero();
    std::size_t flying = 0;
    for (std::size_t i = 0; i < run.steps.size(); ++i) {
      if (!in_formation(i, c)) continue;
      centroid += Eigen::Vector2d(run.steps[i][c].state.px, run.steps[i][c].state.py);
      ++flying;
    }
    // The centre of the formation as planned (the passage plan moves it with the slots).
    Eigen::Vector2d target = scenario.formation_center(t);
    if (flying < run.steps.size() && flying > 0) {  // some are lost: those left have a centre
      target = scenario.reference.position(t);
      Eigen::Vector2d shift_sum = Eigen::Vector2d::Zero();
      for (std::size_t i = 0; i < run.steps.size(); ++i) {
        if (!in_formation(i, c)) continue;
        slot_sum += scenario.slots[i];
        shift_sum += scenario.slot_shift(static_cast<int>(i), t);
      }
      target += scenario.offset_at(slot_sum / static_cast<double>(flying), t);
      if (scenario.plans_passages()) {
        target += scenario.formation_center(t) - scenario.reference.position(t) +
                  shift_sum / static_cast<double>(flying);
      }
    }
    centroid /= static_cast<double>(std::max<std::size_t>(flying, 1));
    double pair = 0.0;
    const auto pair_error = [&](int i, int j) {
      const auto& zi = run.steps[i][c].state;
      const auto& zj = run.steps[j][c].state;
      const Eigen::Vector2d desired = scenario.planned_slot_difference(i, j, t);
      pair = std::max(pair, (Eigen::Vector2d(zi.px - zj.px, zi.py - zj.py) - desired).norm());
    };
    if (silent_leaves && flying < run.steps.size()) {
      // With detection, over the topology repaired round the UAVs out of the formation (as the
      // UAVs left fly it once they all hold them lost: mpc/topology_repair.hpp).
      std::vector<char> out(run.steps.size(), 0);
      for (std::size_t i = 0; i < out.size(); ++i) out[i] = in_formation(i, c) ? 0 : 1;
      for (int i = 0; i < static_cast<int>(out.size()); ++i) {
        if (out[i]) continue;
        for (const int j : repaired_neighbors(neighbors, i, out)) {
          if (j > i) pair_error(i, j);
        }
      }
    } else {
      for (const auto& [i, j] : edges) {
        if (in_formation(i, c) && in_formation(j, c)) pair_error(i, j);
      }
    }
    f.t.push_back(t);
    f.centroid.push_back(flying == 0 ? 0.0 : (centroid - target).norm());
    f.pairwise.push_back(pair);
  }
  return f;
}

json to_json(const std::vector<PassageMetrics>& passages) {
  json out = json::array();
  for (const PassageMetrics& m : passages) {
    out.push_back({{"zone", m.zone},
                   {"entry_s", m.entry_s},
                   {"exit_s", m.exit_s},
                   {"errors_from_s", m.errors_from_s},
                   {"max_centroid_error_m", m.max_centroid_m},
                   {"max_pairwise_error_m", m.max_pairwise_m},
                   {"rejoin_s", optional_json(m.rejoin_s)},
                   {"least_zone_clearance_m", optional_json(m.least_clearance_m)},
                   {"least_separation_m", optional_json(m.least_separation_m)},
                   {"escape_periods", m.escape_periods}});
  }
  return out;
}

std::vector<PassageMetrics> passage_metrics_from_json(const json& value, const std::string& path) {
  const json& array = expect_array(value, path);
  std::vector<PassageMetrics> out;
  for (std::size_t k = 0; k < array.size(); ++k) {
    const std::string p = index_path(path, k);
    JsonObjectReader r(array[k], p);
    PassageMetrics m;
    m.zone = static_cast<int>(r.integer("zone"));
    m.entry_s = r.number("entry_s");
    m.exit_s = r.number("exit_s");
    m.errors_from_s = r.number("errors_from_s");
    m.max_centroid_m = r.number("max_centroid_error_m");
    m.max_pairwise_m = r.number("max_pairwise_error_m");
    m.rejoin_s = optional_number(r.value("rejoin_s"), join_path(p, "rejoin_s"));
    m.least_clearance_m =
        optional_number(r.value("least_zone_clearance_m"), join_path(p, "least_zone_clearance_m"));
    m.least_separation_m =
        optional_number(r.value("least_separation_m"), join_path(p, "least_separation_m"));
    m.escape_periods = static_cast<int>(r.integer("escape_periods"));
    r.finish();
    out.push_back(m);
  }
  return out;
}

std::int64_t RunSummary::total_solves() const {
  std::int64_t total = 0;
  for (int s : solves) total += s;
  return total;
}

std::optional<double> RunSummary::least_zone_clearance() const {
  std::optional<double> least;
  for (const auto& c : min_zone_clearance_m) {
    if (c) least = std::min(least.value_or(*c), *c);
  }
  return least;
}

RunSummary summarize(const problems::Scenario& scenario, const ClosedLoopResult& run) {
  RunSummary s;
  const std::size_t n = run.steps.size();
  s.instants_by_agents_solving.assign(n + 1, 0);
  std::vector<int> solving_per_instant(run.steps.empty() ? 0 : run.steps.front().size(), 0);
  s.inter_solve_periods.assign(1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    int count = 0, avoiding = 0;
    std::optional<std::size_t> last_solve;
    for (std::size_t c = 0; c < run.steps[i].size(); ++c) {
      const StepRecord& step = run.steps[i][c];
      avoiding += step.avoiding;
      s.deferred_decisions += step.deferred;
      if (!step.solved()) continue;
      if (last_solve) {
        const std::size_t gap = c - *last_solve;
        if (s.inter_solve_periods.size() <= gap) s.inter_solve_periods.resize(gap + 1, 0);
        ++s.inter_solve_periods[gap];
      }
      last_solve = c;
      ++count;
      ++solving_per_instant[c];
      auto& row = s.solves_by_condition[step.trigger];
      row.resize(n, 0);
      ++row[i];
      s.solver_seconds += step.solver_seconds;
      s.evaluations += step.evaluations;
      s.failed_solves += !step.solved_usably();
    }
    s.solves.push_back(count);
    s.avoidance_steps.push_back(avoiding);
  }
  for (int k : solving_per_instant) ++s.instants_by_agents_solving[static_cast<std::size_t>(k)];
  s.messages = run.messages;
  s.network = run.network;
  const double delta = scenario.timing.update_period;
  for (const problems::Fault& fault : scenario.faults) {
    RunSummary::FaultEvent e{scenario.agents[fault.agent].id, problems::to_string(fault.kind)};
    const auto& steps = run.steps[fault.agent];
    for (const StepRecord& step : steps) {
      if (!step.fault.empty()) {
        e.from_s = step.t;
        e.happened = true;
        break;
      }
    }
    if (!e.happened) e.from_s = std::ceil(fault.at_s / delta - 1e-9) * delta;
    s.faults.push_back(e);
  }
  s.steady_after_s = scenario.metrics.steady_after;
  const FormationErrors errors = formation_errors(scenario, run);
  s.centroid_error_m = error_summary(errors.t, errors.centroid, s.steady_after_s);
  s.pairwise_error_m = error_summary(errors.t, errors.pairwise, s.steady_after_s);
  s.settle_time_s =
      settle_time(errors, scenario.metrics.centroid_threshold, scenario.metrics.pairwise_threshold);
  s.chattering_index = chattering_index(run, scenario.limits, s.steady_after_s);
  s.passages = passage_metrics(scenario, run, errors);
  for (double c : run.min_zone_clearance) {
    s.min_zone_clearance_m.push_back(std::isfinite(c) ? std::optional<double>(c) : std::nullopt);
  }
  if (const problems::LeastSeparation& l = run.least_separation; std::isfinite(l.distance)) {
    s.least_separation =
        RunSummary::Separation{l.distance, scenario.agents[l.first].id, scenario.agents[l.second].id, l.t};
  }
  if (scenario.fault_detection.enabled)
    s.fault_detection = detection_summary(scenario, run, errors);
  s.wall_seconds = run.wall_seconds;
  return s;
}

std::vector<std::string> RunSummary::warnings() const {
  std::vector<std::string> out;
  if (const std::int64_t total = total_solves(); total > 0 && 2 * failed_solves > total) {
    out.push_back(std::to_string(failed_solves) + " of " + std::to_string(total) +
                  " solves failed (no usable answer): the UAVs flew held plans, so this flight "
                  "does not show the controller at work; check the scenario's numbers (a cost "
                  "that overflows to inf or NaN fails every solve) and the solver's setup");
  }
  return out;
}

json RunSummary::to_json() const {
  json clearance = json::array();
  for (const auto& c : min_zone_clearance_m) clearance.push_back(optional_json(c));
  json out = {
      {"solves", solves},
      {"solves_by_condition", solves_by_condition},
      {"instants_by_agents_solving", instants_by_agents_solving},
      {"inter_solve_periods", inter_solve_periods},
      {"deferred_decisions", deferred_decisions},
      {"failed_solves", failed_solves},
      {"avoidance_steps", avoidance_steps},
      {"messages", messages},
      {"network", network_json(network)},
      {"faults", faults_json(faults)},
      {"steady_after_s", steady_after_s},
      {"settle_time_s", optional_json(settle_time_s)},
      {"chattering_index", optional_json(chattering_index)},
      {"centroid_error_m", error_json(centroid_error_m)},
      {"pairwise_error_m", error_json(pairwise_error_m)},
      {"min_zone_clearance_m", clearance},
      {"least_separation",
       least_separation ? json{{"m", least_separation->m},
                               {"agents", {least_separation->first, least_separation->second}},
                               {"t_s", least_separation->t_s}}
                        : json(nullptr)},
      {"passages", mpc::to_json(passages)},
      {"solver_seconds", solver_seconds},
      {"evaluations", evaluations},
      {"wall_seconds", wall_seconds},
      {"warnings", warnings()}};
  // Only with failure detection on: a record without it reads as it did before it existed.
  if (fault_detection) out["fault_detection"] = detection_json(*fault_detection);
  return out;
}

RunSummary RunSummary::from_json(const json& summary, const std::string& path) {
  JsonObjectReader r(summary, path);
  RunSummary s;
  s.solves = int_list(r.value("solves"), join_path(path, "solves"));
  {
    const std::string p = join_path(path, "solves_by_condition");
    const json& table = r.value("solves_by_condition");
    if (!table.is_object()) throw InputError(p, "expected an object, got " + describe_type(table));
    for (const auto& [name, row] : table.items()) {
      s.solves_by_condition[name] = int_list(row, join_path(p, name));
    }
  }
  s.instants_by_agents_solving = int_list(r.value("instants_by_agents_solving"),
                                          join_path(path, "instants_by_agents_solving"));
  // Records written before these two readings have neither: read as unknown (empty) and 0.
  if (r.has("inter_solve_periods")) {
    s.inter_solve_periods =
        int_list(r.value("inter_solve_periods"), join_path(path, "inter_solve_periods"));
  }
  if (r.has("deferred_decisions")) s.deferred_decisions = r.integer("deferred_decisions");
  s.failed_solves = r.integer("failed_solves");
  s.avoidance_steps = int_list(r.value("avoidance_steps"), join_path(path, "avoidance_steps"));
  s.messages = r.integer("messages");
  // Records written before the network model have neither: every message delivered, no fault.
  if (r.has("network")) {
    s.network = network_from_json(r.value("network"), join_path(path, "network"));
  } else {
    s.network = {s.messages, s.messages, 0, 0, 0};
  }
  if (r.has("faults")) s.faults = faults_from_json(r.value("faults"), join_path(path, "faults"));
  s.steady_after_s = r.number("steady_after_s");
  s.settle_time_s = optional_number(r.value("settle_time_s"), join_path(path, "settle_time_s"));
  s.chattering_index =
      optional_number(r.value("chattering_index"), join_path(path, "chattering_index"));
  s.centroid_error_m =
      error_from_json(r.value("centroid_error_m"), join_path(path, "centroid_error_m"));
  s.pairwise_error_m =
      error_from_json(r.value("pairwise_error_m"), join_path(path, "pairwise_error_m"));
  {
    const std::string p = join_path(path, "min_zone_clearance_m");
    const json& array = expect_array(r.value("min_zone_clearance_m"), p);
    for (std::size_t k = 0; k < array.size(); ++k) {
      s.min_zone_clearance_m.push_back(optional_number(array[k], index_path(p, k)));
    }
  }
  // Records written before the separation was measured have none.
  if (r.has("least_separation") && !r.value("least_separation").is_null()) {
    const std::string p = join_path(path, "least_separation");
    JsonObjectReader l(r.value("least_separation"), p);
    RunSummary::Separation sep;
    sep.m = l.number("m");
    const std::vector<int> pair = int_list(l.value("agents"), join_path(p, "agents"));
    if (pair.size() != 2) throw InputError(join_path(p, "agents"), "expected two UAV ids");
    sep.first = pair[0];
    sep.second = pair[1];
    sep.t_s = l.number("t_s");
    l.finish();
    s.least_separation = sep;
  }
  r.allow("least_separation");
  if (r.has("passages")) {
    s.passages = passage_metrics_from_json(r.value("passages"), join_path(path, "passages"));
  }
  r.allow("passages");
  if (r.has("fault_detection") && !r.value("fault_detection").is_null()) {
    s.fault_detection =
        detection_from_json(r.value("fault_detection"), join_path(path, "fault_detection"));
  }
  r.allow("fault_detection");
  s.solver_seconds = r.number("solver_seconds");
  s.evaluations = r.integer("evaluations");
  s.wall_seconds = r.number("wall_seconds");
  r.allow("warnings");  // derived from the fields above (warnings())
  r.finish();
  return s;
}

}  // namespace etdmpc::mpc
