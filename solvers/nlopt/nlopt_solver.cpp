#include "solvers/nlopt/nlopt_solver.hpp"

#include "common/input_error.hpp"

namespace etdmpc::solvers {

std::unique_ptr<Solver> make_nlopt_solver(const nlohmann::json&, const std::string& path) {
  throw InputError(path, "the nlopt backend is not written yet");
}

}  // namespace etdmpc::solvers
