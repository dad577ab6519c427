// The exact gradients (discrete adjoint, prediction.hpp) and constraint Jacobians of Problem 1
// and Problem 2 against central finite differences, and the second-moment coefficients against
// numerical quadrature. Relative error = max_i |g_i - fd_i| / max_i |fd_i|.
#include <cmath>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "fhocp_test_support.hpp"
#include "problems/central_fhocp.hpp"
#include "problems/fhocp_builder.hpp"
#include "problems/fhocp_file.hpp"
#include "problems/local_fhocp.hpp"
#include "problems/prediction.hpp"
#include "problems/scenario.hpp"

namespace etdmpc::problems {
namespace {

using Vector = Eigen::VectorXd;
using testing::central_difference_gradient;
using testing::central_difference_jacobian;
using testing::random_point;

Scenario example(int number) {
  return read_scenario_file(std::string(ETDMPC_SOURCE_DIR) + "/data/scenarios/paper-example-" +
                            std::to_string(number) + ".json");
}

double relative_error(const Eigen::MatrixXd& exact, const Eigen::MatrixXd& approx) {
  return (exact - approx).cwiseAbs().maxCoeff() / approx.cwiseAbs().maxCoeff();
}

void expect_gradient_matches(const solvers::Problem& p, const Vector& x, double tolerance) {
  Vector g(p.dimension());
  const double f = p.cost_and_gradient(x, g);
  EXPECT_NEAR(f, p.cost(x), 1e-12 * std::abs(f));
  EXPECT_LE(relative_error(g, central_difference_gradient(p, x)), tolerance);
}

void expect_jacobian_matches(const solvers::Problem& p, const Vector& x, double tolerance) {
  Eigen::MatrixXd j(p.num_inequalities(), p.dimension());
  p.inequality_jacobian(x, j);
  EXPECT_LE(relative_error(j, central_difference_jacobian(p, x)), tolerance);
}

// Neighbours with random plans, so that their estimated tracks are not straight lines.
std::vector<AgentEstimate> random_estimates(const Scenario& s, std::mt19937_64& rng) {
  std::vector<AgentEstimate> estimates = initial_estimates(s);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (AgentEstimate& e : estimates) {
    for (int k = 0; k < e.controls.size(); k += 2) {
      e.controls[k] = u(rng) * s.limits.a_max;
      e.controls[k + 1] = u(rng) * s.limits.omega_max;
    }
  }
  return estimates;
}

TEST(SecondMoment, MatchesQuadratureOnBothSidesOfTheSeriesLimit) {
  for (double phi : {0.0, 1e-3, -0.2, 0.4999, 0.5, -0.7, 1.3, 3.0}) {
    const auto k = interval_coefficients(phi);
    const SecondMoment m = interval_second_moment(phi, k);
    // Composite Simpson on 2000 panels of integral_0^1 u^2 (cos, sin)(phi u) du.
    const int panels = 2000;
    double c3 = 0, s3 = 0;
    for (int i = 0; i <= panels; ++i) {
      const double u = static_cast<double>(i) / panels;
      const double w = (i == 0 || i == panels) ? 1 : (i % 2 == 1 ? 4 : 2);
      c3 += w * u * u * std::cos(phi * u);
      s3 += w * u * u * std::sin(phi * u);
    }
    c3 /= 3.0 * panels;
    s3 /= 3.0 * panels;
    EXPECT_NEAR(m.c3, c3, 1e-12) << "phi = " << phi;
    EXPECT_NEAR(m.s3, s3, 1e-12) << "phi = " << phi;
  }
}

TEST(FhocpGradient, LocalProblemsOfEveryExampleMatchCentralDifferences) {
  std::mt19937_64 rng(7);
  for (int number : {1, 2, 3}) {
    const Scenario s = example(number);
    for (int agent = 0; agent < s.num_agents(); ++agent) {
      const LocalFhocp p(local_fhocp_data(s, agent, 3.0, random_estimates(s, rng)));
      for (int trial = 0; trial < 5; ++trial) {
        SCOPED_TRACE("example " + std::to_string(number) + " agent " + std::to_string(agent));
        expect_gradient_matches(p, random_point(p, rng), 1e-6);
      }
    }
  }
}

// A UAV inside d_safe and heading for the zone: the penalty (28) is active at most nodes, and
// its gradient (through position and heading) must match as well.
LocalFhocpData approaching_zone(const Scenario& s, ZoneModel model) {
  LocalFhocpData d = local_fhocp_data(s, 0, 0.0, initial_estimates(s));
  const NoFlyZone& zone = s.zones.at(0);
  d.state = {zone.center.x() - zone.d_safe + 100.0, zone.center.y() - 300.0, 0.1, 150.0};
  d.zone_model = model;
  d.zone_margin = 20.0;
  return d;
}

TEST(FhocpGradient, EveryLibraryProblemMatchesCentralDifferences) {
  // data/fhocp/: the shipped FHOCPs at random points (a random point straddles a penalty switch
  // only with probability ~1e-5). Not at the best known point: the gradient vanishes there, so a
  // relative error would only measure the differences' rounding.
  const auto files = fhocp_files_in(std::string(ETDMPC_SOURCE_DIR) + "/data/fhocp");
  ASSERT_GE(files.size(), 30u);
  std::mt19937_64 rng(23);
  for (const std::string& name : files) {
    SCOPED_TRACE(name);
    const FhocpFile f = read_fhocp_file(name);
    const LocalFhocp p(f.data);
    for (int trial = 0; trial < 4; ++trial) {
      const Vector x = random_point(p, rng);
      expect_gradient_matches(p, x, 1e-6);
      if (p.num_inequalities() > 2 * f.data.intervals) expect_jacobian_matches(p, x, 1e-6);
    }
  }
}

TEST(FhocpGradient, PenaltyGradientMatchesWhereThePenaltyActs) {
  const Scenario s = example(3);
  const LocalFhocp p(approaching_zone(s, ZoneModel::kPaperPenalty));
  std::mt19937_64 rng(11);
  int active = 0;
  for (int trial = 0; trial < 10; ++trial) {
    const Vector x = random_point(p, rng);
    if (p.cost_terms(x).penalty > 0.0) ++active;
    expect_gradient_matches(p, x, 1e-6);
  }
  EXPECT_GE(active, 8);
}

TEST(FhocpGradient, ClearanceConstraintsAndTheirJacobian) {
  const Scenario s = example(3);
  const LocalFhocpData d = approaching_zone(s, ZoneModel::kClearanceConstraint);
  const LocalFhocp p(d);
  const int k2 = 2 * d.intervals;
  ASSERT_EQ(p.num_inequalities(), k2 + d.intervals * d.substeps);
  std::mt19937_64 rng(13);
  const Vector x = random_point(p, rng);
  // No penalty in the cost under this model.
  EXPECT_EQ(p.cost_terms(x).penalty, 0.0);
  Vector c(p.num_inequalities());
  p.inequalities(x, c);
  const auto states = p.predicted_states(x);
  const NoFlyZone& zone = s.zones[0];
  for (int n = 1; n < d.num_nodes(); ++n) {
    const double distance = (Eigen::Vector2d(states[n].px, states[n].py) - zone.center).norm();
    EXPECT_NEAR(c[k2 + n - 1], zone.radius + 20.0 - distance, 1e-9);
  }
  for (int trial = 0; trial < 5; ++trial) expect_jacobian_matches(p, random_point(p, rng), 1e-6);
}

TEST(FhocpGradient, LargeTurnRatesUseTheClosedFormBranch) {
  // |omega h| >= 0.5 takes the closed-form coefficients, not the series.
  const Scenario s = example(1);
  LocalFhocpData d = local_fhocp_data(s, 1, 0.0, initial_estimates(s));
  d.limits.omega_max = 8.0;  // omega h up to 0.8 with h = 0.1 s
  const LocalFhocp p(d);
  std::mt19937_64 rng(17);
  for (int trial = 0; trial < 5; ++trial) expect_gradient_matches(p, random_point(p, rng), 1e-6);
}

TEST(FhocpGradient, CentralProblemGradientAndJacobianForBothZoneModels) {
  std::mt19937_64 rng(19);
  for (ZoneModel model : {ZoneModel::kPaperPenalty, ZoneModel::kClearanceConstraint}) {
    Scenario s = example(3);
    s.zone_model = model;
    std::vector<UnicycleState<double>> states;
    for (const AgentSpec& a : s.agents) states.push_back(a.initial_state);
    const NoFlyZone& zone = s.zones[0];
    states[0] = {zone.center.x() - zone.d_safe + 100.0, zone.center.y() - 300.0, 0.1, 150.0};
    const CentralFhocp p(central_fhocp_data(s, 0.0, states));
    for (int trial = 0; trial < 3; ++trial) {
      const Vector x = random_point(p, rng);
      expect_gradient_matches(p, x, 1e-6);
      expect_jacobian_matches(p, x, 1e-6);
    }
  }
}

}  // namespace
}  // namespace etdmpc::problems

