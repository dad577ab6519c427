#include "bench/study_spec.hpp"

#include <algorithm>
#include <limits>
#include <optional>
#include <set>

namespace etdmpc::bench {

std::string resolve_path(const std::filesystem::path& base, const std::string& path) {
  const std::filesystem::path p(path);
  return (p.is_absolute() ? p : base / p).lexically_normal().string();
}

void read_spec_path(const std::string& field, const std::string& resolved,
                    const std::function<void()>& read) {
  try {
    read();
  } catch (const InputError& e) {
    if (e.path() != resolved) throw;
    const std::string shown = std::filesystem::absolute(resolved).lexically_normal().string();
    throw InputError(field,
                     shown + ": " + e.reason() + " (paths in a spec are relative to its folder)");
  }
}

std::vector<std::uint64_t> read_seeds(const nlohmann::json& value, const std::string& path) {
  std::vector<std::uint64_t> seeds;
  if (value.is_number_integer()) {  // a count: seeds 1..n
    const std::int64_t n = expect_integer(value, path);
    if (n < 1 || n > 10000) throw InputError(path, "expected a count in 1..10000 or a list");
    for (std::int64_t s = 1; s <= n; ++s) seeds.push_back(static_cast<std::uint64_t>(s));
    return seeds;
  }
  const nlohmann::json& array = expect_array(value, path);
  if (array.empty()) throw InputError(path, "expected at least one seed");
  std::set<std::int64_t> seen;
  for (std::size_t k = 0; k < array.size(); ++k) {
    const std::int64_t s = expect_integer(array[k], index_path(path, k));
    if (s < 0) throw InputError(index_path(path, k), "expected a seed >= 0");
    if (!seen.insert(s).second) throw InputError(index_path(path, k), "repeated seed");
    seeds.push_back(static_cast<std::uint64_t>(s));
  }
  return seeds;
}

namespace {

/// A whole number in 0 .. 2^63 - 1 written in full (digits only), or nullopt.
std::optional<std::uint64_t> seed_number(const std::string& text) {
  constexpr auto kMax = static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max());
  if (text.empty() || text.size() > 19) return std::nullopt;
  std::uint64_t value = 0;
  for (char ch : text) {
    if (ch < '0' || ch > '9') return std::nullopt;
    value = value * 10 + static_cast<std::uint64_t>(ch - '0');  // 19 digits fit in 64 bits
  }
  if (value > kMax) return std::nullopt;
  return value;
}

}  // namespace

std::int64_t parse_seed(const std::string& text, const std::string& option) {
  const auto seed = seed_number(text);
  if (!seed) {
    throw InputError(option,
                     "\"" + text + "\": expected a seed, a whole number in 0..9223372036854775807");
  }
  return static_cast<std::int64_t>(*seed);
}

std::vector<std::uint64_t> parse_seed_list(const std::string& text, const std::string& option) {
  constexpr std::uint64_t kMaxSeeds = 10000;
  const std::string expected =
      "expected seeds such as 7, 1-10 or 1,4,9 (whole numbers in 0..9223372036854775807, at "
      "most 10000)";
  std::vector<std::uint64_t> seeds;
  std::set<std::uint64_t> seen;
  std::size_t begin = 0;
  while (begin <= text.size()) {
    const std::size_t comma = std::min(text.find(',', begin), text.size());
    const std::string item = text.substr(begin, comma - begin);
    const std::size_t dash = item.find('-');
    const auto first = seed_number(item.substr(0, dash));
    const auto last = dash == std::string::npos ? first : seed_number(item.substr(dash + 1));
    if (!first || !last) throw InputError(option, "\"" + item + "\": " + expected);
    if (*last < *first) {
      throw InputError(option, "\"" + item + "\": a range runs upwards (e.g. 1-10)");
    }
    if (*last - *first >= kMaxSeeds || seeds.size() + (*last - *first) >= kMaxSeeds) {
      throw InputError(option, "more than 10000 seeds");
    }
    for (std::uint64_t s = *first;; ++s) {
      if (!seen.insert(s).second)
        throw InputError(option, "seed " + std::to_string(s) + " is repeated");
      seeds.push_back(s);
      if (s == *last) break;
    }
    begin = comma + 1;
  }
  return seeds;
}

StudyHeader read_study_header(JsonObjectReader& reader, const std::string& schema) {
  check_schema(reader, schema);
  StudyHeader header;
  header.name = reader.string("name");
  if (header.name.empty()) {
    throw InputError(join_path(reader.path(), "name"), "expected a non-empty name");
  }
  header.description = reader.string_or("description", "");
  return header;
}

bool read_normalised_gap(JsonObjectReader& reader, const std::string& path) {
  const std::string gap = reader.string_or("gap", "normalised");
  if (gap != "normalised" && gap != "relative") {
    throw InputError(join_path(path, "gap"),
                     "expected \"normalised\" ((f - f_best) / (f_start - f_best), the default) or "
                     "\"relative\" ((f - f_best) / |f_best|), got \"" +
                         gap + "\"");
  }
  return gap == "normalised";
}

void check_schema(JsonObjectReader& reader, const std::string& expected) {
  const std::string schema = reader.string_or("schema", expected);
  if (schema != expected) {
    throw InputError(join_path(reader.path(), "schema"),
                     "\"" + schema + "\" is not supported; expected \"" + expected + "\"");
  }
}

}  // namespace etdmpc::bench
