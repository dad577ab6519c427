#pragma once
// Points of an FHOCP file's problem, as a user names them (etdmpc fhocp eval --x): one of the
// file's own points (start, recorded, best_known) or decision vectors given as JSON, and the
// problem's values at a point (cost, its terms, exact gradient, constraints) as a JSON record.
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "problems/fhocp_file.hpp"
#include "problems/local_fhocp.hpp"

namespace etdmpc::problems {

/// A decision vector and where it came from ("best_known", "inline[2]", "points.json").
struct NamedPoint {
  std::string source;
  Eigen::VectorXd x;
};

/// The file's start, recorded.x or best_known.x by name; an empty optional-like result (source
/// empty) for any other name.
NamedPoint file_point(const FhocpFile& file, const std::string& name);

/// Whether `value` is an array of points (a non-empty array of arrays) rather than one point.
bool is_point_list(const nlohmann::json& value);

/// The points of `value`: a JSON array of 2K numbers (one point) or an array of such arrays
/// (several). Each must have the problem's length, finite numbers, and lie inside the control
/// bounds; otherwise InputError at `path` ("--x[3]", "--x[1][3]") saying which index and why.
/// Sources are named `source` (one point) or source[k].
std::vector<NamedPoint> points_from_json(const nlohmann::json& value, const LocalFhocp& problem,
                                         const std::string& path, const std::string& source);

/// cost, cost_terms, gradient, inequalities {airspeed, clearance}, max_violation, gap to the
/// file's best known cost, at one point.
nlohmann::json point_evaluation_json(const FhocpFile& file, const LocalFhocp& problem,
                                     const NamedPoint& point);

/// The cost terms as a JSON object (every term of LocalCostTerms).
nlohmann::json cost_terms_json(const LocalCostTerms& terms);

/// (f - f_best) / |f_best|: the relative gap to the best known cost.
double gap_to_best_known(double cost, double best_known_cost);

/// Below this share of |f_best|, f_start - f_best is too small to divide by: the start is
/// already as good as the best known point up to the cost's own rounding (a sum of terms near
/// 1e6 carries errors near 1e-10 of itself).
inline constexpr double kNormalisedGapFloor = 1e-10;

/// (f - f_best) / (f_start - f_best): the share of the improvable cost a point leaves (0 at the
/// best known point, 1 at the start). Most of an FHOCP's cost is the formation error the UAV
/// starts the instant with, which no control changes, so the relative gap makes every point
/// look close; this measures what the solver could change. Empty where f_start - f_best <=
/// kNormalisedGapFloor |f_best| (or is not a finite number).
std::optional<double> normalised_gap(double cost, double best_known_cost, double start_cost);

}  // namespace etdmpc::problems
