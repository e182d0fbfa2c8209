#pragma once
/// \file jet.hpp
/// Truncated Taylor arithmetic ("jets") for writing trajectories as formulas.
///
/// A `Jet<N>` represents a smooth function of time near a point t₀ by its normalized Taylor
/// coefficients c_k = f⁽ᵏ⁾(t₀)/k!, k = 0..N. Arithmetic on jets is exact to order N (it is the
/// arithmetic of polynomials modulo t^{N+1}); the elementary functions use the usual recurrences
/// on normalized coefficients (each O(N²), no allocation, no finite differences). Starting from
/// the time variable `Jet<4>::variable(t)` = (t, 1, 0, 0, 0), any formula built from +, −, ×, ÷,
/// sin, cos, exp, log, sqrt, pow, atan2 yields its value and first N derivatives at t:
///
///     using J = ommpc::reference::Jet<4>;
///     J t = J::variable(1.5);
///     J x = 2.0 * cos(3.0 * t);          // x.derivative(4) = 162 cos(4.5)
///
/// Domains are those of the underlying functions at the expansion point: log and pow need a
/// positive value, sqrt a positive value (its derivatives are infinite at 0), ÷ a non-zero
/// divisor, atan2 (y, x) ≠ (0, 0). Outside them the result is ±∞/NaN as for doubles; the
/// trajectory classes validate their parameters so that this cannot happen on their path.
#include <array>
#include <cmath>

namespace ommpc::reference {

template <int N>
class Jet {
  static_assert(N >= 0 && N <= 16, "Jet<N>: 0 <= N <= 16");

 public:
  static constexpr int kOrder = N;

  /// The zero function.
  constexpr Jet() : c_{} {}
  /// A constant (implicit, so that `2.0 * t + 1.0` and `Jet x = 1.0` read naturally).
  constexpr Jet(double value) : c_{} { c_[0] = value; }  // NOLINT(google-explicit-constructor)

  /// The independent variable at t: value t, first derivative 1.
  static constexpr Jet variable(double t) {
    Jet j(t);
    if constexpr (N >= 1) j.c_[1] = 1.0;
    return j;
  }
  /// A jet from derivatives d[k] = f⁽ᵏ⁾(t₀).
  static Jet fromDerivatives(const std::array<double, N + 1>& d) {
    Jet j;
    double fact = 1.0;
    for (int k = 0; k <= N; ++k) {
      if (k > 0) fact *= k;
      j.c_[k] = d[k] / fact;
    }
    return j;
  }

  constexpr double value() const { return c_[0]; }
  /// Normalized coefficient c_k = f⁽ᵏ⁾/k!.
  constexpr double coeff(int k) const { return c_[k]; }
  constexpr double& coeff(int k) { return c_[k]; }
  /// The k-th derivative f⁽ᵏ⁾(t₀) = k! c_k (0 ≤ k ≤ N).
  constexpr double derivative(int k) const {
    double fact = 1.0;
    for (int i = 2; i <= k; ++i) fact *= i;
    return fact * c_[k];
  }

  // ---- arithmetic ----
  constexpr Jet operator-() const {
    Jet r;
    for (int k = 0; k <= N; ++k) r.c_[k] = -c_[k];
    return r;
  }
  constexpr Jet& operator+=(const Jet& o) {
    for (int k = 0; k <= N; ++k) c_[k] += o.c_[k];
    return *this;
  }
  constexpr Jet& operator-=(const Jet& o) {
    for (int k = 0; k <= N; ++k) c_[k] -= o.c_[k];
    return *this;
  }
  constexpr Jet& operator+=(double s) {
    c_[0] += s;
    return *this;
  }
  constexpr Jet& operator-=(double s) {
    c_[0] -= s;
    return *this;
  }
  constexpr Jet& operator*=(double s) {
    for (int k = 0; k <= N; ++k) c_[k] *= s;
    return *this;
  }
  constexpr Jet& operator/=(double s) {
    for (int k = 0; k <= N; ++k) c_[k] /= s;
    return *this;
  }
  /// Cauchy product: (ab)_k = Σ_{i≤k} a_i b_{k−i}.
  constexpr Jet& operator*=(const Jet& o) {
    Jet r;
    for (int k = 0; k <= N; ++k) {
      double s = 0.0;
      for (int i = 0; i <= k; ++i) s += c_[i] * o.c_[k - i];
      r.c_[k] = s;
    }
    *this = r;
    return *this;
  }
  /// Division: q_k = (a_k − Σ_{i=1..k} b_i q_{k−i}) / b_0.
  constexpr Jet& operator/=(const Jet& o) {
    Jet q;
    for (int k = 0; k <= N; ++k) {
      double s = c_[k];
      for (int i = 1; i <= k; ++i) s -= o.c_[i] * q.c_[k - i];
      q.c_[k] = s / o.c_[0];
    }
    *this = q;
    return *this;
  }

