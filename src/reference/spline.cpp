#include "ommpc/reference/spline.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "../util/text.hpp"
#include "ommpc/errors.hpp"

namespace ommpc::reference {
namespace {
using detail::formatNumber;

constexpr int kCoefficients = kMaxPolynomialDegree + 1;

/// k!/(k − r)! for k = 0..9, r = 0..4 (0 when r > k).
struct FallingFactorials {
  std::array<std::array<double, kMaxDerivative + 1>, kCoefficients> v{};
  constexpr FallingFactorials() {
    for (int k = 0; k < kCoefficients; ++k) {
      for (int r = 0; r <= kMaxDerivative; ++r) {
        double f = r <= k ? 1.0 : 0.0;
        for (int i = 0; i < r && r <= k; ++i) f *= static_cast<double>(k - i);
        v[k][r] = f;
      }
    }
  }
};
constexpr FallingFactorials kFF{};

double fallingFactorial(int k, int r) {
  double f = 1.0;
  for (int i = 0; i < r; ++i) f *= static_cast<double>(k - i);
  return r <= k ? f : 0.0;
}

/// Hermite basis of degree 2n − 1 on s ∈ [0, 1] (n = m + 1 derivative slots per end):
/// coefficients = Ainv · [d⁰..dᵐ at 0, d⁰..dᵐ at 1] and the snap Gram matrix in that basis,
/// M = Ainvᵀ G Ainv with G_jk = ∫₀¹ (d⁴sʲ/ds⁴)(d⁴sᵏ/ds⁴) ds.
constexpr int kMaxLocal = 2 * (kMaxDerivative + 1);  // 10 slots per segment at most
using LocalMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxLocal, kMaxLocal>;
using LocalVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxLocal, 1>;

struct HermiteTables {
  LocalMatrix Ainv;
  LocalMatrix M;
};

HermiteTables makeTables(int order) {
  // In long double: A has entries up to 9!/5! and its inverse large ones; this keeps the tables
  // accurate to double rounding.
  using MatrixL = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;
  const int n = order + 1;
  const int D = 2 * n;
  MatrixL A = MatrixL::Zero(D, D);
  for (int r = 0; r < n; ++r) {
    A(r, r) = fallingFactorial(r, r);
    for (int k = r; k < D; ++k) A(n + r, k) = fallingFactorial(k, r);
  }
  MatrixL G = MatrixL::Zero(D, D);
  for (int j = 4; j < D; ++j) {
    for (int k = 4; k < D; ++k) {
      G(j, k) = static_cast<long double>(fallingFactorial(j, 4) * fallingFactorial(k, 4)) /
                static_cast<long double>(j + k - 7);
    }
  }
  const MatrixL Ainv = A.fullPivLu().inverse();
  MatrixL M = Ainv.transpose() * G * Ainv;
  M = (0.5L * (M + M.transpose())).eval();
  HermiteTables t;
  t.Ainv = Ainv.cast<double>();
  t.M = M.cast<double>();
  return t;
}

const HermiteTables& tables(int order) {
  static const HermiteTables t3 = makeTables(3);
  static const HermiteTables t4 = makeTables(4);
  return order == 3 ? t3 : t4;
}

/// Coefficients in s of the Hermite polynomial with end data b (s-derivatives), computed
/// relative to the start value: shifting by a constant only changes the constant coefficient,
/// and (p1 − p0) is exact where p0 and p1 are close.
LocalVector hermiteCoefficients(const HermiteTables& tab, LocalVector b, int n) {
  const double p0 = b(0);
  b(0) = 0.0;
  b(n) -= p0;
  LocalVector cs = tab.Ainv * b;
  cs(0) = p0;
  return cs;
}

/// Cholesky factorization LLᵀ of a symmetric positive definite band matrix (half-bandwidth w),
/// stored by rows: entry (i, j), i − w ≤ j ≤ i, at band_[i·(w+1) + (j − i + w)].
class BandCholesky {
 public:
  BandCholesky(int size, int halfBandwidth)
      : n_(size), w_(halfBandwidth), band_(static_cast<std::size_t>(size) * (halfBandwidth + 1)) {}
  double& at(int i, int j) { return band_[static_cast<std::size_t>(i) * (w_ + 1) + (j - i + w_)]; }

