#include "python/python_solver.hpp"

#include <mutex>
#include <set>
#include <stdexcept>

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "common/json_reader.hpp"
#include "python/bindings.hpp"
#include "python/json_convert.hpp"
#include "solvers/evaluation_guard.hpp"
#include "solvers/registry.hpp"
#include "solvers/solve_result.hpp"
#include "solvers/solver_spec.hpp"

namespace etdmpc::python {

namespace py = pybind11;

namespace {

/// A callable shared by the registry and the solvers it makes; released under the GIL, whichever
/// thread drops the last reference.
using SharedCallable = std::shared_ptr<py::object>;

SharedCallable share(py::object fn) {
  return SharedCallable(new py::object(std::move(fn)), [](py::object* p) {
    py::gil_scoped_acquire gil;
    delete p;
  });
}

class PythonSolver final : public solvers::Solver {
 public:
  PythonSolver(std::string name, SharedCallable fn, nlohmann::json spec, solvers::Budget budget)
      : name_(std::move(name)),
        fn_(std::move(fn)),
        spec_(std::move(spec)),
        budget_(budget),
        // A callable stopped by BudgetSpent leaves no point of its own: the guard keeps one.
        guard_(solvers::GuardOptions{
            .keep_best = true, .check_target = true, .throw_on_stop = true}) {}

  std::string name() const override { return name_; }

  nlohmann::json settings() const override {
    nlohmann::json s = spec_;
    s["backend"] = name_;
    s["budget"] = solvers::budget_to_json(budget_);
    return s;
  }

  solvers::Result solve(const solvers::Problem& problem,
                        const solvers::SolveRequest& request) override {
    guard_.arm(problem, budget_, solvers::kFeasibilityTolerance, request.record_trace);
    solvers::Proposal proposal;
    proposal.message = name_ + ": ";
    const std::string bad_start = solvers::start_error(request, problem.dimension(), 1);
    if (!bad_start.empty()) {
      guard_.fail(bad_start);
      proposal.message += bad_start;
      return solvers::finish_result(guard_, std::move(proposal));
    }
    const Eigen::VectorXd x0 = solvers::local_start(problem, request);
    auto alive = std::make_shared<bool>(true);
    py::gil_scoped_acquire gil;
    try {
      ProblemHandle view;
      view.problem =
          std::shared_ptr<const solvers::Problem>(&guard_, [](const solvers::Problem*) {});
      view.alive = alive;
      py::dict options = to_python(spec_);
      options["budget"] = to_python(solvers::budget_to_json(budget_));
      options["seed"] = request.seed;
      py::list starts;
      for (const auto& s : request.starts) starts.append(Eigen::VectorXd(s));
      options["starts"] = starts;
      const py::object out = (*fn_)(py::cast(view), x0, options);
      *alive = false;
      read_answer(out, problem.dimension(), proposal);
    } catch (py::error_already_set& e) {
      *alive = false;
      if (e.matches(budget_spent_exception())) {
        proposal.message += guard_.stop_message();  // the guard's stop decides the status
      } else {
        guard_.fail(e.what());
        proposal.message += e.what();
      }
    } catch (const std::exception& e) {
      *alive = false;
      guard_.fail(e.what());
      proposal.message += e.what();
    }
    return solvers::finish_result(guard_, std::move(proposal));
  }

 private:
  /// The callable's answer: an array, or a dict {x, status, message, iterations}.
  void read_answer(const py::object& out, int dimension, solvers::Proposal& proposal) const {
    py::object x = out;
    proposal.status = solvers::Status::kConverged;
    if (py::isinstance<py::dict>(out)) {
      const py::dict d = out.cast<py::dict>();
      if (!d.contains("x")) throw std::runtime_error("the returned dict has no \"x\"");
      x = d["x"];
      if (d.contains("status")) {
        const std::string status = d["status"].cast<std::string>();
        const auto parsed = solvers::status_from_string(status);
        if (!parsed) throw std::runtime_error("unknown status \"" + status + "\" returned");
        proposal.status = *parsed;
      }
      if (d.contains("message")) proposal.message += d["message"].cast<std::string>();
      if (d.contains("iterations")) proposal.iterations = d["iterations"].cast<std::int64_t>();
    }
    proposal.x = x.cast<Eigen::VectorXd>();
    if (proposal.x.size() != dimension) {
      throw std::runtime_error("returned " + std::to_string(proposal.x.size()) +
                               " values for a problem of " + std::to_string(dimension));
    }
    proposal.authoritative = true;
  }

  std::string name_;
  SharedCallable fn_;
  nlohmann::json spec_;  ///< the spec without "backend" and "budget"
  solvers::Budget budget_;
  solvers::EvaluationGuard guard_;
};

std::mutex& names_mutex() {
  static std::mutex m;
  return m;
}
std::set<std::string>& python_names() {
  static std::set<std::string> names;
  return names;
}

}  // namespace

void register_python_backend(const std::string& name, py::object fn) {
  if (!PyCallable_Check(fn.ptr())) throw py::type_error("register_solver: fn is not callable");
  const SharedCallable callable = share(std::move(fn));
  solvers::register_backend(
      name, [name, callable](const nlohmann::json& spec, const std::string& path) {
        JsonObjectReader r(spec, path);
        solvers::check_backend_field(r, name);
        const solvers::Budget budget = solvers::read_budget(r);
        nlohmann::json rest = spec;
        rest.erase("backend");
        rest.erase("budget");
        return std::make_unique<PythonSolver>(name, callable, std::move(rest), budget);
      });
  std::lock_guard<std::mutex> lock(names_mutex());
  python_names().insert(name);
}

void unregister_python_backends() {
  std::set<std::string> names;
  {
    std::lock_guard<std::mutex> lock(names_mutex());
    names.swap(python_names());
  }
  for (const auto& name : names) solvers::unregister_backend(name);
}

}  // namespace etdmpc::python
