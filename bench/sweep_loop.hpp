#pragma once
// The closed-loop part of the PSO compromise sweep (bench/sweep.hpp): the flights a cell's PSO
// is judged by. The spec's "closed_loop" is either
//   - a list of named loops, each a scenario under a controller and a trigger (a scenario
//     variant and/or "set" overrides, as the suite's configurations set them), judged by its
//     median AND worst steady errors over the seeds against its own thresholds; or
//   - one object, the form from before loops had names: one loop, judged by its median errors
//     alone against the spec's top-level thresholds. Its cells files and answers stay as they
//     were.
// Format: docs/sweep-format.md.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "problems/scenario.hpp"

namespace etdmpc::bench {

/// The controllers a loop may name: the event-triggered and the time-triggered distributed MPC.
inline const std::vector<std::string>& sweep_loop_controllers() {
  static const std::vector<std::string> names = {"event", "distributed"};
  return names;
}

struct SweepLoop {
  std::string name;      ///< "" in the one-object form
  std::string scenario;  ///< the scenario file, resolved against the spec's folder
  std::string variant;   ///< one of the scenario's variants ("": none)
  nlohmann::json overrides = nlohmann::json::object();  ///< "set": {"path": value}
  std::string controller;  ///< "event" or "distributed"; "": the scenario's (after variant, set)
  std::vector<std::uint64_t> seeds;
  double centroid_threshold_m = 20.0;
  double pairwise_threshold_m = 30.0;
  std::string label;  ///< the scenario's name (with its variant) and controller, for the tables
};

struct SweepLoops {
  std::vector<SweepLoop> loops;  ///< empty: no closed-loop part
  bool named = false;            ///< the list form (judged by median and worst errors)
  /// What the loops' measurements depend on, for the spec's digest: the spec's "closed_loop" as
  /// given, less each named loop's "thresholds" (how a cell is judged, not what it measures).
  nlohmann::json canonical;
};

/// Reads the spec's "closed_loop" (`value` at `path`, e.g. "spec.json.closed_loop"): every
/// scenario is read and built, so bad input fails before anything flies. `base` is the spec's
/// folder, `seeds` the study's (the default). A one-object loop's thresholds are left at the
/// defaults' fallback (20 m / 30 m) unless its scenario's trigger has eps_o / eps_p; the spec's
/// top-level "thresholds" then apply on top (read_sweep_spec).
SweepLoops read_sweep_loops(const nlohmann::json& value, const std::string& path,
                            const std::filesystem::path& base,
                            const std::vector<std::uint64_t>& seeds);

/// The scenario the loop flies (variant, overrides and controller applied; solver and seed not).
problems::Scenario loop_scenario(const SweepLoop& loop);

/// Flies the loop once per seed with the PSO `settings`: the measures a cells line carries
/// (named loops add their name, controller and worst errors over the seeds).
nlohmann::json measure_loop(const SweepLoop& loop, const nlohmann::json& settings, bool named);

/// What the loop's flights depend on: its scenario as built (less its name and description)
/// with its seeds and thresholds. Two loops with the same key fly the same flights (Example 2 is
/// Example 1's flight under another trigger, so its variants that replace the trigger are
/// Example 1's), and a cell flies them once.
std::string flight_key(const SweepLoop& loop);

/// The fields of a named loop's entry in a cells line that the summary reads, with their types.
const nlohmann::json& named_loop_shape();

/// The spec block's "loops" (names, labels, thresholds): what a merge's summary judges by.
nlohmann::json loops_block(const SweepLoops& loops);

}  // namespace etdmpc::bench