  /// False when a pivot is not positive or below 1e-12 of its diagonal entry (the unknown is
  /// not determined by the others, up to rounding).
  bool factorize() {
    for (int i = 0; i < n_; ++i) {
      const int j0 = std::max(0, i - w_);
      for (int j = j0; j <= i; ++j) {
        double sum = at(i, j);
        for (int k = std::max(j0, j - w_); k < j; ++k) sum -= at(i, k) * at(j, k);
        if (j < i) {
          at(i, j) = sum / at(j, j);
        } else {
          const double diag = at(i, i);
          if (!(diag > 0.0) || !(sum > 1e-12 * diag)) return false;
          at(i, i) = std::sqrt(sum);
        }
      }
    }
    return true;
  }
  void solveInPlace(Eigen::VectorXd& x) {
    for (int i = 0; i < n_; ++i) {  // L y = b
      double sum = x(i);
      for (int k = std::max(0, i - w_); k < i; ++k) sum -= at(i, k) * x(k);
      x(i) = sum / at(i, i);
    }
    for (int i = n_ - 1; i >= 0; --i) {  // Lᵀ x = y
      double sum = x(i);
      for (int k = i + 1; k <= std::min(n_ - 1, i + w_); ++k) sum -= at(k, i) * x(k);
      x(i) = sum / at(i, i);
    }
  }

