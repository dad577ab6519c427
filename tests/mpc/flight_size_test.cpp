// The flight's sizes, worked out from the scenario before anything is allocated: eccentricities
// by hand on small graphs, the exchange's bytes against what InformationExchange sizes, and the
// refusals that validate and run share.
#include "mpc/flight_size.hpp"

#include <gtest/gtest.h>

#include "common/input_error.hpp"
#include "mpc/information.hpp"
#include "problems/scenario.hpp"
#include "problems/scenario_generator.hpp"

namespace etdmpc::mpc {
namespace {

problems::Scenario generated(int agents, const std::string& formation,
                             const std::string& topology) {
  problems::GeneratorOptions o;
  o.agents = agents;
  o.formation = formation;
  o.topology = topology;
  return problems::scenario_from_json(problems::generate_scenario(o));
}

TEST(FlightSize, EccentricitiesByHand) {
  // A line of 4: 1-2-3-4 has eccentricities 3, 2, 2, 3; a ring of 6: 3 each; complete: 1 each.
  EXPECT_EQ(eccentricities(generated(4, "line", "line")), (std::vector<int>{3, 2, 2, 3}));
  EXPECT_EQ(eccentricities(generated(6, "ring", "ring")), (std::vector<int>(6, 3)));
  EXPECT_EQ(eccentricities(generated(5, "wedge", "complete")), (std::vector<int>(5, 1)));
}

TEST(FlightSize, ExchangeBytesCountOneEntryPerAgentAndAge) {
  // Line of 4, K = 8, 5 sub-steps: entries 3 + 2 + 2 + 3 = 10 of (2*8 + 2*41) doubles + 96 bytes,
  // plus 3 ages of 4 plans of 2*8 doubles + 112 bytes.
  const std::int64_t per_entry = (2 * 8 + 2 * (8 * 5 + 1)) * 8 + 96;
  const std::int64_t per_plan = 2 * 8 * 8 + 112;
  EXPECT_EQ(exchange_bytes({3, 2, 2, 3}, 8, 5), 10 * per_entry + 3 * 4 * per_plan);
  const problems::Scenario s = generated(4, "line", "line");
  const FlightSize size = flight_size(s);
  EXPECT_EQ(size.agents, 4);
  EXPECT_EQ(size.instants, 216);
  EXPECT_EQ(size.intervals, 8);
  EXPECT_EQ(size.nodes, 40);
  EXPECT_EQ(size.diameter, 3);
  EXPECT_EQ(size.exchange_bytes, exchange_bytes({3, 2, 2, 3}, 8, 5));
  EXPECT_EQ(size.hop_table_bytes, 16 * static_cast<std::int64_t>(sizeof(int)));
  EXPECT_TRUE(size.searched);
  EXPECT_NO_THROW(check_flight_size(s));
}

TEST(FlightSize, RefusesWhatWouldNotFitNamingWhatToChange) {
  // A 5000-UAV ring has diameter 2500: its relayed estimates need about 13 GiB.
  const problems::Scenario ring = generated(5000, "ring", "ring");
  EXPECT_EQ(flight_size(ring).diameter, 2500);
  try {
    check_flight_size(ring);
    ADD_FAILURE() << "a 5000-UAV ring was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.path(), "agents");
    EXPECT_NE(e.reason().find("diameter is 2500 hops for 5000 UAVs"), std::string::npos)
        << e.reason();
  }
  // The same ring is refused by the information exchange itself, with the same words.
  try {
    const InformationExchange exchange(ring, false, 1);
    ADD_FAILURE() << "the exchange was built";
  } catch (const InputError& e) {
    EXPECT_NE(e.reason().find("diameter is 2500 hops"), std::string::npos) << e.reason();
  }
  // Ten million instants of 10 UAVs: the record alone is far over 8 GiB.
  problems::Scenario longer = generated(10, "wedge", "knn:3");
  longer.timing.duration = 5e6;
  try {
    check_flight_size(longer);
    ADD_FAILURE() << "a 10-million-instant flight was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.path(), "timing.duration_s");
  }
  EXPECT_FALSE(flight_size(longer).searched);  // refused by its record, before any search
  // 50000 UAVs: the hop table alone (10 GB) is refused before the topology is searched (which
  // is why these agents need no neighbours here).
  problems::Scenario many = longer;
  many.timing.duration = 108.0;
  many.agents.resize(50000);
  const FlightSize size = flight_size(many);
  EXPECT_GT(size.hop_table_bytes, kFlightMemoryLimit);
  EXPECT_FALSE(size.searched);
  EXPECT_EQ(size.diameter, 0);
  try {
    check_flight_size(many);
    ADD_FAILURE() << "50000 UAVs were accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.path(), "agents");
  }
}

}  // namespace
}  // namespace etdmpc::mpc
