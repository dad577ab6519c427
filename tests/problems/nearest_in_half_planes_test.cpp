#include "problems/nearest_in_half_planes.hpp"

#include <cmath>
#include <numbers>
#include <random>

#include <Eigen/LU>
#include <gtest/gtest.h>

namespace etdmpc::problems {
namespace {

Eigen::Vector2d unit(double angle) { return {std::cos(angle), std::sin(angle)}; }

TEST(NearestInHalfPlanes, TheOriginWhereItIsInside) {
  const auto d = nearest_in_half_planes({{{0.0, 1.0}, -5.0}, {{1.0, 0.0}, 0.0}});
  ASSERT_TRUE(d);
  EXPECT_EQ(*d, Eigen::Vector2d::Zero());
  EXPECT_TRUE(nearest_in_half_planes({}));
}

TEST(NearestInHalfPlanes, OneBoundIsMetOnItsNormal) {
  // 2 y >= 10: the nearest point is (0, 5), whatever the normal's length.
  const auto d = nearest_in_half_planes({{{0.0, 2.0}, 10.0}});
  ASSERT_TRUE(d);
  EXPECT_NEAR(d->x(), 0.0, 1e-12);
  EXPECT_NEAR(d->y(), 5.0, 1e-12);
}

TEST(NearestInHalfPlanes, TwoBoundsAcrossATurnMeetOnTheBisector) {
  // Two zones whose frames differ by phi each ask for a push of at least H across their own
  // direction: the least displacement lies on the bisector, H / cos(phi / 2) from the origin.
  const double H = 450.0;
  for (const double phi : {0.2, 0.7, 1.2}) {
    const Eigen::Vector2d a = unit(std::numbers::pi / 2.0), b = unit(std::numbers::pi / 2.0 + phi);
    const auto d = nearest_in_half_planes({{a, H}, {b, H}});
    ASSERT_TRUE(d) << phi;
    EXPECT_NEAR(d->norm(), H / std::cos(phi / 2.0), 1e-9) << phi;
    EXPECT_NEAR(std::atan2(d->y(), d->x()), std::numbers::pi / 2.0 + phi / 2.0, 1e-12) << phi;
    // Pushing along either zone's own direction alone misses the other's bound.
    EXPECT_LT(b.dot(H * a), H);
  }
}

TEST(NearestInHalfPlanes, ABoundMetByAnotherIsNotActive) {
  // y >= 5 and x + y >= 1: the first alone decides, (0, 5).
  const auto d = nearest_in_half_planes({{{0.0, 1.0}, 5.0}, {{1.0, 1.0}, 1.0}});
  ASSERT_TRUE(d);
  EXPECT_NEAR(d->x(), 0.0, 1e-12);
  EXPECT_NEAR(d->y(), 5.0, 1e-12);
}

TEST(NearestInHalfPlanes, OppositeBoundsShareNoPoint) {
  EXPECT_FALSE(nearest_in_half_planes({{{0.0, 1.0}, 1.0}, {{0.0, -1.0}, 1.0}}));
  EXPECT_FALSE(nearest_in_half_planes({{{0.0, 0.0}, 1.0}}));  // 0 >= 1
}

TEST(NearestInHalfPlanes, NoFeasiblePointOnAFineGridIsNearer) {
  // Random sets of three to five bounds against a brute-force search on a 2 m grid.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> angle(0.0, 2.0 * std::numbers::pi), offset(-100, 250);
  int feasible = 0;
  for (int trial = 0; trial < 40; ++trial) {
    std::vector<HalfPlane> planes;
    const int count = 3 + trial % 3;
    for (int k = 0; k < count; ++k) planes.push_back({unit(angle(rng)), offset(rng)});
    const auto d = nearest_in_half_planes(planes);
    double best = std::numeric_limits<double>::infinity();
    for (int x = -600; x <= 600; x += 2) {
      for (int y = -600; y <= 600; y += 2) {
        const Eigen::Vector2d p(x, y);
        bool inside = true;
        for (const HalfPlane& h : planes) inside = inside && h.normal.dot(p) >= h.offset;
        if (inside) best = std::min(best, p.norm());
      }
    }
    if (!d) {
      EXPECT_TRUE(std::isinf(best)) << trial;
      continue;
    }
    ++feasible;
    for (const HalfPlane& h : planes) EXPECT_GE(h.normal.dot(*d), h.offset - 1e-6) << trial;
    // No grid point inside is nearer than the exact least norm ...
    EXPECT_LE(d->norm(), best + 1e-9) << trial;
    // ... and the optimality condition holds: d is a non-negative combination of the normals
    // of the bounds it meets with equality (of one, or of two of them).
    std::vector<Eigen::Vector2d> active;
    for (const HalfPlane& h : planes) {
      if (std::abs(h.normal.dot(*d) - h.offset) < 1e-6 * (1.0 + std::abs(h.offset))) {
        active.push_back(h.normal);
      }
    }
    bool certified = d->isZero(0.0);
    for (std::size_t i = 0; i < active.size() && !certified; ++i) {
      const double along = active[i].dot(*d) / active[i].squaredNorm();
      if (along > 0.0 && (*d - along * active[i]).norm() < 1e-6 * (1.0 + d->norm())) {
        certified = true;
      }
      for (std::size_t j = i + 1; j < active.size() && !certified; ++j) {
        Eigen::Matrix2d n;
        n << active[i], active[j];
        if (std::abs(n.determinant()) < 1e-9) continue;
        const Eigen::Vector2d lambda = n.inverse() * *d;
        certified = lambda.minCoeff() >= -1e-9;
      }
    }
    EXPECT_TRUE(certified) << trial;
  }
  EXPECT_GT(feasible, 10);
}

}  // namespace
}  // namespace etdmpc::problems
