#include "solvers/solver.hpp"

#include <array>
#include <utility>

namespace etdmpc::solvers {
namespace {
constexpr std::array<std::pair<Status, const char*>, 7> kStatusNames{{
    {Status::kConverged, "converged"},
    {Status::kTargetReached, "target_reached"},
    {Status::kMaxIterations, "max_iterations"},
    {Status::kMaxEvaluations, "max_evaluations"},
    {Status::kMaxTime, "max_time"},
    {Status::kInfeasible, "infeasible"},
    {Status::kFailed, "failed"},
}};
}  // namespace

std::string to_string(Status status) {
  for (const auto& [s, name] : kStatusNames) {
    if (s == status) return name;
  }
  return "unknown";
}

std::optional<Status> status_from_string(const std::string& name) {
  for (const auto& [s, n] : kStatusNames) {
    if (name == n) return s;
  }
  return std::nullopt;
}

bool is_usable(Status status) { return status != Status::kInfeasible && status != Status::kFailed; }

}  // namespace etdmpc::solvers
