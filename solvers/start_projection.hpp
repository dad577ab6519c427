#pragma once
// An admissible start for a local backend: the warm start clipped into the bounds and, where it
// violates the constraints, moved onto their linearisation. A closed loop's warm start is the
// shifted plan, whose held last control can break a constraint the previous plan met (an
// airspeed row, say); SLSQP and COBYLA started there can stop at once (NLopt's
// ROUNDOFF_LIMITED after one call) where the nearest point of the linearised constraints would
// have been the expert's first move.
//
// Each step solves min ||dx|| subject to c_V(x) + J_V dx = 0 and d(x) + J_d dx = 0 over the
// violated inequality rows V and every equality row (the minimum-norm least-squares step,
// Eigen's complete orthogonal decomposition), then clips x + dx into the bounds; coordinates the
// clip held on a bound take no part in the next step (all are free again after a step that
// clipped nothing). For linear constraints (the FHOCPs'
// airspeed rows (26)) one step is exact unless a bound cuts it; for nonlinear ones it is
// Gauss-Newton on the violated rows. Only constraint values and Jacobians are used: no cost
// evaluation is spent, so budgets are unchanged.
#include <Eigen/Core>

#include "solvers/problem.hpp"

namespace etdmpc::solvers {

struct StartProjection {
  Eigen::VectorXd x;              ///< the start to use: never more violating than the clipped one
  double violation_before = 0.0;  ///< max_violation of the clipped start
  double violation_after = 0.0;   ///< max_violation of x
  int steps = 0;                  ///< linearised steps taken (0: the clipped start was admissible)
  bool moved = false;             ///< x differs from the start clipped into the bounds
};

/// `start` clipped into the bounds, then, while its violation exceeds `tolerance`, up to
/// `max_steps` linearised steps. With `interior` > 0 the point is also kept off every bound and
/// every inequality: clips go into the box shrunk by interior x (upper - lower) on each side, and
/// inequality r is met with the margin c_r <= -interior x sum_j |J_rj| (upper_j - lower_j) (the
/// same fraction of the range its linearisation spans over the box; NLopt's SLSQP cannot move
/// from a start on a bound or an active constraint: see nlopt_solver.hpp). Non-finite values end
/// the steps (the best point so far is kept).
StartProjection project_start(const Problem& problem, const Eigen::VectorXd& start,
                              double tolerance, double interior = 0.0, int max_steps = 20);

}  // namespace etdmpc::solvers
