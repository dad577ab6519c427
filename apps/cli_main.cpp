// The etdmpc program: its subcommands registered on one CLI::App, parsed and run, and every
// failure turned into one line on stderr with its exit code. In the cli library (not main.cpp) so
// that CLI11, which is header-only and slow to compile, is compiled with the library's
// precompiled headers and main.cpp stays trivial.
#include "apps/cli_main.hpp"

#include <iostream>

#include "apps/cli_support.hpp"
#include "common/build_info.hpp"
#include "common/input_error.hpp"
#include "common/mpi_world.hpp"
#include "common/printable.hpp"

namespace etdmpc::apps {

int run_cli(int argc, char** argv) {
  CLI::App app{
      "etdmpc — event-triggered distributed model predictive control of UAV formations.\n"
      "Runs the scheme of the paper (local FHOCPs, triggers E1-E6, no-fly-zone penalty), solves\n"
      "its optimal control problems with interchangeable solvers and records everything as JSON.",
      "etdmpc"};
  app.set_version_flag("--version", std::string(build_info::kVersion) + " (" +
                                        build_info::kGitCommit + ")");
  app.require_subcommand(1);
  add_validate_command(app);
  add_solve_command(app);
  add_fhocp_command(app);
  add_run_command(app);
  add_reproduce_command(app);
  add_compare_command(app);
  add_sweep_commands(app);
  add_generate_command(app);
  add_scale_command(app);
  add_suite_command(app);
  add_export_command(app);
  add_view_command(app);
  try {
    app.parse(argc, argv);
    print_warnings();  // what a command queued and did not print itself
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    drop_warnings();
    return report_parse_error(app, e);
  } catch (const InputError& e) {
    drop_warnings();  // bad input ends in one line: the error
    // Under --mpi every rank read the same input and failed alike: rank 0 says it for all.
    if (!mpi::quiet_rank()) std::cerr << "error: " << printable(e.what()) << '\n';
    return 2;
  } catch (const std::exception& e) {
    print_warnings();  // a failure of ours: keep everything that was said
    std::cerr << "error: " << printable(e.what()) << '\n';
    return 1;
  }
  return 0;
}

}  // namespace etdmpc::apps
