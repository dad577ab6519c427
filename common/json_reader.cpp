#include "common/json_reader.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <vector>

namespace etdmpc {

using nlohmann::json;

namespace {

/// Deeper nesting than this is refused while parsing, before any copy of the document: copying
/// (and comparing) a JSON value recurses, so a 10^5-deep one would overflow the stack. Every
/// document this program reads nests fewer than 20 levels.
constexpr int kMaxJsonDepth = 200;

/// Thrown from the parser's callback; caught below and reported as an InputError.
struct RefusedJson {
  std::string reason;
};

}  // namespace

json parse_json_text(const std::string& text, const std::string& source) {
  // The keys of every object being read, to refuse a key given twice (JSON leaves it open; most
  // readers keep the last one silently, which hides a typo'd edit of the first).
  std::vector<std::set<std::string>> keys;
  const json::parser_callback_t check = [&keys](int depth, json::parse_event_t event,
                                                json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start:
      case json::parse_event_t::array_start:
        if (depth >= kMaxJsonDepth) {
          throw RefusedJson{"nested deeper than " + std::to_string(kMaxJsonDepth) +
                            " levels; no input of this program needs that"};
        }
        if (event == json::parse_event_t::object_start) keys.emplace_back();
        break;
      case json::parse_event_t::key: {
        const std::string& key = parsed.get_ref<const std::string&>();
        if (!keys.back().insert(key).second) {
          throw RefusedJson{"the key \"" + key + "\" appears twice in one object; give it once"};
        }
        break;
      }
      case json::parse_event_t::object_end:
        keys.pop_back();
        break;
      default:
        break;
    }
    return true;
  };
  try {
    return json::parse(text, check);
  } catch (const RefusedJson& e) {
    throw InputError(source, e.reason);
  } catch (const json::parse_error& e) {
    // nlohmann's message is multi-part; keep the byte position and the reason on one line.
    std::string what = e.what();
    if (const auto colon = what.find("parse error"); colon != std::string::npos) {
      what = what.substr(colon);
    }
    throw InputError(source, "malformed JSON (" + what + "); fix the syntax");
  } catch (const json::out_of_range& e) {
    // nlohmann refuses a number that overflows a double (1e999) with out_of_range, not
    // parse_error; without this it would escape as a non-InputError.
    std::string what = e.what();
    if (const auto bracket = what.find("] "); bracket != std::string::npos) {
      what = what.substr(bracket + 2);
    }
    throw InputError(source, "malformed JSON (" + what + "); expected finite numbers");
  }
}

json read_json_file(const std::string& file_name) {
  std::error_code error;  // (a pipe or /dev/stdin is fine: `--trigger @<(...)`)
  if (std::filesystem::is_directory(file_name, error)) {
    throw InputError(file_name, "is a folder; expected a JSON file");
  }
  std::ifstream in(file_name, std::ios::binary);
  if (!in) throw InputError(file_name, "cannot open file; check the path");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(file_name, "cannot read the file; check its permissions");
  return parse_json_text(text.str(), file_name);
}

std::string join_path(const std::string& path, std::string_view key) {
  return path.empty() ? std::string(key) : path + "." + std::string(key);
}

std::string index_path(const std::string& path, std::size_t index) {
  return path + "[" + std::to_string(index) + "]";
}

std::string describe_type(const json& value) {
  switch (value.type()) {
    case json::value_t::null:
      return "null";
    case json::value_t::object:
      return "an object";
    case json::value_t::array:
      return "an array";
    case json::value_t::string:
      return "a string";
    case json::value_t::boolean:
      return "a boolean";
    case json::value_t::number_integer:
    case json::value_t::number_unsigned:
    case json::value_t::number_float:
      return "a number";
    default:
      return "an unsupported value";
  }
}

double expect_finite_number(const json& value, const std::string& path) {
  if (!value.is_number()) {
    throw InputError(path, "expected a number, got " + describe_type(value));
  }
  const double x = value.get<double>();
  if (!std::isfinite(x)) throw InputError(path, "expected a finite number, got " + value.dump());
  return x;
}

std::int64_t expect_integer(const json& value, const std::string& path) {
  if (value.is_number_integer() || value.is_number_unsigned()) {
    if (value.is_number_unsigned() &&
        value.get<std::uint64_t>() > static_cast<std::uint64_t>(INT64_MAX)) {
      throw InputError(path, "integer too large");
    }
    return value.get<std::int64_t>();
  }
  if (value.is_number_float()) {
    const double x = value.get<double>();
    if (std::isfinite(x) && x == std::floor(x) && std::abs(x) < 9e15) {
      return static_cast<std::int64_t>(x);
    }
    throw InputError(path, "expected a whole number, got " + value.dump());
  }
  throw InputError(path, "expected a whole number, got " + describe_type(value));
}

