#pragma once
// SKELETON: the pagmo backend (issue 4). Being written.
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "solvers/solver.hpp"

namespace etdmpc::solvers {

/// Registry factory for {"backend":"pagmo", ...}.
std::unique_ptr<Solver> make_pagmo_solver(const nlohmann::json& spec, const std::string& path);

}  // namespace etdmpc::solvers
