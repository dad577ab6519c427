#pragma once
// One local FHOCP (Problem 2) as a self-contained JSON file, schema "etdmpc.fhocp/1": everything
// LocalFhocpData holds (own state, neighbours' estimated node positions and offsets, the sum of
// the other agents' estimated positions for the centroid term, reference samples, zones and zone
// model, weights, limits, horizon), where it came from, the solver's answer in the loop, and the
// best cost known for it and how that was found. Doubles are written with enough digits to read
// back bit-identical, so a rebuilt problem evaluates to the recorded cost exactly.
// The format is documented in docs/fhocp-format.md; the shipped library is data/fhocp/.
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "problems/local_fhocp.hpp"

namespace etdmpc::problems {

inline constexpr const char* kFhocpSchema = "etdmpc.fhocp/1";

/// A point and its cost, with a note of how it was obtained.
struct KnownPoint {
  Eigen::VectorXd x;
  double cost = 0.0;
  std::string
      found_by;  ///< e.g. "closed loop: pso 40x100", "polish: nlopt LD_SLSQP from 32 starts"
};

struct FhocpFile {
  std::string name;       ///< e.g. "paper-example-1-distributed-a1-k000"
  nlohmann::json origin;  ///< scenario, variant, controller, agent id, instant, seed, trigger...
  LocalFhocpData data;
  Eigen::VectorXd start;  ///< the warm start the loop gave the solver (the shifted plan)
  KnownPoint recorded;    ///< the loop's solve
  KnownPoint best_known;  ///< the best point known (no worse than `recorded`)
};

nlohmann::json to_json(const LocalFhocpData& data);
/// Strict reading; throws InputError naming the field (paths below `path`).
LocalFhocpData local_fhocp_data_from_json(const nlohmann::json& value, const std::string& path);

nlohmann::json to_json(const FhocpFile& file);
/// Reads and checks a file (schema, sizes, finite numbers, points inside the bounds); `source`
/// prefixes the error paths.
FhocpFile fhocp_file_from_json(const nlohmann::json& document, const std::string& source);
FhocpFile read_fhocp_file(const std::string& file_name);

/// Every *.json file directly in `directory`, sorted by name; throws InputError when the directory
/// does not exist or holds none.
std::vector<std::string> fhocp_files_in(const std::string& directory);

}  // namespace etdmpc::problems
