#pragma once
// The one place that maps a backend name to a Solver. A new backend is one file plus one line in
// registry.cpp. Specs are JSON, e.g. {"backend":"pso","particles":40,"iterations":100}.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "solvers/solver.hpp"

namespace etdmpc::solvers {

/// Builds a solver from its spec. `path` is where the spec sits in the input (for messages).
/// Throws InputError for an unknown backend (suggesting the nearest), unknown or bad fields.
std::unique_ptr<Solver> make_solver(const nlohmann::json& spec, const std::string& path = "solver");

/// Builds one backend's solver from its spec (`path`: where the spec sits, for messages).
using BackendFactory =
    std::function<std::unique_ptr<Solver>(const nlohmann::json& spec, const std::string& path)>;

/// Adds a backend at run time, beside the built-in ones: a solver of your own, or a Python
/// optimiser (the Python module registers its callables here). Every study and command can then
/// name it in a solver spec. Throws std::invalid_argument for an empty name, a name taken by a
/// built-in backend, or no factory; registering a name again replaces the earlier one.
/// Thread-safe.
void register_backend(const std::string& name, BackendFactory factory);
/// Removes a backend added by register_backend; false when there was none of that name.
bool unregister_backend(const std::string& name);

/// Names of every registered backend (built-in and added), sorted.
std::vector<std::string> solver_names();

/// The spec used when a scenario names none: the paper's PSO with our defaults (docs/design.md).
nlohmann::json default_solver_spec();

}  // namespace etdmpc::solvers
