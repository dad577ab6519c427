#pragma once
// SKELETON: the ipopt backend (issue 4). Being written.
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "solvers/solver.hpp"

namespace etdmpc::solvers {

/// Registry factory for {"backend":"ipopt", ...}.
std::unique_ptr<Solver> make_ipopt_solver(const nlohmann::json& spec, const std::string& path);

}  // namespace etdmpc::solvers
