// etdmpc.solve, etdmpc.register_solver, etdmpc.solver_names, etdmpc.compare.
#include <filesystem>
#include <optional>
#include <string>

#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "bench/compare.hpp"
#include "python/bindings.hpp"
#include "python/json_convert.hpp"
#include "python/python_solver.hpp"
#include "solvers/evaluation_guard.hpp"
#include "solvers/registry.hpp"

namespace etdmpc::python {

namespace py = pybind11;

namespace {

/// etdmpc.BudgetSpent, created at import (bind_solvers) and kept for the interpreter's life.
py::object* g_budget_spent = nullptr;

py::dict result_dict(const solvers::Result& r) {
  py::dict d;
  d["x"] = r.x;
  d["cost"] = r.cost;
  d["status"] = solvers::to_string(r.status);
  d["usable"] = solvers::is_usable(r.status);
  d["message"] = r.message;
  d["evaluations"] = r.evaluations;
  d["iterations"] = r.iterations;
  d["seconds"] = r.seconds;
  py::list trace;
  for (const auto& p : r.trace) trace.append(py::make_tuple(p.evaluations, p.seconds, p.cost));
  d["trace"] = trace;
  return d;
}

}  // namespace

py::object budget_spent_exception() { return *g_budget_spent; }

void bind_solvers(py::module_& m) {
  static py::exception<solvers::EvaluationGuard::StopToken> budget_spent(m, "BudgetSpent",
                                                                         PyExc_RuntimeError);
  g_budget_spent = new py::object(budget_spent);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const solvers::EvaluationGuard::StopToken&) {
      PyErr_SetString(g_budget_spent->ptr(),
                      "the solve's budget is spent (or its target reached): let this propagate");
    }
  });

  m.def("solver_names", &solvers::solver_names, "Every backend a solver spec may name");
  m.def(
      "solve",
      [](const ProblemHandle& problem, const py::object& solver, const py::object& start,
         std::uint64_t seed, bool trace) {
        const nlohmann::json spec = from_python(solver, "solver");
        std::unique_ptr<solvers::Solver> s = solvers::make_solver(spec, "solver");
        solvers::SolveRequest request;
        if (!start.is_none()) request.starts.push_back(start.cast<Eigen::VectorXd>());
        request.seed = seed;
        request.record_trace = trace;
        const solvers::Problem& p = problem.get();
        solvers::Result r;
        {
          py::gil_scoped_release release;  // a Python backend takes it back for its calls
          r = s->solve(p, request);
        }
        py::dict out = result_dict(r);
        out["solver"] = to_python(s->settings());
        return out;
      },
      py::arg("problem"), py::arg("solver"), py::arg("start") = py::none(), py::arg("seed") = 0,
      py::arg("trace") = false, R"doc(
Solves `problem` with the backend a solver spec names, e.g. {"backend": "nlopt", "algorithm":
"LD_SLSQP", "budget": {"evaluations": 4000}} (a dict, JSON text or "@file"). `start`: the point to
start from (local backends) or to seed the population with. Returns a dict: x, cost, status,
usable, message, evaluations, iterations, seconds, trace [(evaluations, seconds, best cost)] when
trace=True, and the solver's resolved settings.)doc");

  m.def("register_solver", &register_python_backend, py::arg("name"), py::arg("fn"), R"doc(
Makes a Python callable a solver backend named `name`: every spec {"backend": name, ...} then uses
it, in solve, compare and the closed loop. It is called as fn(problem, x0, options) per solve:
problem is an etdmpc.Problem (evaluations counted, budget enforced: once spent, its cost methods
raise etdmpc.BudgetSpent: let it propagate), x0 the start, options the spec's other fields plus
"budget", "seed" and "starts". Return the point, or {"x", "status", "message", "iterations"}.)doc");
  m.def("unregister_solver", &solvers::unregister_backend, py::arg("name"));
  py::module_::import("atexit").attr("register")(py::cpp_function(&unregister_python_backends));

  m.def(
      "compare",
      [](const py::object& spec_argument, bool closed_loop, int threads, bool progress) {
        // A file name, or the spec itself as a dict (paths in it relative to the working folder).
        const bench::CompareSpec spec =
            py::isinstance<py::str>(spec_argument)
                ? bench::read_compare_spec(spec_argument.cast<std::string>())
                : bench::compare_spec_from_json(from_python(spec_argument, "spec"), "spec",
                                                std::filesystem::current_path());
        bench::CompareOptions options;
        options.threads = threads;
        options.closed_loop = closed_loop;
        if (progress) {
          options.progress = [](const std::string& line) {
            py::gil_scoped_acquire gil;
            py::print(line, py::arg("file") = py::module_::import("sys").attr("stderr"));
          };
        }
        nlohmann::json result;
        {
          py::gil_scoped_release release;
          result = bench::run_compare(spec, options);
        }
        return to_python(result);
      },
      py::arg("spec"), py::arg("closed_loop") = false, py::arg("threads") = 1,
      py::arg("progress") = true, R"doc(
Runs `etdmpc compare` on a study spec (a file name, or the spec as a dict whose paths are relative
to the working folder; docs/compare-format.md) and returns its result as a dict; backends registered from Python may be named in the spec. compare_tables(result) formats
it as the command prints it.)doc");
  m.def(
      "compare_tables",
      [](const py::object& result) {
        return bench::format_compare_tables(from_python(result, "result"));
      },
      py::arg("result"));
}

}  // namespace etdmpc::python
