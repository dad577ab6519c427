// etdmpc.Scenario, etdmpc.ClosedLoop (steppable) and etdmpc.fly.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "common/input_error.hpp"
#include "common/json_path.hpp"
#include "common/json_reader.hpp"
#include "common/resources.hpp"
#include "mpc/closed_loop.hpp"
#include "mpc/run_result.hpp"
#include "problems/local_fhocp.hpp"
#include "problems/scenario.hpp"
#include "python/bindings.hpp"
#include "python/json_convert.hpp"

namespace etdmpc::python {

namespace py = pybind11;
using nlohmann::json;

namespace {

/// A scenario file read as `etdmpc run FILE [--variant V] [--set ...]` reads it.
problems::Scenario load_scenario(const std::string& path, const std::string& variant,
                                 const std::vector<std::string>& overrides) {
  const std::string file = find_input_file(path, "data/scenarios");
  json document = read_json_file(file);
  try {
    if (!variant.empty()) {
      document = problems::to_json(
          problems::scenario_variant(problems::scenario_from_json(document), variant));
    }
    for (const auto& assignment : overrides) apply_override(document, assignment);
    problems::Scenario scenario = problems::scenario_from_json(document);
    mpc::closed_loop_options(scenario);  // the one validation path, as the commands'
    return scenario;
  } catch (const InputError& e) {
    throw InputError(file + ": " + e.path(), e.reason());
  }
}

/// What a flight runs with: the scenario with the options' controller, trigger, solver and seed
/// written into it (as `etdmpc run`'s flags are), and the threads.
struct Flight {
  problems::Scenario scenario;
  mpc::ClosedLoopOptions options;
};

Flight flight(const problems::Scenario& scenario, const py::object& options) {
  json document = problems::to_json(scenario);
  int threads = 1;
  if (!options.is_none()) {
    const json o = from_python(options, "options");
    JsonObjectReader r(o, "options");
    if (const json* c = r.optional("controller")) document["controller"] = *c;
    if (const json* t = r.optional("trigger")) document["trigger"] = *t;
    if (const json* s = r.optional("solver")) document["solver"] = *s;
    if (const json* s = r.optional("seed")) document["seed"] = *s;
    threads = static_cast<int>(r.integer_or("threads", 1));
    if (threads < 1) throw InputError("options.threads", "expected a whole number >= 1");
    r.finish();
  }
  Flight f{problems::scenario_from_json(document), {}};
  f.options = mpc::closed_loop_options(f.scenario);
  f.options.threads = threads;
  return f;
}

Eigen::MatrixXd states_matrix(const std::vector<problems::UnicycleState<double>>& states) {
  Eigen::MatrixXd out(static_cast<Eigen::Index>(states.size()), 4);
  for (std::size_t i = 0; i < states.size(); ++i) {
    const auto r = static_cast<Eigen::Index>(i);
    out.row(r) << states[i].px, states[i].py, states[i].theta, states[i].v;
  }
  return out;
}

/// The Python ClosedLoop: the loop until record() finishes it, then the record.
class PyClosedLoop {
 public:
  PyClosedLoop(const problems::Scenario& scenario, const py::object& options) {
    Flight f = flight(scenario, options);
    loop_ = std::make_unique<mpc::ClosedLoop>(f.scenario, std::move(f.options));
  }

  const mpc::ClosedLoop& loop() const {
    if (!loop_) throw std::logic_error("this ClosedLoop is finished (record() was called)");
    return *loop_;
  }

  py::list step() {
    if (loop().done()) throw py::value_error("the flight is over (done is True)");
    const int c = loop_->instant();
    {
      py::gil_scoped_release release;
      loop_->step();
    }
    py::list out;
    for (const auto& agent : loop_->steps())
      out.append(to_python(mpc::step_json(agent[static_cast<std::size_t>(c)])));
    return out;
  }

  void run() {
    loop();
    py::gil_scoped_release release;
    loop_->run();
  }

  py::object record() {
    if (!record_.is_none()) return record_;
    run();
    const mpc::RunResult result = mpc::finish(std::move(*loop_));
    loop_.reset();
    record_ = to_python(mpc::run_record(result));
    return record_;
  }

