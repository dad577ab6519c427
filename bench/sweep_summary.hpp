#pragma once
// What the PSO compromise sweep's cells say (bench/sweep.hpp measures them): the quality/time
// Pareto front, the compromise (the cheapest cell, fewest evaluations per solve, whose median gap
// is within the tolerance and whose closed-loop errors are within the thresholds), the same by
// the library gap alone, and the cells still missing; and the text table the command prints.
// Format: docs/sweep-format.md.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench/sweep.hpp"

namespace etdmpc::bench {

/// The summary (schema etdmpc.sweep-summary/1): cells sorted by index, the Pareto front of
/// (median solve seconds, median gap), the compromise, and which cells are missing.
nlohmann::json sweep_summary(const SweepSpec& spec, const std::vector<nlohmann::json>& lines);
/// The same from lines alone (merge): spec fields come from the lines' "spec" block.
nlohmann::json sweep_summary_from_lines(const std::vector<nlohmann::json>& lines);

/// The front and the compromise as a text table.
std::string format_sweep_summary(const nlohmann::json& summary);

}  // namespace etdmpc::bench
