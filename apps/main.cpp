// etdmpc: event-triggered distributed MPC of UAV formations — the command-line program.
// Thin by design: parses arguments and calls the libraries (apps/cli_main.cpp). Bad input of any
// kind ends with one line "error: ..." naming the field and the fix, and exit code 2.
#include "apps/cli_main.hpp"

int main(int argc, char** argv) { return etdmpc::apps::run_cli(argc, argv); }
