#pragma once
// The pieces of the Python module, one function per part (module.cpp calls them in order), and
// the Problem handle they share.
#include <memory>

#include <pybind11/pybind11.h>

#include "solvers/problem.hpp"

namespace etdmpc::python {

/// A solvers::Problem seen from Python. It owns its problem (a library file's FHOCP, a closed
/// loop's local problem), or it is a view of the problem a solve is running on, handed to a Python
/// backend: the view refuses every call once that solve has returned (`alive` is false).
struct ProblemHandle {
  std::shared_ptr<const solvers::Problem> problem;
  std::shared_ptr<bool> alive;  ///< null: always usable

  const solvers::Problem& get() const;
};

/// Raised out of a Problem's cost methods inside a Python backend once the solve's budget is spent
/// (or its target reached): the backend should let it propagate.
pybind11::object budget_spent_exception();

void bind_problems(pybind11::module_& m);
void bind_solvers(pybind11::module_& m);
void bind_closed_loop(pybind11::module_& m);

}  // namespace etdmpc::python
