#pragma once
// A Python callable as a solver backend. register_python_backend(name, fn) adds `name` to the
// solver registry (solvers/registry.hpp), so that a solver spec {"backend": name, ...} works
// everywhere a spec does: etdmpc.solve, etdmpc.compare, the closed loop.
//
// The call, per solve:  fn(problem, x0, options)  where
//   problem  an etdmpc.Problem: the solve's problem behind the EvaluationGuard every backend uses,
//            so evaluations are counted, the best feasible point is kept, and once the budget is
//            spent (or the target reached) its cost methods raise etdmpc.BudgetSpent, which fn
//            should let propagate (the result is then the best feasible point seen);
//   x0       the start (the request's first start clipped into the bounds, else the box centre);
//   options  the spec's other fields, plus "budget" (the spec's budget as JSON), "seed" (this
//            solve's random stream) and "starts" (every start given, as arrays).
// fn returns the point (an array), or a dict {"x": ..., "status": "converged" | "max_iterations" |
// ... (default "converged"), "message": "...", "iterations": n}. An exception other than
// BudgetSpent makes the solve kFailed, with the exception's text as the message.
#include <memory>
#include <string>

#include <nlohmann/json.hpp>
#include <pybind11/pybind11.h>

namespace etdmpc::python {

void register_python_backend(const std::string& name, pybind11::object fn);
/// Removes every backend registered from Python (at interpreter exit, while the callables can
/// still be released).
void unregister_python_backends();

}  // namespace etdmpc::python
