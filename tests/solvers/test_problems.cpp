#include "tests/solvers/test_problems.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

namespace etdmpc::solvers::test_problems {
namespace {

using Vector = Eigen::VectorXd;

Vector constant(int n, double value) { return Vector::Constant(n, value); }

}  // namespace

TestProblem::TestProblem(std::string name, Vector lower, Vector upper, int num_inequalities,
                         int num_equalities)
    : Problem(std::move(lower), std::move(upper), num_inequalities, num_equalities),
      name_(std::move(name)) {}

void TestProblem::set_solution(Vector solution, double optimal_cost) {
  solution_ = std::move(solution);
  optimal_cost_ = optimal_cost;
}

// ---- Sphere ----------------------------------------------------------------------------------

Sphere::Sphere(int n, double bound)
    : TestProblem("sphere-" + std::to_string(n), constant(n, -bound), constant(n, bound)) {
  set_solution(Vector::Zero(n), 0.0);
}

double Sphere::cost(const ConstVectorRef& x) const { return x.squaredNorm(); }

double Sphere::cost_and_gradient(const ConstVectorRef& x, VectorRef gradient) const {
  gradient = 2.0 * x;
  return x.squaredNorm();
}

void Sphere::cost_batch(const ConstMatrixRef& points, VectorRef costs) const {
  // A real batch override (not the default loop), so that backends exercise both paths.
  costs = points.colwise().squaredNorm().transpose();
}

// ---- Rosenbrock ------------------------------------------------------------------------------

Rosenbrock::Rosenbrock(int n, double bound)
    : TestProblem("rosenbrock-" + std::to_string(n), constant(n, -bound), constant(n, bound)) {
  if (n < 2) throw std::invalid_argument("Rosenbrock: n must be >= 2");
  set_solution(Vector::Ones(n), 0.0);
}

double Rosenbrock::cost(const ConstVectorRef& x) const {
  double f = 0.0;
  for (Eigen::Index i = 0; i + 1 < x.size(); ++i) {
    const double a = x[i + 1] - x[i] * x[i];
    const double b = 1.0 - x[i];
    f += 100.0 * a * a + b * b;
  }
  return f;
}

double Rosenbrock::cost_and_gradient(const ConstVectorRef& x, VectorRef gradient) const {
  gradient.setZero();
  double f = 0.0;
  for (Eigen::Index i = 0; i + 1 < x.size(); ++i) {
    const double a = x[i + 1] - x[i] * x[i];
    const double b = 1.0 - x[i];
    f += 100.0 * a * a + b * b;
    gradient[i] += -400.0 * x[i] * a - 2.0 * b;
    gradient[i + 1] += 200.0 * a;
  }
  return f;
}

// ---- BoundedQuadratic ------------------------------------------------------------------------

BoundedQuadratic::BoundedQuadratic()
    : BoundedQuadratic((Vector(3) << 2.0, -3.0, 0.5).finished(), constant(3, -1.0),
                       constant(3, 1.0)) {}

BoundedQuadratic::BoundedQuadratic(Vector center, Vector lower, Vector upper)
    : TestProblem("bounded-quadratic", std::move(lower), std::move(upper)),
      center_(std::move(center)) {
  if (center_.size() != dimension()) {
    throw std::invalid_argument("BoundedQuadratic: center and bounds differ in size");
  }
  Vector x = center_.cwiseMax(this->lower()).cwiseMin(this->upper());
  const double f = (x - center_).squaredNorm();
  set_solution(std::move(x), f);
}

double BoundedQuadratic::cost(const ConstVectorRef& x) const { return (x - center_).squaredNorm(); }

double BoundedQuadratic::cost_and_gradient(const ConstVectorRef& x, VectorRef gradient) const {
  gradient = 2.0 * (x - center_);
  return (x - center_).squaredNorm();
}

// ---- DiskLinear ------------------------------------------------------------------------------

DiskLinear::DiskLinear(double center, double radius)
    : TestProblem(radius < 0.1 ? "tiny-disk-linear" : "disk-linear", constant(2, -2.0),
                  constant(2, 2.0), 1, 0),
      center_(center),
      radius_(radius) {
  if (!(radius > 0.0) || std::abs(center) + radius > 2.0) {
    throw std::invalid_argument("DiskLinear: the disk must lie inside [-2, 2]^2");
  }
  // The analytic minimiser rounds to a point just outside the disk (c ~ +2e-16 for the unit
  // disk); step towards the centre one ulp at a time until it is feasible in floating point.
  double coordinate = center - radius / std::sqrt(2.0);
  Vector x = constant(2, coordinate);
  Vector c(1);
  inequalities(x, c);
  while (c[0] > 0.0) {
    coordinate = std::nextafter(coordinate, center);
    x.setConstant(coordinate);
    inequalities(x, c);
  }
  set_solution(x, 2.0 * center - std::sqrt(2.0) * radius);
}

double DiskLinear::cost(const ConstVectorRef& x) const { return x[0] + x[1]; }

double DiskLinear::cost_and_gradient(const ConstVectorRef& x, VectorRef gradient) const {
  gradient.setOnes();
  return x[0] + x[1];
}

void DiskLinear::inequalities(const ConstVectorRef& x, VectorRef c) const {
  const double a = x[0] - center_;
  const double b = x[1] - center_;
  c[0] = a * a + b * b - radius_ * radius_;
}

void DiskLinear::inequality_jacobian(const ConstVectorRef& x, MatrixRef jacobian) const {
  jacobian(0, 0) = 2.0 * (x[0] - center_);
  jacobian(0, 1) = 2.0 * (x[1] - center_);
}

// ---- LineQuadratic ---------------------------------------------------------------------------

LineQuadratic::LineQuadratic()
    : TestProblem("line-quadratic", constant(2, -2.0), constant(2, 2.0), 0, 1) {
  set_solution(constant(2, 0.5), 0.5);
}

double LineQuadratic::cost(const ConstVectorRef& x) const { return x.squaredNorm(); }

double LineQuadratic::cost_and_gradient(const ConstVectorRef& x, VectorRef gradient) const {
  gradient = 2.0 * x;
  return x.squaredNorm();
}

void LineQuadratic::equalities(const ConstVectorRef& x, VectorRef d) const {
  d[0] = x[0] + x[1] - 1.0;
}

std::vector<std::unique_ptr<TestProblem>> standard_problems() {
  std::vector<std::unique_ptr<TestProblem>> problems;
  problems.push_back(std::make_unique<Sphere>());
  problems.push_back(std::make_unique<Rosenbrock>(2));
  problems.push_back(std::make_unique<Rosenbrock>(4));
  problems.push_back(std::make_unique<BoundedQuadratic>());
  problems.push_back(std::make_unique<DiskLinear>());
  problems.push_back(std::make_unique<LineQuadratic>());
  return problems;
}

// ---- pathological problems -------------------------------------------------------------------

NoFeasiblePoint::NoFeasiblePoint() : Problem(constant(2, -1.0), constant(2, 1.0), 1, 0) {}

double NoFeasiblePoint::cost(const ConstVectorRef& x) const { return x.squaredNorm(); }

void NoFeasiblePoint::inequalities(const ConstVectorRef& x, VectorRef c) const {
  c[0] = 1.0 + x.squaredNorm();
}

ThrowingProblem::ThrowingProblem(std::string message, std::int64_t good_calls, int n)
    : Problem(constant(n, -1.0), constant(n, 1.0)),
      message_(std::move(message)),
      good_calls_(good_calls) {}

double ThrowingProblem::cost(const ConstVectorRef& x) const {
  if (calls_++ >= good_calls_) throw std::runtime_error(message_);
  return x.squaredNorm();
}

NanProblem::NanProblem(double nan_above, int n)
    : Problem(constant(n, -5.0), constant(n, 5.0)), nan_above_(nan_above) {}

double NanProblem::cost(const ConstVectorRef& x) const {
  return x[0] > nan_above_ ? std::numeric_limits<double>::quiet_NaN() : x.squaredNorm();
}

// ---- RecordingProblem ------------------------------------------------------------------------

RecordingProblem::RecordingProblem(const Problem& inner)
    : Problem(inner.lower(), inner.upper(), inner.num_inequalities(), inner.num_equalities()),
      inner_(inner) {}

double RecordingProblem::cost(const ConstVectorRef& x) const {
  const double f = inner_.cost(x);
  ++single_calls_;
  points_.emplace_back(x);
  costs_.push_back(f);
  return f;
}

double RecordingProblem::cost_and_gradient(const ConstVectorRef& x, VectorRef gradient) const {
  const double f = inner_.cost_and_gradient(x, gradient);
  ++single_calls_;
  points_.emplace_back(x);
  costs_.push_back(f);
  return f;
}

void RecordingProblem::inequalities(const ConstVectorRef& x, VectorRef c) const {
  inner_.inequalities(x, c);
}

void RecordingProblem::inequality_jacobian(const ConstVectorRef& x, MatrixRef jacobian) const {
  inner_.inequality_jacobian(x, jacobian);
}

void RecordingProblem::equalities(const ConstVectorRef& x, VectorRef d) const {
  inner_.equalities(x, d);
}

void RecordingProblem::cost_batch(const ConstMatrixRef& points, VectorRef costs) const {
  inner_.cost_batch(points, costs);
  batch_sizes_.push_back(points.cols());
  for (Eigen::Index k = 0; k < points.cols(); ++k) {
    points_.emplace_back(points.col(k));
    costs_.push_back(costs[k]);
  }
}

void RecordingProblem::clear() {
  points_.clear();
  costs_.clear();
  batch_sizes_.clear();
  single_calls_ = 0;
}

}  // namespace etdmpc::solvers::test_problems
