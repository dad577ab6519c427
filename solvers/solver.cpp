#include "solvers/solver.hpp"

#include <algorithm>
#include <array>
#include <cmath>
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

nlohmann::json Solver::settings_with_budget_scaled(double factor) const {
  nlohmann::json spec = settings();
  if (!spec.contains("budget") || !spec["budget"].is_object()) return spec;
  nlohmann::json& budget = spec["budget"];
  for (const char* count : {"evaluations", "iterations"}) {
    if (budget.contains(count) && budget[count].is_number_integer() && budget[count] > 0) {
      budget[count] = scaled_count(budget[count].get<std::int64_t>(), factor);
    }
  }
  if (budget.contains("seconds") && budget["seconds"].is_number() && budget["seconds"] > 0) {
    budget["seconds"] = budget["seconds"].get<double>() * std::max(factor, 1.0);
  }
  return spec;
}

std::int64_t scaled_count(std::int64_t count, double factor) {
  return std::max(count,
                  static_cast<std::int64_t>(std::llround(static_cast<double>(count) * factor)));
}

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

std::string start_error(const SolveRequest& request, Eigen::Index dimension, std::size_t count) {
  for (std::size_t k = 0; k < request.starts.size() && k < count; ++k) {
    const Eigen::VectorXd& start = request.starts[k];
    if (start.size() != dimension) {
      return "start " + std::to_string(k) + " has " + std::to_string(start.size()) +
             " values, the problem has " + std::to_string(dimension) + " variables";
    }
    if (!start.allFinite()) return "start " + std::to_string(k) + " has a non-finite value";
  }
  return "";
}

Eigen::VectorXd local_start(const Problem& problem, const SolveRequest& request) {
  if (request.starts.empty()) return 0.5 * (problem.lower() + problem.upper());
  return request.starts.front().cwiseMax(problem.lower()).cwiseMin(problem.upper());
}

}  // namespace etdmpc::solvers
