#pragma once
// The one place that maps a backend name to a Solver. A new backend is one file plus one line in
// registry.cpp. Specs are JSON, e.g. {"backend":"pso","particles":40,"iterations":100}.
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "solvers/solver.hpp"

namespace etdmpc::solvers {

/// Builds a solver from its spec. `path` is where the spec sits in the input (for messages).
/// Throws InputError for an unknown backend (suggesting the nearest), unknown or bad fields.
std::unique_ptr<Solver> make_solver(const nlohmann::json& spec, const std::string& path = "solver");

/// Names of every registered backend.
std::vector<std::string> solver_names();

/// The spec used when a scenario names none: the paper's PSO with our defaults (docs/design.md).
nlohmann::json default_solver_spec();

}  // namespace etdmpc::solvers
