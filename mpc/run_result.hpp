#pragma once
// One flight, start to end: fly() runs the closed loop and summarises it, and run_record() writes
// the run record, schema "etdmpc.run/2" (docs/run-record-format.md): everything a run produced, as
// JSON. Every study, benchmark and command flies through fly(); wall-clock times are the only
// values that differ between two runs with the same seed.
#include <cstdint>

#include <nlohmann/json.hpp>

#include "mpc/closed_loop.hpp"
#include "mpc/run_summary.hpp"
#include "problems/scenario.hpp"

namespace etdmpc::mpc {

inline constexpr const char* kRunRecordSchema = "etdmpc.run/2";

struct RunResult {
  problems::Scenario scenario;  ///< as flown
  ControllerKind controller = ControllerKind::kEvent;
  nlohmann::json trigger;  ///< the resolved policy ({"policy": "always"} unless event)
  std::uint64_t seed = 1;
  ClosedLoopResult loop;  ///< every step of every agent
  RunSummary summary;
};

/// Flies the whole closed loop. Throws InputError only for a bad configuration (checked before
/// flying).
RunResult fly(const problems::Scenario& scenario, const ClosedLoopOptions& options);
/// The result of a loop stepped to its end by hand (ClosedLoop::step()).
RunResult finish(ClosedLoop&& loop);

/// One agent's step at one instant, as the record's "steps" hold it.
nlohmann::json step_json(const StepRecord& step);

/// The whole record (schema kRunRecordSchema).
nlohmann::json run_record(const RunResult& run);

}  // namespace etdmpc::mpc
