// etdmpc: event-triggered distributed MPC of UAV formations — the command-line program.
// Thin by design: parses arguments and calls the libraries. Bad input of any kind ends with one
// line "error: ..." naming the field and the fix, and exit code 2.
#include <iostream>

#include "apps/cli_support.hpp"
#include "common/build_info.hpp"
#include "common/input_error.hpp"
#include "common/printable.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "etdmpc — event-triggered distributed model predictive control of UAV formations.\n"
      "Runs the scheme of the paper (local FHOCPs, triggers E1-E6, no-fly-zone penalty), solves\n"
      "its optimal control problems with interchangeable solvers and records everything as JSON.",
      "etdmpc"};
  app.set_version_flag("--version", std::string(etdmpc::build_info::kVersion) + " (" +
                                        etdmpc::build_info::kGitCommit + ")");
  app.require_subcommand(1);
  etdmpc::apps::add_validate_command(app);
  etdmpc::apps::add_solve_command(app);
  etdmpc::apps::add_fhocp_command(app);
  etdmpc::apps::add_run_command(app);
  etdmpc::apps::add_reproduce_command(app);
  etdmpc::apps::add_compare_command(app);
  etdmpc::apps::add_sweep_commands(app);
  etdmpc::apps::add_generate_command(app);
  etdmpc::apps::add_scale_command(app);
  etdmpc::apps::add_suite_command(app);
  etdmpc::apps::add_export_command(app);
  try {
    app.parse(argc, argv);
    etdmpc::apps::print_warnings();  // what a command queued and did not print itself
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    etdmpc::apps::drop_warnings();
    return etdmpc::apps::report_parse_error(app, e);
  } catch (const etdmpc::InputError& e) {
    etdmpc::apps::drop_warnings();  // bad input ends in one line: the error
    std::cerr << "error: " << etdmpc::printable(e.what()) << '\n';
    return 2;
  } catch (const std::exception& e) {
    etdmpc::apps::print_warnings();  // a failure of ours: keep everything that was said
    std::cerr << "error: " << etdmpc::printable(e.what()) << '\n';
    return 1;
  }
  return 0;
}
