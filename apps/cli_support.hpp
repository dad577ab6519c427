#pragma once
// What every subcommand of `etdmpc` shares: reading JSON arguments, loading a scenario with
// overrides, printing. Subcommands are registered by one function each (add_*_command).
#include <ostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "mpc/run_result.hpp"
#include "problems/scenario.hpp"

namespace etdmpc::apps {

/// A JSON argument given inline ('{"backend":"pso"}') or as @file. Throws InputError naming
/// `option` (e.g. "--solver") when it does not parse.
nlohmann::json json_argument(const std::string& text, const std::string& option);

/// Reads a scenario file, applying --set overrides (in order) before validation.
problems::Scenario load_scenario(const std::string& file,
                                 const std::vector<std::string>& overrides);
/// The raw document with overrides applied (for commands that transform it further).
nlohmann::json load_scenario_document(const std::string& file,
                                      const std::vector<std::string>& overrides);

/// Reads a scenario from a document, prefixing error paths with the file name.
problems::Scenario scenario_from_document(const nlohmann::json& document, const std::string& file);
/// Prints "warning: <file>: zones[k].d_safe: ..." to stderr for every zone setting the FHOCP
/// alone cannot make safe (mpc::unsafe_zone_settings), when the scenario asked to be warned
/// (safety.unsafe_zones = "warn"; otherwise closed_loop_options refuses them).
void warn_about_unsafe_zones(const problems::Scenario& scenario, const std::string& file);
/// A few lines about a run's summary, for the terminal.
void print_run_summary(const mpc::RunResult& run, std::ostream& out);

/// The repeatable --set path=value option (one assignment per flag, so it never swallows the
/// positional file name).
void add_set_option(CLI::App& command, std::vector<std::string>& overrides);

/// Prints JSON to stdout, indented.
void print_json(const nlohmann::json& value);

/// `text` as one word for /bin/sh, whatever it holds.
std::string shell_quote(const std::string& text);
/// tools/<script> in the source tree this program was built from.
std::string tool_path(const std::string& script);
/// Before anything is computed (a missing Python or matplotlib is bad input of the command,
/// reported like any other): throws InputError at `flag` when tools/<script> is missing, and at
/// "--python" when `python` cannot import matplotlib and numpy.
void check_plot_tool(const std::string& script, const std::string& python, const std::string& flag);

void add_validate_command(CLI::App& app);
void add_solve_command(CLI::App& app);
void add_run_command(CLI::App& app);
void add_reproduce_command(CLI::App& app);
void add_compare_command(CLI::App& app);
/// etdmpc sweep and etdmpc merge.
void add_sweep_commands(CLI::App& app);
void add_generate_command(CLI::App& app);
/// etdmpc scale: the scaling study (bench/scale.hpp).
void add_scale_command(CLI::App& app);
/// etdmpc suite: the formation suite (bench/suite.hpp).
void add_suite_command(CLI::App& app);
/// etdmpc export: a result file as one flat CSV table (bench/csv_export.hpp).
void add_export_command(CLI::App& app);

}  // namespace etdmpc::apps
