#pragma once
/// \file so3.hpp
/// SO(3): free functions (hat, Exp, Log, Jacobians) and the manifold primitive `SO3`.
///
/// Conventions (paper Table I, right perturbations as in manif):
///   x ⊞ δ = x Exp(δ),  y ⊟ x = Log(x⁻¹ y),  x ⊕ v = x Exp(v),
///   G_x(x, v) = Exp(−v),  G_f(x, v) = J_r(v)   (eq. 12; Appendix B, J_r(v) = A(v)ᵀ of eq. 24).
/// Storage: a unit quaternion (Eigen::Quaterniond; Eigen stores x, y, z, w and its constructor
/// takes w, x, y, z). Every operation that produces a rotation renormalizes the quaternion, so a
/// flow integrated for millions of steps stays on SO(3) to machine precision. q and −q are the
/// same rotation; no sign is imposed on w, and Log picks the representative with w >= 0 itself.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <numbers>
#include <random>
#include <string_view>

#include "ommpc/errors.hpp"
#include "ommpc/manifold/so3_generic.hpp"

namespace ommpc {
namespace so3 {

/// ⌊w⌋: the skew-symmetric matrix with ⌊w⌋ a = w × a.
Eigen::Matrix3d hat(const Eigen::Vector3d& w);
/// Inverse of hat for a skew-symmetric matrix (uses the antisymmetric part).
Eigen::Vector3d vee(const Eigen::Matrix3d& W);

/// Exp(w) as a unit quaternion; Taylor series in |w|² below |w| = 0.1 (exact to round-off),
/// sin/cos above.
///
/// Every function of w below throws NonFiniteError naming itself when |w|² is not finite: w has a
/// NaN or an infinity, or |w| > ~1.3e154 (|w|² overflows; such an angle has no representable
/// residue modulo 2π anyway). The test costs one comparison on the sin/cos path only.
Eigen::Quaterniond expQuaternion(const Eigen::Vector3d& w);
/// Exp(w) as a rotation matrix (Rodrigues), Taylor series below |w| = 0.1.
Eigen::Matrix3d expMatrix(const Eigen::Vector3d& w);
/// Log(q) ∈ R³ with |Log(q)| ∈ [0, π]. Uses 2·atan2(|q_v|, |q_w|) on the hemisphere w >= 0,
/// so it is accurate at θ → 0 and at θ → π (no acos); the Taylor series of atan(z)/z when
/// z = |q_v|/|q_w| < 0.032. q must be a unit quaternion.
Eigen::Vector3d logQuaternion(const Eigen::Quaterniond& q);
/// Log(R) for a rotation matrix, via a robust matrix → quaternion conversion.
Eigen::Vector3d logMatrix(const Eigen::Matrix3d& R);

/// Right Jacobian J_r(w): Exp(w + δ) ≈ Exp(w) Exp(J_r(w) δ).
Eigen::Matrix3d rightJacobian(const Eigen::Vector3d& w);
/// Inverse of the right Jacobian: Log(Exp(w) Exp(δ)) ≈ w + J_r⁻¹(w) δ. Valid for |w| < 2π.
Eigen::Matrix3d rightJacobianInverse(const Eigen::Vector3d& w);
/// Exp(w) as quaternion and matrix together with J_r(w), from one sin/cos of θ/2 (or the
/// series below |w| = 0.1).
void expWithRightJacobian(const Eigen::Vector3d& w, Eigen::Quaterniond& q, Eigen::Matrix3d& R,
                          Eigen::Matrix3d& Jr);
/// Left Jacobian J_l(w) = J_r(−w) = J_r(w)ᵀ = A(w) of the paper's eq. (24).
Eigen::Matrix3d leftJacobian(const Eigen::Vector3d& w);
/// Inverse of the left Jacobian.
Eigen::Matrix3d leftJacobianInverse(const Eigen::Vector3d& w);

}  // namespace so3

/// A point of SO(3). Always a valid rotation: the factories validate their input and throw
/// NonFiniteError / NotOnManifoldError otherwise.
class Rotation {
 public:
  /// Default tolerance of the validating factories: |‖q‖ − 1| and max|RᵀR − I| must not exceed it.
  static constexpr double kDefaultTolerance = 1e-6;

  /// The identity rotation.
  Rotation() : q_(Eigen::Quaterniond::Identity()) {}

  static Rotation identity() { return Rotation(); }
  /// From a quaternion that must be unit to `tol`; it is then renormalized exactly.
  static Rotation fromQuaternion(const Eigen::Quaterniond& q, double tol = kDefaultTolerance);
  /// From a rotation matrix that must be orthonormal (max|RᵀR − I| ≤ tol) with det R > 0.
  static Rotation fromMatrix(const Eigen::Matrix3d& R, double tol = kDefaultTolerance);
  /// Exp(w) for a rotation vector w (axis · angle, rad).
  static Rotation exp(const Eigen::Vector3d& w);
  /// A uniformly distributed random rotation (normalized 4-D standard normal quaternion).
  template <class Rng>
  static Rotation random(Rng& rng);

  /// Trusted constructor for internal use: normalizes, does not validate.
  static Rotation fromUnitQuaternionUnchecked(const Eigen::Quaterniond& q) {
    Rotation r;
    r.q_ = q.normalized();
    return r;
  }

