#include "solvers/setting_error.hpp"

#include <sstream>

#include "common/json_reader.hpp"

namespace etdmpc::solvers {

std::string error_text(const std::optional<SettingError>& error) {
  return error ? error->field + ": " + error->message : std::string();
}

void throw_if_invalid(const std::optional<SettingError>& error, const std::string& path) {
  if (error) throw InputError(join_path(path, error->field), error->message);
}

std::string number_text(double x) {
  std::ostringstream out;
  out << x;
  return out.str();
}

}  // namespace etdmpc::solvers
