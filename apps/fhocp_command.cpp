// etdmpc fhocp eval|solve FILE: one FHOCP file (etdmpc.fhocp/1, docs/fhocp-format.md) on its
// own: its values at a point, or one solve by any backend, as JSON.

#include "apps/cli_support.hpp"
#include "common/did_you_mean.hpp"
#include "common/input_error.hpp"
#include "common/json_reader.hpp"
#include "common/resources.hpp"
#include "problems/fhocp_file.hpp"
#include "problems/fhocp_point.hpp"
#include "solvers/random.hpp"
#include "solvers/registry.hpp"

namespace etdmpc::apps {
namespace {

const std::vector<std::string> kPointNames{"start", "recorded", "best_known"};

struct EvalOptions {
  std::string file;
  std::string x = "best_known";
};

struct FhocpSolveOptions {
  std::string file;
  std::string solver;
  std::int64_t seed = -1;
  std::string start = "warm";
};

/// --x as the user gave it: a name of one of the file's points, @file.json or inline JSON; `list`
/// when it is an array of points.
std::vector<problems::NamedPoint> points_argument(const std::string& text,
                                                  const problems::FhocpFile& file,
                                                  const problems::LocalFhocp& problem, bool& list) {
  list = false;
  const problems::NamedPoint named = problems::file_point(file, text);
  if (!named.source.empty()) return {named};
  std::string path = "--x", source = "inline";
  nlohmann::json value;
  if (!text.empty() && text.front() == '@') {
    path = source = text.substr(1);
    value = read_json_file(path);
  } else {
    const auto first = text.find_first_not_of(" \t\n");
    if (first == std::string::npos || text[first] != '[') {
      throw InputError("--x", unknown_name("point", text, kPointNames) +
                                  "; or give a JSON array of 2K numbers, or @file.json");
    }
    value = parse_json_text(text, "--x");
  }
  list = problems::is_point_list(value);
  return problems::points_from_json(value, problem, path, source);
}

void run_eval(const EvalOptions& o) {
  const problems::FhocpFile file = problems::read_fhocp_file(find_input_file(o.file, "data/fhocp"));
  const problems::LocalFhocp problem(file.data);
  bool list = false;
  const std::vector<problems::NamedPoint> points = points_argument(o.x, file, problem, list);
  nlohmann::json results = nlohmann::json::array();
  for (const problems::NamedPoint& p : points) {
    nlohmann::json r = {{"problem", file.name}};
    r.update(problems::point_evaluation_json(file, problem, p));
    results.push_back(std::move(r));
  }
  print_json(list ? results : results.front());
}

/// The seed this solve is keyed by: --seed, else the seed of the flight the file came from.
std::uint64_t solve_seed(std::int64_t option, const problems::FhocpFile& file) {
  if (option >= 0) return static_cast<std::uint64_t>(option);
  const auto seed = file.origin.find("seed");
  return seed != file.origin.end() && seed->is_number_unsigned() ? seed->get<std::uint64_t>() : 0;
}

void run_fhocp_solve(const FhocpSolveOptions& o) {
  const problems::FhocpFile file = problems::read_fhocp_file(find_input_file(o.file, "data/fhocp"));
  if (o.start != "warm" && o.start != "none") {
    throw InputError("--start",
                     "expected warm (the file's start, the loop's shifted plan) or "
                     "none (the backend's own start), got \"" +
                         o.start + "\"");
  }
  nlohmann::json spec;
  std::string spec_path = "--solver";
  if (!o.solver.empty()) {
    spec = json_argument(o.solver, "--solver");
  } else if (file.origin.contains("solver")) {
    spec = file.origin["solver"];  // the loop's own solver, as the file records it
    spec_path = o.file + ": origin.solver";
  } else {
    throw InputError("--solver",
                     "required: the file's origin names no solver; give a spec, e.g. "
                     "'{\"backend\":\"nlopt\",\"algorithm\":\"LD_SLSQP\"}'");
  }
  auto solver = solvers::make_solver(spec, spec_path);
  const std::uint64_t seed = solve_seed(o.seed, file);
  const problems::LocalFhocp problem(file.data);

  solvers::SolveRequest request;
  if (o.start == "warm") request.starts = {file.start};
  request.seed = solvers::stream_seed(seed);  // the stream `etdmpc compare` gives its first problem
  const solvers::Result result = solver->solve(problem, request);

  nlohmann::json out;
  out["problem"] = file.name;
  out["solver"] = solver->settings();
  out["seed"] = seed;
  out["start"] = o.start;
  out["status"] = solvers::to_string(result.status);
  out["message"] = result.message;
  out["cost"] = result.cost;
  out["evaluations"] = result.evaluations;
  out["iterations"] = result.iterations;
  out["seconds"] = result.seconds;
  out["best_known_cost"] = file.best_known.cost;
  out["gap"] = nullptr;
  out["normalised_gap"] = nullptr;
  out["max_violation"] = nullptr;
  out["x"] = nullptr;
  if (result.x.size() == problem.dimension()) {
    out["gap"] = problems::gap_to_best_known(result.cost, file.best_known.cost);
    // Against the file's warm start, whatever --start this solve used.
    if (const auto g =
            problems::normalised_gap(result.cost, file.best_known.cost, problem.cost(file.start))) {
      out["normalised_gap"] = *g;
    }
    out["max_violation"] = problem.max_violation(result.x);
    out["cost_terms"] = problems::cost_terms_json(problem.cost_terms(result.x));
    nlohmann::json x = nlohmann::json::array();
    for (Eigen::Index i = 0; i < result.x.size(); ++i) x.push_back(result.x[i]);
    out["x"] = x;
  }
  print_json(out);
}

}  // namespace

void add_fhocp_command(CLI::App& app) {
  auto* group = app.add_subcommand(
      "fhocp",
      "One FHOCP file (etdmpc.fhocp/1, e.g. data/fhocp/*.json) on its own: evaluate it "
      "at a point or solve it with any backend; JSON on stdout");
  group->require_subcommand(1);

  static EvalOptions eval;
  auto* e = group->add_subcommand(
      "eval",
      "Print the problem's values at a point as JSON: cost (23) at full precision, its terms, the "
      "exact gradient, the constraint values c(x) <= 0 (airspeed rows (26), clearance rows), "
      "max_violation, the gap to best_known and the normalised gap (f - f_best)/(f_start - "
      "f_best). Several points (--x as an array of arrays) give "
      "an array of records");
  e->add_option("FILE", eval.file, "FHOCP JSON file (a bare name is a library file of data/fhocp/)")
      ->required();
  e->add_option("--x", eval.x,
                "The point: start, recorded, best_known (default), a JSON array of 2K numbers "
                "[a_0, omega_0, a_1, ...] inside the control bounds, a JSON array of such arrays, "
                "or @file.json holding either");
  e->callback([] { run_eval(eval); });

  static FhocpSolveOptions solve;
  auto* s = group->add_subcommand(
      "solve",
      "Solve the problem once and print status, cost, evaluations, seconds, gap = (f - "
      "f_best)/|f_best| to the file's best_known cost, normalised_gap = (f - f_best)/(f_start - "
      "f_best) (the share of what the file's warm start could improve left; null where the start "
      "is already within 1e-10 of f_best), max_violation and x as JSON");
  s->add_option("FILE", solve.file,
                "FHOCP JSON file (a bare name is a library file of data/fhocp/)")
      ->required();
  s->add_option("--solver", solve.solver,
                "Solver spec, JSON or @file (default: the loop's, the file's origin.solver), e.g. "
                "'{\"backend\":\"nlopt\",\"algorithm\":\"LD_SLSQP\"}'");
  add_seed_option(*s, solve.seed,
                  "Seed of the solve's random stream, 0..2^63-1 (default: the file's origin.seed)");
  s->add_option("--start", solve.start,
                "warm: start from the file's start (the loop's shifted plan, default); none: the "
                "backend's own start");
  s->callback([] { run_fhocp_solve(solve); });
}

}  // namespace etdmpc::apps
