#pragma once
/// \file rn.hpp
/// Euclidean space R^n (paper Table I, Appendix A): x ⊞ δ = x + δ, y ⊟ x = y − x, x ⊕ v = x + v,
/// G_x = G_f = I. `Rn<3>` has its size fixed at compile time; `Rn<Eigen::Dynamic>` (alias `RX`)
/// takes it at construction. Use fixed sizes in real-time code: dynamic vectors allocate.
#include <Eigen/Core>
#include <limits>
#include <random>
#include <string_view>

#include "ommpc/errors.hpp"

namespace ommpc {

template <int N>
class Rn {
  static_assert(N == Eigen::Dynamic || N >= 1, "Rn<N>: N must be positive or Eigen::Dynamic");

 public:
  static constexpr int kDim = N;
  static constexpr int kFlowDim = N;
  static constexpr int kAmbientDim = N;
  using Point = Eigen::Matrix<double, N, 1>;
  using Tangent = Eigen::Matrix<double, N, 1>;
  using Flow = Eigen::Matrix<double, N, 1>;
  using Ambient = Eigen::Matrix<double, N, 1>;
  using Jacobian = Eigen::Matrix<double, N, N>;
  static constexpr double kChartRadius = std::numeric_limits<double>::infinity();
  /// What a system's flow f means on this primitive (docs/mpc.md).
  static constexpr std::string_view kTypeName = "R^n";
  static constexpr std::string_view kFlowMeaning = "the time derivative x' of the vector";

  Rn() requires(N != Eigen::Dynamic) = default;
  explicit Rn(int n) requires(N == Eigen::Dynamic) : n_(n) {
    if (n < 1) throw ConfigError("Rn: dimension must be >= 1, got " + std::to_string(n));
  }

  int dim() const { return N == Eigen::Dynamic ? n_ : N; }
  int flowDim() const { return dim(); }
  double chartRadius() const { return kChartRadius; }

  Point identity() const { return Point::Zero(dim()); }
  template <class Rng>
  Point random(Rng& rng) const {
    std::normal_distribution<double> g(0.0, 1.0);
    Point x(dim());
    for (int i = 0; i < dim(); ++i) x[i] = g(rng);
    return x;
  }

  /// x + δ; throws NonFiniteError when δ is not finite or the sum overflows.
  Point boxplus(const Point& x, const Tangent& d, Jacobian* J_delta = nullptr) const {
    Point y = x + d;
    detail::requireFinite(y, "Rn::boxplus: x + delta");
    if (J_delta) *J_delta = Jacobian::Identity(dim(), dim());
    return y;
  }
  Tangent boxminus(const Point& y, const Point& x) const { return y - x; }
  /// x ⊞ δ and x ⊕ v for a generic scalar (concepts.hpp, HasGenericBoxplus).
  template <class T>
  Eigen::Matrix<T, N, 1> boxplusT(const Point& x, const Eigen::Matrix<T, N, 1>& d) const {
    return x.template cast<T>() + d;
  }
  template <class T>
  Eigen::Matrix<T, N, 1> oplusT(const Point& x, const Eigen::Matrix<T, N, 1>& v) const {
    return x.template cast<T>() + v;
  }
  /// x + v; throws NonFiniteError when v is not finite or the sum overflows.
  Point oplus(const Point& x, const Flow& v) const {
    Point y = x + v;
    detail::requireFinite(y, "Rn::oplus: x + v");
    return y;
  }
  Jacobian Gx(const Point&, const Flow&) const { return Jacobian::Identity(dim(), dim()); }
  Jacobian Gf(const Point&, const Flow&) const { return Jacobian::Identity(dim(), dim()); }
  Ambient ambient(const Point& x) const { return x; }
  void validate(const Point& x) const {
    if (x.size() != dim()) {
      throw NotOnManifoldError("Rn point has size " + std::to_string(x.size()) + ", expected " +
                               std::to_string(dim()));
    }
    detail::requireFinite(x, "Rn point");
  }

 private:
  int n_ = N;
};

using R1 = Rn<1>;
using R2 = Rn<2>;
using R3 = Rn<3>;
using RX = Rn<Eigen::Dynamic>;

}  // namespace ommpc
