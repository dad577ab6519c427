#include "solvers/pso/pso_solver.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <optional>
#include <stdexcept>
#include <utility>

#include "common/json_reader.hpp"
#include "solvers/random.hpp"
#include "solvers/solve_result.hpp"
#include "solvers/solver_spec.hpp"

namespace etdmpc::solvers {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::optional<SettingError> first_invalid(const PsoSettings& s) {
  if (s.particles < 1) {
    return SettingError{"particles",
                        "expected a whole number >= 1, got " + std::to_string(s.particles)};
  }
  if (!(s.max_velocity > 0.0) || s.max_velocity > 1e6) {
    return SettingError{"max_velocity",
                        "expected a fraction of the box's width > 0 (1 is (11)), got " +
                            number_text(s.max_velocity)};
  }
  if (s.iterations < 1) {
    return SettingError{"iterations",
                        "expected a whole number >= 1, got " + std::to_string(s.iterations)};
  }
  if (!std::isfinite(s.inertia)) {
    return SettingError{"inertia", "expected a finite number, got " + number_text(s.inertia)};
  }
  if (!std::isfinite(s.inertia_end)) {
    return SettingError{
        "inertia_end",
        "expected a finite number (< 0 for a constant inertia), got " + number_text(s.inertia_end)};
  }
  if (!std::isfinite(s.cognitive) || s.cognitive < 0.0) {
    return SettingError{"cognitive",
                        "expected a finite number >= 0, got " + number_text(s.cognitive)};
  }
  if (!std::isfinite(s.social) || s.social < 0.0) {
    return SettingError{"social", "expected a finite number >= 0, got " + number_text(s.social)};
  }
  if (!std::isfinite(s.equality_penalty) || s.equality_penalty < 0.0) {
    return SettingError{"equality_penalty",
                        "expected a finite number >= 0, got " + number_text(s.equality_penalty)};
  }
  if (auto e = s.budget.first_invalid()) return e;
  // A budget below one swarm evaluation could not even evaluate the initial swarm; refusing it
  // here means every solve returns an evaluated point.
  const std::int64_t evaluations = s.budget.max_evaluations;
  if (evaluations != 0 && evaluations < s.particles) {
    return SettingError{"budget.evaluations",
                        "expected 0 (unlimited) or at least one swarm evaluation (particles = " +
                            std::to_string(s.particles) + "), got " + std::to_string(evaluations)};
  }
  return std::nullopt;
}

int read_count(JsonObjectReader& reader, std::string_view key, int fallback) {
  const std::int64_t value = reader.integer_or(key, fallback);
  if (value < 1 || value > std::numeric_limits<int>::max()) {
    throw InputError(join_path(reader.path(), key),
                     "expected a whole number >= 1, got " + std::to_string(value));
  }
  return static_cast<int>(value);
}

/// Strict weak order of (fitness, violation) pairs: lower fitness first; among +inf fitness
/// (infeasible or non-finite cost) the smaller inequality violation first. The tie-break is our
/// choice where the paper is silent: with every particle infeasible it steers pbest/gbest
/// towards the feasible set instead of towards an arbitrary infeasible point, and it never
/// changes the ranking once a feasible finite-fitness point exists.
bool better(double fitness, double violation, double than_fitness, double than_violation) {
  if (fitness < than_fitness) return true;
  return fitness == kInf && than_fitness == kInf && violation < than_violation;
}

}  // namespace

std::string to_string(BoundHandling handling) {
  switch (handling) {
    case BoundHandling::kReflect:
      return "reflect";
    case BoundHandling::kRandom:
      return "random";
    case BoundHandling::kDamped:
      return "damped";
    case BoundHandling::kStop:
      break;
  }
  return "stop";
}

std::string PsoSettings::validation_error() const { return error_text(first_invalid(*this)); }

