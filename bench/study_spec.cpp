#include "bench/study_spec.hpp"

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

void check_schema(JsonObjectReader& reader, const std::string& expected) {
  const std::string schema = reader.string_or("schema", expected);
  if (schema != expected) {
    throw InputError(join_path(reader.path(), "schema"),
                     "\"" + schema + "\" is not supported; expected \"" + expected + "\"");
  }
}

}  // namespace etdmpc::bench