 private:
  int n_, w_;
  std::vector<double> band_;
};

void requireOrder(int order, const char* where) {
  if (order != 3 && order != 4) {
    throw ConfigError(std::string(where) + ": order must be 3 (degree 7) or 4 (degree 9), got " +
                      std::to_string(order));
  }
}

}  // namespace

PiecewisePolynomial::PiecewisePolynomial(std::vector<double> breaks,
                                         std::vector<Coefficients> coefficients)
    : breaks_(std::move(breaks)), coefficients_(std::move(coefficients)) {
  if (coefficients_.empty() || breaks_.size() != coefficients_.size() + 1) {
    throw ConfigError("PiecewisePolynomial: need S >= 1 segments and S + 1 breaks, got " +
                      std::to_string(coefficients_.size()) + " segments and " +
                      std::to_string(breaks_.size()) + " breaks");
  }
  for (std::size_t i = 0; i < breaks_.size(); ++i) {
    if (!std::isfinite(breaks_[i])) {
      throw ConfigError("PiecewisePolynomial: break " + std::to_string(i) + " is not finite");
    }
    if (i > 0 && !(breaks_[i] > breaks_[i - 1])) {
      throw ConfigError("PiecewisePolynomial: breaks must increase strictly (break " +
                        std::to_string(i) + " = " + formatNumber(breaks_[i], 9) + " after " +
                        formatNumber(breaks_[i - 1], 9) + ")");
    }
  }
  degree_ = 0;
  for (std::size_t i = 0; i < coefficients_.size(); ++i) {
    if (!coefficients_[i].allFinite()) {
      throw ConfigError("PiecewisePolynomial: coefficients of segment " + std::to_string(i) +
                        " are not finite");
    }
    for (int k = kMaxPolynomialDegree; k > degree_; --k) {
      if ((coefficients_[i].row(k).array() != 0.0).any()) {
        degree_ = k;
        break;
      }
    }
  }
}

int PiecewisePolynomial::segmentAt(double t) const {
  const int S = segmentCount();
  if (S <= 1) return 0;
  // First break > t, among t_1..t_{S-1}.
  const auto first = breaks_.begin() + 1;
  const auto last = breaks_.begin() + S;
  const auto it = std::upper_bound(first, last, t);
  return static_cast<int>(it - first);
}

PiecewisePolynomial::Derivatives PiecewisePolynomial::evaluateSegment(int segment,
                                                                      double tau) const {
  Derivatives out = Derivatives::Zero();
  if (coefficients_.empty()) return out;
  const Coefficients& c = coefficients_[segment];
  const int deg = degree_;
  for (int r = 0; r <= kMaxDerivative && r <= deg; ++r) {
    Eigen::Matrix<double, 1, kFlatChannels> acc = kFF.v[deg][r] * c.row(deg);
    for (int k = deg - 1; k >= r; --k) acc = acc * tau + kFF.v[k][r] * c.row(k);
    out.row(r) = acc;
  }
  return out;
}

PiecewisePolynomial::Derivatives PiecewisePolynomial::evaluate(double t) const {
  if (coefficients_.empty()) return Derivatives::Zero();
  // NaN compares false everywhere: it lands at the start rather than reading out of range.
  const double tc =
      std::isnan(t) ? breaks_.front() : std::clamp(t, breaks_.front(), breaks_.back());
  const int i = segmentAt(tc);
  return evaluateSegment(i, tc - breaks_[i]);
}

double segmentSnapCost(const PiecewisePolynomial::Coefficients& c, double T, int firstChannel,
                       int channelCount) {
  double total = 0.0;
  for (int ch = firstChannel; ch < firstChannel + channelCount; ++ch) {
    // snap(τ) = Σ_{k≥4} q_k τ^{k−4}, q_k = k!/(k−4)! c_k.
    std::array<double, kCoefficients> q{};
    for (int k = 4; k < kCoefficients; ++k) q[k] = kFF.v[k][4] * c(k, ch);
    for (int j = 4; j < kCoefficients; ++j) {
      if (q[j] == 0.0) continue;
      for (int k = 4; k < kCoefficients; ++k) {
        if (q[k] == 0.0) continue;
        const int e = j + k - 8 + 1;
        total += q[j] * q[k] * std::pow(T, e) / static_cast<double>(e);
      }
    }
  }
  return total;
}

double snapCost(const PiecewisePolynomial& poly, int firstChannel, int channelCount) {
  double total = 0.0;
  const std::vector<double>& b = poly.breaks();
  for (int i = 0; i < poly.segmentCount(); ++i) {
    total += segmentSnapCost(poly.coefficients(i), b[i + 1] - b[i], firstChannel, channelCount);
  }
  return total;
}

PiecewisePolynomial::Coefficients hermiteSegment(const PiecewisePolynomial::Derivatives& start,
                                                 const PiecewisePolynomial::Derivatives& end,
                                                 double T, int order) {
  requireOrder(order, "hermiteSegment");
  if (!(std::isfinite(T) && T > 0.0)) {
    throw ConfigError("hermiteSegment: the segment length must be positive and finite, got " +
                      formatNumber(T, 9));
  }
  const int n = order + 1;
  if (!start.topRows(n).allFinite() || !end.topRows(n).allFinite()) {
    throw ConfigError("hermiteSegment: end derivatives must be finite");
  }
  const HermiteTables& tab = tables(order);
  PiecewisePolynomial::Coefficients out = PiecewisePolynomial::Coefficients::Zero();
  LocalVector b(2 * n);
  for (int ch = 0; ch < kFlatChannels; ++ch) {
    double Tr = 1.0;
    for (int r = 0; r < n; ++r) {
      b(r) = start(r, ch) * Tr;  // derivative with respect to s = τ/T
      b(n + r) = end(r, ch) * Tr;
      Tr *= T;
    }
    const LocalVector cs = hermiteCoefficients(tab, b, n);
    double Tk = 1.0;
    for (int k = 0; k < 2 * n; ++k) {
      out(k, ch) = cs(k) / Tk;
      Tk *= T;
    }
  }
  return out;
}

PiecewisePolynomial solveMinSnapSpline(const std::vector<SplineKnot>& knots, int order) {
  requireOrder(order, "solveMinSnapSpline");
  const int K = static_cast<int>(knots.size());
  if (K < 2) {
    throw ConfigError("solveMinSnapSpline: need at least 2 knots, got " + std::to_string(K));
  }
  const int n = order + 1;
  const int D = 2 * n;
  const int S = K - 1;
  std::vector<double> T(S);
  for (int k = 0; k < K; ++k) {
    if (!std::isfinite(knots[k].t)) {
      throw ConfigError("solveMinSnapSpline: knot " + std::to_string(k) + " time is not finite");
    }
    if (k > 0) {
      T[k - 1] = knots[k].t - knots[k - 1].t;
      if (!(T[k - 1] > 0.0)) {
        throw ConfigError("solveMinSnapSpline: knot times must increase strictly (knot " +
                          std::to_string(k) + " at " + formatNumber(knots[k].t, 9) + " after " +
                          formatNumber(knots[k - 1].t, 9) + ")");
      }
    }
    for (int ch = 0; ch < kFlatChannels; ++ch) {
      for (int r = 0; r < n; ++r) {
        if (knots[k].fixed(r, ch) && !std::isfinite(knots[k].value(r, ch))) {
          throw ConfigError("solveMinSnapSpline: knot " + std::to_string(k) +
                            " has a non-finite fixed value (channel " + std::to_string(ch) +
                            ", derivative " + std::to_string(r) + ")");
        }
      }
    }
  }
  // Nondimensionalization: h_k is the local time scale at knot k, hbar the mean segment.
  std::vector<double> h(K);
  for (int k = 0; k < K; ++k) {
    if (k == 0) {
      h[k] = T[0];
    } else if (k == K - 1) {
      h[k] = T[S - 1];
    } else {
      h[k] = 0.5 * (T[k - 1] + T[k]);
    }
  }
  const double hbar = (knots.back().t - knots.front().t) / S;
  const HermiteTables& tab = tables(order);

  // Local Hessians in the scaled unknowns z = [h_i^r p^(r)(t_i), h_{i+1}^r p^(r)(t_{i+1})]:
  // cost_i = zᵀ L_i z with L_i = (hbar/T_i)^7 Σ M Σ, Σ = diag((T_i/h_i)^r, (T_i/h_{i+1})^r).
  auto sigmaOf = [&](int i) {
    LocalVector sigma(D);
    for (int r = 0; r < n; ++r) {
      sigma(r) = std::pow(T[i] / h[i], r);
      sigma(n + r) = std::pow(T[i] / h[i + 1], r);
    }
    return sigma;
  };

  std::vector<PiecewisePolynomial::Coefficients> coeffs(S,
                                                        PiecewisePolynomial::Coefficients::Zero());
  // Channels with the same fixed/free pattern share one factorization.
  std::array<int, kFlatChannels> group{};
  for (int ch = 0; ch < kFlatChannels; ++ch) {
    group[ch] = ch;
    for (int prev = 0; prev < ch && group[ch] == ch; ++prev) {
      bool same = group[prev] == prev;
      for (int k = 0; k < K && same; ++k) {
        same = knots[k].fixed.col(ch).head(n) == knots[k].fixed.col(prev).head(n);
      }
      if (same) group[ch] = prev;
    }
  }
  std::vector<int> index(static_cast<std::size_t>(K) * n);
  std::array<Eigen::VectorXd, kFlatChannels> u;
  for (int rep = 0; rep < kFlatChannels; ++rep) {
    if (group[rep] != rep) continue;
    std::vector<int> members;
    for (int ch = 0; ch < kFlatChannels; ++ch) {
      if (group[ch] == rep) members.push_back(ch);
    }
    int F = 0;
    for (int k = 0; k < K; ++k) {
      for (int r = 0; r < n; ++r) index[k * n + r] = knots[k].fixed(r, rep) ? -1 : F++;
    }
    for (int ch : members) {
      u[ch].resize(K * n);
      for (int k = 0; k < K; ++k) {
        double hr = 1.0;
        for (int r = 0; r < n; ++r) {
          u[ch](k * n + r) = knots[k].fixed(r, ch) ? knots[k].value(r, ch) * hr : 0.0;
          hr *= h[k];
        }
      }
    }
    if (F > 0) {
      // The free unknowns of one segment have indices less than D apart: H is banded.
      BandCholesky H(F, D - 1);
      Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(F, static_cast<int>(members.size()));
      for (int i = 0; i < S; ++i) {
        const int base = i * n;  // the 2n slots of segment i are contiguous
        const LocalVector sigma = sigmaOf(i);
        const LocalMatrix L =
            std::pow(hbar / T[i], 7) * (sigma.asDiagonal() * tables(order).M * sigma.asDiagonal());
        // A constant has no snap (L e = 0 for e = 1 on both position slots): with both
        // positions fixed, their contribution L(a, p0) p0 + L(a, p1) p1 is L(a, p1) (p1 − p0),
        // which avoids losing the digits of large positions on short segments.
        const bool bothPositions = index[base] < 0 && index[base + n] < 0;
        for (int a = 0; a < D; ++a) {
          const int fa = index[base + a];
          if (fa < 0) continue;
          for (int b = 0; b < D; ++b) {
            const int fb = index[base + b];
            if (fb >= 0) {
              if (fb <= fa) H.at(fa, fb) += L(a, b);
              continue;
            }
            if (bothPositions && b == 0) continue;
            for (std::size_t m = 0; m < members.size(); ++m) {
              const Eigen::VectorXd& um = u[members[m]];
              const double value = bothPositions && b == n ? um(base + n) - um(base) : um(base + b);
              rhs(fa, static_cast<int>(m)) -= L(a, b) * value;
            }
          }
        }
      }
      if (!H.factorize()) {
        throw ConfigError("solveMinSnapSpline: the free derivatives of channel " +
                          std::to_string(rep) +
                          " are not determined (fix at least the positions of enough knots)");
      }
      for (std::size_t m = 0; m < members.size(); ++m) {
        Eigen::VectorXd x = rhs.col(static_cast<int>(m));
        H.solveInPlace(x);
        for (int s2 = 0; s2 < K * n; ++s2) {
          if (index[s2] >= 0) u[members[m]](s2) = x(index[s2]);
        }
      }
    }
  }
  for (int i = 0; i < S; ++i) {
    const LocalVector sigma = sigmaOf(i);
    for (int ch = 0; ch < kFlatChannels; ++ch) {
      const LocalVector b = sigma.cwiseProduct(u[ch].segment(i * n, D));
      const LocalVector cs = hermiteCoefficients(tab, b, n);
      double Tk = 1.0;
      for (int k = 0; k < D; ++k) {
        coeffs[i](k, ch) = cs(k) / Tk;
        Tk *= T[i];
      }
    }
  }
  std::vector<double> breaks(K);
  for (int k = 0; k < K; ++k) breaks[k] = knots[k].t;
  return PiecewisePolynomial(std::move(breaks), std::move(coeffs));
}

FlatOutput toFlatOutput(const PiecewisePolynomial::Derivatives& d) {
  FlatOutput out;
  out.p = d.row(0).head<3>().transpose();
  out.v = d.row(1).head<3>().transpose();
  out.a = d.row(2).head<3>().transpose();
  out.j = d.row(3).head<3>().transpose();
  out.s = d.row(4).head<3>().transpose();
  out.heading = d(0, 3);
  out.headingRate = d(1, 3);
  return out;
}

PolynomialTrajectory::PolynomialTrajectory(std::string name, PiecewisePolynomial polynomial)
    : name_(std::move(name)), polynomial_(std::move(polynomial)) {
  if (polynomial_.segmentCount() == 0) {
    throw ConfigError("PolynomialTrajectory '" + name_ + "': the polynomial has no segment");
  }
  if (polynomial_.startTime() != 0.0) {
    throw ConfigError("PolynomialTrajectory '" + name_ + "': must start at t = 0, starts at " +
                      formatNumber(polynomial_.startTime(), 9));
  }
}

FlatOutput PolynomialTrajectory::evaluate(double t) const {
  return toFlatOutput(polynomial_.evaluate(t));
}

}  // namespace ommpc::reference
