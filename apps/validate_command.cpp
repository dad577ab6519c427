// etdmpc validate FILE: reads a scenario or an FHOCP file (etdmpc.fhocp/1) with every check and
// prints "ok" or the error.
#include <iostream>

#include "apps/cli_support.hpp"
#include "common/input_error.hpp"
#include "mpc/closed_loop.hpp"
#include "problems/fhocp_file.hpp"

namespace etdmpc::apps {

namespace {

/// Whether a document declares itself an FHOCP file: those are read as one, not as a scenario.
bool is_fhocp_document(const nlohmann::json& document) {
  const auto schema = document.is_object() ? document.find("schema") : document.end();
  return document.is_object() && schema != document.end() && schema->is_string() &&
         schema->get<std::string>() == problems::kFhocpSchema;
}

/// Every check of the FHOCP reader (sizes, types, finiteness, points inside the bounds).
void validate_fhocp(const nlohmann::json& document, const std::string& file) {
  const problems::FhocpFile f = problems::fhocp_file_from_json(document, file);
  std::cout << "ok: FHOCP " << f.name << ", " << 2 * f.data.intervals << " variables, zone model "
            << problems::to_string(f.data.zone_model) << '\n';
}

}  // namespace

void add_validate_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "validate",
      "Check a scenario file, or an FHOCP file (\"schema\": \"etdmpc.fhocp/1\"); prints ok "
      "(for an FHOCP file with its name, dimension and zone model) or the first error");
  static std::string file;
  static std::vector<std::string> overrides;
  cmd->add_option("FILE", file, "Scenario or FHOCP JSON file")->required();
  add_set_option(*cmd, overrides);
  cmd->callback([] {
    const nlohmann::json document = load_scenario_document(file, overrides);
    if (is_fhocp_document(document)) {
      validate_fhocp(document, file);
      return;
    }
    // The controller, trigger and solver build, for the scenario and for every variant.
    const CheckedScenario checked = checked_scenario(document, file);
    try {
      mpc::check_variants(checked.scenario);
    } catch (const InputError& e) {
      throw InputError(file + ": " + e.path(), e.reason());
    }
    print_warnings();
    std::cout << "ok\n";
  });
}

}  // namespace etdmpc::apps
