// Fuzzes the scenario reader as `etdmpc validate` uses it (apps/validate_command.cpp): bytes ->
// parse_json_text -> problems::scenario_from_json, then mpc::closed_loop_options (the
// controller, trigger and solver must build; the rules across fields, such as the centralized
// controller against faults or a flight that loses every UAV) and the unsafe-zone check, for the
// scenario and for every variant (problems::scenario_variant, as mpc::check_variants does). An
// input whose first line is "--set PATH=VALUE" applies that override to the document first, as
// the apps' --set does (common/json_path.hpp).
// Bad input must end in etdmpc::InputError (caught here); any other exception, a crash, a hang,
// a leak or a sanitizer report is a finding. Nothing is flown.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "common/input_error.hpp"
#include "common/json_path.hpp"
#include "common/json_reader.hpp"
#include "mpc/avoidance.hpp"
#include "mpc/closed_loop.hpp"
#include "problems/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace etdmpc;
  std::string text(reinterpret_cast<const char*>(data), size);
  std::string assignment;  // the "--set " line's PATH=VALUE, if any
  if (text.rfind("--set ", 0) == 0) {
    const std::size_t newline = std::min(text.find('\n'), text.size());
    assignment = text.substr(6, newline - 6);
    text.erase(0, newline + 1);
  }
  try {
    nlohmann::json document = parse_json_text(text, "fuzz");
    if (!assignment.empty()) apply_override(document, assignment);
    const problems::Scenario scenario = problems::scenario_from_json(document);
    mpc::closed_loop_options(scenario);
    mpc::unsafe_zone_settings(scenario);
    for (const nlohmann::json& variant : scenario.variants) {
      const problems::Scenario v =
          problems::scenario_variant(scenario, variant["name"].get<std::string>());
      mpc::closed_loop_options(v);
      mpc::unsafe_zone_settings(v);
    }
  } catch (const InputError& e) {
    // the expected outcome for bad input; anything else propagates and libFuzzer reports it
    if (std::getenv("ETDMPC_FUZZ_VERBOSE") != nullptr)
      std::fprintf(stderr, "InputError: %s\n", e.what());
  }
  return 0;
}
