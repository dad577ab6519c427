#pragma once
// A plan: piecewise-constant controls over a horizon of K intervals of length delta, from its
// start time (the instant it was solved). Controls are interleaved [a_0, omega_0, ...], the
// layout of the FHOCP decision vector.
#include <Eigen/Core>

#include "problems/unicycle.hpp"

namespace etdmpc::mpc {

struct Plan {
  double start_time = 0.0;   ///< t_k, when it was computed
  Eigen::VectorXd controls;  ///< 2K values

  int intervals() const { return static_cast<int>(controls.size() / 2); }
  /// Whole intervals elapsed from start_time to t (rounded to the nearest whole number).
  int age_in_intervals(double t, double delta) const;
  /// The control in force at t, holding the last one beyond the horizon (19).
  problems::UnicycleControl<double> control_at(double t, double delta) const;
};

/// (19) shift and hold: the plan's controls over [t, t + K delta): the part of the plan still
/// ahead, then its last control held to fill the horizon. Writes 2K values into `out`.
void shift_and_hold(const Plan& plan, double t, double delta, Eigen::Ref<Eigen::VectorXd> out);
Eigen::VectorXd shift_and_hold(const Plan& plan, double t, double delta);

}  // namespace etdmpc::mpc
