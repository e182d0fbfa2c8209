// Jet<N>: truncated Taylor arithmetic. Derivatives of the elementary functions against their
// closed forms, of compositions against finite differences, algebraic identities, and the
// smooth steps written with jets.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <ommpc/reference/jet.hpp>
#include <ommpc/reference/library.hpp>
#include <random>

namespace ommpc::reference {
namespace {

using J = Jet<4>;
constexpr double kPi = 3.14159265358979323846;

double factorial(int k) {
  double f = 1.0;
  for (int i = 2; i <= k; ++i) f *= i;
  return f;
}

void expectDerivatives(const J& j, const std::array<double, 5>& d, double rel, const char* what) {
  for (int k = 0; k <= 4; ++k) {
    EXPECT_NEAR(j.derivative(k), d[k], rel * (1.0 + std::abs(d[k]))) << what << ", order " << k;
  }
}

TEST(Jet, VariableConstantAndRoundTrip) {
  const J t = J::variable(1.7);
  expectDerivatives(t, {1.7, 1.0, 0.0, 0.0, 0.0}, 0.0, "t");
  const J c(3.0);
  expectDerivatives(c, {3.0, 0.0, 0.0, 0.0, 0.0}, 0.0, "constant");
  const J r = J::fromDerivatives({1.0, -2.0, 6.0, 24.0, -120.0});
  expectDerivatives(r, {1.0, -2.0, 6.0, 24.0, -120.0}, 1e-15, "fromDerivatives");
  EXPECT_DOUBLE_EQ(r.coeff(4), -120.0 / 24.0);
}

TEST(Jet, ElementaryFunctionsMatchClosedForms) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> ut(0.3, 2.5);
  for (int trial = 0; trial < 20; ++trial) {
    const double t = ut(rng), a = ut(rng) - 1.4;
    const J x = J::variable(t);
    std::array<double, 5> d{};
    // sin(a t), cos(a t): a^k sin(a t + kπ/2)
    for (int k = 0; k <= 4; ++k) d[k] = std::pow(a, k) * std::sin(a * t + k * kPi / 2);
    expectDerivatives(sin(a * x), d, 1e-13, "sin");
    for (int k = 0; k <= 4; ++k) d[k] = std::pow(a, k) * std::cos(a * t + k * kPi / 2);
    expectDerivatives(cos(a * x), d, 1e-13, "cos");
    // exp(a t)
    for (int k = 0; k <= 4; ++k) d[k] = std::pow(a, k) * std::exp(a * t);
    expectDerivatives(exp(a * x), d, 1e-13, "exp");
    // log t: (−1)^{k−1} (k−1)!/t^k
    d[0] = std::log(t);
    for (int k = 1; k <= 4; ++k) d[k] = std::pow(-1.0, k - 1) * factorial(k - 1) / std::pow(t, k);
    expectDerivatives(log(x), d, 1e-13, "log");
    // 1/t: (−1)^k k!/t^{k+1}
    for (int k = 0; k <= 4; ++k) d[k] = std::pow(-1.0, k) * factorial(k) / std::pow(t, k + 1);
    expectDerivatives(1.0 / x, d, 1e-13, "1/t");
    // t^p and sqrt t: p(p−1)…(p−k+1) t^{p−k}
    for (double p : {0.5, -1.3, 2.7}) {
      double fall = 1.0;
      for (int k = 0; k <= 4; ++k) {
        d[k] = fall * std::pow(t, p - k);
        fall *= p - k;
      }
      expectDerivatives(pow(x, p), d, 1e-12, "pow");
      if (p == 0.5) expectDerivatives(sqrt(x), d, 1e-12, "sqrt");
    }
    // atan(t) = atan2(t, 1): 1/(1+t²), −2t/(1+t²)², (6t²−2)/(1+t²)³, 24t(1−t²)/(1+t²)⁴
    const double q = 1.0 + t * t;
    d = {std::atan(t), 1.0 / q, -2.0 * t / (q * q), (6.0 * t * t - 2.0) / (q * q * q),
         24.0 * t * (1.0 - t * t) / (q * q * q * q)};
    expectDerivatives(atan2(x, J(1.0)), d, 1e-12, "atan2");
    // integer powers
    for (int k = 0; k <= 4; ++k) {
      d[k] = k <= 5 ? factorial(5) / factorial(5 - k) * std::pow(t, 5 - k) : 0.0;
    }
    expectDerivatives(powi(x, 5), d, 1e-13, "powi");
  }
}

// A composite formula f(t) evaluated in doubles, and its jet; derivatives against Richardson-
// extrapolated central differences.
template <class T>
T composite(const T& t) {
  const T s = sin(2.0 * t + 0.3);
  return s * exp(0.4 * t) / (1.0 + t * t) + sqrt(t + 2.0) - log(t + 3.0) * cos(t) +
         atan2(t - 0.5, 1.0 + 0.2 * t * t) + pow(t + 1.5, 1.7);
}
double compositeD(double t) {
  using std::atan2, std::cos, std::exp, std::log, std::pow, std::sin, std::sqrt;
  const double s = sin(2.0 * t + 0.3);
  return s * exp(0.4 * t) / (1.0 + t * t) + sqrt(t + 2.0) - log(t + 3.0) * cos(t) +
         atan2(t - 0.5, 1.0 + 0.2 * t * t) + pow(t + 1.5, 1.7);
}

// k-th derivative by central differences with step h (orders 1..4).
double centralDiff(const std::function<double(double)>& f, double t, int k, double h) {
  switch (k) {
    case 1:
      return (f(t + h) - f(t - h)) / (2 * h);
    case 2:
      return (f(t + h) - 2 * f(t) + f(t - h)) / (h * h);
    case 3:
      return (f(t + 2 * h) - 2 * f(t + h) + 2 * f(t - h) - f(t - 2 * h)) / (2 * h * h * h);
    default:
      return (f(t + 2 * h) - 4 * f(t + h) + 6 * f(t) - 4 * f(t - h) + f(t - 2 * h)) /
             (h * h * h * h);
  }
}
double richardson(const std::function<double(double)>& f, double t, int k, double h) {
  return (4.0 * centralDiff(f, t, k, h / 2) - centralDiff(f, t, k, h)) / 3.0;
}

TEST(Jet, CompositionMatchesFiniteDifferences) {
  for (double t : {-0.7, 0.0, 0.4, 1.3, 2.2}) {
    const J j = composite(J::variable(t));
    EXPECT_NEAR(j.value(), compositeD(t), 1e-14);
    const double tol[5] = {0, 1e-8, 1e-6, 1e-4, 5e-3};
    const double steps[5] = {0, 1e-3, 1e-3, 4e-3, 2e-2};
    for (int k = 1; k <= 4; ++k) {
      const double fd = richardson(compositeD, t, k, steps[k]);
      EXPECT_NEAR(j.derivative(k), fd, tol[k] * (1.0 + std::abs(fd)))
          << "t = " << t << " k = " << k;
    }
  }
}

TEST(Jet, AlgebraicIdentities) {
  const J x = 0.3 + 1.2 * J::variable(0.8) - 0.1 * powi(J::variable(0.8), 3);
  J s, c;
  sincos(x, s, c);
  const J one = s * s + c * c;
  expectDerivatives(one, {1.0, 0.0, 0.0, 0.0, 0.0}, 1e-14, "sin²+cos²");
  const J e = exp(log(x));
  const J sq = sqrt(x) * sqrt(x);
  const J dv = (x / (x + 2.0)) * (x + 2.0);
  const J pw = pow(x, 3.0);
  const J cube = x * x * x;
  for (int k = 0; k <= 4; ++k) {
    EXPECT_NEAR(e.derivative(k), x.derivative(k), 1e-13) << k;
    EXPECT_NEAR(sq.derivative(k), x.derivative(k), 1e-13) << k;
    EXPECT_NEAR(dv.derivative(k), x.derivative(k), 1e-13) << k;
    EXPECT_NEAR(pw.derivative(k), cube.derivative(k), 1e-12) << k;
  }
  // the scalar operators agree with the jet ones
  const J a = 2.0 - x, b = J(2.0) - x, m = x / 4.0, n = x * J(0.25), r = 2.0 / x, q = J(2.0) / x;
  for (int k = 0; k <= 4; ++k) {
    EXPECT_DOUBLE_EQ(a.coeff(k), b.coeff(k));
    EXPECT_DOUBLE_EQ(m.coeff(k), n.coeff(k));
    EXPECT_NEAR(r.coeff(k), q.coeff(k), 1e-15 * (1 + std::abs(q.coeff(k))));
  }
  // differentiated(): coefficients 0..N−1 of the derivative
  const J d = x.differentiated();
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(d.derivative(k), x.derivative(k + 1), 1e-14);
}

TEST(SmoothStep, EndpointsAndIntegrals) {
  EXPECT_EQ(smoothStep(0.0), 0.0);
  EXPECT_EQ(smoothStep(1.0), 1.0);
  EXPECT_EQ(smoothStep(-1.0), 0.0);
  EXPECT_EQ(smoothStep(2.0), 1.0);
  EXPECT_NEAR(smoothStep(0.5), 0.5, 1e-15);  // odd symmetry about ½
  EXPECT_NEAR(smoothStepIntegral(1.0), 0.5, 1e-15);
  EXPECT_NEAR(smoothStepIntegral2(1.0), 3.0 / 22.0, 1e-15);
  // derivatives 1..4 vanish at both ends (C⁴): approaching from inside
  for (double x : {1e-7, 1.0 - 1e-7}) {
    const J s = smoothStep(J::variable(x));
    for (int k = 1; k <= 4; ++k) EXPECT_LE(std::abs(s.derivative(k)), 1e-2) << x << " " << k;
  }
  // S₁' = S and S₂' = S₁ everywhere (also beyond 1), and both are continuous at 1
  for (double x : {0.1, 0.37, 0.5, 0.9, 1.0 - 1e-12, 1.0 + 1e-12, 1.6}) {
    const J s1 = smoothStepIntegral(J::variable(x));
    const J s2 = smoothStepIntegral2(J::variable(x));
    EXPECT_NEAR(s1.derivative(1), smoothStep(x), 1e-12) << x;
    EXPECT_NEAR(s2.derivative(1), smoothStepIntegral(x), 1e-12) << x;
    const J s = smoothStep(J::variable(x));
    for (int k = 1; k <= 3; ++k) {
      EXPECT_NEAR(s1.derivative(k + 1), s.derivative(k), 1e-9) << x << " " << k;
    }
  }
  // monotone on [0, 1]
  double prev = 0.0;
  for (int i = 1; i <= 100; ++i) {
    const double v = smoothStep(i / 100.0);
    EXPECT_GE(v, prev);
    prev = v;
  }
}

TEST(SmoothStep, RampedPhaseIsContinuousWithItsDerivatives) {
  const RampedPhase ph{1.0, 5.0, 0.8};
  EXPECT_DOUBLE_EQ(ph.total(), 3.2);
  EXPECT_EQ(ph.integral(0.5), 0.0);
  EXPECT_DOUBLE_EQ(ph.integral(6.0), 3.2);
  for (double tb : {1.0, 1.8, 4.2, 5.0}) {  // the joints
    const J a = ph.integral(J::variable(tb - 1e-9));
    const J b = ph.integral(J::variable(tb + 1e-9));
    for (int k = 0; k <= 4; ++k) {
      EXPECT_NEAR(a.derivative(k), b.derivative(k), 1e-5) << "t = " << tb << " k = " << k;
    }
  }
  // the rate is 1 in the middle
  EXPECT_NEAR(ph.integral(J::variable(3.0)).derivative(1), 1.0, 1e-15);
}

}  // namespace
}  // namespace ommpc::reference
