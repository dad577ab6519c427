#pragma once
// The machine a study ran on, for its records: CPU model, hardware threads, host name, and the
// build (version, commit, compiler, build type). Timings mean little without it.
#include <nlohmann/json.hpp>

namespace etdmpc::bench {

nlohmann::json machine_info();

}  // namespace etdmpc::bench
