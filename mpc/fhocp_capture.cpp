#include "mpc/fhocp_capture.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "common/atomic_file.hpp"

namespace etdmpc::mpc {
namespace {

std::string file_stem(const problems::Scenario& scenario, ControllerKind controller,
                      const LocalSolveEvent& event) {
  std::string stem = scenario.name;  // a variant is named "<scenario>/<variant>"
  std::replace(stem.begin(), stem.end(), '/', '-');
  char suffix[48];
  std::snprintf(suffix, sizeof suffix, "-a%d-k%03d", scenario.agents[event.agent].id,
                event.instant);
  stem += "-";
  stem += to_string(controller);
  stem += suffix;
  return stem;
}

}  // namespace

problems::FhocpFile capture_file(const problems::Scenario& scenario, ControllerKind controller,
                                 const nlohmann::json& solver_settings, std::uint64_t seed,
                                 const LocalSolveEvent& event) {
  problems::FhocpFile f;
  f.name = file_stem(scenario, controller, event);
  f.origin = {{"scenario", scenario.name},
              {"controller", to_string(controller)},
              {"agent", scenario.agents[event.agent].id},
              {"instant", event.instant},
              {"t", event.t},
              {"trigger", event.trigger},
              {"seed", seed},
              {"solver", solver_settings}};
  f.data = event.problem.data();
  f.start = event.request.starts.empty() ? problems::zero_plan(f.data.intervals)
                                         : event.request.starts.front();
  const std::string how = "closed loop: " + solver_settings.dump() + ", status " +
                          solvers::to_string(event.result.status);
  f.recorded = {event.result.x, event.result.cost, how};
  f.best_known = f.recorded;
  return f;
}

std::function<void(const LocalSolveEvent&)> capture_callback(const problems::Scenario& scenario,
                                                             ControllerKind controller,
                                                             nlohmann::json solver_settings,
                                                             std::uint64_t seed,
                                                             std::string directory, int every) {
  std::filesystem::create_directories(directory);
  return [&scenario, controller, settings = std::move(solver_settings), seed,
          dir = std::move(directory), every](const LocalSolveEvent& event) {
    if (event.instant % every != 0) return;
    if (!solvers::is_usable(event.result.status) ||
        event.result.x.size() != event.problem.dimension()) {
      return;
    }
    const problems::FhocpFile f = capture_file(scenario, controller, settings, seed, event);
    write_file_atomically(dir + "/" + f.name + ".json", to_json(f).dump(1) + "\n");
  };
}

}  // namespace etdmpc::mpc