PsoSettings PsoSettings::from_json(const nlohmann::json& spec, const std::string& path) {
  JsonObjectReader reader(spec, path);
  check_backend_field(reader, "pso");
  PsoSettings s;
  s.particles = read_count(reader, "particles", s.particles);
  s.iterations = read_count(reader, "iterations", s.iterations);
  s.inertia = reader.number_or("inertia", s.inertia);
  s.inertia_end = reader.number_or("inertia_end", s.inertia_end);
  s.cognitive = reader.number_or("cognitive", s.cognitive);
  s.social = reader.number_or("social", s.social);
  s.equality_penalty = reader.number_or("equality_penalty", s.equality_penalty);
  const std::string handling = reader.string_or("bound_handling", to_string(s.bound_handling));
  const std::vector<std::string> handlings{"stop", "reflect", "random", "damped"};
  bool known = false;
  for (const BoundHandling h : {BoundHandling::kStop, BoundHandling::kReflect,
                                BoundHandling::kRandom, BoundHandling::kDamped}) {
    if (handling == to_string(h)) {
      s.bound_handling = h;
      known = true;
    }
  }
  if (!known) {
    throw InputError(join_path(path, "bound_handling"),
                     unknown_name("bound handling", handling, handlings));
  }
  s.max_velocity = reader.number_or("max_velocity", s.max_velocity);
  s.budget = read_budget(reader, s.budget);
  reader.finish();
  throw_if_invalid(first_invalid(s), path);
  return s;
}

nlohmann::json PsoSettings::to_json() const {
  return {{"backend", "pso"},
          {"particles", particles},
          {"iterations", iterations},
          {"inertia", inertia},
          {"inertia_end", inertia_end},
          {"cognitive", cognitive},
          {"social", social},
          {"equality_penalty", equality_penalty},
          {"bound_handling", to_string(bound_handling)},
          {"max_velocity", max_velocity},
          {"budget", budget_to_json(budget)}};
}

nlohmann::json PsoSolver::settings_with_budget_scaled(double factor) const {
  nlohmann::json spec = Solver::settings_with_budget_scaled(factor);
  spec["iterations"] = scaled_count(settings_.iterations, factor);
  return spec;
}

PsoSolver::PsoSolver(PsoSettings settings)
    : settings_(std::move(settings)),
      // PSO keeps its own best (gbest) and tests the target on its own merit (J').
      guard_(GuardOptions{/*keep_best=*/false, /*check_target=*/false, /*throw_on_stop=*/false}) {
  if (const std::string error = settings_.validation_error(); !error.empty()) {
    throw std::invalid_argument("PsoSettings: " + error);
  }
}

void PsoSolver::prepare(const Problem& problem) {
  // Eigen's resize() keeps the storage when the size is unchanged, so after the first solve of a
  // given (dimension, M, constraint counts) none of this allocates.
  const Eigen::Index n = problem.dimension();
  const Eigen::Index m = settings_.particles;
  Swarm& s = swarm_;
  s.position.resize(n, m);
  s.velocity.resize(n, m);
  s.best_position.resize(n, m);
  s.raw_cost.resize(m);
  s.fitness.resize(m);
  s.violation.resize(m);
  s.best_fitness.resize(m);
  s.best_cost.resize(m);
  s.best_violation.resize(m);
  if (settings_.bound_handling != BoundHandling::kStop) {  // the one-pass move needs neither
    s.r1.resize(n, m);
    s.r2.resize(n, m);
  }
  s.lower_box.resize(n, m);
  s.upper_box.resize(n, m);
  s.span_box.resize(n, m);
  s.inequality.resize(problem.num_inequalities());
  s.equality.resize(problem.num_equalities());
  // The limits of (11), precomputed once per solve and laid out like the swarm so that the
  // update is plain element-wise array arithmetic: la <= x <= lb and |v| <= |lb - la|.
  s.lower_box.colwise() = problem.lower();
  s.upper_box.colwise() = problem.upper();
  s.span_box = s.upper_box - s.lower_box;
  if (settings_.max_velocity != 1.0) s.span_box *= settings_.max_velocity;  // 1: (11) exactly
}

