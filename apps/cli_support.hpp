#pragma once
// What every subcommand of `etdmpc` shares: reading JSON arguments, loading a scenario with
// overrides, printing. Subcommands are registered by one function each (add_*_command).
#include <functional>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "common/mpi_world.hpp"
#include "mpc/run_result.hpp"
#include "problems/scenario.hpp"

namespace etdmpc::apps {

/// A JSON argument given inline ('{"backend":"pso"}') or as @file. Throws InputError naming
/// `option` (e.g. "--solver") when it does not parse.
nlohmann::json json_argument(const std::string& text, const std::string& option);

/// A scenario file's document with --set overrides applied (in order), for checked_scenario or
/// for commands that transform it further. A bare name that is no file here ("paper-example-1")
/// is a shipped scenario (common/resources.hpp).
nlohmann::json load_scenario_document(const std::string& file,
                                      const std::vector<std::string>& overrides);

/// Reads a scenario from a document, prefixing error paths with the file name (the reader's
/// checks only: a scenario to be flown or reported on goes through checked_scenario).
problems::Scenario scenario_from_document(const nlohmann::json& document, const std::string& file);

/// A scenario that passed the one validation path, and the options it flies with.
struct CheckedScenario {
  problems::Scenario scenario;
  mpc::ClosedLoopOptions options;
};
/// The one validation path of every command that takes a scenario: the reader, then
/// mpc::closed_loop_options (the flight's own checks and the rules across fields), errors
/// prefixed with the file name; then the scenario's warnings are queued (warn). `validate`,
/// `run`, `solve` and the rest refuse a scenario in the same words; `validate` also checks every
/// variant (mpc::check_variants).
CheckedScenario checked_scenario(const nlohmann::json& document, const std::string& file);
/// checked_scenario of a file with --set overrides (load_scenario_document).
CheckedScenario load_checked_scenario(const std::string& file,
                                      const std::vector<std::string>& overrides);
/// Queues "warning: <file>: passage_plan: ..." for whatever the passage plan could not plan
/// (problems/passage_plan.hpp), and "warning: <file>: zones[k].d_safe: ..." for every zone
/// setting the FHOCP alone cannot make safe (mpc::unsafe_zone_settings), when the scenario asked
/// to be warned (safety.unsafe_zones = "warn"; otherwise closed_loop_options refuses them).
void warn_about_unsafe_zones(const problems::Scenario& scenario, const std::string& file);

/// Warnings wait until a command's checks are done, so that bad input ends in exactly one line
/// (an error after a warning would be two): warn() queues "warning: <text>", print_warnings()
/// prints the queue on stderr, in order, when the checks are through and before the work (a
/// banner, a progress line) starts. main() prints what is still queued after a command succeeds
/// and drops it after an error.
void warn(const std::string& text);
void print_warnings();
void drop_warnings();
/// A few lines about a run's summary, for the terminal.
void print_run_summary(const mpc::RunResult& run, std::ostream& out);

/// Queues "warning: <option> has no effect <why>" (warn) and carries on: an option
/// was given whose value cannot change what this invocation does, e.g.
/// warn_no_effect("--capture-every", "without --capture").
void warn_no_effect(const std::string& option, const std::string& why);

/// A progress line on stderr. On a terminal it is redrawn in place ('\r') and ended with a
/// newline before anything else is printed (end(), or when it goes out of scope, e.g. on an
/// error); elsewhere each update is a line of its own.
class ProgressLine {
 public:
  explicit ProgressLine(bool terminal) : terminal_(terminal) {}
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;
  ~ProgressLine() { end(); }
  bool terminal() const { return terminal_; }
  void update(const std::string& text);
  void end();

