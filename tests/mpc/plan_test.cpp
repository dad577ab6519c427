#include "mpc/plan.hpp"

#include <gtest/gtest.h>

namespace etdmpc::mpc {
namespace {

Plan numbered_plan(double start) {
  // Four intervals whose controls name themselves: (a, omega) = (k+1, -(k+1)).
  Plan p{start, Eigen::VectorXd(8)};
  for (int k = 0; k < 4; ++k) {
    p.controls[2 * k] = k + 1;
    p.controls[2 * k + 1] = -(k + 1);
  }
  return p;
}

TEST(Plan, ShiftAndHold19) {
  const Plan p = numbered_plan(1.0);
  const double delta = 0.5;
  // At its own start the plan is unchanged.
  EXPECT_EQ(shift_and_hold(p, 1.0, delta), p.controls);
  // One period later: u*(s; t_{c-1}) on [t_c, t_{c-1} + Tp), then its last control held.
  Eigen::VectorXd one(8);
  one << 2, -2, 3, -3, 4, -4, 4, -4;
  EXPECT_EQ(shift_and_hold(p, 1.5, delta), one);
  Eigen::VectorXd three(8);
  three << 4, -4, 4, -4, 4, -4, 4, -4;
  EXPECT_EQ(shift_and_hold(p, 2.5, delta), three);
  // Long after the horizon: still the last control.
  EXPECT_EQ(shift_and_hold(p, 11.0, delta), three);
}

TEST(Plan, ControlAtHoldsTheLastInterval) {
  const Plan p = numbered_plan(0.0);
  EXPECT_EQ(p.control_at(0.0, 0.5).a, 1);
  EXPECT_EQ(p.control_at(0.5, 0.5).omega, -2);
  EXPECT_EQ(p.control_at(1.5, 0.5).a, 4);
  EXPECT_EQ(p.control_at(9.0, 0.5).a, 4);
  EXPECT_EQ(p.age_in_intervals(1.5, 0.5), 3);
}

}  // namespace
}  // namespace etdmpc::mpc
