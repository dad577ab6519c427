#pragma once
// The etdmpc program (apps/cli_main.cpp): main() is run_cli(argc, argv).

namespace etdmpc::apps {

/// Parses the command line, runs the subcommand and returns the exit code: 0, 2 for bad input
/// (one line "error: ..." on stderr), 1 for a failure of ours.
int run_cli(int argc, char** argv);

}  // namespace etdmpc::apps
