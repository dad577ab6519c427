#pragma once
// The UAV model (1): a unicycle in the plane, state z = [px, py, theta, v], control u = [a, omega]:
//   px' = v cos(theta),  py' = v sin(theta),  theta' = omega,  v' = a.
// Over an interval of length t with constant control the motion has a closed form (below);
// RK4 is kept as an independent cross-check. Templated on the scalar type so that automatic
// differentiation can run through it.
#include <cmath>

namespace etdmpc::problems {

template <typename T>
struct UnicycleState {
  T px{}, py{}, theta{}, v{};
};

template <typename T>
struct UnicycleControl {
  T a{}, omega{};
};

/// Control and state limits: |a| <= a_max, |omega| <= omega_max, v_min <= v <= v_max.
struct UnicycleLimits {
  double a_max = 10.0;      ///< m/s^2
  double omega_max = 0.15;  ///< rad/s
  double v_min = 60.0;      ///< m/s (stall)
  double v_max = 250.0;     ///< m/s
};

/// The right-hand side of (1).
template <typename T>
UnicycleState<T> unicycle_derivative(const UnicycleState<T>& z, const UnicycleControl<T>& u) {
  using std::cos;
  using std::sin;
  return {z.v * cos(z.theta), z.v * sin(z.theta), u.omega, u.a};
}

/// Coefficients of the displacement over an interval of length t with constant (a, omega),
/// in the frame of the initial heading. With phi = omega t,
///   displacement = v0 t (c1 + i s1) + a t^2 (c2 + i s2),
///   c1 + i s1 = integral_0^1 exp(i phi u) du,  c2 + i s2 = integral_0^1 u exp(i phi u) du,
/// and (cos phi, sin phi) = (1 - phi s1, phi c1). For |phi| < kSeriesLimit the Taylor series is
/// used (smooth and exact through omega = 0, no cancellation); otherwise the closed form.
template <typename T>
struct IntervalCoefficients {
  T c1, s1, c2, s2, cos_phi, sin_phi;
};

inline constexpr double kSeriesLimit = 0.5;

namespace detail {
constexpr double factorial(int n) { return n <= 1 ? 1.0 : n * factorial(n - 1); }
inline constexpr int kSeriesTerms = 9;  // first omitted term < 0.5^18 / 18! ~ 6e-22
struct SeriesTable {
  double c1[kSeriesTerms], s1[kSeriesTerms], c2[kSeriesTerms], s2[kSeriesTerms];
};
// c1 = sum (-1)^n phi^2n / (2n+1)!         s1 = phi * sum (-1)^n phi^2n / (2n+2)!
// c2 = sum (-1)^n phi^2n / ((2n)! (2n+2))  s2 = phi * sum (-1)^n phi^2n / ((2n+1)! (2n+3))
constexpr SeriesTable make_series_table() {
  SeriesTable t{};
  for (int n = 0; n < kSeriesTerms; ++n) {
    const double sign = (n % 2 == 0) ? 1.0 : -1.0;
    t.c1[n] = sign / factorial(2 * n + 1);
    t.s1[n] = sign / factorial(2 * n + 2);
    t.c2[n] = sign / (factorial(2 * n) * (2 * n + 2));
    t.s2[n] = sign / (factorial(2 * n + 1) * (2 * n + 3));
  }
  return t;
}
inline constexpr SeriesTable kSeries = make_series_table();
}  // namespace detail

template <typename T>
IntervalCoefficients<T> interval_coefficients(const T& phi) {
  using std::abs;
  using std::cos;
  using std::sin;
  IntervalCoefficients<T> k;
  if (abs(phi) < kSeriesLimit) {
    const T q = phi * phi;
    T c1 = T(0), s1 = T(0), c2 = T(0), s2 = T(0);
    for (int n = detail::kSeriesTerms - 1; n >= 0; --n) {  // Horner in phi^2
      c1 = c1 * q + detail::kSeries.c1[n];
      s1 = s1 * q + detail::kSeries.s1[n];
      c2 = c2 * q + detail::kSeries.c2[n];
      s2 = s2 * q + detail::kSeries.s2[n];
    }
    k.c1 = c1;
    k.s1 = s1 * phi;
    k.c2 = c2;
    k.s2 = s2 * phi;
    k.sin_phi = phi * k.c1;
    k.cos_phi = T(1) - phi * k.s1;
  } else {
    const T c = cos(phi), s = sin(phi);
    k.c1 = s / phi;
    k.s1 = (T(1) - c) / phi;
    k.c2 = s / phi + (c - T(1)) / (phi * phi);
    k.s2 = -c / phi + s / (phi * phi);
    k.cos_phi = c;
    k.sin_phi = s;
  }
  return k;
}

/// The second moment c3 + i s3 = integral_0^1 u^2 exp(i phi u) du, which the exact gradient
/// needs: d/dphi (c1 + i s1) = i (c2 + i s2) and d/dphi (c2 + i s2) = i (c3 + i s3). Series for
/// |phi| < kSeriesLimit (c3 = sum (-1)^n phi^2n / ((2n)! (2n+3)),
/// s3 = phi sum (-1)^n phi^2n / ((2n+1)! (2n+4))), otherwise by parts:
/// c3 = (sin phi - 2 s2) / phi, s3 = (2 c2 - cos phi) / phi.
struct SecondMoment {
  double c3, s3;
};

namespace detail {
struct SecondMomentTable {
  double c3[kSeriesTerms], s3[kSeriesTerms];
};
constexpr SecondMomentTable make_second_moment_table() {
  SecondMomentTable t{};
  for (int n = 0; n < kSeriesTerms; ++n) {
    const double sign = (n % 2 == 0) ? 1.0 : -1.0;
    t.c3[n] = sign / (factorial(2 * n) * (2 * n + 3));
    t.s3[n] = sign / (factorial(2 * n + 1) * (2 * n + 4));
  }
  return t;
}
inline constexpr SecondMomentTable kSecondMoment = make_second_moment_table();
}  // namespace detail

inline SecondMoment interval_second_moment(double phi, const IntervalCoefficients<double>& k) {
  if (std::abs(phi) < kSeriesLimit) {
    const double q = phi * phi;
    double c3 = 0.0, s3 = 0.0;
    for (int n = detail::kSeriesTerms - 1; n >= 0; --n) {
      c3 = c3 * q + detail::kSecondMoment.c3[n];
      s3 = s3 * q + detail::kSecondMoment.s3[n];
    }
    return {c3, s3 * phi};
  }
  return {(k.sin_phi - 2.0 * k.s2) / phi, (2.0 * k.c2 - k.cos_phi) / phi};
}

/// Exact propagation of (1) over `t` seconds with constant control u.
template <typename T>
UnicycleState<T> propagate(const UnicycleState<T>& z, const UnicycleControl<T>& u, double t) {
  using std::cos;
  using std::sin;
  const IntervalCoefficients<T> k = interval_coefficients<T>(u.omega * t);
  const T along = z.v * t * k.c1 + u.a * (t * t) * k.c2;   // along the initial heading
  const T across = z.v * t * k.s1 + u.a * (t * t) * k.s2;  // to its left
  const T ct = cos(z.theta), st = sin(z.theta);
  return {z.px + ct * along - st * across, z.py + st * along + ct * across, z.theta + u.omega * t,
          z.v + u.a * t};
}

/// Classical fourth-order Runge-Kutta over `t` seconds in `steps` equal steps: the cross-check.
template <typename T>
UnicycleState<T> propagate_rk4(const UnicycleState<T>& z, const UnicycleControl<T>& u, double t,
                               int steps) {
  const double h = t / steps;
  auto axpy = [](const UnicycleState<T>& x, double s, const UnicycleState<T>& d) {
    return UnicycleState<T>{x.px + s * d.px, x.py + s * d.py, x.theta + s * d.theta, x.v + s * d.v};
  };
  UnicycleState<T> x = z;
  for (int i = 0; i < steps; ++i) {
    const auto k1 = unicycle_derivative(x, u);
    const auto k2 = unicycle_derivative(axpy(x, h / 2, k1), u);
    const auto k3 = unicycle_derivative(axpy(x, h / 2, k2), u);
    const auto k4 = unicycle_derivative(axpy(x, h, k3), u);
    x = {x.px + h / 6 * (k1.px + 2 * k2.px + 2 * k3.px + k4.px),
         x.py + h / 6 * (k1.py + 2 * k2.py + 2 * k3.py + k4.py),
         x.theta + h / 6 * (k1.theta + 2 * k2.theta + 2 * k3.theta + k4.theta),
         x.v + h / 6 * (k1.v + 2 * k2.v + 2 * k3.v + k4.v)};
  }
  return x;
}

/// The control clipped to the limits (the plant applies only what the actuators allow).
inline UnicycleControl<double> clip(const UnicycleControl<double>& u, const UnicycleLimits& l) {
  auto clamp = [](double x, double m) { return x < -m ? -m : (x > m ? m : x); };
  return {clamp(u.a, l.a_max), clamp(u.omega, l.omega_max)};
}

}  // namespace etdmpc::problems
