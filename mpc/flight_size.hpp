#pragma once
// What a flight of a scenario needs in memory, worked out from the scenario alone before anything
// is allocated. `validate` and `run` (through closed_loop_options) and the closed loop itself all
// refuse a scenario by this one estimate, so a scenario that validates never dies of bad_alloc
// or a silly size hours into its flight.
#include <cstdint>
#include <vector>

#include "problems/scenario.hpp"

namespace etdmpc::mpc {

/// The most memory a flight allows itself, in bytes (8 GiB).
inline constexpr std::int64_t kFlightMemoryLimit = std::int64_t{8} << 30;

struct FlightSize {
  std::int64_t agents = 0;
  std::int64_t instants = 0;   ///< update instants flown
  std::int64_t intervals = 0;  ///< K: the plan's intervals
  std::int64_t nodes = 0;      ///< K x quadrature sub-steps per prediction
  std::int64_t diameter = 0;   ///< the topology's diameter in hops (how far estimates relay)
  /// Relayed estimates and tracks of the information exchange (18)-(20) (mpc/information.hpp).
  std::int64_t exchange_bytes = 0;
  std::int64_t hop_table_bytes = 0;  ///< the hop counts of every pair
  std::int64_t record_bytes = 0;     ///< the run record's steps, in memory and as JSON
  /// Whether the topology was searched (diameter and exchange_bytes are set): not when the hop
  /// table and the record alone are over the limit already.
  bool searched = false;
  std::int64_t total_bytes() const { return exchange_bytes + hop_table_bytes + record_bytes; }
};

/// The eccentricity of every agent in the (connected, undirected) topology: the most hops from it
/// to any other. O(N E) time, O(N) memory.
std::vector<int> eccentricities(const problems::Scenario& scenario);

/// Bytes of the information exchange's relayed estimates for a topology whose agents have these
/// eccentricities (each agent's estimate is kept at every age 1..ecc some agent sees it at).
std::int64_t exchange_bytes(const std::vector<int>& eccentricity, std::int64_t intervals,
                            std::int64_t substeps);

/// The sizes of flying `scenario`. The hop table and the record come first (O(1)): when they alone
/// are over the limit, the topology is not searched (O(N E)) and diameter and exchange_bytes
/// stay 0. So the search runs only for flights of at most about 15000 UAVs, where it takes
/// seconds, and a scenario too big to fly is refused at once.
FlightSize flight_size(const problems::Scenario& scenario);

/// Throws InputError naming what to change when flight_size(scenario) is over kFlightMemoryLimit.
void check_flight_size(const problems::Scenario& scenario);

}  // namespace etdmpc::mpc
