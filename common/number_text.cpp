#include "common/number_text.hpp"

#include <fmt/format.h>

namespace etdmpc {

std::string number_text(double x) { return fmt::format("{:.6g}", x); }

std::string json_text(const nlohmann::json& value) {
  if (value.is_number_float()) return number_text(value.get<double>());
  if (value.is_array()) {
    std::string text = "[";
    for (const auto& element : value) {
      if (text.size() > 1) text += ", ";
      text += json_text(element);
    }
    return text + "]";
  }
  if (value.is_object()) {
    std::string text = "{";
    for (const auto& [key, element] : value.items()) {
      if (text.size() > 1) text += ", ";
      text += nlohmann::json(key).dump() + ": " + json_text(element);
    }
    return text + "}";
  }
  return value.dump();
}

}  // namespace etdmpc
