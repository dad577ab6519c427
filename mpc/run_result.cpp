#include "mpc/run_result.hpp"

#include <utility>

#include "common/build_info.hpp"
#include "problems/local_fhocp.hpp"

namespace etdmpc::mpc {
namespace {

using nlohmann::json;

json state_json(const problems::UnicycleState<double>& z) { return {z.px, z.py, z.theta, z.v}; }

json steps_json(const std::vector<StepRecord>& steps) {
  json out = json::array();
  for (const StepRecord& s : steps) out.push_back(step_json(s));
  return out;
}

}  // namespace

json step_json(const StepRecord& s) {
  json step = {{"t", s.t},
               {"state", state_json(s.state)},
               {"control", {s.control.a, s.control.omega}},
               {"solved", s.solved()},
               {"fired", s.fired},
               {"cost", s.cost}};
  if (s.avoiding) step["avoiding"] = true;
  if (s.deferred) step["deferred"] = true;
  if (!s.fault.empty()) step["fault"] = s.fault;
  if (s.solved()) {
    step["solver"] = {{"status", solvers::to_string(*s.solver_status)},
                      {"evaluations", s.evaluations},
                      {"seconds", s.solver_seconds}};
    if (!s.solved_usably()) step["solver"]["message"] = s.message;
  } else {
    step["solver"] = {{"status", "held"}, {"evaluations", 0}, {"seconds", 0.0}};
  }
  return step;
}

RunResult fly(const problems::Scenario& scenario, const ClosedLoopOptions& options) {
  ClosedLoop loop(scenario, options);
  loop.run();
  return finish(std::move(loop));
}

RunResult finish(ClosedLoop&& loop) {
  RunResult run;
  run.scenario = loop.scenario();
  run.controller = loop.options().controller;
  run.trigger = run.controller == ControllerKind::kEvent ? loop.options().trigger.spec()
                                                         : json{{"policy", "always"}};
  run.seed = loop.options().seed;
  run.loop = std::move(loop).take_result();
  run.summary = summarize(run.scenario, run.loop);
  return run;
}

json run_record(const RunResult& run) {
  json agents = json::array();
  for (std::size_t i = 0; i < run.loop.steps.size(); ++i) {
    agents.push_back({{"id", run.scenario.agents[i].id}, {"steps", steps_json(run.loop.steps[i])}});
  }
  return {{"schema", kRunRecordSchema},
          {"scenario", problems::to_json(run.scenario)},
          {"controller", to_string(run.controller)},
          {"trigger", run.trigger},
          {"solver", run.loop.solver_settings},
          {"fhocp",
           {{"gradient", problems::LocalFhocp::kGradientMethod},
            {"zone_model", problems::to_string(run.scenario.zone_model)}}},
          {"seed", run.seed},
          {"build",
           {{"version", build_info::kVersion},
            {"git_commit", build_info::kGitCommit},
            {"compiler", build_info::kCompiler},
            {"build_type", build_info::kBuildType}}},
          {"agents", agents},
          {"summary", run.summary.to_json()}};
}

}  // namespace etdmpc::mpc