  const Eigen::Quaterniond& quaternion() const { return q_; }
  Eigen::Matrix3d matrix() const { return q_.toRotationMatrix(); }
  Eigen::Vector3d log() const { return so3::logQuaternion(q_); }
  Rotation inverse() const { return fromUnitQuaternionUnchecked(q_.conjugate()); }
  Rotation operator*(const Rotation& o) const { return fromUnitQuaternionUnchecked(q_ * o.q_); }
  Eigen::Vector3d operator*(const Eigen::Vector3d& a) const { return q_ * a; }

 private:
  Eigen::Quaterniond q_;
};

template <class Rng>
Rotation Rotation::random(Rng& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Quaterniond q;
  do {
    q = Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng));
  } while (q.norm() < 1e-3);
  return fromUnitQuaternionUnchecked(q);
}

/// The SO(3) primitive manifold: n = 3, l = 3.
struct SO3 {
  using Point = Rotation;
  static constexpr int kDim = 3;
  static constexpr int kFlowDim = 3;
  static constexpr int kAmbientDim = 9;
  using Tangent = Eigen::Matrix<double, 3, 1>;
  using Flow = Eigen::Matrix<double, 3, 1>;
  using Ambient = Eigen::Matrix<double, 9, 1>;

  /// Injectivity radius of the chart: ⊟ is the inverse of ⊞ for |δ| < π.
  static constexpr double kChartRadius = std::numbers::pi;
  static constexpr std::string_view kTypeName = "SO(3)";
  static constexpr std::string_view kFlowMeaning =
      "the body angular rate w (R' = R hat(w); x + v = R Exp(v))";

  int dim() const { return kDim; }
  int flowDim() const { return kFlowDim; }
  double chartRadius() const { return kChartRadius; }

  Point identity() const { return Rotation(); }
  template <class Rng>
  Point random(Rng& rng) const {
    return Rotation::random(rng);
  }

  /// x ⊞ δ = x Exp(δ). Optional J_delta = ∂((x ⊞ (δ + ε)) ⊟ (x ⊞ δ))/∂ε = J_r(δ).
  Point boxplus(const Point& x, const Tangent& delta, Eigen::Matrix3d* J_delta = nullptr) const {
    detail::requireFiniteNorm(delta, "SO3::boxplus: delta");
    if (J_delta) *J_delta = so3::rightJacobian(delta);
    return Rotation::fromUnitQuaternionUnchecked(x.quaternion() * so3::expQuaternion(delta));
  }
  /// y ⊟ x = Log(x⁻¹ y) ∈ R³, |y ⊟ x| ≤ π.
  Tangent boxminus(const Point& y, const Point& x) const {
    return so3::logQuaternion(x.quaternion().conjugate() * y.quaternion());
  }
  /// x ⊕ v = x Exp(v).
  Point oplus(const Point& x, const Flow& v) const {
    detail::requireFiniteNorm(v, "SO3::oplus: v");
    return Rotation::fromUnitQuaternionUnchecked(x.quaternion() * so3::expQuaternion(v));
  }
  /// G_x = Exp(−v) (eq. 23a); independent of x.
  /// x ⊞ δ = R Exp(δ) and x ⊕ v = R Exp(v) for a generic scalar, as rotation matrices.
  template <class T>
  Eigen::Matrix<T, 3, 3> boxplusT(const Point& x, const Eigen::Matrix<T, 3, 1>& d) const {
    return x.matrix().cast<T>() * so3::expMatrixT<T>(d);
  }
  template <class T>
  Eigen::Matrix<T, 3, 3> oplusT(const Point& x, const Eigen::Matrix<T, 3, 1>& v) const {
    return boxplusT<T>(x, v);
  }
  Eigen::Matrix3d Gx(const Point& /*x*/, const Flow& v) const { return so3::expMatrix(-v); }
  /// G_f = J_r(v) = A(v)ᵀ (eq. 23b); independent of x.
  Eigen::Matrix3d Gf(const Point& /*x*/, const Flow& v) const { return so3::rightJacobian(v); }

  /// x ⊕ v with G_x and G_f, sharing one sin/cos evaluation (used by the linearization).
  Point oplusWithJacobians(const Point& x, const Flow& v, Eigen::Matrix3d& Gx,
                           Eigen::Matrix3d& Gf) const {
    detail::requireFiniteNorm(v, "SO3::oplus: v");
    Eigen::Quaterniond q;
    Eigen::Matrix3d R;
    so3::expWithRightJacobian(v, q, R, Gf);
    Gx = R.transpose();
    return Rotation::fromUnitQuaternionUnchecked(x.quaternion() * q);
  }
  /// ∂((y ⊞ ε) ⊟ x)/∂ε at y = x ⊞ δ: the inverse of the ⊞ Jacobian, J_r⁻¹(δ).
  Eigen::Matrix3d boxplusJacobianInverse(const Point& /*x*/, const Tangent& delta) const {
    return so3::rightJacobianInverse(delta);
  }

  /// Rotation matrix, column-major.
  Ambient ambient(const Point& x) const {
    const Eigen::Matrix3d R = x.matrix();
    return Eigen::Map<const Ambient>(R.data());
  }
  /// Points built by Rotation are valid by construction; re-checks the quaternion's norm.
  void validate(const Point& x) const;
};

}  // namespace ommpc
