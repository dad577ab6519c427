#include "problems/fhocp_point.hpp"

#include <algorithm>
#include <cmath>

#include "common/json_reader.hpp"

namespace etdmpc::problems {
namespace {

using nlohmann::json;

json vector_json(const Eigen::VectorXd& x) {
  json out = json::array();
  for (Eigen::Index i = 0; i < x.size(); ++i) out.push_back(x[i]);
  return out;
}

/// a_k or omega_k: the control that decision variable i is (the interleaved layout).
std::string variable_name(Eigen::Index i) {
  return (i % 2 == 0 ? "a_" : "omega_") + std::to_string(i / 2);
}

std::string number_text(double v) { return json(v).dump(); }

Eigen::VectorXd read_point(const json& value, const LocalFhocp& problem, const std::string& path) {
  const json& array = expect_array(value, path);
  const auto size = static_cast<std::size_t>(problem.dimension());
  if (array.size() != size) {
    throw InputError(path, "expected " + std::to_string(size) +
                               " numbers [a_0, omega_0, ..., a_K-1, omega_K-1] (2K, K = " +
                               std::to_string(size / 2) + "), got " + std::to_string(array.size()));
  }
  Eigen::VectorXd x(problem.dimension());
  for (std::size_t i = 0; i < size; ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    x[k] = expect_finite_number(array[i], index_path(path, i));
    if (x[k] < problem.lower()[k] || x[k] > problem.upper()[k]) {
      throw InputError(index_path(path, i), number_text(x[k]) + " is outside the control bounds [" +
                                                number_text(problem.lower()[k]) + ", " +
                                                number_text(problem.upper()[k]) + "] of " +
                                                variable_name(k) + "; give a value inside them");
    }
  }
  return x;
}

}  // namespace

NamedPoint file_point(const FhocpFile& file, const std::string& name) {
  if (name == "start") return {name, file.start};
  if (name == "recorded") return {name, file.recorded.x};
  if (name == "best_known") return {name, file.best_known.x};
  return {};
}

bool is_point_list(const json& value) {
  return value.is_array() && !value.empty() &&
         std::all_of(value.begin(), value.end(), [](const json& v) { return v.is_array(); });
}

std::vector<NamedPoint> points_from_json(const json& value, const LocalFhocp& problem,
                                         const std::string& path, const std::string& source) {
  const json& array = expect_array(value, path);
  std::vector<NamedPoint> points;
  if (!is_point_list(array)) {
    points.push_back({source, read_point(array, problem, path)});
    return points;
  }
  for (std::size_t k = 0; k < array.size(); ++k) {
    points.push_back({index_path(source, k), read_point(array[k], problem, index_path(path, k))});
  }
  return points;
}

json cost_terms_json(const LocalCostTerms& terms) {
  return {{"formation", terms.formation},     {"centroid", terms.centroid},
          {"control", terms.control},         {"penalty", terms.penalty},
          {"consistency", terms.consistency}, {"control_rate", terms.control_rate},
          {"barrier", terms.barrier},         {"separation", terms.separation}};
}

double gap_to_best_known(double cost, double best_known_cost) {
  return (cost - best_known_cost) / std::max(std::abs(best_known_cost), 1e-300);
}

std::optional<double> normalised_gap(double cost, double best_known_cost, double start_cost) {
  const double improvable = start_cost - best_known_cost;
  if (!std::isfinite(improvable) ||
      !(improvable > kNormalisedGapFloor * std::abs(best_known_cost))) {
    return std::nullopt;
  }
  return (cost - best_known_cost) / improvable;
}

json point_evaluation_json(const FhocpFile& file, const LocalFhocp& problem,
                           const NamedPoint& point) {
  Eigen::VectorXd gradient(problem.dimension());
  problem.cost_and_gradient(point.x, gradient);
  Eigen::VectorXd c(problem.num_inequalities());
  problem.inequalities(point.x, c);
  // c(x) is the 2K airspeed rows (26), then the clearance rows of zone_clearance.hpp if any (the
  // zone barrier's rows of zone_barrier.hpp when it is on).
  const Eigen::Index airspeed_rows = 2 * file.data.intervals;
  json out;
  out["point"] = point.source;
  out["x"] = vector_json(point.x);
  out["cost"] = problem.cost(point.x);
  out["cost_terms"] = cost_terms_json(problem.cost_terms(point.x));
  out["gradient"] = vector_json(gradient);
  out["gradient_method"] = LocalFhocp::kGradientMethod;
  out["inequalities"] = {{"airspeed", vector_json(c.head(airspeed_rows))},
                         {file.data.zone_barrier.enabled ? "barrier" : "clearance",
                          vector_json(c.tail(c.size() - airspeed_rows))}};
  out["max_violation"] = problem.max_violation(point.x);
  out["best_known_cost"] = file.best_known.cost;
  out["gap"] = gap_to_best_known(problem.cost(point.x), file.best_known.cost);
  const auto normalised =
      normalised_gap(problem.cost(point.x), file.best_known.cost, problem.cost(file.start));
  out["normalised_gap"] = normalised ? nlohmann::json(*normalised) : nlohmann::json(nullptr);
  return out;
}

}  // namespace etdmpc::problems
