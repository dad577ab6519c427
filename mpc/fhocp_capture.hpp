#pragma once
// `etdmpc run --capture DIR`: every local FHOCP the loop solves (or those of every k-th instant)
// saved as an etdmpc.fhocp/1 file (problems/fhocp_file.hpp), named
// <scenario>-<controller>-a<agent id>-k<instant>.json, with the loop's answer as both "recorded"
// and the initial "best_known".
#include <string>

#include "mpc/closed_loop.hpp"
#include "problems/fhocp_file.hpp"

namespace etdmpc::mpc {

/// The file for one solve.
problems::FhocpFile capture_file(const problems::Scenario& scenario, ControllerKind controller,
                                 const nlohmann::json& solver_settings, std::uint64_t seed,
                                 const LocalSolveEvent& event);

/// A callback for ClosedLoopOptions::on_local_solve that writes the solves of instants
/// c = 0, every, 2*every, ... into `directory` (created if missing). Each file is written
/// atomically; safe to call from several threads. Solves without a usable answer are skipped.
std::function<void(const LocalSolveEvent&)> capture_callback(const problems::Scenario& scenario,
                                                             ControllerKind controller,
                                                             nlohmann::json solver_settings,
                                                             std::uint64_t seed,
                                                             std::string directory, int every);

}  // namespace etdmpc::mpc