std::string expect_string(const json& value, const std::string& path) {
  if (!value.is_string()) throw InputError(path, "expected a string, got " + describe_type(value));
  return value.get<std::string>();
}

const json& expect_array(const json& value, const std::string& path) {
  if (!value.is_array()) throw InputError(path, "expected an array, got " + describe_type(value));
  return value;
}

const json& expect_object(const json& value, const std::string& path) {
  if (!value.is_object()) throw InputError(path, "expected an object, got " + describe_type(value));
  return value;
}

const json& expect_member(const json& object, std::string_view key, const std::string& path) {
  const auto it = expect_object(object, path).find(key);
  if (it == object.end()) throw InputError(join_path(path, key), "missing required field");
  return *it;
}

JsonObjectReader::JsonObjectReader(const json& value, std::string path)
    : value_(value), path_(std::move(path)) {
  if (!value_.is_object()) {
    throw InputError(path_.empty() ? "(top level)" : path_,
                     "expected an object, got " + describe_type(value_));
  }
}

bool JsonObjectReader::has(std::string_view key) const { return value_.contains(std::string(key)); }

const json& JsonObjectReader::require(std::string_view key) {
  known_.emplace(key);
  const auto it = value_.find(std::string(key));
  if (it == value_.end()) {
    throw InputError(join_path(path_, key), "missing required field");
  }
  return *it;
}

const json& JsonObjectReader::value(std::string_view key) { return require(key); }

double JsonObjectReader::number(std::string_view key) {
  return expect_finite_number(require(key), join_path(path_, key));
}

std::int64_t JsonObjectReader::integer(std::string_view key) {
  return expect_integer(require(key), join_path(path_, key));
}

bool JsonObjectReader::boolean(std::string_view key) {
  const json& v = require(key);
  if (!v.is_boolean()) {
    throw InputError(join_path(path_, key), "expected true or false, got " + describe_type(v));
  }
  return v.get<bool>();
}

std::string JsonObjectReader::string(std::string_view key) {
  return expect_string(require(key), join_path(path_, key));
}

const json* JsonObjectReader::optional(std::string_view key) {
  known_.emplace(key);
  const auto it = value_.find(std::string(key));
  return it == value_.end() ? nullptr : &*it;
}

double JsonObjectReader::number_or(std::string_view key, double fallback) {
  return has(key) ? number(key) : (known_.emplace(key), fallback);
}

std::int64_t JsonObjectReader::integer_or(std::string_view key, std::int64_t fallback) {
  return has(key) ? integer(key) : (known_.emplace(key), fallback);
}

bool JsonObjectReader::boolean_or(std::string_view key, bool fallback) {
  return has(key) ? boolean(key) : (known_.emplace(key), fallback);
}

std::string JsonObjectReader::string_or(std::string_view key, std::string fallback) {
  return has(key) ? string(key) : (known_.emplace(key), std::move(fallback));
}

std::vector<double> JsonObjectReader::numbers(std::string_view key, std::size_t expected_size) {
  const std::string path = join_path(path_, key);
  const json& array = expect_array(require(key), path);
  if (array.size() != expected_size) {
    throw InputError(path, "expected an array of " + std::to_string(expected_size) +
                               " numbers, got " + std::to_string(array.size()));
  }
  std::vector<double> out;
  out.reserve(expected_size);
  for (std::size_t i = 0; i < array.size(); ++i) {
    out.push_back(expect_finite_number(array[i], index_path(path, i)));
  }
  return out;
}

void JsonObjectReader::allow(std::string_view key) { known_.emplace(key); }

void JsonObjectReader::finish() const {
  for (const auto& [key, unused] : value_.items()) {
    if (known_.count(key) != 0) continue;
    const std::vector<std::string> candidates(known_.begin(), known_.end());
    std::string what = "unknown field" + did_you_mean(key, candidates);
    if (what == "unknown field") what += "; known fields: " + name_list(candidates);
    throw InputError(join_path(path_, key), what);
  }
}

JsonObjectReader open_object(const json& value, const std::string& path,
                             std::initializer_list<std::string_view> fields) {
  JsonObjectReader reader(value, path);
  for (std::string_view f : fields) reader.allow(f);
  reader.finish();
  return reader;
}

}  // namespace etdmpc
