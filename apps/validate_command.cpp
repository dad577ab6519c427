// etdmpc validate FILE: reads a scenario with every check and prints "ok" or the error.
#include <iostream>

#include "apps/cli_support.hpp"
#include "common/input_error.hpp"
#include "mpc/closed_loop.hpp"

namespace etdmpc::apps {

void add_validate_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("validate", "Check a scenario file; prints ok or the first error");
  static std::string file;
  static std::vector<std::string> overrides;
  cmd->add_option("FILE", file, "Scenario JSON file")->required();
  add_set_option(*cmd, overrides);
  cmd->callback([] {
    const problems::Scenario scenario = load_scenario(file, overrides);
    // The controller, trigger and solver must build too, for the scenario and every variant.
    std::string where;
    try {
      mpc::closed_loop_options(scenario);
      warn_about_unsafe_zones(scenario, file);
      for (std::size_t k = 0; k < scenario.variants.size(); ++k) {
        where = "variants[" + std::to_string(k) + "] (" +
                scenario.variants[k]["name"].get<std::string>() + "): ";
        mpc::closed_loop_options(
            problems::scenario_variant(scenario, scenario.variants[k]["name"].get<std::string>()));
      }
    } catch (const InputError& e) {
      throw InputError(file + ": " + where + e.path(), e.reason());
    }
    std::cout << "ok\n";
  });
}

}  // namespace etdmpc::apps
