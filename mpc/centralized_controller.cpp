#include "mpc/centralized_controller.hpp"

#include "problems/central_fhocp.hpp"
#include "problems/fhocp_builder.hpp"
#include "solvers/random.hpp"
#include "solvers/registry.hpp"

namespace etdmpc::mpc {

CentralizedController::CentralizedController(const SolverFactory& make_solver, std::uint64_t seed,
                                             double budget_scale)
    : solver_(make_solver()), seed_(seed) {
  if (budget_scale != 1.0) {
    solver_ = solvers::make_solver(solver_->settings_with_budget_scaled(budget_scale), "solver");
  }
}

void CentralizedController::decide(FlightState& flight, std::vector<StepRecord>& out) {
  const problems::Scenario& scenario = flight.scenario;
  const int n = scenario.num_agents();
  const int block = 2 * scenario.timing.intervals();
  const int c = flight.instant;
  const double delta = scenario.timing.update_period;
  const double t = flight.t();
  const problems::CentralFhocp problem(problems::central_fhocp_data(scenario, t, flight.states));
  Eigen::VectorXd held(problem.dimension());
  for (int i = 0; i < n; ++i) {
    shift_and_hold(flight.plans[i], t, delta, held.segment(i * block, block));  // (19)
  }
  solvers::SolveRequest request;
  request.starts = {held};
  request.seed =
      solvers::stream_seed(seed_, static_cast<std::uint64_t>(n), static_cast<std::uint64_t>(c));
  const solvers::Result result = solver_->solve(problem, request);
  const bool usable = solvers::is_usable(result.status) && result.x.size() == problem.dimension();
  const double cost = usable ? result.cost : problem.cost(held);
  for (int i = 0; i < n; ++i) {
    if (usable) flight.plans[i] = {t, result.x.segment(i * block, block)};
    StepRecord& rec = out[i];
    rec = StepRecord{};
    rec.t = t;
    rec.state = flight.states[i];
    rec.fired = {c == 0 ? "initial" : "always"};
    rec.trigger = rec.fired.front();
    rec.cost = cost;
    record_solve(rec, result);
    if (i > 0) {  // one Problem 1 solve: its effort is counted once, on the first agent's step
      rec.evaluations = 0;
      rec.solver_seconds = 0.0;
    }
  }
}

}  // namespace etdmpc::mpc
