#include "solvers/solver_spec.hpp"

#include <cmath>

namespace etdmpc::solvers {

void check_backend_field(JsonObjectReader& reader, const std::string& backend) {
  if (!reader.has("backend")) {
    reader.allow("backend");
    return;
  }
  const std::string name = reader.string("backend");
  if (name != backend) {
    std::string message = "expected \"";
    message += backend;
    message += "\" for these settings, got \"";
    message += name;
    message += "\"";
    throw InputError(join_path(reader.path(), "backend"), message);
  }
}

Budget read_budget(JsonObjectReader& reader, const Budget& defaults) {
  Budget budget = defaults;
  const nlohmann::json* value = reader.optional("budget");
  if (value == nullptr) return budget;
  JsonObjectReader b(*value, join_path(reader.path(), "budget"));
  budget.max_evaluations = b.integer_or("evaluations", budget.max_evaluations);
  budget.max_iterations = b.integer_or("iterations", budget.max_iterations);
  budget.max_seconds = b.number_or("seconds", budget.max_seconds);
  budget.target_cost = b.number_or("target", budget.target_cost);
  b.finish();
  throw_if_invalid(budget.first_invalid(), reader.path());
  return budget;
}

nlohmann::json budget_to_json(const Budget& budget) {
  nlohmann::json out{{"evaluations", budget.max_evaluations}, {"seconds", budget.max_seconds}};
  if (std::isfinite(budget.target_cost)) out["target"] = budget.target_cost;
  if (budget.max_iterations > 0) out["iterations"] = budget.max_iterations;
  return out;
}

}  // namespace etdmpc::solvers
