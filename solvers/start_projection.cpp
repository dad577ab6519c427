#include "solvers/start_projection.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/QR>

#include "solvers/derivatives.hpp"

namespace etdmpc::solvers {
namespace {

/// The problem's constraints at x, and how far x is from meeting them with the margins:
/// max(0, max_r c_r(x) + margin_r, max_r |d_r(x)|) (NaN when a value is NaN).
double shortfall(const Problem& problem, const Eigen::VectorXd& x, const Eigen::VectorXd& margins,
                 Eigen::VectorXd& c, Eigen::VectorXd& d) {
  problem.inequalities(x, c);
  problem.equalities(x, d);
  double worst = 0.0;
  for (Eigen::Index r = 0; r < c.size(); ++r) {
    const double s = c[r] + margins[r];
    if (std::isnan(s)) return s;
    worst = std::max(worst, s);
  }
  for (Eigen::Index r = 0; r < d.size(); ++r) {
    if (std::isnan(d[r])) return d[r];
    worst = std::max(worst, std::abs(d[r]));
  }
  return worst;
}

}  // namespace

StartProjection project_start(const Problem& problem, const Eigen::VectorXd& start,
                              double tolerance, double interior, int max_steps) {
  const Eigen::Index n = problem.dimension();
  const Eigen::Index p = problem.num_inequalities();
  const Eigen::Index q = problem.num_equalities();
  // The box every point is clipped into: the bounds, or the bounds shrunk by `interior`.
  const Eigen::VectorXd range = problem.upper() - problem.lower();
  const Eigen::VectorXd lower = problem.lower() + interior * range;
  const Eigen::VectorXd upper = problem.upper() - interior * range;
  StartProjection out;
  const Eigen::VectorXd clipped = start.cwiseMax(problem.lower()).cwiseMin(problem.upper());
  out.x = clipped.cwiseMax(lower).cwiseMin(upper);
  out.violation_before = problem.max_violation(clipped);
  out.violation_after = problem.max_violation(out.x);
  out.moved = out.x != clipped;
  if (p + q == 0) return out;

  Eigen::VectorXd x = out.x, c(p), d(q), scratch_c(p), scratch_d(q);
  Eigen::MatrixXd jacobian_c(p, n), jacobian_d(q, n);
  // Each inequality's margin: `interior` of the range its linearisation spans over the box, so
  // that with interior > 0 no constraint is left active either (c_r <= -margin_r).
  Eigen::VectorXd margins = Eigen::VectorXd::Zero(p);
  if (interior > 0.0 && p > 0) {
    problem.inequalities(x, c);
    inequality_jacobian(problem, x, c, jacobian_c, scratch_c);
    margins = interior * (jacobian_c.cwiseAbs() * range);
    if (!margins.allFinite()) margins.setZero();
  }
  double best = shortfall(problem, x, margins, c, d);
  if (!(best > tolerance)) return out;

  std::vector<bool> held(static_cast<std::size_t>(n), false);  // clipped onto a bound last step
  for (int step = 1; step <= max_steps; ++step) {
    if (p > 0) inequality_jacobian(problem, x, c, jacobian_c, scratch_c);
    if (q > 0) equality_jacobian(problem, x, d, jacobian_d, scratch_d);
    std::vector<Eigen::Index> rows;  // the inequalities short of their margin, then every equality
    for (Eigen::Index r = 0; r < p; ++r) {
      if (c[r] + margins[r] > 0.0) rows.push_back(r);
    }
    std::vector<Eigen::Index> columns;
    for (Eigen::Index j = 0; j < n; ++j) {
      if (!held[static_cast<std::size_t>(j)]) columns.push_back(j);
    }
    const auto violated = static_cast<Eigen::Index>(rows.size());
    const Eigen::Index m = violated + q;
    if (m == 0 || columns.empty()) break;
    Eigen::MatrixXd a(m, static_cast<Eigen::Index>(columns.size()));
    Eigen::VectorXd residual(m);
    for (Eigen::Index k = 0; k < m; ++k) {
      const bool inequality = k < violated;
      const Eigen::Index r = inequality ? rows[static_cast<std::size_t>(k)] : k - violated;
      residual[k] = inequality ? c[r] + margins[r] : d[r];
      for (std::size_t j = 0; j < columns.size(); ++j) {
        a(k, static_cast<Eigen::Index>(j)) =
            inequality ? jacobian_c(r, columns[j]) : jacobian_d(r, columns[j]);
      }
    }
    if (!a.allFinite() || !residual.allFinite()) break;
    const Eigen::VectorXd dx = a.completeOrthogonalDecomposition().solve(-residual);
    if (!dx.allFinite()) break;
    bool cut = false;
    for (std::size_t j = 0; j < columns.size(); ++j) {
      const Eigen::Index i = columns[j];
      const double moved = x[i] + dx[static_cast<Eigen::Index>(j)];
      x[i] = std::min(std::max(moved, lower[i]), upper[i]);
      held[static_cast<std::size_t>(i)] = x[i] != moved;
      cut = cut || x[i] != moved;
    }
    if (!cut) held.assign(held.size(), false);  // nothing was cut: every coordinate is free
    out.steps = step;
    const double s = shortfall(problem, x, margins, c, d);  // also c(x), d(x) for the next step
    if (s < best) {
      best = s;
      out.x = x;
      out.moved = true;
    }
    if (!(s > tolerance)) break;
  }
  out.violation_after = problem.max_violation(out.x);
  return out;
}

}  // namespace etdmpc::solvers
