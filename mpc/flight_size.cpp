#include "mpc/flight_size.hpp"

#include <algorithm>
#include <numeric>
#include <string>

#include "common/input_error.hpp"
#include "mpc/step_record.hpp"

namespace etdmpc::mpc {

namespace {

/// A step of the run record: the StepRecord itself, its short strings, and its JSON object in
/// the record written at the end (about 20 fields).
constexpr std::int64_t kRecordBytesPerStep = static_cast<std::int64_t>(sizeof(StepRecord)) + 2048;

std::string gib(std::int64_t bytes) { return std::to_string((bytes + (1 << 29)) >> 30) + " GiB"; }

}  // namespace

std::vector<int> eccentricities(const problems::Scenario& scenario) {
  const int n = scenario.num_agents();
  std::vector<int> ecc(static_cast<std::size_t>(n), 0);
  std::vector<int> hops(static_cast<std::size_t>(n));
  std::vector<int> frontier(static_cast<std::size_t>(n));
  for (int source = 0; source < n; ++source) {
    std::fill(hops.begin(), hops.end(), -1);
    hops[source] = 0;
    frontier[0] = source;
    std::size_t head = 0, tail = 1;
    while (head < tail) {
      const int a = frontier[head++];
      for (int b : scenario.agents[a].neighbors) {
        if (hops[b] < 0) {
          hops[b] = hops[a] + 1;
          frontier[tail++] = b;
        }
      }
    }
    ecc[source] = hops[frontier[tail - 1]];  // BFS order: the last reached is the farthest
  }
  return ecc;
}

std::int64_t exchange_bytes(const std::vector<int>& eccentricity, std::int64_t intervals,
                            std::int64_t substeps) {
  // In a connected graph the hop counts from g to the others are exactly 1..ecc(g), so agent g's
  // estimate is kept at ecc(g) ages; a snapshot of every plan is kept for each age up to the
  // diameter (mpc/information.cpp sizes exactly these).
  const std::int64_t entries =
      std::accumulate(eccentricity.begin(), eccentricity.end(), std::int64_t{0});
  const std::int64_t diameter =
      eccentricity.empty() ? 0 : *std::max_element(eccentricity.begin(), eccentricity.end());
  const std::int64_t n = static_cast<std::int64_t>(eccentricity.size());
  const std::int64_t doubles = 2 * intervals + 2 * (intervals * substeps + 1);
  return entries * (doubles * 8 + 96) + diameter * n * (2 * intervals * 8 + 112);
}

FlightSize flight_size(const problems::Scenario& scenario) {
  FlightSize size;
  size.agents = scenario.num_agents();
  size.instants = scenario.timing.instants();
  size.intervals = scenario.timing.intervals();
  size.nodes = size.intervals * scenario.timing.quadrature_substeps;
  size.hop_table_bytes = size.agents * size.agents * static_cast<std::int64_t>(sizeof(int));
  size.record_bytes = size.agents * size.instants * kRecordBytesPerStep;
  if (size.hop_table_bytes + size.record_bytes > kFlightMemoryLimit) return size;
  size.searched = true;
  const std::vector<int> ecc = eccentricities(scenario);
  size.diameter = ecc.empty() ? 0 : *std::max_element(ecc.begin(), ecc.end());
  size.exchange_bytes = exchange_bytes(ecc, size.intervals, scenario.timing.quadrature_substeps);
  return size;
}

void check_flight_size(const problems::Scenario& scenario) {
  const FlightSize size = flight_size(scenario);
  if (size.hop_table_bytes > kFlightMemoryLimit) {
    throw InputError("agents", std::to_string(size.agents) +
                                   " UAVs: the hop counts of every pair alone need " +
                                   gib(size.hop_table_bytes) +
                                   ", over the 8 GiB this program allows itself; use fewer UAVs");
  }
  if (size.total_bytes() <= kFlightMemoryLimit) return;
  if (size.searched && size.exchange_bytes >= size.record_bytes) {
    throw InputError("agents",
                     "this topology's diameter is " + std::to_string(size.diameter) + " hops for " +
                         std::to_string(size.agents) + " UAVs: relaying information over it (20) " +
                         "needs about " + gib(size.exchange_bytes) +
                         " (over the 8 GiB this program allows itself); use a topology with a "
                         "smaller diameter (e.g. knn:4 on a grid formation) or a shorter horizon");
  }
  throw InputError("timing.duration_s",
                   std::to_string(size.instants) + " instants x " + std::to_string(size.agents) +
                       " UAVs: the run record needs about " + gib(size.record_bytes) +
                       (size.hop_table_bytes >= (std::int64_t{1} << 29)
                            ? " and the hop table " + gib(size.hop_table_bytes)
                            : std::string()) +
                       " (over the 8 GiB this program allows itself); fly a shorter duration, a "
                       "longer timing.update_period_s or fewer UAVs");
}

}  // namespace etdmpc::mpc
