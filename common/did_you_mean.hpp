#pragma once
// "Did you mean" suggestions for unknown names (fields, backends, algorithms, conditions,
// controllers): one wording everywhere, e.g.
//   unknown backend "psoo"; did you mean "pso"? (known: ipopt, nlopt, pagmo, pso)
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace etdmpc {

/// Levenshtein distance.
std::size_t edit_distance(std::string_view a, std::string_view b);
/// The candidate nearest to `name`, or "" when none is reasonably close (within
/// max(3, |name| / 2) edits).
std::string nearest_name(std::string_view name, const std::vector<std::string>& candidates);

/// "; did you mean \"<nearest>\"?", or "" when no candidate is close.
std::string did_you_mean(std::string_view name, const std::vector<std::string>& candidates);
/// The names joined by ", ".
std::string name_list(const std::vector<std::string>& names);
/// "unknown <what> \"<name>\"[; did you mean \"<nearest>\"?] (known: <names>)", or with
/// "(none known)" when there are no names.
std::string unknown_name(std::string_view what, std::string_view name,
                         const std::vector<std::string>& known);

}  // namespace etdmpc
