// project_start against points worked by hand: the nearest point of a line or a plane, a step a
// bound cuts, the interior margins.
#include "solvers/start_projection.hpp"

#include <gtest/gtest.h>

namespace etdmpc::solvers {
namespace {

using Vector = Eigen::VectorXd;

/// Linear constraints A x <= b (and E x = e) on a box, with exact Jacobians.
class LinearConstraints final : public Problem {
 public:
  LinearConstraints(Vector lower, Vector upper, Eigen::MatrixXd a, Vector b, Eigen::MatrixXd e = {},
                    Vector rhs = {})
      : Problem(std::move(lower), std::move(upper), static_cast<int>(a.rows()),
                static_cast<int>(e.rows())),
        a_(std::move(a)),
        b_(std::move(b)),
        e_(std::move(e)),
        rhs_(std::move(rhs)) {}
  double cost(const ConstVectorRef&) const override { return 0.0; }
  void inequalities(const ConstVectorRef& x, VectorRef c) const override { c = a_ * x - b_; }
  bool has_inequality_jacobian() const override { return true; }
  void inequality_jacobian(const ConstVectorRef&, MatrixRef jacobian) const override {
    jacobian = a_;
  }
  void equalities(const ConstVectorRef& x, VectorRef d) const override { d = e_ * x - rhs_; }

 private:
  Eigen::MatrixXd a_;
  Vector b_;
  Eigen::MatrixXd e_;
  Vector rhs_;
};

Vector vec(std::initializer_list<double> values) {
  Vector v(static_cast<Eigen::Index>(values.size()));
  Eigen::Index i = 0;
  for (double x : values) v[i++] = x;
  return v;
}

Eigen::MatrixXd row(std::initializer_list<double> values) { return vec(values).transpose(); }

TEST(StartProjection, AnAdmissibleStartIsKept) {
  const LinearConstraints problem(vec({-5, -5}), vec({5, 5}), row({1, 1}), vec({1}));
  const StartProjection p = project_start(problem, vec({0.2, 0.3}), 1e-6);
  EXPECT_EQ(p.x, vec({0.2, 0.3}));
  EXPECT_FALSE(p.moved);
  EXPECT_EQ(p.steps, 0);
  EXPECT_EQ(p.violation_before, 0.0);
}

TEST(StartProjection, AViolatedLinearConstraintGivesTheNearestPointOfItsLine) {
  // x + y <= 1 from (2, 2): the nearest point of the line is (0.5, 0.5), in one step.
  const LinearConstraints problem(vec({-5, -5}), vec({5, 5}), row({1, 1}), vec({1}));
  const StartProjection p = project_start(problem, vec({2, 2}), 1e-6);
  EXPECT_NEAR(p.x[0], 0.5, 1e-12);
  EXPECT_NEAR(p.x[1], 0.5, 1e-12);
  EXPECT_EQ(p.steps, 1);
  EXPECT_TRUE(p.moved);
  EXPECT_DOUBLE_EQ(p.violation_before, 3.0);
  EXPECT_LE(p.violation_after, 1e-12);
}

TEST(StartProjection, EqualitiesAreMetToo) {
  // x - y = 0 from (1, 0) (no inequality is violated): the nearest point is (0.5, 0.5).
  const LinearConstraints problem(vec({-5, -5}), vec({5, 5}), row({1, 1}), vec({10}), row({1, -1}),
                                  vec({0}));
  const StartProjection p = project_start(problem, vec({1, 0}), 1e-9);
  EXPECT_NEAR(p.x[0], 0.5, 1e-12);
  EXPECT_NEAR(p.x[1], 0.5, 1e-12);
}

TEST(StartProjection, AStepCutByABoundIsFinishedByTheFreeCoordinates) {
  // x + y >= 3 (-x - y <= -3) on [0, 1] x [0, 5] from (0, 0): the minimum-norm step (1.5, 1.5)
  // leaves x's box, so x is held at 1 and the next step moves y alone to 2.
  const LinearConstraints problem(vec({0, 0}), vec({1, 5}), row({-1, -1}), vec({-3}));
  const StartProjection p = project_start(problem, vec({0, 0}), 1e-9);
  EXPECT_DOUBLE_EQ(p.x[0], 1.0);
  EXPECT_NEAR(p.x[1], 2.0, 1e-12);
  EXPECT_EQ(p.steps, 2);
  EXPECT_LE(p.violation_after, 1e-12);
}

TEST(StartProjection, OutsideTheBoundsIsClippedFirst) {
  const LinearConstraints problem(vec({-1, -1}), vec({1, 1}), row({1, 0}), vec({2}));
  const StartProjection p = project_start(problem, vec({3, -4}), 1e-6);
  EXPECT_EQ(p.x, vec({1, -1}));
  EXPECT_FALSE(p.moved);  // moved counts only what the projection did beyond the clip
}

TEST(StartProjection, InteriorKeepsThePointOffTheBoundsAndTheConstraints) {
  // On [0, 10]^2 with x + y <= 10: the start (10, 0) lies on a bound and on the constraint.
  // interior 1e-3: the box shrinks by 0.01 on each side, and the constraint's margin is
  // 1e-3 x (|1| 10 + |1| 10) = 0.02.
  const LinearConstraints problem(vec({0, 0}), vec({10, 10}), row({1, 1}), vec({10}));
  const StartProjection p = project_start(problem, vec({10, 0}), 1e-9, 1e-3);
  EXPECT_TRUE(p.moved);
  EXPECT_GE(p.x[1], 0.01);
  EXPECT_LE(p.x[0], 10 - 0.01);
  EXPECT_LE(p.x[0] + p.x[1], 10 - 0.02 + 1e-12);
  EXPECT_EQ(p.violation_before, 0.0);
  EXPECT_EQ(p.violation_after, 0.0);
  // Without interior the same start is admissible as it is.
  EXPECT_FALSE(project_start(problem, vec({10, 0}), 1e-9).moved);
}

TEST(StartProjection, ANanConstraintEndsTheStepsWithTheClippedStart) {
  class NanConstraint final : public Problem {
   public:
    NanConstraint() : Problem(Vector::Constant(2, -1.0), Vector::Constant(2, 1.0), 1, 0) {}
    double cost(const ConstVectorRef&) const override { return 0.0; }
    void inequalities(const ConstVectorRef& x, VectorRef c) const override {
      c[0] = x[0] > 0.5 ? std::nan("") : 1.0;  // violated where it is a number
    }
  };
  const NanConstraint problem;
  const StartProjection p = project_start(problem, vec({0.0, 0.0}), 1e-6);
  EXPECT_TRUE(p.x.allFinite());
  EXPECT_LE(p.steps, 20);
}

}  // namespace
}  // namespace etdmpc::solvers
