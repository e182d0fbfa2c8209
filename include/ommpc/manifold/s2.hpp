#pragma once
/// \file s2.hpp
/// The 2-sphere S² = {q ∈ R³ : |q| = 1} (the paper's 3-D pendulum, Sec. III-A).
///
/// Chart (n = 2): x ⊞ δ = Exp(B(x) δ) x, where B(x) = [b₁ b₂] is an orthonormal basis of the
/// tangent plane at x with (b₁, b₂, x) right-handed. δ is the rotation vector (in the basis B(x))
/// that carries x along the great circle to x ⊞ δ; |δ| is the geodesic distance.
///   y ⊟ x = φ B(x)ᵀ u / |u|,  u = x × y,  φ = atan2(|u|, x·y) ∈ [0, π].
/// Flow (l = 3): x ⊕ v = Exp(v) x (the pendulum: v = Δt ω).
///
/// Jacobians of eq. (12), with y = x ⊕ v and R_v = Exp(v) (derivation in docs/manifolds.md):
///   G_x(x, v) = B(y)ᵀ R_v B(x)            (2×2)
///   G_f(x, v) = B(y)ᵀ J_l(v) = B(y)ᵀ R_v J_r(v)   (2×3)
/// Steps: (x ⊞ δ) ⊕ v = R_v Exp(B(x)δ) x ≈ y + (R_v B(x) δ) × y, and for w ∈ R³ the first-order
/// chart coordinate of y + w × y at y is B(y)ᵀ w; likewise Exp(v + ε) ≈ Exp(J_l(v) ε) Exp(v).
///
/// The basis: B(x) is the first two columns of the minimal rotation taking e₃ to x when x_z ≥ 0,
/// and of the minimal rotation taking e₃ to −x (second column negated) when x_z < 0. Both
/// formulas are well conditioned (1 + |x_z| ≥ 1), so B is defined everywhere, including both poles
/// ±e₃. B jumps across the equator x_z = 0; that changes which chart is used at a point but not
/// the correctness of ⊞, ⊟, G_x or G_f, which only ever use B at fixed base points.
#include <Eigen/Core>
#include <numbers>
#include <random>
#include <string_view>

#include "ommpc/manifold/so3.hpp"

namespace ommpc {

/// A point of S²: a unit vector.
class UnitVector3 {
 public:
  static constexpr double kDefaultTolerance = 1e-6;
  /// e₃.
  UnitVector3() : v_(0.0, 0.0, 1.0) {}
  /// From a vector of unit norm (to `tol`), renormalized. Throws NonFiniteError or
  /// NotOnManifoldError (zero vector, non-unit vector).
  static UnitVector3 fromVector(const Eigen::Vector3d& v, double tol = kDefaultTolerance);
  /// From any non-zero finite vector: its direction. Throws for a zero or non-finite vector.
  static UnitVector3 fromDirection(const Eigen::Vector3d& v);
  static UnitVector3 fromUnitUnchecked(const Eigen::Vector3d& v) {
    UnitVector3 u;
    u.v_ = v.normalized();
    return u;
  }
  const Eigen::Vector3d& vector() const { return v_; }

 private:
  Eigen::Vector3d v_;
};

struct S2 {
  using Point = UnitVector3;
  static constexpr int kDim = 2;
  static constexpr int kFlowDim = 3;
  static constexpr int kAmbientDim = 3;
  using Tangent = Eigen::Matrix<double, 2, 1>;
  using Flow = Eigen::Matrix<double, 3, 1>;
  using Ambient = Eigen::Matrix<double, 3, 1>;
  using Basis = Eigen::Matrix<double, 3, 2>;
  static constexpr double kChartRadius = std::numbers::pi;
  static constexpr std::string_view kTypeName = "S2";
  static constexpr std::string_view kFlowMeaning =
      "a rotation-vector rate w (q' = w x q; x + v = Exp(v) q), not q' itself";

  int dim() const { return kDim; }
  int flowDim() const { return kFlowDim; }
  double chartRadius() const { return kChartRadius; }
  Point identity() const { return UnitVector3(); }
  template <class Rng>
  Point random(Rng& rng) const {
    std::normal_distribution<double> n(0.0, 1.0);
    Eigen::Vector3d v;
    do {
      v = Eigen::Vector3d(n(rng), n(rng), n(rng));
    } while (v.norm() < 1e-3);
    return UnitVector3::fromUnitUnchecked(v);
  }

  /// The tangent basis B(x) described above.
  static Basis tangentBasis(const Eigen::Vector3d& x);

  /// x ⊞ δ = Exp(B(x)δ) x. Optional J_delta = B(x ⊞ δ)ᵀ J_l(B(x)δ) B(x).
  Point boxplus(const Point& x, const Tangent& delta, Eigen::Matrix2d* J_delta = nullptr) const;
  /// y ⊟ x as above; at the exact antipode (outside the chart) returns π b₁.
  Tangent boxminus(const Point& y, const Point& x) const;
  /// x ⊕ v = Exp(v) x.
  Point oplus(const Point& x, const Flow& v) const;
  /// x ⊞ δ = Exp(B(x)δ) x and x ⊕ v = Exp(v) x for a generic scalar, as unit vectors.
  template <class T>
  Eigen::Matrix<T, 3, 1> boxplusT(const Point& x, const Eigen::Matrix<T, 2, 1>& d) const {
    const Eigen::Matrix<T, 3, 1> w = tangentBasis(x.vector()).cast<T>() * d;
    return so3::expMatrixT<T>(w) * x.vector().cast<T>();
  }
  template <class T>
  Eigen::Matrix<T, 3, 1> oplusT(const Point& x, const Eigen::Matrix<T, 3, 1>& v) const {
    return so3::expMatrixT<T>(v) * x.vector().cast<T>();
  }
  Eigen::Matrix2d Gx(const Point& x, const Flow& v) const;
  Eigen::Matrix<double, 2, 3> Gf(const Point& x, const Flow& v) const;
  Ambient ambient(const Point& x) const { return x.vector(); }
  void validate(const Point& x) const;
};

}  // namespace ommpc
