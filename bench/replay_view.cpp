#include "bench/replay_view.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "common/input_error.hpp"
#include "common/json_reader.hpp"
#include "mpc/run_result.hpp"
#include "mpc/run_summary.hpp"
#include "problems/scenario.hpp"
#include "solvers/solver.hpp"

namespace etdmpc::bench {
namespace {

using nlohmann::json;

using namespace replay_flags;  // a step's flags, as the page reads them (replay_view.hpp)

std::string schema_of(const json& document) {
  if (!document.is_object()) return "";
  const auto it = document.find("schema");
  return it != document.end() && it->is_string() ? it->get<std::string>() : "";
}

/// Positions are drawn from the record's own numbers (a test compares them to 1e-6 m); what is
/// only drawn (slots, the reference, headings, the series) is rounded, which keeps a page of a
/// thousand UAVs small: 1 cm, 1e-4 rad.
double rounded(double value, double step) { return std::round(value / step) * step; }

/// The record's steps as the closed loop kept them, for the summary's own error functions.
struct ReadSteps {
  mpc::ClosedLoopResult loop;
  std::vector<std::vector<int>> flags;  ///< [agent][instant]
  std::vector<std::string> conditions;  ///< deciding conditions, in order of first appearance
};

ReadSteps read_steps(const json& record, const problems::Scenario& scenario,
                     const std::string& file) {
  ReadSteps out;
  const auto at = [&](const std::string& path) { return file + ": " + path; };
  const auto found = record.find("agents");
  if (found == record.end()) throw InputError(at("agents"), "missing");
  if (!found->is_array()) {
    throw InputError(at("agents"), "expected an array, got " + describe_type(*found));
  }
  const json& agents = *found;
  if (agents.empty()) throw InputError(at("agents"), "no UAVs");
  if (agents.size() != scenario.agents.size()) {
    throw InputError(at("agents"), "holds " + std::to_string(agents.size()) +
                                       " UAV(s) but its scenario has " +
                                       std::to_string(scenario.agents.size()));
  }
  std::map<std::string, int> condition_index;
  std::vector<double> times;
  for (std::size_t a = 0; a < agents.size(); ++a) {
    const std::string path = index_path("agents", a);
    if (!agents[a].is_object()) {
      throw InputError(at(path), "expected an object, got " + describe_type(agents[a]));
    }
    const auto member = [&](const json& object, const char* key,
                            const std::string& where) -> const json& {
      const auto it = object.find(key);
      if (it == object.end()) throw InputError(at(join_path(where, key)), "missing");
      return *it;
    };
    const json& id = member(agents[a], "id", path);
    if (!id.is_number_integer() || id.get<std::int64_t>() != scenario.agents[a].id) {
      throw InputError(at(join_path(path, "id")),
                       "expected " + std::to_string(scenario.agents[a].id) +
                           " (the scenario's UAV in this place), got " + id.dump());
    }
    const json& steps = member(agents[a], "steps", path);
    if (!steps.is_array()) {
      throw InputError(at(path + ".steps"), "expected an array, got " + describe_type(steps));
    }
    if (a == 0 && steps.empty()) throw InputError(at(path + ".steps"), "no update instants");
    if (a > 0 && steps.size() != times.size()) {
      throw InputError(at(path + ".steps"), "holds " + std::to_string(steps.size()) +
                                                " instants, agents[0] " +
                                                std::to_string(times.size()));
    }
    std::vector<mpc::StepRecord> records;
    std::vector<int> flags;
    records.reserve(steps.size());
    flags.reserve(steps.size());
    for (std::size_t k = 0; k < steps.size(); ++k) {
      const std::string where = index_path(path + ".steps", k);
      const json& step = steps[k];
      if (!step.is_object()) {
        throw InputError(at(where), "expected an object, got " + describe_type(step));
      }
      mpc::StepRecord s;
      try {
        s.t = expect_finite_number(member(step, "t", where), "t");
        const json& state = expect_array(member(step, "state", where), "state");
        if (state.size() != 4) throw InputError("state", "expected [px, py, theta, v]");
        s.state.px = expect_finite_number(state[0], "state[0]");
        s.state.py = expect_finite_number(state[1], "state[1]");
        s.state.theta = expect_finite_number(state[2], "state[2]");
        s.state.v = expect_finite_number(state[3], "state[3]");
        const json& fired = expect_array(member(step, "fired", where), "fired");
        for (std::size_t f = 0; f < fired.size(); ++f) {
          s.fired.push_back(expect_string(fired[f], index_path("fired", f)));
        }
        const json& solved = member(step, "solved", where);
        if (!solved.is_boolean()) throw InputError("solved", "expected true or false");
        const auto flag = [&](const char* key) {
          const auto it = step.find(key);
          if (it == step.end()) return false;
          if (!it->is_boolean()) throw InputError(key, "expected true or false");
          return it->get<bool>();
        };
        s.avoiding = flag("avoiding");
        s.deferred = flag("deferred");
        if (step.contains("fault")) s.fault = expect_string(step.at("fault"), "fault");
        int f = 0;
        if (solved.get<bool>()) {
          f |= kSolved;
          const auto solver = step.find("solver");
          if (solver != step.end() && solver->is_object() && solver->contains("status")) {
            const auto status =
                solvers::status_from_string(expect_string(solver->at("status"), "solver.status"));
            if (status && !solvers::is_usable(*status)) f |= kFailed;
          }
        }
        if (s.avoiding) f |= kAvoiding;
        if (s.deferred) f |= kDeferred;
        if (s.fault == "silent") f |= kSilent;
        if (s.fault == "lost") f |= kLost;
        if ((solved.get<bool>() || s.deferred) && s.fired.empty()) {
          // The program never writes this: a solve (or a deferred one) has a deciding condition.
          throw InputError("fired", "empty, but the step solved or deferred a solve");
        }
        if (solved.get<bool>() || s.deferred) {
          const auto [it, added] =
              condition_index.emplace(s.fired.front(), static_cast<int>(out.conditions.size()));
          if (added) out.conditions.push_back(s.fired.front());
          f |= (it->second + 1) << kConditionShift;
        }
        flags.push_back(f);
      } catch (const InputError& e) {
        if (e.path().rfind(file + ": ", 0) == 0) throw;
        throw InputError(at(join_path(where, e.path())), e.reason());
      }
      if (a == 0) {
        if (!times.empty() && !(s.t > times.back())) {
          throw InputError(at(where + ".t"), "instants must increase");
        }
        times.push_back(s.t);
      } else if (s.t != times[k]) {
        throw InputError(at(where + ".t"),
                         "differs from agents[0]'s instant " + json(times[k]).dump());
      }
      records.push_back(std::move(s));
    }
    out.loop.steps.push_back(std::move(records));
    out.flags.push_back(std::move(flags));
  }
  return out;
}

/// The least distance between two of `points`, or NaN with fewer than two: a sweep along the
/// axis they spread most along, which meets few pairs when the UAVs are spread out (a thousand
/// UAVs at every instant; a formation in one column would make a sweep across it quadratic).
double least_separation(std::vector<Eigen::Vector2d> points) {
  if (points.size() < 2) return std::numeric_limits<double>::quiet_NaN();
  Eigen::Vector2d lo = points.front(), hi = points.front();
  for (const auto& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const int axis = hi.x() - lo.x() >= hi.y() - lo.y() ? 0 : 1;
  std::sort(
      points.begin(), points.end(),
      [axis](const Eigen::Vector2d& p, const Eigen::Vector2d& q) { return p[axis] < q[axis]; });
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < points.size(); ++i) {
    for (std::size_t j = i + 1; j < points.size() && points[j][axis] - points[i][axis] < best;
         ++j) {
      best = std::min(best, (points[j] - points[i]).norm());
    }
  }
  return best;
}

json series_json(const std::vector<double>& values, double step) {
  json out = json::array();
  for (double v : values) out.push_back(std::isfinite(v) ? json(rounded(v, step)) : json());
  return out;
}

}  // namespace

json read_run_record(const std::string& file) {
  std::error_code error;
  if (std::filesystem::is_directory(file, error)) {
    throw InputError(file, "is a folder; expected a run record (etdmpc.run/2)");
  }
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file, "cannot open file; check the path");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  if (!json::accept(text)) {
    // A cells file is JSON Lines: say so rather than point at its second line.
    const std::string first_line = text.substr(0, text.find('\n'));
    if (first_line.size() < text.size() && json::accept(first_line)) {
      const json first = json::parse(first_line);
      if (first.is_object() && first.contains("cell")) {
        throw InputError(file,
                         "is a cells file (JSON Lines), not a run record; give one of "
                         "its flights' records (etdmpc.run/2)");
      }
    }
  }
  const json record = parse_json_text(text, file);  // a syntax error: where it is
  const std::string schema = schema_of(record);
  if (schema != "etdmpc.run/2" && schema != "etdmpc.run/1") {
    const std::string got = schema.empty() ? "no schema" : "schema \"" + schema + "\"";
    throw InputError(file + ": schema", "expected a run record (etdmpc.run/2 or /1), got " + got);
  }
  return record;
}

