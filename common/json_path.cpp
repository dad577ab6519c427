#include "common/json_path.hpp"

#include <sstream>
#include <utility>

#include "common/input_error.hpp"
#include "common/json_reader.hpp"

namespace etdmpc {
namespace {

using nlohmann::json;

constexpr std::size_t kMaxIndexDigits = 9;  // an index below 10^9 always fits a std::size_t
constexpr std::size_t kShownLength = 60;    // of a refused overlong path, in its message

template <typename... Args>
[[noreturn]] void fail(const std::string& path, const Args&... args) {
  std::ostringstream out;
  (out << ... << args);
  throw InputError(path, out.str());
}

bool is_digit(char c) { return c >= '0' && c <= '9'; }
bool ends_key(char c) { return c == '.' || c == '[' || c == ']'; }

/// The start of an overlong text, marked as cut, for a message that stays one readable line.
std::string shortened(const std::string& text) {
  return text.size() <= kShownLength ? text : text.substr(0, kShownLength) + "...";
}

// Sets the value at `target`; errors are reported at `error_path`, about the override `what`.
// Every check comes before the document is touched, so a refused override changes nothing.
void assign(json& document, const std::string& target, json value, const std::string& error_path,
            const std::string& what) {
  auto bad = [&](const auto&... why) { fail(error_path, "override \"", what, "\": ", why...); };
  if (target.size() > kMaxJsonPathLength) {
    fail(shortened(error_path), "override \"", shortened(what), "\": the path has ", target.size(),
         " characters; expected at most ", kMaxJsonPathLength);
  }
  const auto steps = parse_json_path(target);
  if (!steps) bad("malformed path; expected e.g. agents[0].state.v");
  json* node = &document;
  std::string walked;
  bool created = false;  // node is a key just created (null until its first key makes it an object)
  for (std::size_t k = 0; k < steps->size(); ++k) {
    const JsonPathStep& step = (*steps)[k];
    const std::string where = walked.empty() ? "the document" : walked;
    if (!step.is_index) {
      if (!node->is_object() && !created)
        bad(where, " is ", describe_type(*node), ", not an object");
      walked = join_path(walked, step.key);
      // A missing key is created (an object when a key follows), and checked when the document
      // is read: `network.loss=0.1` on a scenario without a network block creates it, and a
      // misspelt block is the reader's unknown field. An index into a missing array is refused.
      if (k + 1 < steps->size() && !node->contains(step.key)) {
        // Below a missing key everything is new: refuse an index anywhere below it before the
        // document is touched.
        for (std::size_t later = k + 1; later < steps->size(); ++later) {
          if ((*steps)[later].is_index) bad(walked, " does not exist");
        }
        created = true;
      }
      node = &(*node)[step.key];
    } else {
      if (!node->is_array()) bad(where, " is ", describe_type(*node), ", not an array");
      if (step.index >= node->size()) {
        bad("index ", step.index, " is out of range; ", where, " has ", node->size(),
            " element(s)");
      }
      walked = index_path(walked, step.index);
      node = &(*node)[step.index];
    }
  }
  *node = std::move(value);
}

}  // namespace

// A loop over the characters, not a regular expression: std::regex matches recursively, so a
// long path (a 30 000-character --set) overflowed the stack instead of being refused.
std::optional<std::vector<JsonPathStep>> parse_json_path(std::string_view path) {
  std::vector<JsonPathStep> steps;
  std::size_t at = 0;
  while (true) {
    const std::size_t key_start = at;
    while (at < path.size() && !ends_key(path[at])) ++at;
    if (at == key_start) return std::nullopt;  // an empty key: "", ".a", "a..b", "[0]"
    steps.push_back({std::string(path.substr(key_start, at - key_start)), 0, false});
    while (at < path.size() && path[at] == '[') {
      const std::size_t digits_start = ++at;
      std::size_t index = 0;
      while (at < path.size() && is_digit(path[at])) {
        index = 10 * index + static_cast<std::size_t>(path[at] - '0');
        ++at;
      }
      const std::size_t digits = at - digits_start;
      if (digits == 0 || digits > kMaxIndexDigits || at == path.size() || path[at] != ']') {
        return std::nullopt;
      }
      ++at;  // the ']'
      steps.push_back({"", index, true});
    }
    if (at == path.size()) return steps;
    if (path[at] != '.') return std::nullopt;  // "a]" or "a[0]b"
    ++at;
  }
}

void apply_override(json& document, const std::string& assignment) {
  const std::size_t equals = assignment.find('=');
  if (equals == std::string::npos) {
    fail(assignment, "override \"", assignment, "\" has no '='; expected path=value, e.g. a.b=1");
  }
  const std::string target = assignment.substr(0, equals), text = assignment.substr(equals + 1);
  // A value that is not JSON is taken as a string, so that controller=distributed works. JSON
  // that parse_json_text refuses (nested too deep, a key given twice) is refused: a 10^5-deep
  // value would overflow the stack when the document is copied.
  json value;
  try {
    value = parse_json_text(text, target);
  } catch (const InputError& e) {
    if (json::accept(text)) fail(target, "override \"", shortened(assignment), "\": ", e.reason());
    value = text;
  }
  assign(document, target, std::move(value), target, assignment);
}

void apply_overrides(json& document, const json& set, const std::string& path) {
  if (!set.is_object()) {
    fail(path, "expected an object mapping override paths to values, got ", describe_type(set));
  }
  for (const auto& [target, value] : set.items()) assign(document, target, value, path, target);
}

}  // namespace etdmpc
