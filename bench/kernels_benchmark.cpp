// bench_kernels: the inner kernels of the loop, each beside its baseline so that a ratio is read
// from one run (docs/benchmarks.md):
//   propagation of one interval of (1): closed form vs RK4 at 1, 5 and 50 steps;
//   one FHOCP cost: cost() vs cost_batch() on 40 candidates vs a literal RK4 re-evaluation;
//   cost and gradient: the discrete adjoint vs central differences (2n costs);
//   the per-instant bookkeeping of Algorithm 2: trigger decision, shift and hold (19), estimates
//   relayed by the information exchange (20).
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include <benchmark/benchmark.h>

#include "bench/benchmark_support.hpp"
#include "problems/batch_rollout.hpp"
#include "problems/no_fly_zone.hpp"

namespace etdmpc::bench {
namespace {

using problems::UnicycleControl;
using problems::UnicycleState;

// A typical interval: cruise speed, a firm acceleration and turn, one update period.
constexpr UnicycleState<double> kState{0.0, 0.0, 0.3, 150.0};
constexpr UnicycleControl<double> kControl{5.0, 0.1};
constexpr double kDelta = 0.5;

double position_error(const UnicycleState<double>& a, const UnicycleState<double>& b) {
  return std::hypot(a.px - b.px, a.py - b.py);
}

/// Sets evaluations/s and seconds per evaluation, so that single and batched calls compare per
/// evaluation whatever they do per iteration.
void count_evaluations(benchmark::State& state, double per_iteration) {
  const double total = per_iteration * static_cast<double>(state.iterations());
  state.counters["evals_per_s"] = benchmark::Counter(total, benchmark::Counter::kIsRate);
  state.counters["s_per_eval"] =
      benchmark::Counter(total, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

// ---- propagation of one interval ---------------------------------------------------------------

void BM_PropagateClosedForm(benchmark::State& state) {
  UnicycleState<double> z = kState;
  UnicycleControl<double> u = kControl;
  for (auto _ : state) {
    benchmark::DoNotOptimize(z);  // opaque inputs: nothing is folded at compile time
    benchmark::DoNotOptimize(u);
    UnicycleState<double> next = problems::propagate(z, u, kDelta);
    benchmark::DoNotOptimize(next);
  }
  state.counters["pos_err_vs_rk4_50_m"] =
      position_error(problems::propagate(kState, kControl, kDelta),
                     problems::propagate_rk4(kState, kControl, kDelta, 50));
}
BENCHMARK(BM_PropagateClosedForm);

void BM_PropagateRk4(benchmark::State& state) {
  const int steps = static_cast<int>(state.range(0));
  UnicycleState<double> z = kState;
  UnicycleControl<double> u = kControl;
  for (auto _ : state) {
    benchmark::DoNotOptimize(z);
    benchmark::DoNotOptimize(u);
    UnicycleState<double> next = problems::propagate_rk4(z, u, kDelta, steps);
    benchmark::DoNotOptimize(next);
  }
  state.counters["pos_err_vs_closed_form_m"] =
      position_error(problems::propagate_rk4(kState, kControl, kDelta, steps),
                     problems::propagate(kState, kControl, kDelta));
}
BENCHMARK(BM_PropagateRk4)->ArgName("steps")->Arg(1)->Arg(5)->Arg(50);

// ---- one cost evaluation ----------------------------------------------------------------------

constexpr const char* kEx1 = "paper-example-1-distributed-a1-k000";  // 3 UAVs, no zone
constexpr const char* kEx3 = "paper-example-3-event-a1-k105";        // zone penalty (28) active
constexpr int kBatch = 40;                                           // the paper's swarm, M = 40

/// kBatch candidates spread uniformly over the bounds, as a swarm's first iteration (seeded).
Eigen::MatrixXd candidates(const solvers::Problem& problem) {
  std::mt19937_64 random(1);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Eigen::MatrixXd points(problem.dimension(), kBatch);
  for (int k = 0; k < kBatch; ++k) {
    for (int j = 0; j < problem.dimension(); ++j) {
      points(j, k) = problem.lower()[j] + unit(random) * (problem.upper()[j] - problem.lower()[j]);
    }
  }
  return points;
}

void BM_Cost(benchmark::State& state, const char* name) {
  const problems::LocalFhocp& problem = library_problem(name).problem;
  const Eigen::MatrixXd points = candidates(problem);
  int k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(problem.cost(points.col(k)));
    k = (k + 1) % kBatch;
  }
  count_evaluations(state, 1);
}
BENCHMARK_CAPTURE(BM_Cost, ex1, kEx1);
BENCHMARK_CAPTURE(BM_Cost, ex3_zone, kEx3);

/// Floating-point operations of one batched cost evaluation without zones (LocalFhocp::cost_lanes
/// per lane), counted by hand from batch_rollout.hpp and local_fhocp.cpp. Per interval: omega h
/// (1); lane_interval_coefficients: phi^2 (1), Horner over 8 terms for c1, s1, c2, s2 (8 x 4 x 2 =
/// 64), s1 phi and s2 phi (2), sin phi (1), cos phi (2); a h, a h^2 c2, a h^2 s2 (5); per sub-step
/// v h (1), along and across (2 + 2), px and py (4 + 4), v (1), the heading rotation (3 + 3): 20;
/// per node the folded quadratic w ((px - mx)^2 + (py - my)^2) accumulated (7); theta_start (2).
/// Then the control term (6 per interval, 2 to scale) and the total (3). The interval-start
/// cos/sin (one libm sincos per lane and interval) is not counted: its operation count is libm's.
constexpr double cost_flops(int intervals, int substeps) {
  const int kHorner = 2 * 4 * (problems::detail::kSeriesTerms - 1);
  const int per_interval = 1 + (1 + kHorner + 2 + 1 + 2) + 5 + substeps * (20 + 7) + 2;
  return static_cast<double>(intervals * per_interval + 6 * intervals + 2 + 3);
}

void BM_CostBatch(benchmark::State& state, const char* name) {
  const problems::LocalFhocp& problem = library_problem(name).problem;
  const Eigen::MatrixXd points = candidates(problem);
  Eigen::VectorXd costs(kBatch);
  for (auto _ : state) {
    problem.cost_batch(points, costs);
    benchmark::DoNotOptimize(costs.data());
    benchmark::ClobberMemory();
  }
  count_evaluations(state, kBatch);
  const problems::LocalFhocpData& d = problem.data();
  if (d.zones.empty() || d.zone_model != problems::ZoneModel::kPaperPenalty) {
    const double flops = cost_flops(d.intervals, d.substeps);
    state.counters["flops_per_eval"] = flops;
    state.counters["GFLOP_per_s"] =
        benchmark::Counter(flops * kBatch * static_cast<double>(state.iterations()) * 1e-9,
                           benchmark::Counter::kIsRate);
  }
}
BENCHMARK_CAPTURE(BM_CostBatch, ex1, kEx1);
BENCHMARK_CAPTURE(BM_CostBatch, ex3_zone, kEx3);

/// Floating-point operations of rollout_lanes per candidate with a visitor that accumulates one
/// weighted squared distance per node (7): the cost's prediction part, cost_flops without the
/// control term and the total.
constexpr double rollout_flops(int intervals, int substeps) {
  const int kHorner = 2 * 4 * (problems::detail::kSeriesTerms - 1);
  return static_cast<double>(intervals *
                             (1 + (1 + kHorner + 2 + 1 + 2) + 5 + substeps * (20 + 7) + 2));
}

/// The batched prediction alone (8 lanes, Example 1's 40 candidates), with the heading taken from
/// libm at every interval start (CarryHeading false: the default build, bit-stable) or carried by
/// the rotation recurrence (true: the fast-kernels build's arithmetic, here on this build's
/// instruction set). The two GFLOP_per_s against BM_PeakPackedMulAdd say how much of the gap to
/// the peak is the interval-start sin/cos.
template <bool CarryHeading>
void BM_RolloutLanes(benchmark::State& state) {
  const problems::LocalFhocp& problem = library_problem(kEx1).problem;
  const problems::LocalFhocpData& d = problem.data();
  const Eigen::MatrixXd points = candidates(problem);
  const Eigen::Index stride = points.outerStride();
  for (auto _ : state) {
    for (int k = 0; k + 8 <= kBatch; k += 8) {
      problems::Lanes<8> sum = problems::Lanes<8>::Zero();
      problems::rollout_lanes<8, CarryHeading>(
          d.state, points.data() + k * stride, stride, d.intervals, d.delta, d.substeps,
          [&](int node, const problems::LaneNodes<8>& s) {
            const Eigen::Vector2d& target = d.reference[node];
            sum += 0.5 * ((s.px - target.x()).square() + (s.py - target.y()).square());
          });
      benchmark::DoNotOptimize(sum.data());
    }
  }
  count_evaluations(state, kBatch);
  const double flops = rollout_flops(d.intervals, d.substeps);
  state.counters["GFLOP_per_s"] =
      benchmark::Counter(flops * kBatch * static_cast<double>(state.iterations()) * 1e-9,
                         benchmark::Counter::kIsRate);
}
BENCHMARK_TEMPLATE(BM_RolloutLanes, false)->Name("BM_RolloutLanes/ex1/libm_heading");
BENCHMARK_TEMPLATE(BM_RolloutLanes, true)->Name("BM_RolloutLanes/ex1/carried_heading");

/// Problem 2's cost computed literally from its data, the baseline for LocalFhocp::cost (which
/// folds (21) into one quadratic per node and rolls out in closed form): every quadrature sub-step
/// by RK4, (21) summed term by term over the neighbours, the trapezoid rule, the penalty (28) at
/// every node after the first, and the control term.
double reference_cost(const problems::LocalFhocpData& d, const double* x, int rk4_steps) {
  const double h = d.delta / d.substeps;
  const int nodes = d.num_nodes();
  auto running_cost = [&](int n, const UnicycleState<double>& z) {
    const Eigen::Vector2d p(z.px, z.py);
    double f = 0.0;
    for (std::size_t j = 0; j < d.neighbor_offsets.size(); ++j) {
      f += d.weights.alpha * (p - d.neighbor_positions[j][n] - d.neighbor_offsets[j]).squaredNorm();
    }
    const Eigen::Vector2d centroid = (p + d.others_sum[n]) / d.num_agents;
    f += d.weights.beta * (centroid - d.reference[n]).squaredNorm();
    return (n == 0 || n == nodes - 1 ? h / 2 : h) * f;
  };
  UnicycleState<double> z = d.state;
  double cost = running_cost(0, z);
  for (int n = 1; n < nodes; ++n) {
    const int k = (n - 1) / d.substeps;
    z = problems::propagate_rk4(z, UnicycleControl<double>{x[2 * k], x[2 * k + 1]}, h, rk4_steps);
    cost += running_cost(n, z);
    if (d.zone_model == problems::ZoneModel::kPaperPenalty) {
      for (const problems::NoFlyZone& zone : d.zones) {
        cost += problems::zone_penalty(z.px, z.py, std::cos(z.theta), std::sin(z.theta), zone,
                                       d.weights.mu);
      }
    }
  }
  for (int k = 0; k < d.intervals; ++k) {
    const double a = x[2 * k] / d.limits.a_max, w = x[2 * k + 1] / d.limits.omega_max;
    cost += d.weights.gamma * d.delta * (a * a + w * w);
  }
  return cost;
}

void BM_CostRk4Reference(benchmark::State& state, const char* name) {
  const problems::LocalFhocp& problem = library_problem(name).problem;
  const Eigen::MatrixXd points = candidates(problem);
  // The baseline must compute the same thing: otherwise its time means nothing.
  double worst = 0.0;
  for (int k = 0; k < kBatch; ++k) {
    const double exact = problem.cost(points.col(k));
    const double literal = reference_cost(problem.data(), points.col(k).data(), 1);
    worst = std::max(worst, std::abs(literal - exact) / std::max(std::abs(exact), 1e-300));
  }
  if (!(worst < 1e-6)) {
    state.SkipWithError("the RK4 reference cost disagrees with LocalFhocp::cost");
    return;
  }
  int k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(reference_cost(problem.data(), points.col(k).data(), 1));
    k = (k + 1) % kBatch;
  }
  count_evaluations(state, 1);
  state.counters["rel_diff_vs_cost"] = worst;
}
BENCHMARK_CAPTURE(BM_CostRk4Reference, ex1, kEx1);
BENCHMARK_CAPTURE(BM_CostRk4Reference, ex3_zone, kEx3);

/// The machine's peak for the instructions cost_lanes compiles to (this build's packed double
/// multiplies and adds on 8-lane Eigen arrays, no FMA: the build does not contract), measured:
/// 8 independent accumulators, each x = x * m + c per step (2 flops per lane), so that latency is
/// hidden and throughput is what is left. BM_CostBatch's GFLOP_per_s over this one is the
/// fraction of peak the cost kernel reaches.
void BM_PeakPackedMulAdd(benchmark::State& state) {
  using L8 = problems::Lanes<8>;
  constexpr int kChains = 8;
  constexpr int kSteps = 1000;
  L8 x[kChains];
  for (int c = 0; c < kChains; ++c) x[c] = L8::LinSpaced(1.0 + c, 2.0 + c);
  const L8 m = L8::Constant(0.999999), add = L8::Constant(1e-6);
  for (auto _ : state) {
    for (int step = 0; step < kSteps; ++step) {
      for (int c = 0; c < kChains; ++c) x[c] = x[c] * m + add;
    }
    for (int c = 0; c < kChains; ++c) benchmark::DoNotOptimize(x[c].data());
  }
  const double flops = 2.0 * 8 * kChains * kSteps * static_cast<double>(state.iterations());
  state.counters["GFLOP_per_s"] = benchmark::Counter(flops * 1e-9, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PeakPackedMulAdd);

// ---- cost and gradient ------------------------------------------------------------------------

/// Central differences, 2n cost calls: the baseline of the adjoint.
double central_difference_gradient(const solvers::Problem& problem, Eigen::VectorXd& x,
                                   Eigen::VectorXd& gradient) {
  const double step_scale = std::cbrt(std::numeric_limits<double>::epsilon());
  for (int j = 0; j < problem.dimension(); ++j) {
    const double xj = x[j];
    const double h = step_scale * std::max(1.0, std::abs(xj));
    x[j] = xj + h;
    const double up = problem.cost(x);
    x[j] = xj - h;
    const double down = problem.cost(x);
    x[j] = xj;
    gradient[j] = (up - down) / (2 * h);
  }
  return problem.cost(x);
}

/// The point where gradients are taken: the best known plan (a solver's answer, in the interior
/// of the bounds so that central steps stay inside).
Eigen::VectorXd gradient_point(const LibraryProblem& p) {
  return p.file.best_known.x.cwiseMax(p.problem.lower() * 0.99).cwiseMin(p.problem.upper() * 0.99);
}

void BM_GradientAdjoint(benchmark::State& state, const char* name) {
  const LibraryProblem& p = library_problem(name);
  const Eigen::VectorXd x = gradient_point(p);
  Eigen::VectorXd gradient(x.size());
  for (auto _ : state) {
    benchmark::DoNotOptimize(p.problem.cost_and_gradient(x, gradient));
    benchmark::ClobberMemory();
  }
  // How far central differences are from the exact gradient, relative to its size (the zone
  // penalty jumps where its switch D flips; there differences are the ones that are wrong).
  Eigen::VectorXd x_copy = x, differences(x.size());
  central_difference_gradient(p.problem, x_copy, differences);
  state.counters["fd_rel_diff"] = (differences - gradient).norm() / gradient.norm();
}
BENCHMARK_CAPTURE(BM_GradientAdjoint, ex1, kEx1);
BENCHMARK_CAPTURE(BM_GradientAdjoint, ex3_zone, kEx3);

void BM_GradientCentralDifference(benchmark::State& state, const char* name) {
  const LibraryProblem& p = library_problem(name);
  Eigen::VectorXd x = gradient_point(p);
  Eigen::VectorXd gradient(x.size());
  for (auto _ : state) {
    benchmark::DoNotOptimize(central_difference_gradient(p.problem, x, gradient));
    benchmark::ClobberMemory();
  }
  state.counters["cost_calls"] = static_cast<double>(2 * x.size() + 1);
}
BENCHMARK_CAPTURE(BM_GradientCentralDifference, ex1, kEx1);
BENCHMARK_CAPTURE(BM_GradientCentralDifference, ex3_zone, kEx3);

// ---- per-instant bookkeeping of Algorithm 2 ----------------------------------------------------

// Example 1 flown by its event trigger (E3, E4, E6) to t = 20 s, still converging: agent index 1
// (UAV 2) has two neighbours, index 0 (UAV 1) sees UAV 3 through a relay (20).
constexpr int kSnapshotInstant = 40;

const LoopSnapshot& example1_snapshot() {
  static const LoopSnapshot snap = loop_snapshot(scenario("paper-example-1"), kSnapshotInstant);
  return snap;
}

void BM_TriggerDecide(benchmark::State& state) {
  const LoopSnapshot& snap = example1_snapshot();
  const int agent = static_cast<int>(state.range(0));
  const mpc::TriggerPolicy policy = mpc::TriggerPolicy::from_json(snap.scenario().trigger);
  const mpc::TriggerContext ctx = snap.loop->trigger_context(agent);
  if (policy.decide(ctx).solve != snap.solved_in_loop[agent]) {
    state.SkipWithError("the snapshot's trigger context decides differently from the loop");
    return;
  }
  for (auto _ : state) {
    mpc::TriggerDecision decision = policy.decide(ctx);
    benchmark::DoNotOptimize(decision);
  }
  state.SetLabel(snap.solved_in_loop[agent] ? "solves" : "holds");
}
BENCHMARK(BM_TriggerDecide)->ArgName("agent")->Arg(0)->Arg(1);

/// Baseline of the decision: everything the loop does to be able to ask it (the FHOCP built
/// from what the agent knows, the held plan's predicted cost, the context).
void BM_TriggerContext(benchmark::State& state) {
  const LoopSnapshot& snap = example1_snapshot();
  const int agent = static_cast<int>(state.range(0));
  for (auto _ : state) {
    mpc::TriggerContext ctx = snap.loop->trigger_context(agent);
    benchmark::DoNotOptimize(ctx.predicted_cost);
  }
}
BENCHMARK(BM_TriggerContext)->ArgName("agent")->Arg(0)->Arg(1);

void BM_ShiftAndHold(benchmark::State& state) {
  const LoopSnapshot& snap = example1_snapshot();
  const mpc::Plan& plan = snap.flight().plans[1];
  const double delta = snap.scenario().timing.update_period;
  Eigen::VectorXd out(plan.controls.size());
  double t = snap.t();
  for (auto _ : state) {
    benchmark::DoNotOptimize(t);
    mpc::shift_and_hold(plan, t, delta, out);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_ShiftAndHold);

void BM_EstimatesFor(benchmark::State& state) {
  const LoopSnapshot& snap = example1_snapshot();
  const int agent = static_cast<int>(state.range(0));
  for (auto _ : state) {
    auto estimates =
        snap.flight().information.estimates_for(agent, snap.instant(), snap.flight().states[agent]);
    benchmark::DoNotOptimize(estimates.data());
  }
}
BENCHMARK(BM_EstimatesFor)->ArgName("agent")->Arg(0)->Arg(1);

}  // namespace
}  // namespace etdmpc::bench

BENCHMARK_MAIN();