 private:
  bool terminal_;
  bool open_ = false;
  std::size_t width_ = 0;  ///< of the longest text drawn, to blank what a shorter one leaves
};

/// Prints "resuming: <done> of <total> cells already in <file>" on stderr when done > 0, and a
/// no-effect warning for --threads when at most one cell is left to do (`threads_given`: the
/// flag was on the command line).
void print_resume_notice(int done, int todo, int total, const std::string& file, int threads,
                         bool threads_given);

/// 8 hex digits of a stable hash (FNV-1a, bench::spec_digest) of `value`'s canonical JSON: default
/// output names carry it so that runs that differ in their arguments do not share a file.
std::string short_hash(const nlohmann::json& value);

/// What a command compares before replacing an output file: "" when `existing` (the file's JSON)
/// is the output of the same run, otherwise what differs, e.g. "its scenario differs at
/// /timing/duration_s".
using SameRunCheck = std::function<std::string(const nlohmann::json& existing)>;
/// Refuses (InputError at `flag`) to replace `path` when it holds the output of another run (or
/// something that is not such an output at all), unless `force`; a missing file is fine.
void check_overwrite(const std::string& path, const std::string& flag, bool force,
                     const SameRunCheck& same_run);
/// "" when a and b are equal, otherwise "<what> differs at <first JSON pointer that differs>".
std::string json_difference(const std::string& what, const nlohmann::json& a,
                            const nlohmann::json& b);

/// --seed N into `seed` (left as it is when the flag is absent), read strictly by
/// bench::parse_seed: "-1", "", "1.5" or a number past 2^63 - 1 is an error, never another seed.
void add_seed_option(CLI::App& command, std::int64_t& seed, const std::string& help);

/// The most threads any command starts (more is refused: threads cannot be created in such
/// numbers, and no machine this runs on has that many cores).
inline constexpr int kMaxThreads = 1024;
/// Throws InputError at "--threads" unless 1 <= threads <= kMaxThreads.
void check_threads(int threads);

/// The --mpi flag of the study commands (docs/cluster.md).
void add_mpi_flag(CLI::App& command, bool& mpi);
/// With --mpi, this process's place among the ranks mpirun or srun started (the world lives as
/// long as the pointer); without it, none. Throws InputError at "--mpi" when this build has no MPI
/// or the process was not started by a launcher.
std::unique_ptr<mpi::World> join_world(bool mpi);

/// The repeatable --set path=value option (one assignment per flag, so it never swallows the
/// positional file name).
void add_set_option(CLI::App& command, std::vector<std::string>& overrides);

/// For a positional study spec: the file as given when it exists, else the shipped spec of that
/// bare name (e.g. "backends" for data/studies/backends.json, common/resources.hpp); refuses a
/// name that is neither, as CLI::ExistingFile does.
CLI::Validator study_spec_file();

/// The one --out rule of every command that writes a file: no --out gives `default_path` (under
/// results/); an --out that is a folder (one exists there, or it ends in '/') means the default
/// file name inside it; anything else is the file itself.
std::string output_file(const std::string& out, const std::string& default_path);

/// Where a study's summary goes beside its cells file: results/x.jsonl -> results/x.summary.json
/// (a name without .jsonl gets .summary.json appended).
std::string summary_path(const std::string& cells_file);

/// Prints JSON to stdout, indented.
void print_json(const nlohmann::json& value);

/// `text` as one word for /bin/sh, whatever it holds.
std::string shell_quote(const std::string& text);
/// tools/<script> among the shipped resources (common/resources.hpp).
std::string tool_path(const std::string& script);
/// Before anything is computed (a missing Python or matplotlib is bad input of the command,
/// reported like any other): throws InputError at `flag` when tools/<script> is missing, and at
/// "--python" when `python` cannot import matplotlib and numpy.
void check_plot_tool(const std::string& script, const std::string& python, const std::string& flag);

/// CLI11's own parse errors (unknown option or command, missing or unconvertible value, a failed
/// check) as one line "error: <field>: <what and fix>" on stderr, with "did you mean" for a
/// misspelt option or command. Returns the exit code, 2.
int report_parse_error(const CLI::App& app, const CLI::ParseError& e);

void add_validate_command(CLI::App& app);
void add_solve_command(CLI::App& app);
/// etdmpc fhocp eval and etdmpc fhocp solve: one FHOCP file on its own.
void add_fhocp_command(CLI::App& app);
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
/// etdmpc view: a run record as a self-contained HTML replay (bench/replay_view.hpp).
void add_view_command(CLI::App& app);

}  // namespace etdmpc::apps