 private:
  std::unique_ptr<mpc::ClosedLoop> loop_;
  py::object record_ = py::none();
};

}  // namespace

void bind_closed_loop(py::module_& m) {
  py::class_<problems::Scenario>(m, "Scenario", "A validated scenario (docs/scenario-format.md)")
      .def_static("load", &load_scenario, py::arg("path"), py::arg("variant") = "",
                  py::arg("set") = std::vector<std::string>{}, R"doc(
Reads a scenario file as `etdmpc run PATH --variant V --set ...` does: a bare name such as
"paper-example-1" is a shipped scenario; `set` holds "path=value" overrides.)doc")
      .def_static(
          "from_dict",
          [](const py::object& document) {
            problems::Scenario scenario =
                problems::scenario_from_json(from_python(document, "scenario"));
            mpc::closed_loop_options(scenario);  // the one validation path
            return scenario;
          },
          py::arg("document"))
      .def("to_dict", [](const problems::Scenario& s) { return to_python(problems::to_json(s)); })
      .def_readonly("name", &problems::Scenario::name)
      .def_property_readonly("num_agents", &problems::Scenario::num_agents)
      .def_property_readonly("agent_ids", &problems::Scenario::agent_ids)
      .def_property_readonly("duration",
                             [](const problems::Scenario& s) { return s.timing.duration; })
      .def_property_readonly("update_period",
                             [](const problems::Scenario& s) { return s.timing.update_period; });

  py::class_<PyClosedLoop>(m, "ClosedLoop", R"doc(
The closed loop, one update instant per step(). `options` (a dict) may set "controller"
("centralized" | "distributed" | "event"), "trigger", "solver" (specs as in a scenario), "seed"
and "threads" (agents solved in parallel per instant), as `etdmpc run`'s flags do.)doc")
      .def(py::init<const problems::Scenario&, const py::object&>(), py::arg("scenario"),
           py::arg("options") = py::none())
      .def("step", &PyClosedLoop::step,
           "Runs one update instant; returns each agent's step (as in the record)")
      .def("run", &PyClosedLoop::run, "Steps to the end")
      .def("record", &PyClosedLoop::record,
           "Steps to the end (if needed) and returns the run record as a dict; the loop is then "
           "finished")
      .def_property_readonly(
          "instant", [](const PyClosedLoop& l) { return l.loop().instant(); },
          "c: the next update instant")
      .def_property_readonly("instants", [](const PyClosedLoop& l) { return l.loop().instants(); })
      .def_property_readonly("time", [](const PyClosedLoop& l) { return l.loop().time(); })
      .def_property_readonly("done", [](const PyClosedLoop& l) { return l.loop().done(); })
      .def_property_readonly(
          "states", [](const PyClosedLoop& l) { return states_matrix(l.loop().flight().states); },
          "Each agent's measured state [px, py, theta, v] at t_c (rows: agents)")
      .def_property_readonly(
          "plans",
          [](const PyClosedLoop& l) {
            py::list out;
            for (const auto& plan : l.loop().flight().plans) out.append(plan.controls);
            return out;
          },
          "The plan each agent holds: 2K controls [a_0, omega_0, ...]")
      .def(
          "local_problem",
          [](const PyClosedLoop& l, int agent) {
            const mpc::ClosedLoop& loop = l.loop();
            if (agent < 0 || agent >= loop.scenario().num_agents())
              throw py::index_error("agent index out of range");
            ProblemHandle h;
            h.problem = std::make_shared<problems::LocalFhocp>(loop.local_problem(agent));
            return h;
          },
          py::arg("agent"),
          "Agent `agent`'s (index) local FHOCP at the coming instant, from what it knows then "
          "(distributed and event controllers)");

  m.def(
      "fly",
      [](const problems::Scenario& scenario, const py::object& options) {
        Flight f = flight(scenario, options);
        json record;
        {
          py::gil_scoped_release release;
          record = mpc::run_record(mpc::fly(f.scenario, f.options));
        }
        return to_python(record);
      },
      py::arg("scenario"), py::arg("options") = py::none(),
      "Flies the whole closed loop and returns the run record as a dict (what `etdmpc run` "
      "writes)");
}

}  // namespace etdmpc::python
