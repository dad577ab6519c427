// The Python module etdmpc._etdmpc (the package etdmpc re-exports it).
#include <pybind11/pybind11.h>

#include "common/build_info.hpp"
#include "common/input_error.hpp"
#include "common/resources.hpp"
#include "python/bindings.hpp"

namespace py = pybind11;

PYBIND11_MODULE(_etdmpc, m) {
  m.doc() = "etdmpc: event-triggered distributed MPC of UAV formations (C++ core)";
  m.attr("__version__") = etdmpc::build_info::kVersion;
  // Bad input raises ValueError with the command line's one-line message ("field: reason").
  py::register_exception<etdmpc::InputError>(m, "InputError", PyExc_ValueError);
  m.def("_set_resource_root", &etdmpc::set_resource_root,
        "Where the shipped data/ and tools/ are (the package sets it when installed)");
  m.def(
      "data_path", [](const std::string& relative) { return etdmpc::resource_path(relative); },
      py::arg("relative") = "data",
      "A path among the shipped resources, e.g. data_path('data/fhocp') or "
      "data_path('data/scenarios/paper-example-1.json')");
  etdmpc::python::bind_problems(m);
  etdmpc::python::bind_solvers(m);
  etdmpc::python::bind_closed_loop(m);
}
