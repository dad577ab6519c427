#include "python/json_convert.hpp"

#include <stdexcept>

#include "common/json_reader.hpp"

namespace etdmpc::python {

namespace py = pybind11;

py::object to_python(const nlohmann::json& value) {
  return py::module_::import("json").attr("loads")(value.dump());
}

nlohmann::json from_python(const py::handle& value, const std::string& what) {
  if (py::isinstance<py::str>(value)) {
    const std::string text = value.cast<std::string>();
    if (!text.empty() && text.front() == '@') return read_json_file(text.substr(1));
    return parse_json_text(text, what);
  }
  // NumPy arrays and scalars become plain lists and numbers first.
  py::object plain = py::reinterpret_borrow<py::object>(value);
  if (py::hasattr(plain, "tolist")) plain = plain.attr("tolist")();
  std::string text;
  try {
    text = py::module_::import("json")
               .attr("dumps")(plain, py::arg("allow_nan") = false)
               .cast<std::string>();
  } catch (const py::error_already_set& e) {
    throw py::value_error(what + ": not JSON-serialisable (" + std::string(e.what()) + ")");
  }
  return nlohmann::json::parse(text);
}

}  // namespace etdmpc::python