void PsoSolver::evaluate(const Problem& problem) {
  Swarm& s = swarm_;
  // One batch call per iteration: problems evaluate several candidates per SIMD register.
  problem.cost_batch(s.position, s.raw_cost);
  const bool has_inequalities = problem.num_inequalities() > 0;
  const bool has_equalities = problem.num_equalities() > 0;
  const double zeta = settings_.equality_penalty;
  for (Eigen::Index k = 0; k < s.position.cols(); ++k) {
    double violation = 0.0;
    if (has_inequalities) {
      problem.inequalities(s.position.col(k), s.inequality);
      for (const double c : s.inequality) {
        if (c > 0.0) {
          violation += c;
        } else if (!(c <= 0.0)) {
          violation = kInf;  // NaN: count it as violated, and worst among violations
        }
      }
    }
    s.violation[k] = violation;
    if (violation > 0.0) {
      // End of II.C: a particle violating an inequality gets J = +inf, and its velocity is set
      // to zero so that its next move (12) follows only the cognitive and social terms.
      s.fitness[k] = kInf;
      s.velocity.col(k).setZero();
      continue;
    }
    double fitness = s.raw_cost[k];
    if (has_equalities) {
      // (14): J' = J + sum_p zeta_p |d_p(x)|, one weight zeta for every equality.
      problem.equalities(s.position.col(k), s.equality);
      fitness += zeta * s.equality.cwiseAbs().sum();
    }
    // NaN ranks as the worst value; otherwise every comparison with it would be false and a
    // NaN could never be replaced as pbest, or could hide as gbest.
    s.fitness[k] = std::isnan(fitness) ? kInf : fitness;
  }
}

void PsoSolver::leave_the_walls(Xoshiro256pp& rng) {
  Swarm& s = swarm_;
  const BoundHandling handling = settings_.bound_handling;
  // Column by column, coordinate by coordinate: the random draws (random, damped) happen in a
  // fixed order, so a seed gives the same swarm.
  for (Eigen::Index k = 0; k < s.position.cols(); ++k) {
    for (Eigen::Index i = 0; i < s.position.rows(); ++i) {
      double& x = s.position(i, k);
      double& v = s.velocity(i, k);
      const double lo = s.lower_box(i, k), hi = s.upper_box(i, k);
      if (x >= lo && x <= hi) continue;
      if (handling == BoundHandling::kRandom) {
        x = rng.uniform(lo, hi);
        continue;
      }
      // Mirrored at the bound it crossed; a jump of more than the box's width ends on the bound.
      x = x < lo ? std::min(2.0 * lo - x, hi) : std::max(2.0 * hi - x, lo);
      v = handling == BoundHandling::kDamped ? -rng.uniform() * v : -v;
    }
  }
}

// (12), (11), (13) and the absorbing wall for every coordinate in one pass, particle by particle
// and dimension by dimension, drawing r1 then r2 for each as the whole-array form
// (move_then_leave_the_walls) draws them all first: the same numbers meet the same operations in
// the same order (std::min and std::max are what Eigen's packed min and max compute), so the
// swarm is the same bit for bit, without the two n x M arrays of random numbers.
void PsoSolver::move_with_stop(double w, double c1, double c2, Eigen::Index global,
                               Xoshiro256pp& rng) {
  Swarm& s = swarm_;
  const Eigen::Index n = s.position.rows();
  const double* gbest = s.best_position.col(global).data();
  for (Eigen::Index k = 0; k < s.position.cols(); ++k) {
    double* x = s.position.col(k).data();
    double* v = s.velocity.col(k).data();
    const double* pbest = s.best_position.col(k).data();
    const double* lo = s.lower_box.col(k).data();
    const double* hi = s.upper_box.col(k).data();
    const double* span = s.span_box.col(k).data();
    for (Eigen::Index i = 0; i < n; ++i) {
      const double r1 = rng.uniform();
      const double r2 = rng.uniform();
      double vi = w * v[i] + c1 * r1 * (pbest[i] - x[i]) - c2 * r2 * (x[i] - gbest[i]);
      vi = std::max(std::min(vi, span[i]), -span[i]);  // (11), see the form below
      const double xi = x[i] + vi;                     // (13), see the form below
      // (11): la_i <= x_i <= lb_i. A particle that hits a wall stops there in that coordinate
      // (absorbing wall, our choice): keeping the velocity would push it into the wall again on
      // the next update.
      v[i] = (xi < lo[i] || xi > hi[i]) ? 0.0 : vi;
      x[i] = std::min(std::max(xi, lo[i]), hi[i]);
    }
  }
}

