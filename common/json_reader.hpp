#pragma once
// Strict reading of JSON objects: every field is looked up by name, typed, checked to be finite,
// and at the end the reader refuses any field it was not asked for (with the nearest known name
// as a suggestion). All failures throw InputError naming the JSON path.
#include <cstdint>
#include <initializer_list>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/did_you_mean.hpp"
#include "common/input_error.hpp"

namespace etdmpc {

/// Parses text as JSON; a syntax error becomes an InputError at `source` (a file name).
nlohmann::json parse_json_text(const std::string& text, const std::string& source);
/// Reads and parses a JSON file; a missing file or a syntax error throws InputError.
nlohmann::json read_json_file(const std::string& file_name);

/// Joins a path and a key: join_path("a.b", "c") == "a.b.c"; join_path("", "c") == "c".
std::string join_path(const std::string& path, std::string_view key);
std::string index_path(const std::string& path, std::size_t index);

class JsonObjectReader {
 public:
  /// Throws InputError unless `value` is an object.
  JsonObjectReader(const nlohmann::json& value, std::string path);

  const std::string& path() const { return path_; }
  bool has(std::string_view key) const;

  /// Required fields. Numbers must be finite.
  double number(std::string_view key);
  std::int64_t integer(std::string_view key);
  bool boolean(std::string_view key);
  std::string string(std::string_view key);
  const nlohmann::json& value(std::string_view key);  // any type; marks the field as known

  /// Optional fields with a default.
  double number_or(std::string_view key, double fallback);
  std::int64_t integer_or(std::string_view key, std::int64_t fallback);
  bool boolean_or(std::string_view key, bool fallback);
  std::string string_or(std::string_view key, std::string fallback);
  const nlohmann::json* optional(std::string_view key);  // nullptr when absent

  /// A fixed-size array of finite numbers, e.g. a 2-vector [x, y].
  std::vector<double> numbers(std::string_view key, std::size_t expected_size);

  /// Marks a field as known without reading it (it is read elsewhere).
  void allow(std::string_view key);
  /// Throws InputError for the first field that was never asked for, suggesting the nearest
  /// asked-for (or allowed) name.
  void finish() const;

 private:
  const nlohmann::json& require(std::string_view key);
  const nlohmann::json& value_;
  std::string path_;
  std::set<std::string, std::less<>> known_;
};

/// Opens an object whose fields are `fields` and refuses any other before anything is read, so
/// that a misspelt field is reported with its "did you mean" rather than as the intended field
/// being missing.
JsonObjectReader open_object(const nlohmann::json& value, const std::string& path,
                             std::initializer_list<std::string_view> fields);

/// Checks of single values, used by readers and validators alike.
double expect_finite_number(const nlohmann::json& value, const std::string& path);
std::int64_t expect_integer(const nlohmann::json& value, const std::string& path);
std::string expect_string(const nlohmann::json& value, const std::string& path);
const nlohmann::json& expect_array(const nlohmann::json& value, const std::string& path);
const nlohmann::json& expect_object(const nlohmann::json& value, const std::string& path);
/// `object`'s field `key`, for readers of outputs (which take any further fields): throws
/// InputError at `path` unless `object` is an object, and at path.key when the field is missing.
const nlohmann::json& expect_member(const nlohmann::json& object, std::string_view key,
                                    const std::string& path);
/// "a number" / "a string" / ... : the JSON type of a value, as a phrase for messages.
std::string describe_type(const nlohmann::json& value);

}  // namespace etdmpc
