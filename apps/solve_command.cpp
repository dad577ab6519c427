// etdmpc solve FILE --agent ID: agent ID's local FHOCP (Problem 2) at t = 0, with the
// neighbours' estimated controls zero (Algorithm 1, line 4), solved once; prints a JSON result.
#include "apps/cli_support.hpp"
#include "common/input_error.hpp"
#include "problems/fhocp_builder.hpp"
#include "problems/local_fhocp.hpp"
#include "solvers/random.hpp"
#include "solvers/registry.hpp"

namespace etdmpc::apps {
namespace {

struct SolveOptions {
  std::string file;
  int agent_id = 0;
  std::string solver;
  std::int64_t seed = -1;
  std::vector<std::string> overrides;
};

nlohmann::json controls_json(const Eigen::VectorXd& x) {
  nlohmann::json out = nlohmann::json::array();
  for (Eigen::Index k = 0; k + 1 < x.size(); k += 2) out.push_back({x[k], x[k + 1]});
  return out;
}

/// The solver's settings as shown to people: the backends' settings() use sentinels for "no
/// limit" and "the library's own value" (budget 0, inertia_end -1, pagmo's -1, NLopt's 0), which
/// keeps them valid solver specs; printed, those read as numbers that were chosen, so here they
/// are words. (Records written by run keep settings() as it is.)
nlohmann::json displayed_settings(nlohmann::json settings) {
  const auto replace = [&](nlohmann::json& object, const char* key, auto is_sentinel,
                           const char* word) {
    const auto it = object.find(key);
    if (it != object.end() && it->is_number() && is_sentinel(it->template get<double>())) {
      *it = word;
    }
  };
  const auto zero = [](double x) { return x == 0.0; };
  const auto negative = [](double x) { return x < 0.0; };
  if (settings.contains("budget") && settings["budget"].is_object()) {
    replace(settings["budget"], "evaluations", zero, "unlimited");
    replace(settings["budget"], "seconds", zero, "unlimited");
  }
  const std::string backend = settings.value("backend", "");
  if (backend == "pso") replace(settings, "inertia_end", negative, "unset");
  if (backend == "nlopt") {
    for (const char* key : {"ftol_rel", "ftol_abs", "xtol_rel", "xtol_abs"}) {
      replace(settings, key, zero, "off");
    }
    replace(settings, "initial_step", zero, "unset");
    replace(settings, "population", zero, "unset");
  }
  if (backend == "pagmo") {
    replace(settings, "generations", zero, "unset");
    for (const char* key : {"cc", "cs", "c1", "cmu", "eta_mu", "eta_sigma", "eta_b", "sigma0"}) {
      replace(settings, key, negative, "unset");
    }
  }
  return settings;
}

void run_solve(const SolveOptions& o) {
  // Checked as `run` checks it (the trigger and controller too, though one solve uses neither):
  // a scenario this command accepts is one the loop flies.
  const problems::Scenario scenario = load_checked_scenario(o.file, o.overrides).scenario;
  const int agent = scenario.index_of(o.agent_id);
  if (agent < 0) {
    std::string ids;
    for (const auto& a : scenario.agents) ids += (ids.empty() ? "" : ", ") + std::to_string(a.id);
    throw InputError("--agent", "no agent with id " + std::to_string(o.agent_id) + " in " + o.file +
                                    " (ids: " + ids + ")");
  }
  const nlohmann::json spec =
      o.solver.empty() ? scenario.solver : json_argument(o.solver, "--solver");
  auto solver = solvers::make_solver(spec, o.solver.empty() ? o.file + ": solver" : "--solver");
  const std::uint64_t seed = o.seed >= 0 ? static_cast<std::uint64_t>(o.seed) : scenario.seed;
  print_warnings();

  const problems::LocalFhocp problem(
      problems::local_fhocp_data(scenario, agent, 0.0, problems::initial_estimates(scenario)));
  const Eigen::VectorXd zero = problems::zero_plan(scenario.timing.intervals());
  solvers::SolveRequest request;
  request.starts = {zero};  // the loop's t_0 warm start: u^_i(s; t_0) = 0 (Algorithm 1, line 4)
  request.seed = solvers::stream_seed(seed, static_cast<std::uint64_t>(agent), 0);
  const solvers::Result result = solver->solve(problem, request);

  nlohmann::json out;
  out["scenario"] = scenario.name;
  out["agent"] = o.agent_id;
  out["t"] = 0.0;
  out["solver"] = displayed_settings(solver->settings());
  out["gradient"] = problems::LocalFhocp::kGradientMethod;
  out["zone_model"] = problems::to_string(scenario.zone_model);
  out["seed"] = seed;
  out["status"] = solvers::to_string(result.status);
  out["message"] = result.message;
  out["cost"] = result.cost;
  out["zero_plan_cost"] = problem.cost(zero);
  out["evaluations"] = result.evaluations;
  out["iterations"] = result.iterations;
  out["seconds"] = result.seconds;
  if (result.x.size() == problem.dimension()) {
    const problems::LocalCostTerms terms = problem.cost_terms(result.x);
    out["cost_terms"] = {{"formation", terms.formation},
                         {"centroid", terms.centroid},
                         {"control", terms.control},
                         {"penalty", terms.penalty},
                         {"barrier", terms.barrier},
                         {"separation", terms.separation}};
    out["max_violation"] = problem.max_violation(result.x);
    out["controls"] = controls_json(result.x);
  }
  print_json(out);
}

}  // namespace

void add_solve_command(CLI::App& app) {
  static SolveOptions options;
  auto* cmd = app.add_subcommand(
      "solve", "Solve one agent's local FHOCP (Problem 2) at t = 0 and print the result as JSON");
  cmd->add_option("FILE", options.file, "Scenario JSON file")->required();
  cmd->add_option("--agent", options.agent_id, "Agent id as written in the scenario")->required();
  cmd->add_option("--solver", options.solver,
                  "Solver spec, JSON or @file (default: the scenario's), e.g. "
                  "'{\"backend\":\"pso\",\"particles\":40,\"iterations\":100}'");
  add_seed_option(*cmd, options.seed, "Seed, 0..2^63-1 (default: the scenario's)");
  add_set_option(*cmd, options.overrides);
  cmd->callback([] { run_solve(options); });
}

}  // namespace etdmpc::apps