namespace etdmpc::problems {
namespace {

// The costs the library's files record were computed by the default build: it reproduces them
// bit for bit. The fast-kernels build (prediction.hpp's kHeadingRecurrence) may not, and states
// how far it may be off: kFastKernelsCostTolerance, relative (docs/benchmarks.md).
constexpr double kFastKernelsCostTolerance = 1e-9;

void expect_recorded_cost(double cost, double recorded, const std::string& name) {
  if constexpr (kHeadingRecurrence) {
    EXPECT_LE(std::abs(cost - recorded), kFastKernelsCostTolerance * std::abs(recorded)) << name;
  } else {
    EXPECT_EQ(cost, recorded) << name;
  }
}

TEST(FhocpLibrary, EveryShippedProblemEvaluatesToItsRecordedCosts) {
  const auto files = fhocp_files_in(std::string(ETDMPC_SOURCE_DIR) + "/data/fhocp");
  ASSERT_GE(files.size(), 30u);
  for (const std::string& name : files) {
    const FhocpFile f = read_fhocp_file(name);
    const LocalFhocp p(f.data);
    expect_recorded_cost(p.cost(f.recorded.x), f.recorded.cost, name);
    expect_recorded_cost(p.cost(f.best_known.x), f.best_known.cost, name);
    EXPECT_LE(f.best_known.cost, f.recorded.cost) << name;
    EXPECT_LE(p.max_violation(f.best_known.x), 1e-6) << name;
    EXPECT_FALSE(f.best_known.found_by.empty()) << name;
  }
}

}  // namespace
}  // namespace etdmpc::problems