  friend constexpr Jet operator+(Jet a, const Jet& b) { return a += b; }
  friend constexpr Jet operator-(Jet a, const Jet& b) { return a -= b; }
  friend constexpr Jet operator*(Jet a, const Jet& b) { return a *= b; }
  friend constexpr Jet operator/(Jet a, const Jet& b) { return a /= b; }
  friend constexpr Jet operator+(Jet a, double s) { return a += s; }
  friend constexpr Jet operator+(double s, Jet a) { return a += s; }
  friend constexpr Jet operator-(Jet a, double s) { return a -= s; }
  friend constexpr Jet operator-(double s, const Jet& a) { return (-a) += s; }
  friend constexpr Jet operator*(Jet a, double s) { return a *= s; }
  friend constexpr Jet operator*(double s, Jet a) { return a *= s; }
  friend constexpr Jet operator/(Jet a, double s) { return a /= s; }
  friend constexpr Jet operator/(double s, const Jet& a) { return Jet(s) /= a; }

  /// The derivative as a jet of the same order; its top coefficient is unknown and set to 0
  /// (only the coefficients 0..N−1 are exact).
  constexpr Jet differentiated() const {
    Jet d;
    for (int k = 0; k < N; ++k) d.c_[k] = (k + 1) * c_[k + 1];
    return d;
  }

 private:
  std::array<double, N + 1> c_;
};

/// sin and cos together: k s_k = Σ_{j=1..k} j a_j c_{k−j},  k c_k = −Σ_{j=1..k} j a_j s_{k−j}.
template <int N>
void sincos(const Jet<N>& a, Jet<N>& s, Jet<N>& c) {
  s = Jet<N>(std::sin(a.value()));
  c = Jet<N>(std::cos(a.value()));
  for (int k = 1; k <= N; ++k) {
    double ss = 0.0, cc = 0.0;
    for (int j = 1; j <= k; ++j) {
      ss += j * a.coeff(j) * c.coeff(k - j);
      cc -= j * a.coeff(j) * s.coeff(k - j);
    }
    s.coeff(k) = ss / k;
    c.coeff(k) = cc / k;
  }
}
template <int N>
Jet<N> sin(const Jet<N>& a) {
  Jet<N> s, c;
  sincos(a, s, c);
  return s;
}
template <int N>
Jet<N> cos(const Jet<N>& a) {
  Jet<N> s, c;
  sincos(a, s, c);
  return c;
}
/// exp: k e_k = Σ_{j=1..k} j a_j e_{k−j}.
template <int N>
Jet<N> exp(const Jet<N>& a) {
  Jet<N> e(std::exp(a.value()));
  for (int k = 1; k <= N; ++k) {
    double s = 0.0;
    for (int j = 1; j <= k; ++j) s += j * a.coeff(j) * e.coeff(k - j);
    e.coeff(k) = s / k;
  }
  return e;
}
/// log (a₀ > 0): l_k = (a_k − (1/k) Σ_{j=1..k−1} j l_j a_{k−j}) / a₀.
template <int N>
Jet<N> log(const Jet<N>& a) {
  Jet<N> l(std::log(a.value()));
  for (int k = 1; k <= N; ++k) {
    double s = 0.0;
    for (int j = 1; j < k; ++j) s += j * l.coeff(j) * a.coeff(k - j);
    l.coeff(k) = (a.coeff(k) - s / k) / a.value();
  }
  return l;
}
/// sqrt (a₀ > 0): r_k = (a_k − Σ_{j=1..k−1} r_j r_{k−j}) / (2 r₀).
template <int N>
Jet<N> sqrt(const Jet<N>& a) {
  Jet<N> r(std::sqrt(a.value()));
  for (int k = 1; k <= N; ++k) {
    double s = a.coeff(k);
    for (int j = 1; j < k; ++j) s -= r.coeff(j) * r.coeff(k - j);
    r.coeff(k) = s / (2.0 * r.value());
  }
  return r;
}
/// a^p for real p (a₀ > 0): k a₀ y_k = Σ_{j=1..k} (p j − (k − j)) a_j y_{k−j}.
template <int N>
Jet<N> pow(const Jet<N>& a, double p) {
  Jet<N> y(std::pow(a.value(), p));
  for (int k = 1; k <= N; ++k) {
    double s = 0.0;
    for (int j = 1; j <= k; ++j) s += (p * j - (k - j)) * a.coeff(j) * y.coeff(k - j);
    y.coeff(k) = s / (k * a.value());
  }
  return y;
}
/// a^n for an integer n ≥ 0 by repeated squaring (any a₀, including 0).
template <int N>
Jet<N> powi(Jet<N> a, int n) {
  Jet<N> r(1.0);
  while (n > 0) {
    if (n & 1) r *= a;
    a *= a;
    n >>= 1;
  }
  return r;
}
/// atan2(y, x) with the value of std::atan2 and θ' = (x y' − y x') / (x² + y²).
template <int N>
Jet<N> atan2(const Jet<N>& y, const Jet<N>& x) {
  Jet<N> th(std::atan2(y.value(), x.value()));
  if constexpr (N >= 1) {
    const Jet<N> q = (x * y.differentiated() - y * x.differentiated()) / (x * x + y * y);
    for (int k = 1; k <= N; ++k) th.coeff(k) = q.coeff(k - 1) / k;
  }
  return th;
}

}  // namespace ommpc::reference
