#pragma once
// The centralized controller, the second baseline: Problem 1 ((16), all agents' controls at once)
// solved at every update instant from every agent's measured state, warm-started from the held
// plans shifted to t_c (19) and seeded by (seed, N, instant). Every agent's record says it solved
// (fired "initial" at t_0, then "always"); the one solve's effort is counted once, on the first
// agent's record.
#include <cstdint>
#include <memory>

#include "mpc/controller.hpp"

namespace etdmpc::mpc {

class CentralizedController final : public Controller {
 public:
  /// With budget_scale > 1 the solver gets that many times the budget of make_solver()'s
  /// (Solver::settings_with_budget_scaled): N for the scenario's "centralized_budget": "scaled".
  CentralizedController(const SolverFactory& make_solver, std::uint64_t seed,
                        double budget_scale = 1.0);

  void prepare(FlightState&) override {}
  void decide(FlightState& flight, std::vector<StepRecord>& out) override;
  nlohmann::json solver_settings() const override { return solver_->settings(); }

 private:
  std::unique_ptr<solvers::Solver> solver_;
  std::uint64_t seed_;
};

}  // namespace etdmpc::mpc
