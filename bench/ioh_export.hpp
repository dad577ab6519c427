#pragma once
// Best-so-far traces in the IOHprofiler format that IOHanalyzer reads (docs/compare-format.md,
// "IOHprofiler data"), and as the long CSV IOHanalyzer also accepts. One algorithm per backend
// (its own folder, as IOHexperimenter writes one folder per algorithm), one function per library
// problem (ids 1, 2, ... by name), one instance (1), one run per seed:
//   DIR/<algorithm folder>/IOHprofiler_f<id>_<name>.info
//   DIR/<algorithm folder>/data_f<id>_<name>/IOHprofiler_f<id>_DIM<d>.dat
// The value is minimised: the relative gap (f - f_ref) / |f_ref| of the best feasible cost so far.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace etdmpc::bench {

struct IohRun {
  std::uint64_t seed = 0;
  std::int64_t final_evaluations = 0;  ///< the run's last evaluation (ends its block)
  /// (evaluations, best-so-far value) at each improvement, in order; empty: no feasible point.
  std::vector<std::pair<std::int64_t, double>> best_so_far;
};

struct IohFunction {
  int id = 0;
  std::string name;
  int dimension = 0;
  std::vector<IohRun> runs;
};

struct IohAlgorithm {
  std::string label;  ///< algId
  std::vector<IohFunction> functions;
};

/// `text` with every character but letters, digits, '-' and '.' replaced by '_' (file names).
std::string ioh_file_name(const std::string& text);

/// The .info text of one algorithm on one function (a three-line block).
std::string ioh_info_text(const IohAlgorithm& algorithm, const IohFunction& function,
                          const std::string& suite);
/// The .dat text: one block per run, each opened by the header line and ended by the run's last
/// evaluation; a run without a feasible point is one line at its last evaluation with Inf.
std::string ioh_dat_text(const IohFunction& function);
/// The long CSV: evaluation,best_so_far,function_id,function_name,algorithm_id,dimension,run_id,
/// seed; one line per .dat line.
std::string ioh_long_csv(const std::vector<IohAlgorithm>& algorithms);

/// Writes the IOHprofiler folder `dir` (replacing one that is there, all at once: built beside it
/// under a temporary name and renamed into place). Returns the algorithm folders' names.
std::vector<std::string> write_ioh_folder(const std::vector<IohAlgorithm>& algorithms,
                                          const std::string& dir, const std::string& suite);

}  // namespace etdmpc::bench
