#include "mpc/delay_compensation.hpp"

namespace etdmpc::mpc {

problems::Scenario delay_compensated(const problems::Scenario& scenario) {
  problems::Scenario flown = scenario;
  if (!scenario.network.compensates_delay()) return flown;
  if (flown.centroid_term == problems::CentroidTerm::kPaper) {
    flown.centroid_term = problems::CentroidTerm::kSlot;
  }
  if (flown.weights.consistency == 0.0) flown.weights.consistency = kDelayConsistency;
  return flown;
}

}  // namespace etdmpc::mpc
