#pragma once
// What the study specs (compare, sweep, scale) read the same way: the header (schema, name,
// description), paths relative to the spec's folder, seed lists.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/json_reader.hpp"

namespace etdmpc::bench {

/// `path` resolved against `base` (the spec file's folder) unless it is absolute.
std::string resolve_path(const std::filesystem::path& base, const std::string& path);

/// Runs `read`, which reads the file or folder at `resolved` (a path a spec's `field` gave,
/// resolved with resolve_path). An InputError about that path itself (missing, not a folder, empty)
/// is rethrown at `field`, naming the path as resolved, absolute, e.g.
///   "spec.json.problems: /home/u/fhocp: not a directory (...) (paths in a spec are relative to
///   its folder)";
/// errors inside the file already name the resolved file and pass through.
void read_spec_path(const std::string& field, const std::string& resolved,
                    const std::function<void()>& read);

/// A count n (the seeds 1..n, n <= 10000) or a list of distinct seeds >= 0.
std::vector<std::uint64_t> read_seeds(const nlohmann::json& value, const std::string& path);

/// One seed as a command line writes it: digits only, 0 .. 2^63 - 1 (what a scenario's "seed"
/// holds). Throws InputError at `option` for anything else ("-1", "", "1.5", 2^64): nothing is
/// silently changed.
std::int64_t parse_seed(const std::string& text, const std::string& option);

/// A seed list as a command line writes it: "7", "1-10", "1,4,9" or a mix such as "1-3,8";
/// distinct seeds, each as parse_seed takes it, at most 10000. Throws InputError at `option`
/// (e.g. "--seeds").
std::vector<std::uint64_t> parse_seed_list(const std::string& text, const std::string& option);

/// Reads the optional "schema" field; throws InputError unless it is absent or `expected`.
void check_schema(JsonObjectReader& reader, const std::string& expected);

/// A study's "gap": true for "normalised" (the default), (f - f_best) / (f_start - f_best);
/// false for "relative", (f - f_best) / |f_best|; anything else is an InputError at `path`.gap.
bool read_normalised_gap(JsonObjectReader& reader, const std::string& path);

/// What every study spec starts with.
struct StudyHeader {
  std::string name;         ///< required, non-empty: it names the result and its default file
  std::string description;  ///< optional, "" by default
};
/// Reads "schema" (check_schema), "name" and "description"; throws InputError naming the field.
StudyHeader read_study_header(JsonObjectReader& reader, const std::string& schema);

}  // namespace etdmpc::bench
