#pragma once
// The machine a study ran on, for its records: CPU model, hardware threads, host name, and the
// build (version, commit, compiler, build type). Timings mean little without it.
#include <nlohmann/json.hpp>

namespace etdmpc::bench {

nlohmann::json machine_info();

/// Where and how one cell of a study was measured, for auditing results merged from many
/// machines: machine_info() with the rank that ran it and the ranks of its run (0 and 1 without
/// MPI), the threads that rank measured cells on (its cores in use), and when it finished (UTC,
/// ISO 8601 to the millisecond).
nlohmann::json cell_provenance(int rank, int ranks, int threads);

}  // namespace etdmpc::bench