// The same move with the random numbers drawn first, then the walls the bound handling asks
// for (which may draw more).
void PsoSolver::move_then_leave_the_walls(double w, double c1, double c2, Eigen::Index global,
                                          Xoshiro256pp& rng) {
  Swarm& s = swarm_;
  for (Eigen::Index k = 0; k < s.position.cols(); ++k) {
    for (Eigen::Index i = 0; i < s.position.rows(); ++i) {
      s.r1(i, k) = rng.uniform();
      s.r2(i, k) = rng.uniform();
    }
  }
  auto x = s.position.array();
  auto v = s.velocity.array();
  // (12): v^(j+1) = w v^(j) + c1 r1 (pbest - x^(j)) + c2 r2 (gbest - x^(j)), written with
  // -(x - gbest) so that gbest broadcasts over the columns without a temporary.
  v = w * v + c1 * s.r1.array() * (s.best_position.array() - x) -
      c2 * s.r2.array() * (x.colwise() - s.best_position.col(global).array());
  // (11): |v_i| <= |lb_i - la_i| (times max_velocity; span_box holds the product). With the
  // absorbing wall this limit rarely binds (a larger |v_i| would leave the box from anywhere
  // and be zeroed); it differs only when a particle on one wall jumps exactly onto the other.
  // Kept because (11) says so.
  v = v.min(s.span_box.array()).max(-s.span_box.array());
  // (13) prints x^(j+1) = x^(j) + v^(j); like the standard algorithm (Kennedy & Eberhart,
  // Shi & Eberhart) we move by the velocity just computed, v^(j+1): with v^(j) the new
  // velocity would act one iteration late and the first move of a zero-velocity swarm
  // would be no move at all.
  x += v;
  leave_the_walls(rng);
}

