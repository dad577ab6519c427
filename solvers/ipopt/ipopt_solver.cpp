#include "solvers/ipopt/ipopt_solver.hpp"

#include "common/input_error.hpp"

namespace etdmpc::solvers {

std::unique_ptr<Solver> make_ipopt_solver(const nlohmann::json&, const std::string& path) {
  throw InputError(path, "the ipopt backend is not written yet");
}

}  // namespace etdmpc::solvers
