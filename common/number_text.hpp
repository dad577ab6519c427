#pragma once
// Numbers in terminal text (summaries, tables, progress): one format everywhere, six significant
// digits ("{:.6g}": 12.3456, 0.000123457, 1.23457e+06), so that no line mixes a 17-digit JSON
// rendering with a 6-digit stream one. Records (JSON files) keep full precision; this is for
// what people read.
#include <string>

#include <nlohmann/json.hpp>

namespace etdmpc {

/// x with six significant digits; "nan", "inf" and "-inf" for the non-finite.
std::string number_text(double x);

/// A JSON value on one line for the terminal: as dump() but every floating-point number through
/// number_text (integers, strings, booleans and null as dump() writes them).
std::string json_text(const nlohmann::json& value);

}  // namespace etdmpc
