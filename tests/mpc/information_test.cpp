#include "mpc/information.hpp"

#include <map>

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
  // 6 directed links, one message each at instants 0..4 (the flight's last instant, 215, would
  // send nothing: it reaches nobody in time).
  EXPECT_EQ(info.messages(), 6 * 5);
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

namespace etdmpc::mpc {
namespace {

// Publishes instant c of a flight whose plans change now and then (and turn, so that any
// reordering of the arithmetic would show in the last bits).
void publish_tagged(InformationExchange& info, int c, std::vector<Plan>& plans,
                    std::span<const char> sending = {}) {
  std::vector<problems::UnicycleState<double>> states;
  for (int g = 0; g < static_cast<int>(plans.size()); ++g) {
    states.push_back(tagged_state(g, c));
    if (c == 0 || (c + g) % 3 == 0) {
      plans[g] = tagged_plan(g, c);
      for (int k = 0; k < 4; ++k) plans[g].controls[2 * k + 1] = 0.01 * (g + 1) - 0.003 * k;
    }
  }
  info.publish(c, states, plans, sending);
}

// The per-receiver exchange, run on an ideal network, must be the ideal exchange: the same
// knowledge, ages, messages and bytes, bit for bit.
TEST(InformationExchange, PerReceiverOnAnIdealNetworkIsTheIdealExchange) {
  const problems::Scenario scenario = line_of_four();
  InformationExchange ideal(scenario), per_receiver(scenario, true);
  ASSERT_FALSE(ideal.per_receiver());
  ASSERT_TRUE(per_receiver.per_receiver());
  std::vector<Plan> plans_a(4), plans_b(4);
  for (int c = 0; c < 9; ++c) {
    ThreadPool pool(2);
    ideal.prepare(c);
    per_receiver.prepare(c, c % 2 == 0 ? &pool : nullptr);
    for (int i = 0; i < 4; ++i) {
      for (int g = 0; g < 4; ++g) {
        if (g == i) continue;
        const KnownAgent &a = ideal.known(i, g), &b = per_receiver.known(i, g);
        EXPECT_EQ(a.estimate.state.px, b.estimate.state.px) << c << " " << i << " " << g;
        EXPECT_EQ(a.estimate.state.theta, b.estimate.state.theta) << c << " " << i << " " << g;
        EXPECT_EQ(a.estimate.state.v, b.estimate.state.v) << c << " " << i << " " << g;
        EXPECT_EQ(a.estimate.controls, b.estimate.controls) << c << " " << i << " " << g;
        EXPECT_EQ(a.track, b.track) << c << " " << i << " " << g;
        EXPECT_EQ(ideal.information_age(i, g), per_receiver.information_age(i, g));
      }
    }
    publish_tagged(ideal, c, plans_a);
    publish_tagged(per_receiver, c, plans_b);
  }
  ideal.prepare(9);
  per_receiver.prepare(9);
  EXPECT_EQ(ideal.counts().sent, 6 * 9);  // instants 0 .. 8
  EXPECT_EQ(per_receiver.counts().sent, ideal.counts().sent);
  EXPECT_EQ(per_receiver.counts().delivered, ideal.counts().sent);
  EXPECT_EQ(per_receiver.counts().bytes, ideal.counts().bytes);
  // Bytes by hand: instant 0 carries one entry per message; instant 1 everyone within 1 hop but
  // the receiver; from instant 3 on everyone but the receiver. Degrees 1, 2, 2, 1.
  const std::int64_t e1 = message_bytes(1, 4);
  const std::int64_t at0 = 6 * e1;
  const std::int64_t at1 = (1 * 1 + 2 * 2 + 2 * 2 + 1 * 1) * e1;  // 0 knows {1}; 1 {0,2} ...
  const std::int64_t at2 = (1 * 2 + 2 * 3 + 2 * 3 + 1 * 2) * e1;  // within 2 hops, less one
  const std::int64_t later = 6 * 3 * e1;                          // 3 entries each
  EXPECT_EQ(ideal.counts().bytes, at0 + at1 + at2 + 6 * later);   // instants 3 .. 8
}

problems::Scenario line_with(const problems::NetworkModel& network) {
  problems::Scenario s = line_of_four();
  s.network = network;
  return s;
}

// A delay of d periods makes a neighbour's information 1 + d periods old and a relayed one
// hops * (1 + d); what is known is that information shifted and held for its true age (19)-(20).
TEST(InformationExchange, ADelayedNetworkKnowsOlderPlansForTheirTrueAge) {
  problems::NetworkModel network;
  network.delay_periods = 2;
  InformationExchange info(line_with(network));
  std::vector<Plan> plans(4);
  const int c = 8;
  std::vector<std::vector<Plan>> published;
  for (int k = 0; k < c; ++k) {
    info.prepare(k);
    publish_tagged(info, k, plans);
    published.push_back(plans);
  }
  info.prepare(c);
  EXPECT_EQ(info.information_age(0, 1), 3);
  EXPECT_EQ(info.information_age(0, 2), 6);
  EXPECT_EQ(info.information_age(0, 3), c);  // 9 periods away: still the t_0 knowledge
  const int source = c - 3;
  const Plan& plan = published[source][1];
  const KnownAgent& k = info.known(0, 1);
  EXPECT_EQ(k.estimate.controls, shift_and_hold(plan, c * 0.5, 0.5));
  auto z = tagged_state(1, source);
  for (int p = 0; p < 3; ++p) {
    z = problems::propagate(z, plan.control_at((source + p) * 0.5, 0.5), 0.5);
  }
  EXPECT_NEAR(k.estimate.state.px, z.px, 1e-9);
  EXPECT_NEAR(k.estimate.state.py, z.py, 1e-9);
  EXPECT_NEAR(k.estimate.state.theta, z.theta, 1e-12);
}

// A known loss pattern: link 1 -> 0 is out over [1.0 s, 2.5 s), instants 2, 3 and 4 at
// delta = 0.5 s. Agent 0 then knows agent 1 as of instant 1 until the message of instant 5
// arrives at instant 6.
TEST(InformationExchange, AKnownOutageLeavesTheLastDeliveredPlan) {
  problems::NetworkModel network;
  network.outages.push_back({1, 0, 1.0, 2.5});
  InformationExchange info(line_with(network));
  std::vector<Plan> plans(4);
  const std::vector<int> expected_age = {0, 1, 1, 2, 3, 4, 1, 1};
  for (int c = 0; c < 8; ++c) {
    info.prepare(c);
    EXPECT_EQ(info.information_age(0, 1), expected_age[c]) << c;
    EXPECT_EQ(info.information_age(1, 0), std::min(c, 1)) << c;  // the other way is up
    publish_tagged(info, c, plans);
  }
  EXPECT_EQ(info.counts().lost, 3);
  EXPECT_EQ(info.counts().sent, 6 * 8);
  EXPECT_EQ(info.counts().delivered, 6 * 7 - 3);  // instant 7's are still on their way
}

// One message per receiver and instant, the stalest sender first: agent 1 hears 0 and 2 in
// turn. Instant 1: both never heard (staleness 2), the lower index, 0, wins; instant 2: 2 is
// never heard (3) against 0 heard from instant 0 (2); instant 3: 0 (3) against 2 (2); ...
TEST(InformationExchange, ABandwidthLimitServesTheStalestSenderFirst) {
  problems::NetworkModel network;
  network.bandwidth = 1;
  InformationExchange info(line_with(network));
  std::vector<Plan> plans(4);
  const std::vector<int> age_of_0 = {0, 1, 2, 1, 2, 1, 2};
  const std::vector<int> age_of_2 = {0, 1, 1, 2, 1, 2, 1};
  for (int c = 0; c < 7; ++c) {
    info.prepare(c);
    EXPECT_EQ(info.information_age(1, 0), age_of_0[c]) << c;
    EXPECT_EQ(info.information_age(1, 2), age_of_2[c]) << c;
    publish_tagged(info, c, plans);
  }
  EXPECT_GT(info.counts().dropped, 0);
  EXPECT_EQ(info.counts().delivered + info.counts().dropped + 6, info.counts().sent);
}

// The line's first two agents, 0 - 1, transmitting on change with the given heartbeat.
problems::Scenario pair_on_change(int heartbeat_periods) {
  problems::Scenario s = line_of_four();
  s.agents.resize(2);
  s.agents[1].neighbors = {0};
  s.agents[1].offsets.resize(1);
  s.network.transmit = problems::Transmit::kOnChange;
  s.network.heartbeat_periods = heartbeat_periods;
  return s;
}

// On-change transmission between two agents whose plans do not change: only the heartbeats
// (instants 0, 3, 6 with heartbeat_periods = 3) go out; a new plan of agent 0 at instant 4 is
// sent at once and restarts its heartbeat (4, 7).
TEST(InformationExchange, OnChangeSendsNewPlansAndHeartbeatsOnly) {
  problems::Scenario s = pair_on_change(3);
  InformationExchange info(s);
  std::vector<Plan> plans = {tagged_plan(0, 0), tagged_plan(1, 0)};
  std::vector<problems::UnicycleState<double>> states = {tagged_state(0, 0), tagged_state(1, 0)};
  for (int c = 0; c < 8; ++c) {
    info.prepare(c);
    // Nothing since instant 0 at 3; the heartbeat of 3 at 4; the new plan, sent at 4, at 5.
    if (c >= 3 && c <= 5) {
      EXPECT_EQ(info.information_age(1, 0), c == 3 ? 3 : 1) << c;
    }
    if (c == 4) plans[0] = tagged_plan(0, 4);
    info.publish(c, states, plans);
  }
  EXPECT_EQ(info.counts().sent, 4 + 3);  // agent 0: 0, 3, 4, 7; agent 1: 0, 3, 6
}

// Relayed news under on-change transmission: agent 0 changes its plan at instant 1 only; the
// others never do (heartbeat 4: they send their own plans at 0, 4, 8; agent 0 at 0, 1, 5, 9).
// Relayed at once, it
// reaches agent 3 (three hops) at instant 4, 3 periods old. Relayed with the relay's own next
// transmission, it waits at agent 1 until 4, reaches 2 at 5, waits until 8 and reaches 3 at 9:
// 8 periods old.
TEST(InformationExchange, OnChangeRelaysNewsAtOnceOrWithTheRelaysOwnPlan) {
  for (const problems::Relay relay : {problems::Relay::kImmediate, problems::Relay::kWithOwn}) {
    problems::Scenario s = line_of_four();
    s.network.transmit = problems::Transmit::kOnChange;
    s.network.heartbeat_periods = 4;
    s.network.relay = relay;
    InformationExchange info(s);
    std::vector<Plan> plans;
    std::vector<problems::UnicycleState<double>> states;
    for (int g = 0; g < 4; ++g) {
      plans.push_back(tagged_plan(g, 0));
      states.push_back(tagged_state(g, 0));
    }
    const bool at_once = relay == problems::Relay::kImmediate;
    for (int c = 0; c < 10; ++c) {
      info.prepare(c);
      // At once: instant 1's plan at 4; 0's heartbeat of 5 at 8. With own: nothing but the t_0
      // knowledge until 9 (ages 4 and 8), then instant 1's plan.
      const std::map<int, int> expected = at_once ? std::map<int, int>{{4, 3}, {8, 3}, {9, 4}}
                                                  : std::map<int, int>{{4, 4}, {8, 8}, {9, 8}};
      if (const auto e = expected.find(c); e != expected.end()) {
        EXPECT_EQ(info.information_age(3, 0), e->second) << c;
      }
      if (c == 1) plans[0] = tagged_plan(0, 1);
      info.publish(c, states, plans);
    }
  }
}

// A change tolerance: two agents flying their plans exactly (states rolled along them), the
// horizon 2 s. Agent 0 flies a = 2 from t_0 (4 m from the zero plan by the horizon's end: sent),
// changes to a = 2 + 1e-4 at instant 4 (2e-4 m: not news at 1 m, news at 0 m) and to a = 4 at
// instant 6 (4 m: news). Agent 1 never changes. No heartbeat within the 10 instants.
TEST(InformationExchange, OnChangeWithAToleranceSendsOnlyPlansThatMoveTheTrack) {
  for (const double tolerance : {0.0, 1.0}) {
    problems::Scenario s = pair_on_change(100);
    s.network.change_tolerance = tolerance;
    InformationExchange info(s);
    const auto constant = [](double a, int c) {
      Plan p{c * 0.5, Eigen::VectorXd::Zero(8)};
      for (int k = 0; k < 4; ++k) p.controls[2 * k] = a;
      return p;
    };
    std::vector<Plan> plans = {constant(2.0, 0), constant(1.0, 0)};
    std::vector<problems::UnicycleState<double>> states = {s.agents[0].initial_state,
                                                           s.agents[1].initial_state};
    for (int c = 0; c < 10; ++c) {
      info.prepare(c);
      if (c == 4) plans[0] = constant(2.0 + 1e-4, 4);
      if (c == 6) plans[0] = constant(4.0, 6);
      info.publish(c, states, plans);
      for (int g = 0; g < 2; ++g) {  // fly the plan exactly as the exchange rolls it
        states[g] = problems::propagate(states[g], plans[g].control_at(c * 0.5, 0.5), 0.5);
      }
    }
    EXPECT_EQ(info.counts().sent, tolerance == 0.0 ? 4 : 3) << tolerance;
  }
}

// A silent agent 1 cuts the line: agent 0 never hears of 1, 2 or 3 again.
TEST(InformationExchange, ASilentAgentSendsAndRelaysNothing) {
  InformationExchange info(line_of_four(), true);
  std::vector<Plan> plans(4);
  const std::vector<char> sending = {1, 0, 1, 1};
  for (int c = 0; c < 6; ++c) {
    info.prepare(c);
    for (int g = 1; g < 4; ++g) EXPECT_EQ(info.information_age(0, g), c) << c << " " << g;
    publish_tagged(info, c, plans, sending);
  }
  EXPECT_EQ(info.counts().sent, (1 + 2 + 1) * 6);
}

// Failure detection with a window of 3 periods, by hand. Link 1 -> 0 is out over [1.0 s, 2.5 s)
// (instants 2, 3, 4 lost): agent 0 last hears agent 1 at instant 2 (its message of instant 1),
// so at instant 5 it has heard nothing from it for 3 periods and declares it lost, as of
// origin 1; the message of instant 5 arrives at 6 and takes it back. While it holds 1 lost, 0's
// repaired neighbour is 2 (the link across 1), and the one message it sends there tells 2 of a
// declaration older than what 2 knows of 1: 2 never holds 1 lost.
TEST(InformationExchange, ANeighbourUnheardForTheWindowIsDeclaredLostAndTakenBack) {
  problems::NetworkModel network;
  network.outages.push_back({1, 0, 1.0, 2.5});
  problems::Scenario s = line_with(network);
  s.fault_detection.enabled = true;
  s.fault_detection.after_periods = 3;
  InformationExchange info(s);
  ASSERT_TRUE(info.detects());
  std::vector<Plan> plans(4);
  const std::vector<char> expected = {0, 0, 0, 0, 0, 1, 0, 0};
  for (int c = 0; c < 8; ++c) {
    info.prepare(c);
    EXPECT_EQ(info.considers_lost(0, 1), expected[c] != 0) << c;
    EXPECT_EQ(info.formation_neighbors(0), expected[c] ? std::vector<int>{2} : std::vector<int>{1})
        << c;
    for (int i = 1; i < 4; ++i) {
      for (int g = 0; g < 4; ++g) EXPECT_FALSE(info.considers_lost(i, g)) << c << i << g;
    }
    publish_tagged(info, c, plans);
  }
  EXPECT_EQ(info.counts().lost, 3);
  EXPECT_EQ(info.counts().sent, 6 * 8 + 1);  // the one message across the gap, at instant 5
}

// Agent 1 goes silent from instant 3 (its last message, of instant 2, arrives at 3). With a
// window of 2 its neighbours 0 and 2 declare it at instant 5, as of origin 2; agent 3 hears of
// it from 2 at instant 6, when what it knows of 1 is no newer (origin 2): it holds 1 lost from
// then. 0 and 2 link across the gap; 2's repaired neighbours are 3 (its own) then 0.
TEST(InformationExchange, ASilentAgentIsDeclaredAndTheDeclarationSpreads) {
  problems::Scenario s = line_of_four();
  s.fault_detection.enabled = true;
  s.fault_detection.after_periods = 2;
  InformationExchange info(s);
  std::vector<Plan> plans(4);
  for (int c = 0; c < 9; ++c) {
    info.prepare(c);
    EXPECT_EQ(info.considers_lost(0, 1), c >= 5) << c;
    EXPECT_EQ(info.considers_lost(2, 1), c >= 5) << c;
    EXPECT_EQ(info.considers_lost(3, 1), c >= 6) << c;
    if (c >= 5) {
      EXPECT_EQ(info.formation_neighbors(0), (std::vector<int>{2})) << c;
      EXPECT_EQ(info.formation_neighbors(2), (std::vector<int>{3, 0})) << c;
    }
    if (c >= 6) {  // 0 hears 2 (and so 3) across the gap: their information is fresh again
      EXPECT_LE(info.information_age(0, 2), 1) << c;
    }
    const std::vector<char> sending = {1, static_cast<char>(c < 3 ? 1 : 0), 1, 1};
    publish_tagged(info, c, plans, sending);
  }
}

}  // namespace
}  // namespace etdmpc::mpc
