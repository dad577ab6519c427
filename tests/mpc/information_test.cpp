#include "mpc/information.hpp"

#include <gtest/gtest.h>

#include "common/input_error.hpp"
#include "problems/fhocp_builder.hpp"
#include "problems/prediction.hpp"

namespace etdmpc::mpc {
namespace {

// Four agents on a line 0 - 1 - 2 - 3: agent 0 is 1, 2 and 3 hops from the others.
problems::Scenario line_of_four() {
  problems::Scenario s;
  s.timing.prediction_horizon = 2.0;
  s.timing.update_period = 0.5;  // K = 4
  for (int i = 0; i < 4; ++i) {
    problems::AgentSpec a;
    a.id = i + 1;
    a.initial_state = {100.0 * i, 0.0, 0.0, 100.0};
    if (i > 0) a.neighbors.push_back(i - 1);
    if (i < 3) a.neighbors.push_back(i + 1);
    a.offsets.assign(a.neighbors.size(), Eigen::Vector2d::Zero());
    s.agents.push_back(a);
  }
  return s;
}

// Agent g's plan published at instant c: straight flight (omega = 0), with accelerations that
// name their source: a_k = 10 g + c + 0.1 k.
Plan tagged_plan(int g, int c) {
  Plan p{c * 0.5, Eigen::VectorXd::Zero(8)};
  for (int k = 0; k < 4; ++k) p.controls[2 * k] = 10.0 * g + c + 0.1 * k;
  return p;
}

// States published at instant c: something recognisable per agent and instant.
problems::UnicycleState<double> tagged_state(int g, int c) {
  return {1000.0 * g + c, 0.0, 0.0, 100.0 + c};
}

// Straight flight along x under constant acceleration a for one period.
problems::UnicycleState<double> straight(problems::UnicycleState<double> z, double a, double dt) {
  z.px += z.v * dt + 0.5 * a * dt * dt;
  z.v += a * dt;
  return z;
}

TEST(InformationExchange, HopCountsOnALine) {
  const auto hops = hop_counts(line_of_four());
  EXPECT_EQ(hops[0][1], 1);
  EXPECT_EQ(hops[0][2], 2);
  EXPECT_EQ(hops[0][3], 3);
  EXPECT_EQ(hops[3][0], 3);
  EXPECT_EQ(hops[2][2], 0);
}

TEST(InformationExchange, RelayedPlansAreHopsPeriodsOld) {
  InformationExchange info(line_of_four());
  const int c = 3;
  for (int k = 0; k < c; ++k) {
    std::vector<problems::UnicycleState<double>> states;
    std::vector<Plan> plans;
    for (int g = 0; g < 4; ++g) {
      states.push_back(tagged_state(g, k));
      plans.push_back(tagged_plan(g, k));
    }
    info.publish(k, states, plans);
  }
  for (int g = 1; g <= 3; ++g) {
    // Agent 0 knows g's plan and state from instant c - hops = 3 - g ...
    const int source = c - g;
    const auto e = info.estimate(0, g, c);
    // ... shifted by g periods (19)/(20), the last control held:
    for (int k = 0; k < 4; ++k) {
      const int held = std::min(k + g, 3);
      EXPECT_DOUBLE_EQ(e.controls[2 * k], 10.0 * g + source + 0.1 * held) << g << " " << k;
      EXPECT_EQ(e.controls[2 * k + 1], 0.0);
    }
    // ... and its state rolled forward g periods along that plan.
    auto z = tagged_state(g, source);
    for (int p = 0; p < g; ++p) z = straight(z, 10.0 * g + source + 0.1 * p, 0.5);
    EXPECT_NEAR(e.state.px, z.px, 1e-9) << g;
    EXPECT_NEAR(e.state.v, z.v, 1e-12) << g;
  }
}

TEST(InformationExchange, BeforeAnyTransmissionUseInitialStatesAndZeroControls) {
  InformationExchange info(line_of_four());
  std::vector<problems::UnicycleState<double>> states;
  std::vector<Plan> plans;
  for (int g = 0; g < 4; ++g) {
    states.push_back(tagged_state(g, 0));
    plans.push_back(tagged_plan(g, 0));
  }
  info.publish(0, states, plans);
  // At instant 1, agent 3 (3 hops away) has told agent 0 nothing yet: Algorithm 1's t_0
  // knowledge, the initial state under zero controls, rolled forward one period.
  const auto e = info.estimate(0, 3, 1);
  EXPECT_NEAR(e.state.px, 300.0 + 100.0 * 0.5, 1e-9);
  EXPECT_TRUE(e.controls.isZero());
  // Its neighbour's information, however, is from instant 0.
  EXPECT_DOUBLE_EQ(info.estimate(0, 1, 1).controls[0], 10.0 + 0.0 + 0.1);
}

TEST(InformationExchange, CountsOneMessagePerLinkAndInstant) {
  InformationExchange info(line_of_four());
  std::vector<problems::UnicycleState<double>> states(4);
  std::vector<Plan> plans(4, tagged_plan(0, 0));
  for (int k = 0; k < 5; ++k) {
    for (auto& p : plans) p.start_time = k * 0.5;
    info.publish(k, states, plans);
  }
  // 6 directed links; transmissions of instants 0..3 have been received by instants 1..4.
  EXPECT_EQ(info.messages(), 6 * 4);
}

TEST(InformationExchange, EstimatesForPutsTheOwnStateInItsSlot) {
  InformationExchange info(line_of_four());
  const problems::UnicycleState<double> own{5, 6, 0.1, 120};
  const auto all = info.estimates_for(2, 0, own);
  ASSERT_EQ(all.size(), 4u);
  EXPECT_EQ(all[2].state.px, 5);
  EXPECT_EQ(all[0].state.px, 0);  // instant 0: everyone's initial state
}

// prepare() shares each (agent, age) estimate among everyone who asks and rolls snapshots forward
// incrementally; it must give exactly what estimate() works out from scratch, for every pair,
// before and after the farthest agent's first transmission arrives, with plans held over several
// instants (start times older than the snapshot) and turning (omega != 0, so trig rounding would
// show any reordering of the arithmetic).
TEST(InformationExchange, PreparedKnowledgeEqualsEstimatesBitForBit) {
  const problems::Scenario scenario = line_of_four();
  InformationExchange info(scenario);
  std::vector<Plan> plans(4);
  for (int c = 0; c < 8; ++c) {
    ThreadPool pool(2);
    info.prepare(c, c % 2 == 0 ? &pool : nullptr);
    for (int i = 0; i < 4; ++i) {
      for (int g = 0; g < 4; ++g) {
        if (g == i) continue;
        const problems::AgentEstimate e = info.estimate(i, g, c);
        const KnownAgent& k = info.known(i, g);
        EXPECT_EQ(k.estimate.state.px, e.state.px) << c << " " << i << " " << g;
        EXPECT_EQ(k.estimate.state.py, e.state.py) << c << " " << i << " " << g;
        EXPECT_EQ(k.estimate.state.theta, e.state.theta) << c << " " << i << " " << g;
        EXPECT_EQ(k.estimate.state.v, e.state.v) << c << " " << i << " " << g;
        EXPECT_EQ(k.estimate.controls, e.controls) << c << " " << i << " " << g;
        const auto track = problems::node_positions(e.state, e.controls.data(), 4, 0.5, 5);
        ASSERT_EQ(k.track.size(), track.size());
        for (std::size_t n = 0; n < track.size(); ++n) EXPECT_EQ(k.track[n], track[n]);
      }
    }
    std::vector<problems::UnicycleState<double>> states;
    for (int g = 0; g < 4; ++g) {
      states.push_back(tagged_state(g, c));
      if (c == 0 || (c + g) % 3 == 0) {  // g re-solves now and then, otherwise holds its plan
        plans[g] = tagged_plan(g, c);
        for (int k = 0; k < 4; ++k) plans[g].controls[2 * k + 1] = 0.01 * (g + 1) - 0.003 * k;
      }
    }
    info.publish(c, states, plans);
  }
}

// The closed loop builds each local FHOCP from the prepared tracks (local_fhocp_data with a
// TrackOf); before, it built it from estimates_for(). Both must give the same problem data, bit
// for bit: the centroid sum over all others in index order and the neighbours' tracks.
TEST(InformationExchange, PreparedTracksBuildTheSameFhocpAsEstimates) {
  const problems::Scenario scenario = line_of_four();
  InformationExchange info(scenario);
  for (int c = 0; c < 5; ++c) {
    info.prepare(c);
    for (int i = 0; i < 4; ++i) {
      const problems::UnicycleState<double> own = tagged_state(i, c);
      const double t = c * 0.5;
      const problems::LocalFhocpData from_estimates =
          problems::local_fhocp_data(scenario, i, t, info.estimates_for(i, c, own));
      const problems::LocalFhocpData from_tracks = problems::local_fhocp_data(
          scenario, i, t, own,
          [&](int j) -> const std::vector<Eigen::Vector2d>& { return info.known(i, j).track; });
      ASSERT_EQ(from_tracks.others_sum.size(), from_estimates.others_sum.size());
      for (std::size_t n = 0; n < from_tracks.others_sum.size(); ++n) {
        EXPECT_EQ(from_tracks.others_sum[n], from_estimates.others_sum[n]) << c << " " << i;
      }
      ASSERT_EQ(from_tracks.neighbor_positions.size(), from_estimates.neighbor_positions.size());
      for (std::size_t k = 0; k < from_tracks.neighbor_positions.size(); ++k) {
        EXPECT_EQ(from_tracks.neighbor_positions[k], from_estimates.neighbor_positions[k]);
      }
      EXPECT_EQ(from_tracks.state.px, own.px);
    }
    std::vector<problems::UnicycleState<double>> states;
    std::vector<Plan> plans;
    for (int g = 0; g < 4; ++g) {
      states.push_back(tagged_state(g, c));
      plans.push_back(tagged_plan(g, c));
      plans.back().controls[1] = 0.02 * (g - 1.5);  // turning, so trig rounding matters
    }
    info.publish(c, states, plans);
  }
}

// A 4000-UAV chain has diameter 3999: relaying over it would need about 10 GiB. Refused up front
// with an InputError naming the agents, not a bad_alloc mid-flight.
TEST(InformationExchange, RefusesTopologiesWhoseRelaysWouldNotFitInMemory) {
  problems::Scenario s = line_of_four();
  const problems::AgentSpec prototype = s.agents.front();
  s.agents.clear();
  const int n = 4000;
  for (int i = 0; i < n; ++i) {
    problems::AgentSpec a = prototype;
    a.id = i + 1;
    a.neighbors.clear();
    if (i > 0) a.neighbors.push_back(i - 1);
    if (i < n - 1) a.neighbors.push_back(i + 1);
    a.offsets.assign(a.neighbors.size(), Eigen::Vector2d::Zero());
    s.agents.push_back(a);
  }
  try {
    InformationExchange info(s);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.path(), "agents");
    EXPECT_NE(std::string(e.what()).find("diameter is 3999 hops"), std::string::npos) << e.what();
  }
}

TEST(InformationExchange, PrepareRefusesInstantsOutOfOrder) {
  InformationExchange info(line_of_four());
  EXPECT_THROW(info.prepare(1), std::logic_error);  // instant 0 not published yet
  info.prepare(0);
  EXPECT_THROW(info.prepare(1), std::logic_error);  // prepared, but instant 0 not published
}

}  // namespace
}  // namespace etdmpc::mpc
