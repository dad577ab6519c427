// The zone detour (problems/zone_detour.hpp): the lane's profile worked by hand, its curvature
// against the turn radius by finite differences, where targets go, and the local FHOCP built on
// the moved targets (the slot term against a hand-integrated value, the split against the cost,
// the gradient against central differences, the FHOCP file round trip).
#include "problems/zone_detour.hpp"

#include <cmath>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "fhocp_test_support.hpp"
#include "problems/fhocp_builder.hpp"
#include "problems/fhocp_file.hpp"
#include "problems/local_fhocp.hpp"
#include "problems/prediction.hpp"

namespace etdmpc::problems {
namespace {

using Vector = Eigen::VectorXd;

const NoFlyZone kZone{{5000.0, 0.0}, 800.0, 1000.0};
const Eigen::Vector2d kEast{1.0, 0.0};

TEST(ZoneDetour, TheBumpIsTheLaneThenAHalfCosineRampThenNothing) {
  const double w = 1000.0, ramp = 2000.0;
  EXPECT_EQ(detour_bump(0.0, w, ramp), 1.0);
  EXPECT_EQ(detour_bump(-w, w, ramp), 1.0);
  EXPECT_EQ(detour_bump(w, w, ramp), 1.0);
  EXPECT_NEAR(detour_bump(w + ramp / 2, w, ramp), 0.5, 1e-12);  // cos(pi/2) = 0
  EXPECT_NEAR(detour_bump(-(w + ramp / 2), w, ramp), 0.5, 1e-12);
  EXPECT_NEAR(detour_bump(w + ramp - 1e-9, w, ramp), 0.0, 1e-9);
  EXPECT_EQ(detour_bump(w + ramp, w, ramp), 0.0);
  EXPECT_EQ(detour_bump(-5.0 * (w + ramp), w, ramp), 0.0);
}

TEST(ZoneDetour, TheRampBendsNoTighterThanTheTurnRadius) {
  // The ramp's curvature is largest at its ends, where its slope is zero: |y''| there.
  for (const auto& [h, rho] :
       {std::pair{1000.0, 1000.0}, {1200.0, 1666.7}, {50.0, 1000.0}, std::pair{50.0, 80.0}}) {
    const double height = h;  // a structured binding cannot be captured by clang 14's lambdas
    const double ramp = detour_ramp(height, rho);
    const double step = 1e-3 * ramp, w = 300.0;
    const auto y = [&](double s) { return height * detour_bump(s, w, ramp); };
    const double s = w + 2 * step;  // inside the ramp, just after the lane
    const double curvature = std::abs(y(s + step) - 2 * y(s) + y(s - step)) / (step * step);
    EXPECT_NEAR(curvature, 1.0 / rho, 1e-3 / rho);
  }
}

TEST(ZoneDetour, TargetsInsideGoAcrossOnTheirOwnSideTargetsClearStay) {
  const double rho = 1000.0;
  // On the zone's line (within 1 m): always to the left, so the pass never flips.
  EXPECT_TRUE(
      detoured({5000.0, 0.0}, {kZone}, 0, kEast, rho).isApprox(Eigen::Vector2d(5000.0, 1000.0)));
  EXPECT_TRUE(
      detoured({5000.0, -0.5}, {kZone}, 0, kEast, rho).isApprox(Eigen::Vector2d(5000.0, 1000.0)));
  // Right of it: to the right, onto the lane.
  EXPECT_TRUE(detoured({4500.0, -500.0}, {kZone}, 0, kEast, rho)
                  .isApprox(Eigen::Vector2d(4500.0, -1000.0)));
  // On the ramp, halfway: half of the 900 m it has to go, across only. Its line at 100 m is
  // inside the circle for |s| < sqrt(1000^2 - 100^2).
  const double inside = std::sqrt(1000.0 * 1000.0 - 100.0 * 100.0);
  const double ramp_900 = detour_ramp(900.0, rho);
  const double s_half = 5000.0 - inside - ramp_900 / 2;
  const Eigen::Vector2d on_ramp = detoured({s_half, 100.0}, {kZone}, 0, kEast, rho);
  EXPECT_NEAR(on_ramp.x(), s_half, 1e-9);
  EXPECT_NEAR(on_ramp.y(), 100.0 + 450.0, 1e-6);
  // A line that grazes the circle is moved only where it is inside it (and its short ramps).
  const double graze = std::sqrt(1000.0 * 1000.0 - 990.0 * 990.0);
  EXPECT_NEAR(detoured({5000.0 + graze, 990.0}, {kZone}, 0, kEast, rho).y(), 1000.0, 1e-9);
  EXPECT_EQ(detoured({5000.0 + graze + detour_ramp(10.0, rho), 990.0}, {kZone}, 0, kEast, rho).y(),
            990.0);
  const double ramp = detour_ramp(1000.0, rho);
  // Clear: beyond the lane, beyond the ramps.
  EXPECT_EQ(detoured({5000.0, 1200.0}, {kZone}, 0, kEast, rho), Eigen::Vector2d(5000.0, 1200.0));
  EXPECT_EQ(detoured({5000.0, -1001.0}, {kZone}, 0, kEast, rho), Eigen::Vector2d(5000.0, -1001.0));
  EXPECT_EQ(detoured({5000.0 + 1000.0 + ramp, 0.0}, {kZone}, 0, kEast, rho),
            Eigen::Vector2d(5000.0 + 1000.0 + ramp, 0.0));
  // The frame is the path's: heading north, "left" is west.
  const NoFlyZone north_zone{{0.0, 5000.0}, 800.0, 1000.0};
  EXPECT_TRUE(detoured({0.0, 5000.0}, {north_zone}, 0, {0.0, 1.0}, rho)
                  .isApprox(Eigen::Vector2d(-1000.0, 5000.0)));
}

TEST(ZoneDetour, ATargetGoesRoundTheOtherSideWhenAnotherZoneBlocksItsOwn) {
  const double rho = 1000.0;
  // A second zone up-left of the first: the left lane (y = 1000 m for 4000 <= x <= 6000 m)
  // runs through its d_safe circle, the right one does not.
  const NoFlyZone up_left{{4000.0, 1800.0}, 800.0, 1000.0};
  EXPECT_TRUE(detoured({5000.0, 0.0}, {kZone, up_left}, 0, kEast, rho)
                  .isApprox(Eigen::Vector2d(5000.0, -1000.0)));
  EXPECT_TRUE(detoured({5000.0, 300.0}, {kZone, up_left}, 0, kEast, rho)
                  .isApprox(Eigen::Vector2d(5000.0, -1000.0)));
  // Blocked both ways: its own side, as without the others.
  const NoFlyZone down_left{{4000.0, -1800.0}, 800.0, 1000.0};
  EXPECT_TRUE(detoured({5000.0, 0.0}, {kZone, up_left, down_left}, 0, kEast, rho)
                  .isApprox(Eigen::Vector2d(5000.0, 1000.0)));
  // A zone the line crosses anyway does not block the side that moves it: two zones of a
  // generated scenario (wedge, seed 2), a track at y = 354 m that passes below the first
  // (across -707 m: round it on the right, down to the lane at y = 61 m) and on through the
  // second, which its own detour then handles.
  const NoFlyZone first{{8352.5, 1060.7}, 800.0, 1000.0}, second{{10174.1, -353.6}, 800.0, 1000.0};
  EXPECT_NEAR(detoured({8352.5, 353.6}, {first, second}, 0, kEast, rho).y(), 60.7, 1e-6);
  // A far zone changes nothing.
  const NoFlyZone far{{5000.0, 9000.0}, 800.0, 1000.0};
  EXPECT_EQ(detoured({5000.0, 300.0}, {kZone, far}, 0, kEast, rho),
            detoured({5000.0, 300.0}, {kZone}, 0, kEast, rho));
}

TEST(ZoneDetour, NoTargetIsLeftInsideCirclesThatDoNotOverlap) {
  // Two zones diagonally across a path along +x (a generated wedge, seed 2: their circles 221 m
  // apart), targets on tracks every 50 m across, nodes every 15 m along: after the detour none
  // lies inside either circle.
  const std::vector<NoFlyZone> zones{{{8352.5, 1060.7}, 800.0, 1000.0},
                                     {{10174.1, -353.6}, 800.0, 1000.0}};
  ASSERT_GT((zones[0].center - zones[1].center).norm(), 2000.0);
  for (double y = -2000.0; y <= 2500.0; y += 50.0) {
    std::vector<Eigen::Vector2d> reference, targets;
    for (double x = 4000.0; x <= 14000.0; x += 15.0) {
      reference.emplace_back(x, 0.0);
      targets.emplace_back(x, y);
    }
    detour_targets(targets, reference, 0.1, zones, 0.15);
    for (const Eigen::Vector2d& g : targets) {
      for (const NoFlyZone& z : zones) {
        EXPECT_GE((g - z.center).norm(), z.d_safe - 1e-9) << "track y = " << y << ", x = " << g.x();
      }
    }
  }
  EXPECT_TRUE(out_of_circle({8352.5, 1060.7}, zones[0], kEast)
                  .isApprox(Eigen::Vector2d(8352.5, 2060.7)));  // the centre: to the left
  EXPECT_TRUE(out_of_circle({8352.5 + 300.0, 1060.7 - 400.0}, zones[0], kEast)
                  .isApprox(Eigen::Vector2d(8352.5 + 600.0, 1060.7 - 800.0)));
}

TEST(ZoneDetour, NodesTakeThePathsDirectionAndSpeedAndAStandingPathIsLeftAlone) {
  // A reference along +x at 150 m/s, nodes 0.1 s apart: rho = 150 / 0.15 = 1000 m.
  std::vector<Eigen::Vector2d> reference, targets;
  for (int k = 0; k < 5; ++k) {
    reference.emplace_back(4800.0 + 15.0 * k, 0.0);
    targets.emplace_back(4800.0 + 15.0 * k, 300.0);
  }
  std::vector<Eigen::Vector2d> moved = targets;
  detour_targets(moved, reference, 0.1, {kZone}, 0.15);
  for (std::size_t k = 0; k < targets.size(); ++k) {
    EXPECT_TRUE(moved[k].isApprox(detoured(targets[k], {kZone}, 0, kEast, 1000.0))) << k;
    EXPECT_NEAR(moved[k].y(), 1000.0, 1e-9) << k;
  }
  std::vector<Eigen::Vector2d> standing(5, Eigen::Vector2d(5000.0, 0.0));
  std::vector<Eigen::Vector2d> kept = targets;
  detour_targets(kept, standing, 0.1, {kZone}, 0.15);
  EXPECT_EQ(kept, targets);
}

/// Agent 1 of Example 3 at t = 3 s, its zones replaced by one on the agent's slot track, everyone
/// holding random plans.
LocalFhocpData zoned_data(ZoneDetour detour, CentroidTerm term, std::mt19937_64& rng) {
  Scenario s =
      read_scenario_file(std::string(ETDMPC_SOURCE_DIR) + "/data/scenarios/paper-example-3.json");
  s.centroid_term = term;
  s.zone_detour = detour;
  std::vector<AgentEstimate> estimates = initial_estimates(s);
  for (AgentEstimate& e : estimates) {
    e.controls = testing::random_plan(s.timing.intervals(), s.limits, rng);
  }
  // On agent 1's slot track, 1500 m ahead of its slot at t = 3 s: the horizon's targets (600 m
  // of path) lie on the ramp.
  const double heading = s.reference.heading(3.0);
  const Eigen::Vector2d ahead(std::cos(heading), std::sin(heading));
  s.zones = {NoFlyZone{s.reference.position(3.0) + s.slots[1] + 1500.0 * ahead, 800.0, 1000.0}};
  return local_fhocp_data(s, 1, 3.0, estimates, {0.0, 0.0});
}

TEST(ZoneDetour, TheLocalFhocpTracksTheMovedSlotAndStaysConsistent) {
  std::mt19937_64 rng(7);
  const LocalFhocpData d = zoned_data(ZoneDetour::kLateral, CentroidTerm::kSlot, rng);
  const LocalFhocpData plain = zoned_data(ZoneDetour::kNone, CentroidTerm::kSlot, rng);
  const LocalFhocp p(d);
  const Vector x = testing::random_plan(d.intervals, d.limits, rng);
  const double h = d.delta / d.substeps;
  std::vector<Eigen::Vector2d> slot_targets;
  for (int n = 0; n < d.num_nodes(); ++n) slot_targets.push_back(d.reference[n] + d.slot);
  std::vector<Eigen::Vector2d> moved = slot_targets;
  detour_targets(moved, d.reference, h, d.zones, d.limits.omega_max);
  ASSERT_NE(moved, slot_targets);  // the zone is close enough to move them
  const std::vector<Eigen::Vector2d> pos =
      node_positions(d.state, x.data(), d.intervals, d.delta, d.substeps);
  double by_hand = 0.0;
  for (int n = 0; n < d.num_nodes(); ++n) {
    const double w = (n == 0 || n == d.num_nodes() - 1) ? h / 2 : h;
    by_hand += w * d.weights.beta * (pos[n] - moved[n]).squaredNorm();
  }
  EXPECT_NEAR(p.cost_terms(x).centroid, by_hand, 1e-9 * by_hand);
  EXPECT_NEAR(p.cost(x), p.cost_terms(x).total(), 1e-9 * p.cost(x));
  EXPECT_NE(p.cost(x), LocalFhocp(plain).cost(x));
  Vector g(p.dimension());
  EXPECT_EQ(p.cost_and_gradient(x, g), p.cost(x));
  const Vector fd = testing::central_difference_gradient(p, x);
  EXPECT_LE((g - fd).cwiseAbs().maxCoeff() / fd.cwiseAbs().maxCoeff(), 1e-6);
  Eigen::MatrixXd points(p.dimension(), 9);
  for (int k = 0; k < points.cols(); ++k) {
    points.col(k) = testing::random_plan(d.intervals, d.limits, rng);
  }
  Vector batch(points.cols());
  p.cost_batch(points, batch);
  for (int k = 0; k < points.cols(); ++k) EXPECT_EQ(batch[k], p.cost(points.col(k)));
  const LocalFhocpData back = local_fhocp_data_from_json(to_json(d), "problem");
  EXPECT_EQ(back.zone_detour, ZoneDetour::kLateral);
  EXPECT_EQ(LocalFhocp(back).cost(x), p.cost(x));
}

TEST(ZoneDetour, WithoutZonesNearbyTheCostIsUnchangedBitForBit) {
  for (CentroidTerm term : {CentroidTerm::kPaper, CentroidTerm::kSlot, CentroidTerm::kOwnShare}) {
    std::mt19937_64 rng_a(8), rng_b(8);
    LocalFhocpData with = zoned_data(ZoneDetour::kLateral, term, rng_a);
    LocalFhocpData without = zoned_data(ZoneDetour::kNone, term, rng_b);
    for (LocalFhocpData* d : {&with, &without}) d->zones[0].center += Eigen::Vector2d(0.0, 2e4);
    std::mt19937_64 rng(9);
    const Vector x = testing::random_plan(with.intervals, with.limits, rng);
    EXPECT_EQ(LocalFhocp(with).cost(x), LocalFhocp(without).cost(x)) << to_string(term);
  }
}

}  // namespace
}  // namespace etdmpc::problems
