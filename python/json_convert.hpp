#pragma once
// JSON between the libraries (nlohmann::json) and Python (dicts, lists, numbers, strings), through
// JSON text: records and specs are small next to the work they describe.
#include <string>

#include <nlohmann/json.hpp>
#include <pybind11/pybind11.h>

namespace etdmpc::python {

pybind11::object to_python(const nlohmann::json& value);
/// A dict, list, number, string, bool or None (NumPy scalars and arrays too, via tolist()), or a
/// str holding JSON text (or "@file"); raises ValueError naming `what` otherwise.
nlohmann::json from_python(const pybind11::handle& value, const std::string& what);

}  // namespace etdmpc::python
