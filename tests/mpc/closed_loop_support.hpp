#pragma once
// What the closed-loop tests share: the paper's Example 1 with overrides, a record without its
// wall-clock times (the only values that differ between two runs of one seed), and a solver that
// always fails (every UAV then keeps its t_0 plan: zero controls, straight flight).
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/json_path.hpp"
#include "common/json_reader.hpp"
#include "problems/scenario.hpp"
#include "solvers/solver.hpp"

namespace etdmpc::mpc::test_support {

inline problems::Scenario example1(const std::vector<std::string>& overrides) {
  nlohmann::json document =
      read_json_file(std::string(ETDMPC_SOURCE_DIR) + "/data/scenarios/paper-example-1.json");
  for (const auto& o : overrides) apply_override(document, o);
  return problems::scenario_from_json(document);
}

/// The record with every wall-clock time removed.
inline nlohmann::json without_wall_times(nlohmann::json record) {
  record["summary"].erase("wall_seconds");
  record["summary"].erase("solver_seconds");
  for (auto& agent : record["agents"]) {
    for (auto& step : agent["steps"]) step["solver"].erase("seconds");
  }
  return record;
}

class AlwaysFails final : public solvers::Solver {
 public:
  solvers::Result solve(const solvers::Problem&, const solvers::SolveRequest&) override {
    solvers::Result r;
    r.status = solvers::Status::kFailed;
    r.message = "this solver always fails";
    return r;
  }
  std::string name() const override { return "always-fails"; }
  nlohmann::json settings() const override { return {{"backend", "always-fails"}}; }
};

}  // namespace etdmpc::mpc::test_support
