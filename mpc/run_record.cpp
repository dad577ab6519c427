#include "mpc/run_record.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "common/build_info.hpp"
#include "problems/local_fhocp.hpp"
#include "problems/no_fly_zone.hpp"

namespace etdmpc::mpc {
namespace {

using nlohmann::json;

/// The instant after which summaries look at steady formation flight (Section IV discusses
/// convergence "before about 18 s" to "40 s").
constexpr double kSteadyAfter = 40.0;

json max_after_and_final(const std::vector<double>& t, const std::vector<double>& e) {
  double worst = 0.0;
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (t[k] >= kSteadyAfter - 1e-9) worst = std::max(worst, e[k]);
  }
  return {{"max_after_40s", worst}, {"final", e.empty() ? 0.0 : e.back()}};
}

json state_json(const problems::UnicycleState<double>& z) { return {z.px, z.py, z.theta, z.v}; }

json steps_json(const std::vector<StepRecord>& steps) {
  json out = json::array();
  for (const StepRecord& s : steps) {
    json step = {{"t", s.t},
                 {"state", state_json(s.state)},
                 {"control", {s.control.a, s.control.omega}},
                 {"solved", s.solved},
                 {"fired", s.fired},
                 {"cost", s.cost}};
    if (s.solved) {
      step["solver"] = {
          {"status", s.status}, {"evaluations", s.evaluations}, {"seconds", s.solver_seconds}};
      if (!solvers::status_from_string(s.status) ||
          !solvers::is_usable(*solvers::status_from_string(s.status))) {
        step["solver"]["message"] = s.message;
      }
    } else {
      step["solver"] = {{"status", "held"}, {"evaluations", 0}, {"seconds", 0.0}};
    }
    out.push_back(std::move(step));
  }
  return out;
}

}  // namespace

FormationErrors formation_errors(const problems::Scenario& scenario, const ClosedLoopResult& run) {
  FormationErrors f;
  const std::size_t instants = run.steps.empty() ? 0 : run.steps.front().size();
  const auto edges = scenario.edges();
  for (std::size_t c = 0; c < instants; ++c) {
    const double t = run.steps.front()[c].t;
    Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
    for (const auto& agent : run.steps)
      centroid += Eigen::Vector2d(agent[c].state.px, agent[c].state.py);
    centroid /= static_cast<double>(run.steps.size());
    double pair = 0.0;
    for (const auto& [i, j] : edges) {
      const auto& zi = run.steps[i][c].state;
      const auto& zj = run.steps[j][c].state;
      const Eigen::Vector2d desired = scenario.slots[i] - scenario.slots[j];  // p_ij^d
      pair = std::max(pair, (Eigen::Vector2d(zi.px - zj.px, zi.py - zj.py) - desired).norm());
    }
    f.t.push_back(t);
    f.centroid.push_back((centroid - scenario.reference.position(t)).norm());
    f.pairwise.push_back(pair);
  }
  return f;
}

double settling_time(const std::vector<double>& t, const std::vector<double>& error,
                     double threshold) {
  if (error.empty() || error.back() >= threshold) return std::numeric_limits<double>::quiet_NaN();
  std::size_t k = error.size();
  while (k > 0 && error[k - 1] < threshold) --k;
  return t[k];
}

json run_summary(const problems::Scenario& scenario, const ClosedLoopResult& run) {
  json solves = json::array();
  std::map<std::string, std::vector<int>> by_condition;
  const std::size_t n = run.steps.size();
  double solver_seconds = 0.0;
  std::int64_t evaluations = 0, failures = 0;
  std::vector<int> solving_per_instant(run.steps.empty() ? 0 : run.steps.front().size(), 0);
  for (std::size_t i = 0; i < n; ++i) {
    int count = 0;
    for (std::size_t c = 0; c < run.steps[i].size(); ++c) {
      const StepRecord& s = run.steps[i][c];
      if (!s.solved) continue;
      ++count;
      ++solving_per_instant[c];
      auto& row = by_condition[s.trigger];
      row.resize(n, 0);
      ++row[i];
      solver_seconds += s.solver_seconds;
      evaluations += s.evaluations;
      const auto status = solvers::status_from_string(s.status);
      failures += !(status && solvers::is_usable(*status));
    }
    solves.push_back(count);
  }
  const FormationErrors errors = formation_errors(scenario, run);
  json clearance = json::array();
  for (double c : run.min_zone_clearance) {
    clearance.push_back(std::isfinite(c) ? json(c) : json(nullptr));
  }
  // How often several agents solve at the same instant (the E4 synchronisation of DESIGN.md).
  std::vector<int> histogram(n + 1, 0);
  for (int k : solving_per_instant) ++histogram[static_cast<std::size_t>(k)];
  return {{"solves", solves},
          {"solves_by_condition", by_condition},
          {"instants_by_agents_solving", histogram},
          {"failed_solves", failures},
          {"messages", run.messages},
          {"centroid_error_m", max_after_and_final(errors.t, errors.centroid)},
          {"pairwise_error_m", max_after_and_final(errors.t, errors.pairwise)},
          {"min_zone_clearance_m", clearance},
          {"solver_seconds", solver_seconds},
          {"evaluations", evaluations},
          {"wall_seconds", run.wall_seconds}};
}

json make_run_record(const problems::Scenario& scenario, const ClosedLoopOptions& options,
                     const ClosedLoopResult& run) {
  json agents = json::array();
  for (std::size_t i = 0; i < run.steps.size(); ++i) {
    agents.push_back({{"id", scenario.agents[i].id}, {"steps", steps_json(run.steps[i])}});
  }
  const json trigger = options.controller == ControllerKind::kEvent ? options.trigger.spec()
                                                                    : json{{"policy", "always"}};
  return {{"schema", "etdmpc.run/1"},
          {"scenario", problems::to_json(scenario)},
          {"controller", to_string(options.controller)},
          {"trigger", trigger},
          {"solver", run.solver_settings},
          {"fhocp",
           {{"gradient", problems::LocalFhocp::kGradientMethod},
            {"zone_model", problems::to_string(scenario.zone_model)}}},
          {"seed", options.seed},
          {"build",
           {{"version", build_info::kVersion},
            {"git_commit", build_info::kGitCommit},
            {"compiler", build_info::kCompiler},
            {"build_type", build_info::kBuildType}}},
          {"agents", agents},
          {"summary", run_summary(scenario, run)}};
}

}  // namespace etdmpc::mpc
