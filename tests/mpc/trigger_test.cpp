#include "mpc/trigger.hpp"

#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "common/input_error.hpp"

namespace etdmpc::mpc {
namespace {

using nlohmann::json;
using Names = std::vector<std::string>;

double below(double x) { return std::nextafter(x, -std::numeric_limits<double>::infinity()); }
double above(double x) { return std::nextafter(x, std::numeric_limits<double>::infinity()); }

/// A context in which none of E1..E6 fires: on formation, centroid on the reference, zero
/// control, no zone nearby, cost decreasing, plan half used. Each test moves one input.
TriggerContext quiet_context() {
  TriggerContext ctx;
  ctx.instant = 10;
  ctx.delta = 0.5;
  ctx.t = 5.0;
  ctx.horizon = 4.0;
  ctx.last_solve_time = 3.0;
  ctx.state = {0.0, 0.0, 0.0, 150.0};
  ctx.planned_control = {0.0, 0.0};
  ctx.limits = {10.0, 0.15, 60.0, 250.0};
  ctx.neighbor_positions = {{-1000.0, 1000.0}};
  ctx.neighbor_offsets = {{1000.0, -1000.0}};  // p_i - p_j exactly as desired
  ctx.estimated_centroid = {5.0, 5.0};
  ctx.reference = {5.0, 5.0};
  ctx.zones = {problems::NoFlyZone{{20000.0, 0.0}, 1000.0, 1200.0}};
  ctx.cost_history = {10, 9, 8, 7, 6, 5, 4, 3, 2, 1};  // J_i at instants 0..9
  ctx.predicted_cost = 0.5;
  return ctx;
}

json event_spec(Names conditions, json thresholds = json::object()) {
  json spec = {{"policy", "event"}, {"conditions", conditions}};
  spec.update(thresholds);
  return spec;
}

/// Whether condition `name` alone, with `thresholds`, fires in ctx.
bool fires(const std::string& name, const TriggerContext& ctx, json thresholds = json::object()) {
  return TriggerPolicy::from_json(event_spec({name}, std::move(thresholds))).decide(ctx).solve;
}

/// The InputError that from_json(spec) throws; fails the test if it throws none.
InputError policy_error(const json& spec, const std::string& path = "trigger") {
  try {
    TriggerPolicy::from_json(spec, path);
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no InputError for " << spec.dump();
  return InputError("", "");
}

#define EXPECT_CONTAINS(text, part)                          \
  EXPECT_NE(std::string(text).find(part), std::string::npos) \
      << "\"" << (text) << "\" does not contain \"" << (part) << "\""

// ---------------------------------------------------------------- E1 (32), read as (29)

TriggerContext near_zone(double x, double theta, double d_safe = 500.0) {
  TriggerContext ctx = quiet_context();
  ctx.zones = {problems::NoFlyZone{{0.0, 0.0}, 300.0, d_safe}};
  ctx.state.px = x;  // on the x axis, west of the centre: the line of sight points along +x
  ctx.state.py = 0.0;
  ctx.state.theta = theta;
  return ctx;
}

TEST(TriggerE1, InsideSafeDistanceHeadingInFires) {
  EXPECT_TRUE(fires("E1", near_zone(-400.0, 0.0)));
  EXPECT_TRUE(fires("E1", near_zone(-400.0, 1.0)));  // |sigma| = 1 rad < pi/2
  EXPECT_FALSE(fires("E1", quiet_context()));
}

TEST(TriggerE1, SafeDistanceIsExclusiveAsIn29) {
  EXPECT_FALSE(fires("E1", near_zone(-500.0, 0.0)));         // d == d_safe
  EXPECT_TRUE(fires("E1", near_zone(above(-500.0), 0.0)));   // d just under d_safe
  EXPECT_FALSE(fires("E1", near_zone(below(-500.0), 0.0)));  // just outside
  EXPECT_FALSE(fires("E1", near_zone(-2000.0, 0.0)));
}

TEST(TriggerE1, HeadingPerpendicularDoesNotFireJustUnderDoes) {
  const double half_pi = std::numbers::pi / 2;
  EXPECT_FALSE(fires("E1", near_zone(-400.0, half_pi)));  // |sigma| == pi/2
  EXPECT_FALSE(fires("E1", near_zone(-400.0, -half_pi)));
  EXPECT_TRUE(fires("E1", near_zone(-400.0, below(half_pi))));
  EXPECT_TRUE(fires("E1", near_zone(-400.0, above(-half_pi))));
}

TEST(TriggerE1, HeadingAwayDoesNotFire) {
  EXPECT_FALSE(fires("E1", near_zone(-400.0, std::numbers::pi)));
  EXPECT_FALSE(fires("E1", near_zone(-100.0, 2.5)));  // deep inside, but flying out
}

TEST(TriggerE1, OneActiveZoneOfTwoSuffices) {
  TriggerContext ctx = near_zone(-400.0, 0.0);
  const problems::NoFlyZone active = ctx.zones[0];
  const problems::NoFlyZone behind{{-1000.0, 0.0}, 300.0, 800.0};  // inside d_safe, behind
  ctx.zones = {behind, active};
  EXPECT_TRUE(fires("E1", ctx));
  ctx.zones = {active, behind};
  EXPECT_TRUE(fires("E1", ctx));
  ctx.zones = {behind};
  EXPECT_FALSE(fires("E1", ctx));
}

TEST(TriggerE1, NoZonesNeverFires) {
  TriggerContext ctx = near_zone(-400.0, 0.0);
  ctx.zones.clear();
  EXPECT_FALSE(fires("E1", ctx));
}

// ---------------------------------------------------------------- E2 (34)

TriggerContext with_control(double a, double omega) {
  TriggerContext ctx = quiet_context();
  ctx.planned_control = {a, omega};
  return ctx;
}

TEST(TriggerE2, AccelerationAtEtaTimesBoundFires) {
  const json eta = {{"eta", 0.8}};
  const double a = 0.8 * 10.0;
  EXPECT_TRUE(fires("E2", with_control(a, 0.0), eta));
  EXPECT_FALSE(fires("E2", with_control(below(a), 0.0), eta));
  EXPECT_TRUE(fires("E2", with_control(-a, 0.0), eta));  // |a|: braking saturates too
  EXPECT_FALSE(fires("E2", with_control(-below(a), 0.0), eta));
}

TEST(TriggerE2, TurnRateAtEtaTimesBoundFires) {
  const json eta = {{"eta", 0.8}};
  const double w = 0.8 * 0.15;
  EXPECT_TRUE(fires("E2", with_control(0.0, w), eta));
  EXPECT_FALSE(fires("E2", with_control(0.0, below(w)), eta));
  EXPECT_TRUE(fires("E2", with_control(0.0, -w), eta));
  EXPECT_FALSE(fires("E2", with_control(0.0, -below(w)), eta));
  // Either component suffices.
  EXPECT_TRUE(fires("E2", with_control(below(0.8 * 10.0), w), eta));
}

TEST(TriggerE2, DefaultEtaOneFiresExactlyOnTheBound) {
  EXPECT_TRUE(fires("E2", with_control(10.0, 0.0)));
  EXPECT_TRUE(fires("E2", with_control(0.0, -0.15)));
  EXPECT_FALSE(fires("E2", with_control(below(10.0), below(0.15))));
}

TEST(TriggerE2, EtaZeroFiresEvenForZeroControl) {
  EXPECT_TRUE(fires("E2", with_control(0.0, 0.0), {{"eta", 0.0}}));
}

// ---------------------------------------------------------------- E3 (36), distance in metres

TriggerContext with_neighbors(Eigen::Vector2d own, std::vector<Eigen::Vector2d> positions,
                              std::vector<Eigen::Vector2d> offsets) {
  TriggerContext ctx = quiet_context();
  ctx.state.px = own.x();
  ctx.state.py = own.y();
  ctx.neighbor_positions = std::move(positions);
  ctx.neighbor_offsets = std::move(offsets);
  return ctx;
}

TEST(TriggerE3, FiresExactlyAtEpsP) {
  const json eps = {{"eps_p", 30.0}};
  // p_i - p_j - p_ij^d = (30, 0): a distance of exactly 30 m (not 900 m^2).
  EXPECT_TRUE(
      fires("E3", with_neighbors({1030.0, -1000.0}, {{0.0, 0.0}}, {{1000.0, -1000.0}}), eps));
  EXPECT_FALSE(fires(
      "E3", with_neighbors({below(1030.0), -1000.0}, {{0.0, 0.0}}, {{1000.0, -1000.0}}), eps));
  EXPECT_FALSE(fires("E3", quiet_context(), eps));
}

TEST(TriggerE3, OneNeighbourSuffices) {
  const json eps = {{"eps_p", 30.0}};
  const std::vector<Eigen::Vector2d> offsets = {{1000.0, -1000.0}, {-1000.0, -1000.0}};
  // Neighbour 0 is on its desired offset; neighbour 1 is 40 m off.
  EXPECT_TRUE(
      fires("E3", with_neighbors({0.0, 0.0}, {{-1000.0, 1000.0}, {1040.0, 1000.0}}, offsets), eps));
  EXPECT_FALSE(
      fires("E3", with_neighbors({0.0, 0.0}, {{-1000.0, 1000.0}, {1000.0, 1000.0}}, offsets), eps));
}

TEST(TriggerE3, OffsetIsOwnMinusNeighbour) {
  const json eps = {{"eps_p", 30.0}};
  const Eigen::Vector2d p_j{0.0, 0.0}, offset{1000.0, -1000.0};
  // p_i = p_j + p_ij^d is the desired place: silent. With the sign read the other way
  // (p_j - p_i - p_ij^d, or p_i - p_j + p_ij^d) the error there would be 2828 m.
  EXPECT_FALSE(fires("E3", with_neighbors(p_j + offset, {p_j}, {offset}), eps));
  EXPECT_TRUE(fires("E3", with_neighbors(p_j - offset, {p_j}, {offset}), eps));
}

// ---------------------------------------------------------------- E4 (38), full centroid

TEST(TriggerE4, FiresExactlyAtEpsO) {
  const json eps = {{"eps_o", 20.0}};
  TriggerContext ctx = quiet_context();
  ctx.reference = {1500.0, -300.0};
  ctx.estimated_centroid = {1500.0, -320.0};
  EXPECT_TRUE(fires("E4", ctx, eps));
  ctx.estimated_centroid = {1500.0, above(-320.0)};
  EXPECT_FALSE(fires("E4", ctx, eps));
  ctx.estimated_centroid = {1480.0, -300.0};
  EXPECT_TRUE(fires("E4", ctx, eps));
  // It reads the centroid the loop estimated, not the agent's own position.
  ctx.estimated_centroid = ctx.reference;
  ctx.state.px = 1e6;
  EXPECT_FALSE(fires("E4", ctx, eps));
}

// ---------------------------------------------------------------- E4-age

TEST(TriggerE4Age, ToleranceWidensWithTheAgeOfTheOldestInformation) {
  const json eps = {{"eps_o", 20.0}, {"eps_o_per_s", 4.0}};
  TriggerContext ctx = quiet_context();
  ctx.reference = {0.0, 0.0};
  ctx.oldest_information_age = 2.5;  // eps_o + 4 m/s * 2.5 s = 30 m
  ctx.estimated_centroid = {0.0, 30.0};
  EXPECT_TRUE(fires("E4-age", ctx, eps));
  ctx.estimated_centroid = {0.0, below(30.0)};
  EXPECT_FALSE(fires("E4-age", ctx, eps));
  EXPECT_TRUE(fires("E4", ctx, {{"eps_o", 20.0}}));  // where plain E4 fires
  // Fresh information: the tolerance is eps_o again.
  ctx.oldest_information_age = 0.0;
  ctx.estimated_centroid = {20.0, 0.0};
  EXPECT_TRUE(fires("E4-age", ctx, eps));
  ctx.estimated_centroid = {below(20.0), 0.0};
  EXPECT_FALSE(fires("E4-age", ctx, eps));
}

TEST(TriggerE4Age, ZeroWideningIsE4) {
  TriggerContext ctx = quiet_context();
  ctx.oldest_information_age = 10.0;
  for (const double offset : {19.0, below(20.0), 20.0, 21.0}) {
    ctx.estimated_centroid = ctx.reference + Eigen::Vector2d(0.0, offset);
    EXPECT_EQ(fires("E4-age", ctx, {{"eps_o", 20.0}, {"eps_o_per_s", 0.0}}),
              fires("E4", ctx, {{"eps_o", 20.0}}))
        << offset;
  }
}

TEST(TriggerE4Age, ParametersAreCheckedAndWrittenOut) {
  EXPECT_EQ(policy_error(event_spec({"E4-age"}, {{"eps_o", 20.0}})).path(), "trigger.eps_o_per_s");
  EXPECT_EQ(policy_error(event_spec({"E4-age"}, {{"eps_o", 20.0}, {"eps_o_per_s", -1.0}})).path(),
            "trigger.eps_o_per_s");
  EXPECT_EQ(policy_error(event_spec({"E4-age"}, {{"eps_o", 0.0}, {"eps_o_per_s", 1.0}})).path(),
            "trigger.eps_o");
  // Shares eps_o with E4 when both are listed.
  const TriggerPolicy both = TriggerPolicy::from_json(
      event_spec({"E4", "E4-age"}, {{"eps_o", 20.0}, {"eps_o_per_s", 1.5}}));
  EXPECT_EQ(both.spec(), json({{"policy", "event"},
                               {"conditions", {"E4", "E4-age"}},
                               {"eps_o", 20.0},
                               {"eps_o_per_s", 1.5}}));
}

// ---------------------------------------------------------------- E3-ahead

/// One neighbour; over 2 periods of 5 nodes each the own track drifts off the neighbour's by
/// drift_per_node metres in x per node (the error at node n is n * drift_per_node), the offset
/// constant and as desired at node 0.
TriggerContext with_tracks(double drift_per_node, int periods = 2) {
  TriggerContext ctx = quiet_context();
  ctx.substeps = 5;
  const int nodes = periods * ctx.substeps + 1;
  const Eigen::Vector2d offset = ctx.neighbor_offsets[0];
  std::vector<Eigen::Vector2d> own, neighbour, offsets;
  for (int n = 0; n < nodes; ++n) {
    const Eigen::Vector2d p_j(-1000.0 + 75.0 * n, 1000.0);
    neighbour.push_back(p_j);
    own.push_back(p_j + offset + Eigen::Vector2d(n * drift_per_node, 0.0));
    offsets.push_back(offset);
  }
  ctx.own_track = own;
  ctx.neighbor_tracks = {neighbour};
  ctx.offsets_ahead = {offsets};
  return ctx;
}

TEST(TriggerE3Ahead, FiresWhenThePredictedErrorReachesEpsPWithinTheLookAhead) {
  // The error grows 3 m per node: 30 m at node 10 (2 periods), 15 m at node 5 (1 period).
  const TriggerContext ctx = with_tracks(3.0);
  EXPECT_TRUE(fires("E3-ahead", ctx, {{"eps_p", 30.0}, {"lookahead_periods", 2}}));
  EXPECT_FALSE(fires("E3-ahead", with_tracks(2.99), {{"eps_p", 30.0}, {"lookahead_periods", 2}}));
  EXPECT_FALSE(fires("E3-ahead", ctx, {{"eps_p", 30.0}, {"lookahead_periods", 1}}));
  EXPECT_TRUE(fires("E3-ahead", ctx, {{"eps_p", 15.0}, {"lookahead_periods", 1}}));
  EXPECT_FALSE(fires("E3", ctx, {{"eps_p", 15.0}}));  // at t_c the formation is exact
  // A look-ahead beyond the tracks is the whole horizon, however far beyond (one rule: any whole
  // number >= 0; the largest one must not overflow the node index).
  EXPECT_TRUE(fires("E3-ahead", ctx, {{"eps_p", 30.0}, {"lookahead_periods", 40}}));
  EXPECT_TRUE(fires("E3-ahead", ctx,
                    {{"eps_p", 30.0},
                     {"lookahead_periods", std::numeric_limits<std::int64_t>::max()}}));
  EXPECT_EQ(lookahead_last_node(std::numeric_limits<std::int64_t>::max(), 10, 81), 80u);
  EXPECT_EQ(lookahead_last_node(3, 10, 81), 30u);
  EXPECT_EQ(lookahead_last_node(8, 10, 81), 80u);
  EXPECT_EQ(lookahead_last_node(0, 10, 81), 0u);
}

TEST(TriggerE3Ahead, ZeroLookAheadIsE3) {
  for (const double dx : {29.0, below(30.0), 30.0, 31.0}) {
    TriggerContext ctx = with_tracks(5.0);
    ctx.own_track[0].x() += dx;
    ctx.neighbor_positions = {ctx.neighbor_tracks[0][0]};
    ctx.state.px = ctx.own_track[0].x();
    ctx.state.py = ctx.own_track[0].y();
    EXPECT_EQ(fires("E3-ahead", ctx, {{"eps_p", 30.0}, {"lookahead_periods", 0}}),
              fires("E3", ctx, {{"eps_p", 30.0}}))
        << dx;
  }
}

TEST(TriggerE3Ahead, ReadsTheOffsetAtEachNode) {
  // The offset turns: with the own track keeping the node-0 offset, the error at node n is the
  // difference of the two offsets.
  TriggerContext ctx = with_tracks(0.0);
  for (std::size_t n = 0; n < ctx.offsets_ahead[0].size(); ++n) {
    ctx.offsets_ahead[0][n] += Eigen::Vector2d(0.0, 4.0 * static_cast<double>(n));  // 40 m at 10
  }
  EXPECT_TRUE(fires("E3-ahead", ctx, {{"eps_p", 40.0}, {"lookahead_periods", 2}}));
  EXPECT_FALSE(fires("E3-ahead", ctx, {{"eps_p", 40.0}, {"lookahead_periods", 1}}));
}

TEST(TriggerE3Ahead, ParametersAreCheckedAndWrittenOut) {
  EXPECT_EQ(policy_error(event_spec({"E3-ahead"}, {{"eps_p", 30.0}})).path(),
            "trigger.lookahead_periods");
  EXPECT_EQ(
      policy_error(event_spec({"E3-ahead"}, {{"eps_p", 30.0}, {"lookahead_periods", -1}})).path(),
      "trigger.lookahead_periods");
  EXPECT_EQ(
      policy_error(event_spec({"E3-ahead"}, {{"eps_p", 30.0}, {"lookahead_periods", 1.5}})).path(),
      "trigger.lookahead_periods");
  const TriggerPolicy p = TriggerPolicy::from_json(
      event_spec({"E3-ahead", "E4"}, {{"eps_p", 30.0}, {"lookahead_periods", 2}, {"eps_o", 20}}));
  EXPECT_EQ(p.spec().at("lookahead_periods"), 2);
  // Only a policy with it asks the loop for the horizon fields.
  EXPECT_TRUE(p.reads_horizon());
  EXPECT_FALSE(TriggerPolicy::from_json(event_spec({"E3", "E4"}, {{"eps_p", 30.0}, {"eps_o", 20}}))
                   .reads_horizon());
  EXPECT_FALSE(TriggerPolicy::from_json({{"policy", "always"}}).reads_horizon());
}

// ---------------------------------------------------------------- E4-ahead

/// Over 2 periods of 5 nodes each the predicted centre drifts off the reference by
/// drift_per_node metres in y per node (the error at node n is n * drift_per_node).
TriggerContext with_centre_tracks(double drift_per_node, int periods = 2) {
  TriggerContext ctx = quiet_context();
  ctx.substeps = 5;
  const int nodes = periods * ctx.substeps + 1;
  for (int n = 0; n < nodes; ++n) {
    const Eigen::Vector2d reference(5.0 + 75.0 * n, 5.0);
    ctx.reference_ahead.push_back(reference);
    ctx.centroid_ahead.push_back(reference + Eigen::Vector2d(0.0, n * drift_per_node));
  }
  return ctx;
}

TEST(TriggerE4Ahead, FiresWhenThePredictedCentreErrorReachesEpsOWithinTheLookAhead) {
  // 2 m per node: 20 m at node 10 (2 periods), 10 m at node 5 (1 period).
  const TriggerContext ctx = with_centre_tracks(2.0);
  EXPECT_TRUE(fires("E4-ahead", ctx, {{"eps_o", 20.0}, {"lookahead_periods", 2}}));
  EXPECT_FALSE(fires("E4-ahead", with_centre_tracks(below(2.0)),
                     {{"eps_o", 20.0}, {"lookahead_periods", 2}}));
  EXPECT_FALSE(fires("E4-ahead", ctx, {{"eps_o", 20.0}, {"lookahead_periods", 1}}));
  EXPECT_TRUE(fires("E4-ahead", ctx, {{"eps_o", 10.0}, {"lookahead_periods", 1}}));
  EXPECT_FALSE(fires("E4", ctx, {{"eps_o", 10.0}}));  // at t_c the centre is on the reference
  EXPECT_TRUE(fires("E4-ahead", ctx, {{"eps_o", 20.0}, {"lookahead_periods", 40}}));
}

TEST(TriggerE4Ahead, ZeroLookAheadIsE4) {
  for (const double dy : {19.0, below(20.0), 20.0, 21.0}) {
    TriggerContext ctx = with_centre_tracks(3.0);
    ctx.centroid_ahead[0].y() += dy;
    ctx.estimated_centroid = ctx.centroid_ahead[0];
    ctx.reference = ctx.reference_ahead[0];
    EXPECT_EQ(fires("E4-ahead", ctx, {{"eps_o", 20.0}, {"lookahead_periods", 0}}),
              fires("E4", ctx, {{"eps_o", 20.0}}))
        << dy;
  }
}

TEST(TriggerE4Ahead, ParametersAreCheckedAndOnlyItAsksForTheCentresHorizon) {
  EXPECT_EQ(policy_error(event_spec({"E4-ahead"}, {{"eps_o", 20.0}})).path(),
            "trigger.lookahead_periods");
  EXPECT_EQ(policy_error(event_spec({"E4-ahead"}, {{"lookahead_periods", 2}})).path(),
            "trigger.eps_o");
  EXPECT_EQ(policy_error(event_spec({"E4-ahead"}, {{"eps_o", 20.0}, {"lookahead_periods", -1}}))
                .path(),
            "trigger.lookahead_periods");
  // One rule, any whole number >= 0: past the horizon is the whole horizon (no cap at 10000).
  EXPECT_EQ(TriggerPolicy::from_json(
                event_spec({"E4-ahead"}, {{"eps_o", 20.0}, {"lookahead_periods", 10001}}))
                .spec()
                .at("lookahead_periods"),
            10001);
  const TriggerPolicy p = TriggerPolicy::from_json(
      event_spec({"E3", "E4-ahead"}, {{"eps_p", 30.0}, {"eps_o", 20.0}, {"lookahead_periods", 3}}));
  EXPECT_EQ(p.spec().at("lookahead_periods"), 3);
  EXPECT_TRUE(p.reads_horizon());
  EXPECT_TRUE(p.reads_centroid_horizon());
  const TriggerPolicy e3_ahead = TriggerPolicy::from_json(
      event_spec({"E3-ahead"}, {{"eps_p", 30.0}, {"lookahead_periods", 3}}));
  EXPECT_TRUE(e3_ahead.reads_horizon());
  EXPECT_FALSE(e3_ahead.reads_centroid_horizon());
  // Without the centre's horizon it cannot decide, and says so rather than guess.
  EXPECT_THROW(fires("E4-ahead", quiet_context(), {{"eps_o", 20.0}, {"lookahead_periods", 1}}),
               std::logic_error);
}

// ---------------------------------------------------------------- E5 (40)

TriggerContext with_costs(int instant, std::vector<double> history, double predicted) {
  TriggerContext ctx = quiet_context();
  ctx.instant = instant;
  ctx.t = instant * ctx.delta;
  ctx.last_solve_time = ctx.t;  // keep E6 quiet
  ctx.cost_history = std::move(history);
  ctx.predicted_cost = predicted;
  return ctx;
}

TEST(TriggerE5, FiresWhenCostDidNotDecreaseOverOnePeriod) {
  const std::vector<double> h = {5.0, 4.0, 3.0, 2.0};
  EXPECT_TRUE(fires("E5", with_costs(4, h, 2.0)));  // == J(t_c - delta)
  EXPECT_FALSE(fires("E5", with_costs(4, h, below(2.0))));
  EXPECT_TRUE(fires("E5", with_costs(4, h, 7.0)));
}

TEST(TriggerE5, DeltaKThreeComparesWithThreePeriodsAgo) {
  const json dk = {{"delta_k", 3}};
  const std::vector<double> h = {5.0, 4.0, 3.0, 2.0};  // J at instants 0..3; c = 4 reads h[1]
  EXPECT_TRUE(fires("E5", with_costs(4, h, 4.0), dk));
  EXPECT_FALSE(fires("E5", with_costs(4, h, below(4.0)), dk));
  EXPECT_FALSE(fires("E5", with_costs(4, h, 3.5), dk));  // above h[2], h[3] but below h[1]
  EXPECT_TRUE(fires("E5", with_costs(3, {5.0, 4.0, 3.0}, 5.0), dk));  // c == delta_k: h[0]
}

TEST(TriggerE5, SilentWithoutHistoryThatOld) {
  EXPECT_FALSE(fires("E5", with_costs(2, {5.0, 4.0}, 1e9), {{"delta_k", 3}}));
  EXPECT_FALSE(fires("E5", with_costs(0, {}, 1e9)));
}

TEST(TriggerE5, ShortHistoryIsAProgrammingError) {
  // The loop must record one cost per earlier instant; a gap is a bug, not "no event".
  EXPECT_THROW(fires("E5", with_costs(4, {5.0, 4.0}, 1.0)), std::logic_error);
}

// ---------------------------------------------------------------- E6 (41)-(42)

TEST(TriggerE6, FiresWhenThePlanIsUsedUp) {
  TriggerContext ctx = quiet_context();  // t = 5, delta = 0.5, Tp = 4
  ctx.last_solve_time = 1.0;             // t_c == t_k + Tp
  EXPECT_TRUE(fires("E6", ctx));
  ctx.last_solve_time = 1.5;  // one delta earlier
  EXPECT_FALSE(fires("E6", ctx));
  ctx.last_solve_time = 0.0;  // overdue (only if nothing solved at t_k + Tp)
  EXPECT_TRUE(fires("E6", ctx));
}

TEST(TriggerE6, ToleratesRoundingOfMultiplesOfDelta) {
  // delta = 0.1 and Tp = 0.8 are not exact in binary; t = c * delta as the loop computes it.
  TriggerContext ctx = quiet_context();
  ctx.delta = 0.1;
  ctx.horizon = 8 * 0.1;
  for (int k = 0; k < 200; ++k) {
    ctx.last_solve_time = k * ctx.delta;
    ctx.t = (k + 8) * ctx.delta;
    EXPECT_TRUE(fires("E6", ctx)) << "k = " << k;
    ctx.t = (k + 7) * ctx.delta;
    EXPECT_FALSE(fires("E6", ctx)) << "k = " << k;
  }
}

// ---------------------------------------------------------------- independence

TEST(TriggerConditions, EachFiresAloneWhenOnlyItsInputMoves) {
  const TriggerPolicy all = TriggerPolicy::from_json(event_spec(
      {"E1", "E2", "E3", "E4", "E5", "E6"}, {{"eta", 0.9}, {"eps_p", 30}, {"eps_o", 20}}));
  EXPECT_FALSE(all.decide(quiet_context()).solve);

  std::vector<std::pair<std::string, TriggerContext>> cases;
  TriggerContext c = quiet_context();
  c.zones = {problems::NoFlyZone{{600.0, 0.0}, 300.0, 1200.0}};  // ahead, within d_safe
  cases.emplace_back("E1", c);
  c = quiet_context();
  c.planned_control.a = 9.0;
  cases.emplace_back("E2", c);
  c = quiet_context();
  c.neighbor_positions[0].x() += 30.0;
  cases.emplace_back("E3", c);
  c = quiet_context();
  c.estimated_centroid.y() += 20.0;
  cases.emplace_back("E4", c);
  c = quiet_context();
  c.predicted_cost = c.cost_history.back();
  cases.emplace_back("E5", c);
  c = quiet_context();
  c.last_solve_time = c.t - c.horizon;
  cases.emplace_back("E6", c);

  for (const auto& [name, ctx] : cases) {
    const TriggerDecision d = all.decide(ctx);
    EXPECT_TRUE(d.solve) << name;
    EXPECT_EQ(d.first, name);
    EXPECT_EQ(d.fired, Names{name});
  }
}

// ---------------------------------------------------------------- policy

TEST(TriggerPolicy, FirstIsFirstInListOrderAndFiredListsAll) {
  TriggerContext ctx = quiet_context();
  ctx.planned_control.a = 10.0;               // E2
  ctx.last_solve_time = ctx.t - ctx.horizon;  // E6
  const json eps = {{"eps_o", 20}};

  const TriggerDecision d1 =
      TriggerPolicy::from_json(event_spec({"E6", "E4", "E2"}, eps)).decide(ctx);
  EXPECT_TRUE(d1.solve);
  EXPECT_EQ(d1.first, "E6");
  EXPECT_EQ(d1.fired, (Names{"E6", "E2"}));

  const TriggerDecision d2 =
      TriggerPolicy::from_json(event_spec({"E2", "E4", "E6"}, eps)).decide(ctx);
  EXPECT_EQ(d2.first, "E2");
  EXPECT_EQ(d2.fired, (Names{"E2", "E6"}));

  const TriggerDecision quiet =
      TriggerPolicy::from_json(event_spec({"E2", "E4", "E6"}, eps)).decide(quiet_context());
  EXPECT_FALSE(quiet.solve);
  EXPECT_TRUE(quiet.first.empty());
  EXPECT_TRUE(quiet.fired.empty());
}

TEST(TriggerPolicy, AlwaysSolvesEveryInstant) {
  const TriggerPolicy p = TriggerPolicy::from_json({{"policy", "always"}});
  EXPECT_TRUE(p.always());
  const TriggerDecision d = p.decide(quiet_context());
  EXPECT_TRUE(d.solve);
  EXPECT_EQ(d.first, "always");
  EXPECT_EQ(d.fired, Names{"always"});
  EXPECT_EQ(p.condition_names(), Names{"always"});
  EXPECT_EQ(p.spec(), json({{"policy", "always"}}));

  const TriggerPolicy e = TriggerPolicy::from_json(event_spec({"E6"}));
  EXPECT_FALSE(e.always());
  EXPECT_EQ(e.condition_names(), Names{"E6"});
}

TEST(TriggerPolicyJson, UnknownConditionSuggestsNearest) {
  const InputError e = policy_error(event_spec({"E3", "e4"}, {{"eps_p", 30}}));
  EXPECT_EQ(e.path(), "trigger.conditions[1]");
  EXPECT_CONTAINS(e.reason(), "unknown condition \"e4\"");
  EXPECT_CONTAINS(e.reason(), "did you mean \"E4\"?");
  EXPECT_CONTAINS(e.reason(), "E1, E2, E3, E4, E5, E6");
}

TEST(TriggerPolicyJson, DuplicateConditionRejected) {
  const InputError e = policy_error(event_spec({"E6", "E2", "E6"}));
  EXPECT_EQ(e.path(), "trigger.conditions[2]");
  EXPECT_CONTAINS(e.reason(), "listed twice");
  EXPECT_CONTAINS(e.reason(), "trigger.conditions[0]");
}

TEST(TriggerPolicyJson, RequiredThresholdMissing) {
  const InputError e3 = policy_error(event_spec({"E3", "E6"}));
  EXPECT_EQ(e3.path(), "trigger.eps_p");
  EXPECT_CONTAINS(e3.reason(), "missing required field");
  EXPECT_CONTAINS(e3.reason(), "E3");
  // E4 is built before E3 reads eps_p: still reported as eps_o missing, not eps_p unknown.
  const InputError e4 = policy_error(event_spec({"E4", "E3"}, {{"eps_p", 30}}));
  EXPECT_EQ(e4.path(), "trigger.eps_o");
  EXPECT_CONTAINS(e4.reason(), "missing required field");
}

TEST(TriggerPolicyJson, MisspeltThresholdGetsSuggestion) {
  const InputError missing = policy_error(event_spec({"E4"}, {{"eps_oo", 20}}));
  EXPECT_EQ(missing.path(), "trigger.eps_oo");
  EXPECT_CONTAINS(missing.reason(), "did you mean \"eps_o\"?");
  const InputError extra = policy_error(event_spec({"E4"}, {{"eps_o", 20}, {"eps_oo", 20}}));
  EXPECT_EQ(extra.path(), "trigger.eps_oo");
  EXPECT_CONTAINS(extra.reason(), "did you mean \"eps_o\"?");
  const InputError optional = policy_error(event_spec({"E2"}, {{"etaa", 0.9}}));
  EXPECT_EQ(optional.path(), "trigger.etaa");
  EXPECT_CONTAINS(optional.reason(), "did you mean \"eta\"?");
}

TEST(TriggerPolicyJson, ParameterOfUnlistedConditionRejected) {
  const InputError e = policy_error(event_spec({"E2", "E5", "E6"}, {{"eps_p", 30}}));
  EXPECT_EQ(e.path(), "trigger.eps_p");
  EXPECT_EQ(e.reason().rfind("unknown field", 0), 0u) << e.reason();
  EXPECT_CONTAINS(e.reason(), "E2, E5, E6");
  const InputError a = policy_error({{"policy", "always"}, {"conditions", {"E6"}}});
  EXPECT_EQ(a.path(), "trigger.conditions");
  EXPECT_CONTAINS(a.reason(), "unknown field");
}

TEST(TriggerPolicyJson, ThresholdRanges) {
  const InputError eta = policy_error(event_spec({"E2"}, {{"eta", 1.5}}));
  EXPECT_EQ(std::string(eta.what()).rfind("trigger.eta: 1.5 is outside [0, 1]", 0), 0u)
      << eta.what();
  EXPECT_EQ(policy_error(event_spec({"E2"}, {{"eta", -0.1}})).path(), "trigger.eta");
  EXPECT_EQ(policy_error(event_spec({"E2"}, {{"eta", "high"}})).path(), "trigger.eta");
  for (const double bad : {0.0, -5.0}) {
    const InputError e = policy_error(event_spec({"E3"}, {{"eps_p", bad}}));
    EXPECT_EQ(e.path(), "trigger.eps_p");
    EXPECT_CONTAINS(e.reason(), "not positive");
    EXPECT_EQ(policy_error(event_spec({"E4"}, {{"eps_o", bad}})).path(), "trigger.eps_o");
  }
  EXPECT_EQ(policy_error(event_spec({"E3"}, {{"eps_p", "30"}})).path(), "trigger.eps_p");
  const InputError dk = policy_error(event_spec({"E5"}, {{"delta_k", 0}}));
  EXPECT_EQ(dk.path(), "trigger.delta_k");
  EXPECT_CONTAINS(dk.reason(), ">= 1");
  EXPECT_EQ(policy_error(event_spec({"E5"}, {{"delta_k", 1.5}})).path(), "trigger.delta_k");
  // Boundary values are accepted.
  EXPECT_NO_THROW(TriggerPolicy::from_json(event_spec({"E2"}, {{"eta", 0.0}})));
  EXPECT_NO_THROW(TriggerPolicy::from_json(event_spec({"E2"}, {{"eta", 1.0}})));
  EXPECT_NO_THROW(TriggerPolicy::from_json(event_spec({"E3"}, {{"eps_p", 1e-9}})));
}

TEST(TriggerPolicyJson, PolicyField) {
  const InputError unknown = policy_error({{"policy", "evnt"}, {"conditions", {"E6"}}});
  EXPECT_EQ(unknown.path(), "trigger.policy");
  EXPECT_CONTAINS(unknown.reason(), "did you mean \"event\"?");
  EXPECT_EQ(policy_error({{"conditions", {"E6"}}}).path(), "trigger.policy");
  EXPECT_EQ(policy_error({{"policy", 1}}).path(), "trigger.policy");
  EXPECT_EQ(policy_error(json::array()).path(), "trigger");
}

TEST(TriggerPolicyJson, ConditionsMustBeANonEmptyArrayOfNames) {
  const InputError not_array = policy_error({{"policy", "event"}, {"conditions", "E3"}});
  EXPECT_EQ(not_array.path(), "trigger.conditions");
  EXPECT_CONTAINS(not_array.reason(), "expected an array");
  const InputError empty = policy_error({{"policy", "event"}, {"conditions", json::array()}});
  EXPECT_EQ(empty.path(), "trigger.conditions");
  EXPECT_CONTAINS(empty.reason(), "empty");
  EXPECT_EQ(policy_error({{"policy", "event"}, {"conditions", {"E6", 3}}}).path(),
            "trigger.conditions[1]");
  EXPECT_EQ(policy_error({{"policy", "event"}}).path(), "trigger.conditions");
}

TEST(TriggerPolicyJson, PathArgumentPrefixesEveryError) {
  const std::string at = "variants[0].set.trigger";
  EXPECT_EQ(policy_error(event_spec({"E3"}), at).path(), at + ".eps_p");
  EXPECT_EQ(policy_error(event_spec({"E6", "E7"}), at).path(), at + ".conditions[1]");
  EXPECT_EQ(policy_error(event_spec({"E2"}, {{"eta", 2}}), at).path(), at + ".eta");
  EXPECT_EQ(policy_error(event_spec({"E6"}, {{"eta", 1}}), at).path(), at + ".eta");
}

TEST(TriggerPolicySpec, DefaultsAreWrittenOut) {
  const TriggerPolicy p = TriggerPolicy::from_json(event_spec({"E2", "E5", "E6"}));
  const json expected = {
      {"policy", "event"}, {"conditions", {"E2", "E5", "E6"}}, {"eta", 1.0}, {"delta_k", 1}};
  EXPECT_EQ(p.spec(), expected);
}

TEST(TriggerPolicySpec, RoundTrip) {
  const TriggerPolicy p = TriggerPolicy::from_json(
      event_spec({"E6", "E1", "E2", "E3", "E4", "E5"},
                 {{"eta", 0.85}, {"eps_p", 30.5}, {"eps_o", 20}, {"delta_k", 3}}));
  const TriggerPolicy q = TriggerPolicy::from_json(p.spec());
  EXPECT_EQ(q.condition_names(), (Names{"E6", "E1", "E2", "E3", "E4", "E5"}));
  EXPECT_EQ(q.condition_names(), p.condition_names());
  EXPECT_EQ(q.spec(), p.spec());
  EXPECT_EQ(q.spec()["eta"], 0.85);
  EXPECT_EQ(q.spec()["eps_p"], 30.5);
  EXPECT_EQ(q.spec()["eps_o"], 20.0);
  EXPECT_EQ(q.spec()["delta_k"], 3);
  const TriggerPolicy a =
      TriggerPolicy::from_json(TriggerPolicy::from_json({{"policy", "always"}}).spec());
  EXPECT_TRUE(a.always());
}

// ---------------------------------------------------------------- registry

TEST(TriggerRegistry, KnowsThePapersSixConditionsInOrderThenOurs) {
  EXPECT_EQ(trigger_condition_names(), (Names{"E1", "E2", "E3", "E4", "E5", "E6", "E4-age",
                                              "E3-ahead", "E4-ahead", "E3-dyn", "E4-dyn", "ST"}));
  const json fields = {{"eps_p", 30}, {"eps_o", 20}, {"eps_o_per_s", 1}, {"lookahead_periods", 2},
                       {"lambda", 1}, {"theta", 1}};
  for (const std::string& name : trigger_condition_names()) {
    JsonObjectReader reader(fields, "trigger");
    EXPECT_EQ(make_trigger_condition(name, reader, "trigger.conditions[0]")->name(), name);
  }
  JsonObjectReader reader(fields, "trigger");
  EXPECT_THROW(make_trigger_condition("E7", reader, "x"), InputError);
}

}  // namespace
}  // namespace etdmpc::mpc
