#pragma once
// For tests of what is made from a run record (the replay's data, the MCAP recording): Example 3
// (three UAVs past two zones) flown a short while with a cheap solver.
#include <string>

#include <nlohmann/json.hpp>

#include "common/json_path.hpp"
#include "common/json_reader.hpp"
#include "mpc/closed_loop.hpp"
#include "mpc/run_result.hpp"
#include "problems/scenario.hpp"

namespace etdmpc::test_support {

inline mpc::RunResult example_flight(double seconds) {
  nlohmann::json document =
      read_json_file(std::string(ETDMPC_SOURCE_DIR) + "/data/scenarios/paper-example-3.json");
  apply_override(document, R"(solver={"backend":"pso","particles":6,"iterations":3})");
  apply_override(document, "timing.duration_s=" + std::to_string(seconds));
  const problems::Scenario scenario = problems::scenario_from_json(document);
  return mpc::fly(scenario, mpc::closed_loop_options(scenario));
}

}  // namespace etdmpc::test_support
