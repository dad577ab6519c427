#pragma once
// Overrides of one field of a JSON document, named by its path: "weights.gamma=0",
// "agents[0].state.v=140" (keys separated by '.', [n] indexes an array), or a {"path": value}
// set of them. The scenario's --set and variants use them, and so do the studies' "set" blocks;
// they apply to any document, which is then read (and checked) by its own reader.
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace etdmpc {

/// Paths longer than this are refused: no document has fields nested that deep, and the limit
/// keeps a pasted or generated --set argument from costing time or memory out of proportion.
inline constexpr std::size_t kMaxJsonPathLength = 1000;

/// One step of a path: a key of an object or an index into an array.
struct JsonPathStep {
  std::string key;        ///< "" for an index
  std::size_t index = 0;  ///< for an index
  bool is_index = false;
};

/// The steps of "a.b[2].c" (keys: any characters but '.', '[' and ']', non-empty; indices: 1 to 9
/// digits), or nullopt when it is malformed (empty, "a..b", "a[x]", "[0]", "a]", ...).
std::optional<std::vector<JsonPathStep>> parse_json_path(std::string_view path);

/// Applies one "path=value" override, e.g. "weights.gamma=0", "trigger.eps_o=40",
/// "agents[0].state.v=140". The text after the first '=' is parsed as JSON (a bare word that is
/// not JSON is taken as a string, so that controller=distributed works). Missing objects on the
/// path are created ("network.loss=0.1" on a document without "network"), to be checked by the
/// document's reader. Throws InputError for a malformed override, a path through a non-object or
/// an index into a missing array; the document is left unchanged then.
void apply_override(nlohmann::json& document, const std::string& assignment);

/// Applies a {"path": value, ...} object of overrides (e.g. a scenario variant's "set"), in key
/// order; errors are reported at `path` (where the set sits, e.g. "variants[1].set").
void apply_overrides(nlohmann::json& document, const nlohmann::json& set, const std::string& path);

}  // namespace etdmpc
