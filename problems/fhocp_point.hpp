#pragma once
// Points of an FHOCP file's problem, as a user names them (etdmpc fhocp eval --x): one of the
// file's own points (start, recorded, best_known) or decision vectors given as JSON, and the
// problem's values at a point (cost, its terms, exact gradient, constraints) as a JSON record.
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

/// (f - f_best) / |f_best|: the relative gap to the best known cost (the studies' measure).
double gap_to_best_known(double cost, double best_known_cost);

}  // namespace etdmpc::problems
