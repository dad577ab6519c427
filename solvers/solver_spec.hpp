#pragma once
// What every backend's JSON spec shares: the "backend" field, checked the same way by each
// backend's settings reader, and the "budget" object, read and written the same way:
//   "budget": {"evaluations": N, "iterations": N, "seconds": S, "target": f}
// Absent fields (and 0) mean "no limit of this kind"; an absent target means none.
#include <string>

#include <nlohmann/json.hpp>

#include "common/json_reader.hpp"
#include "solvers/solver.hpp"

namespace etdmpc::solvers {

/// Marks reader's "backend" field as read; throws InputError at "<path>.backend" unless it is
/// absent or equal to `backend` (a backend's settings read from another backend's spec).
void check_backend_field(JsonObjectReader& reader, const std::string& backend);

/// Reads reader's optional "budget" field over `defaults`. Throws InputError naming the field
/// (e.g. "solver.budget.seconds") for a wrong type or a value Budget::first_invalid() refuses.
Budget read_budget(JsonObjectReader& reader, const Budget& defaults = {});

/// The budget as JSON; the "no target" default (-inf, which JSON cannot hold) and an
/// iteration cap of 0 are left out, which read_budget reads back as the same defaults.
nlohmann::json budget_to_json(const Budget& budget);

}  // namespace etdmpc::solvers
