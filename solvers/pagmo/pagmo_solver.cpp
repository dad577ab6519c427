#include "solvers/pagmo/pagmo_solver.hpp"

#include "common/input_error.hpp"

namespace etdmpc::solvers {

std::unique_ptr<Solver> make_pagmo_solver(const nlohmann::json&, const std::string& path) {
  throw InputError(path, "the pagmo backend is not written yet");
}

}  // namespace etdmpc::solvers
