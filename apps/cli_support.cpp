#include "apps/cli_support.hpp"

#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "common/input_error.hpp"
#include "common/json_path.hpp"
#include "common/json_reader.hpp"

namespace etdmpc::apps {

nlohmann::json json_argument(const std::string& text, const std::string& option) {
  if (!text.empty() && text.front() == '@') return read_json_file(text.substr(1));
  return parse_json_text(text, option);
}

nlohmann::json load_scenario_document(const std::string& file,
                                      const std::vector<std::string>& overrides) {
  nlohmann::json document = read_json_file(file);
  for (const std::string& assignment : overrides) apply_override(document, assignment);
  return document;
}

problems::Scenario scenario_from_document(const nlohmann::json& document, const std::string& file) {
  try {
    return problems::scenario_from_json(document);
  } catch (const InputError& e) {
    throw InputError(file + ": " + e.path(), e.reason());
  }
}

problems::Scenario load_scenario(const std::string& file,
                                 const std::vector<std::string>& overrides) {
  return scenario_from_document(load_scenario_document(file, overrides), file);
}

void print_run_summary(const nlohmann::json& record, std::ostream& out) {
  const nlohmann::json& s = record["summary"];
  const nlohmann::json& scenario = record["scenario"];
  out << scenario["name"].get<std::string>() << ": " << record["controller"].get<std::string>();
  if (record["trigger"].value("policy", "") == "event") {
    std::string names;
    for (const auto& c : record["trigger"]["conditions"])
      names += (names.empty() ? "" : ",") + c.get<std::string>();
    out << " (" << names << ")";
  }
  out << ", solver " << record["solver"].value("backend", "?") << ", seed " << record["seed"]
      << "; " << scenario["timing"]["duration_s"] << " s flown in "
      << s["wall_seconds"].get<double>() << " s\n";
  out << "  solves per UAV:";
  for (std::size_t i = 0; i < s["solves"].size(); ++i) {
    out << "  " << record["agents"][i]["id"] << ": " << s["solves"][i];
  }
  out << "  (of " << record["agents"][0]["steps"].size() << " instants)\n";
  out << "  centroid error: max after 40 s " << s["centroid_error_m"]["max_after_40s"].get<double>()
      << " m, final " << s["centroid_error_m"]["final"].get<double>() << " m\n";
  out << "  pairwise error: max after 40 s " << s["pairwise_error_m"]["max_after_40s"].get<double>()
      << " m, final " << s["pairwise_error_m"]["final"].get<double>() << " m\n";
  bool zones = false;
  for (const auto& c : s["min_zone_clearance_m"]) zones = zones || !c.is_null();
  if (zones)
    out << "  least zone clearance per UAV (m): " << s["min_zone_clearance_m"].dump() << '\n';
  out << "  solver time " << s["solver_seconds"].get<double>() << " s, " << s["evaluations"]
      << " evaluations, " << s["messages"] << " messages\n";
}

void add_set_option(CLI::App& command, std::vector<std::string>& overrides) {
  command.add_option("--set", overrides, "Override a scenario field: path=value (repeatable)")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
}

void print_json(const nlohmann::json& value) { std::cout << value.dump(2) << '\n'; }

std::string shell_quote(const std::string& text) {
  std::string out = "'";
  for (char ch : text) {
    if (ch == '\'') {
      out += "'\\''";
    } else {
      out += ch;
    }
  }
  out += "'";
  return out;
}

std::string tool_path(const std::string& script) {
  return std::string(ETDMPC_SOURCE_DIR) + "/tools/" + script;
}

void check_plot_tool(const std::string& script, const std::string& python,
                     const std::string& flag) {
  if (!std::filesystem::exists(tool_path(script))) {
    throw InputError(flag, "the plotting tool " + tool_path(script) +
                               " is missing (the source tree this program was built from)");
  }
  std::string probe = shell_quote(python);
  probe += " -c 'import matplotlib, numpy' >/dev/null 2>&1";
  if (std::system(probe.c_str()) != 0) {
    std::string why = python;
    why += " cannot import matplotlib and numpy (Debian: apt-get install python3-matplotlib); ";
    why += "give another interpreter with --python PATH";
    throw InputError("--python", why);
  }
}

}  // namespace etdmpc::apps