Result PsoSolver::solve(const Problem& problem, const SolveRequest& request) {
  // PSO's search is strict (an infeasible particle is +inf) and its stopping tests are its own;
  // the guard counts, checks the evaluation and time budgets, times, and judges the answer
  // with kFeasibilityTolerance.
  guard_.arm(problem, settings_.budget, kFeasibilityTolerance, request.record_trace);
  Proposal proposal;
  Swarm& s = swarm_;
  Eigen::Index global = -1;    // index of gbest among the pbests, once the swarm is evaluated
  std::int64_t iteration = 0;  // iterations completed (swarm evaluated)
  try {
    const Eigen::Index n = problem.dimension();
    const int particles = settings_.particles;
    const Budget& budget = settings_.budget;
    const std::int64_t nit =
        budget.max_iterations > 0
            ? std::min<std::int64_t>(settings_.iterations, budget.max_iterations)
            : settings_.iterations;
    if (const std::string bad = start_error(request, n); !bad.empty()) {
      proposal.message = "pso: " + bad;
      return finish_result(guard_, std::move(proposal));
    }

    prepare(problem);
    const Eigen::VectorXd& lower = problem.lower();
    const Eigen::VectorXd& upper = problem.upper();
    // The raw seed: callers key it (stream_seed(seed, agent, instant)) before it gets here.
    Xoshiro256pp rng(request.seed);

    // Initial swarm: positions uniform in the box (8), velocities zero (the paper gives no
    // initial velocity; zero keeps the first move (12) purely cognitive/social and inside (11)).
    // Every particle draws its position, even one replaced by a start below, so that the random
    // stream and the other particles do not depend on how many starts were given.
    for (Eigen::Index k = 0; k < particles; ++k) {
      for (Eigen::Index i = 0; i < n; ++i) s.position(i, k) = rng.uniform(lower[i], upper[i]);
    }
    const std::size_t used_starts =
        std::min(request.starts.size(), static_cast<std::size_t>(particles));
    for (std::size_t k = 0; k < used_starts; ++k) {
      s.position.col(static_cast<Eigen::Index>(k)) =
          request.starts[k].cwiseMax(lower).cwiseMin(upper);
    }
    s.velocity.setZero();
    s.best_fitness.setConstant(kInf);
    s.best_violation.setConstant(kInf);
    s.best_cost.setConstant(kInf);
    s.best_position = s.position;

    // Linearly varying inertia: NIT iterations have NIT - 1 velocity updates, the first with
    // `inertia` and the last with `inertia_end`.
    const bool varying_inertia = settings_.inertia_end >= 0.0;
    const double inertia_step =
        varying_inertia && nit > 2
            ? (settings_.inertia_end - settings_.inertia) / static_cast<double>(nit - 2)
            : 0.0;
    const double c1 = settings_.cognitive;
    const double c2 = settings_.social;

    while (true) {
      if (iteration > 0) {
        // Move the swarm: iteration j + 1 from iteration j.
        const double w = settings_.inertia + inertia_step * static_cast<double>(iteration - 1);
        if (settings_.bound_handling == BoundHandling::kStop) {
          move_with_stop(w, c1, c2, global, rng);
        } else {
          move_then_leave_the_walls(w, c1, c2, global, rng);
        }
      }

      evaluate(guard_);
      ++iteration;

      // pbest(m) and gbest, ranked by (fitness, violation) as in better().
      for (Eigen::Index k = 0; k < particles; ++k) {
        if (better(s.fitness[k], s.violation[k], s.best_fitness[k], s.best_violation[k])) {
          s.best_position.col(k) = s.position.col(k);
          s.best_fitness[k] = s.fitness[k];
          s.best_violation[k] = s.violation[k];
          s.best_cost[k] = s.raw_cost[k];
        }
      }
      if (global < 0) global = 0;
      for (Eigen::Index k = 0; k < particles; ++k) {
        if (better(s.best_fitness[k], s.best_violation[k], s.best_fitness[global],
                   s.best_violation[global])) {
          global = k;
        }
      }

      // Stopping tests, between iterations: the target (on J'), NIT, then the other budgets.
      if (s.best_fitness[global] <= budget.target_cost) {
        guard_.stop(Status::kTargetReached, budget.spent_text(Status::kTargetReached));
        break;
      }
      if (iteration >= nit || !guard_.admits(particles)) break;
    }

    // gbest is the answer whatever the guard saw (authoritative): finish_result only judges
    // it, with kFeasibilityTolerance (it matters for equalities, which (14) only penalises).
    const std::string size_text =
        std::to_string(particles) + " particles x " + std::to_string(iteration) + " iterations";
    proposal.status = Status::kMaxIterations;
    proposal.message = guard_.stopped() ? guard_.stop_message() + " after " + size_text : size_text;
    if (s.best_fitness[global] < kInf) {
      if (problem.num_equalities() > 0) {
        proposal.message += "; penalised cost J' (14) = " + number_text(s.best_fitness[global]);
      }
    } else if (s.best_violation[global] > 0.0) {
      proposal.message +=
          "; no point satisfying the inequality constraints was found, x is the "
          "least-violating position seen (total violation " +
          number_text(s.best_violation[global]) + ")";
    }
    proposal.x = s.best_position.col(global);
    proposal.cost = s.best_cost[global];
    proposal.authoritative = true;
  } catch (const std::exception& e) {
    guard_.fail(e.what());
    proposal.message = std::string("pso: ") + e.what();
  } catch (...) {
    guard_.fail("unknown exception");
    proposal.message = "pso: unknown exception";
  }
  if (guard_.failed() && global >= 0) {
    // Best point of the iterations completed before the failure, for the record; not usable.
    proposal.x = s.best_position.col(global);
  }
  proposal.iterations = iteration;
  return finish_result(guard_, std::move(proposal));
}

std::unique_ptr<Solver> make_pso_solver(const nlohmann::json& spec, const std::string& path) {
  return std::make_unique<PsoSolver>(PsoSettings::from_json(spec, path));
}

}  // namespace etdmpc::solvers
