// Bring your own problem: the Rosenbrock function on [-2, 2]^2, solved with etdmpc's PSO and
// with NLopt's L-BFGS through the same interface. Prints one line per backend.
#include <cmath>
#include <cstdio>
#include <memory>

#include <etdmpc/solvers/registry.hpp>
#include <etdmpc/solvers/solver.hpp>

namespace {

class Rosenbrock final : public etdmpc::solvers::Problem {
 public:
  Rosenbrock() : Problem(Vector::Constant(2, -2.0), Vector::Constant(2, 2.0)) {}
  double cost(const ConstVectorRef& x) const override {
    return 100.0 * std::pow(x[1] - x[0] * x[0], 2) + std::pow(1.0 - x[0], 2);
  }
  bool has_gradient() const override { return true; }
  double cost_and_gradient(const ConstVectorRef& x, VectorRef g) const override {
    g[0] = -400.0 * x[0] * (x[1] - x[0] * x[0]) - 2.0 * (1.0 - x[0]);
    g[1] = 200.0 * (x[1] - x[0] * x[0]);
    return cost(x);
  }
  std::string name() const override { return "rosenbrock"; }
};

}  // namespace

int main() {
  const Rosenbrock problem;
  const nlohmann::json specs[] = {
      {{"backend", "pso"}, {"particles", 40}, {"iterations", 300}},
      {{"backend", "nlopt"}, {"algorithm", "LD_LBFGS"}, {"budget", {{"evaluations", 2000}}}},
  };
  int failures = 0;
  for (const auto& spec : specs) {
    const auto solver = etdmpc::solvers::make_solver(spec);
    etdmpc::solvers::SolveRequest request;
    request.seed = 7;
    request.starts = {Eigen::Vector2d(-1.5, 1.5)};
    const etdmpc::solvers::Result r = solver->solve(problem, request);
    const double distance = std::hypot(r.x[0] - 1.0, r.x[1] - 1.0);
    std::printf("%s: status %s, f = %.3g, |x - (1, 1)| = %.3g, %lld evaluations\n",
                solver->name().c_str(), etdmpc::solvers::to_string(r.status).c_str(), r.cost,
                distance, static_cast<long long>(r.evaluations));
    if (!etdmpc::solvers::is_usable(r.status) || distance > 1e-2) ++failures;
  }
  return failures == 0 ? 0 : 1;
}