json replay_data(const json& record, const std::string& file) {
  const auto it = record.find("scenario");
  if (it == record.end()) throw InputError(file + ": scenario", "missing");
  problems::Scenario scenario;
  try {
    scenario = problems::scenario_from_json(*it);
  } catch (const InputError& e) {
    throw InputError(file + ": " + join_path("scenario", e.path()),
                     e.reason() +
                         " (the viewer reads the record's scenario as etdmpc reads "
                         "scenarios today)");
  }
  const ReadSteps steps = read_steps(record, scenario, file);
  const auto& all = steps.loop.steps;
  const std::size_t n = all.size();
  const std::size_t instants = all.front().size();

  json times = json::array();
  for (const auto& s : all.front()) times.push_back(s.t);

  // Per UAV: the record's positions as they are, the heading and the planned slot rounded.
  json x = json::array(), y = json::array(), heading = json::array();
  json slot_x = json::array(), slot_y = json::array(), flags = json::array();
  for (std::size_t i = 0; i < n; ++i) {
    json xi = json::array(), yi = json::array(), hi = json::array();
    json sxi = json::array(), syi = json::array();
    for (const auto& s : all[i]) {
      xi.push_back(s.state.px);
      yi.push_back(s.state.py);
      hi.push_back(rounded(s.state.theta, 1e-4));
      // Where the planned formation puts UAV i: the reference, its slot in the frame of t and
      // the passage plan's displacement (as formation_errors measures against).
      const Eigen::Vector2d slot = scenario.formation_center(s.t) +
                                   scenario.offset_at(scenario.slots[i], s.t) +
                                   scenario.slot_shift(static_cast<int>(i), s.t);
      sxi.push_back(rounded(slot.x(), 0.01));
      syi.push_back(rounded(slot.y(), 0.01));
    }
    x.push_back(std::move(xi));
    y.push_back(std::move(yi));
    heading.push_back(std::move(hi));
    slot_x.push_back(std::move(sxi));
    slot_y.push_back(std::move(syi));
    flags.push_back(steps.flags[i]);
  }

  // The reference over the whole flight, a few samples per update period so that turns are
  // round, and the planned formation centre at the instants.
  const double duration = scenario.timing.duration;
  const int samples = std::clamp(static_cast<int>(instants) * 4, 64, 4000);
  json ref_x = json::array(), ref_y = json::array();
  for (int k = 0; k <= samples; ++k) {
    const Eigen::Vector2d p = scenario.reference.position(duration * k / samples);
    ref_x.push_back(rounded(p.x(), 0.01));
    ref_y.push_back(rounded(p.y(), 0.01));
  }
  json center_x = json::array(), center_y = json::array();
  for (const auto& s : all.front()) {
    const Eigen::Vector2d c = scenario.formation_center(s.t);
    center_x.push_back(rounded(c.x(), 0.01));
    center_y.push_back(rounded(c.y(), 0.01));
  }

  // The series under the map, per instant, over the UAVs still in the formation.
  const mpc::FormationErrors errors = mpc::formation_errors(scenario, steps.loop);
  std::vector<double> clearance(instants, std::numeric_limits<double>::quiet_NaN());
  std::vector<double> separation(instants, std::numeric_limits<double>::quiet_NaN());
  std::map<std::string, std::vector<int>> solves;
  for (const std::string& c : steps.conditions) solves[c].assign(instants, 0);
  std::vector<int> deferred(instants, 0), avoiding(instants, 0), failed(instants, 0);
  std::vector<Eigen::Vector2d> points;
  for (std::size_t k = 0; k < instants; ++k) {
    points.clear();
    double least = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < n; ++i) {
      const mpc::StepRecord& s = all[i][k];
      const int f = steps.flags[i][k];
      if (f & kSolved) ++solves[steps.conditions[(f >> kConditionShift) - 1]][k];
      if (f & kDeferred) ++deferred[k];
      if (f & kAvoiding) ++avoiding[k];
      if (f & kFailed) ++failed[k];
      if (f & kLost) continue;
      const Eigen::Vector2d p(s.state.px, s.state.py);
      points.push_back(p);
      for (const auto& z : scenario.zones)
        least = std::min(least, (p - z.center).norm() - z.radius);
    }
    if (!scenario.zones.empty() && std::isfinite(least)) clearance[k] = least;
    separation[k] = least_separation(points);
  }
  json solves_json = json::object();
  for (const auto& [condition, counts] : solves) solves_json[condition] = counts;

  json zones = json::array();
  for (const auto& z : scenario.zones) {
    zones.push_back(
        {{"x", z.center.x()}, {"y", z.center.y()}, {"R", z.radius}, {"d_safe", z.d_safe}});
  }
  json edges = json::array();
  for (const auto& [i, j] : scenario.edges()) edges.push_back({i, j});
  json ids = json::array();
  for (const auto& a : scenario.agents) ids.push_back(a.id);

  // What the summary says that no per-instant field does (messages are only counted in total),
  // read by the summary's own strict reader and written again, so that the page meets only the
  // fields and types it knows. An etdmpc.run/1 summary is laid out otherwise: none is shown.
  json facts = json::object();
  if (schema_of(record) == mpc::kRunRecordSchema) {
    const auto summary = record.find("summary");
    if (summary == record.end()) throw InputError(file + ": summary", "missing");
    mpc::RunSummary read;
    try {
      read = mpc::RunSummary::from_json(*summary);
    } catch (const InputError& e) {
      throw InputError(file + ": " + e.path(), e.reason());
    }
    const json written = read.to_json();
    for (const char* key : {"messages", "network", "settle_time_s", "least_separation",
                            "deferred_decisions", "failed_solves", "faults", "passages"}) {
      if (written.contains(key)) facts[key] = written.at(key);
    }
  }
  const auto seed = record.find("seed");
  const auto text_field = [&](const char* key) {
    const auto f = record.find(key);
    return f != record.end() && f->is_string() ? f->get<std::string>() : std::string();
  };
  // The trigger in a few words: "E3, E4, E6" for the event policy, else its policy's name.
  std::string trigger;
  if (const auto tr = record.find("trigger"); tr != record.end() && tr->is_object()) {
    const auto conditions = tr->find("conditions");
    if (conditions != tr->end() && conditions->is_array()) {
      for (const json& c : *conditions) {
        if (c.is_string()) trigger += (trigger.empty() ? "" : ", ") + c.get<std::string>();
      }
    } else {
      trigger = tr->value("policy", std::string());
    }
  }

  return {{"schema", kReplaySchema},
          {"source", std::filesystem::path(file).filename().string()},
          {"record_schema", schema_of(record)},
          {"scenario", scenario.name},
          {"controller", text_field("controller")},
          {"trigger", trigger},
          {"seed", seed != record.end() && seed->is_number_integer() ? *seed : json()},
          {"delta", scenario.timing.update_period},
          {"horizon", scenario.timing.prediction_horizon},
          {"duration", duration},
          {"times", times},
          {"ids", ids},
          {"x", x},
          {"y", y},
          {"heading", heading},
          {"flags", flags},
          {"conditions", steps.conditions},
          {"slot_x", slot_x},
          {"slot_y", slot_y},
          {"reference", {{"x", ref_x}, {"y", ref_y}}},
          {"center", {{"x", center_x}, {"y", center_y}}},
          {"zones", zones},
          {"edges", edges},
          {"separation_min", scenario.separation.enabled ? json(scenario.separation.min) : json()},
          {"series",
           {{"centroid", series_json(errors.centroid, 1e-3)},
            {"pairwise", series_json(errors.pairwise, 1e-3)},
            {"centroid_threshold", scenario.metrics.centroid_threshold},
            {"pairwise_threshold", scenario.metrics.pairwise_threshold},
            {"solves", solves_json},
            {"deferred", deferred},
            {"avoiding", avoiding},
            {"failed", failed},
            {"zone_clearance", scenario.zones.empty() ? json() : series_json(clearance, 1e-3)},
            {"separation", n < 2 ? json() : series_json(separation, 1e-3)}}},
          {"summary", facts}};
}

std::string script_safe_json(const json& data) {
  // ensure_ascii: no U+2028/U+2029 or bytes a browser might read in another encoding.
  const std::string text = data.dump(-1, ' ', true);
  std::string safe;
  safe.reserve(text.size() + text.size() / 64);
  for (std::size_t k = 0; k < text.size(); ++k) {
    // Inside JSON strings "<" may be written "\u003c", so "</script>" or "<!--" in a scenario's
    // name cannot end or confuse the script element; outside strings JSON has no "<".
    if (text[k] == '<') {
      safe += "\\u003c";
    } else {
      safe += text[k];
    }
  }
  return safe;
}

std::string replay_page(const std::string& page_template, const json& data) {
  static constexpr std::string_view kMarker = "/*ETDMPC_VIEW_DATA*/";
  const std::size_t at = page_template.find(kMarker);
  if (at == std::string::npos) throw std::logic_error("the viewer's page has no data marker");
  return page_template.substr(0, at) + script_safe_json(data) +
         page_template.substr(at + kMarker.size());
}

}  // namespace etdmpc::bench
