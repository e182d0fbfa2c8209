#include "ommpc/manifold/s2.hpp"

#include <cmath>
#include <string>

namespace ommpc {

UnitVector3 UnitVector3::fromVector(const Eigen::Vector3d& v, double tol) {
  detail::requireFinite(v, "UnitVector3::fromVector: vector");
  const double n = v.norm();
  if (n == 0.0) throw NotOnManifoldError("UnitVector3::fromVector: the zero vector is not on S^2");
  if (!(std::abs(n - 1.0) <= tol)) {
    throw NotOnManifoldError("UnitVector3::fromVector: norm is " + std::to_string(n) +
                             ", not 1 (tolerance " + std::to_string(tol) + ")");
  }
  return fromUnitUnchecked(v);
}

UnitVector3 UnitVector3::fromDirection(const Eigen::Vector3d& v) {
  detail::requireFinite(v, "UnitVector3::fromDirection: vector");
  const double n = v.norm();
  if (!(n > 1e-300)) {
    throw NotOnManifoldError("UnitVector3::fromDirection: the zero vector has no direction");
  }
  return fromUnitUnchecked(v / n);
}

S2::Basis S2::tangentBasis(const Eigen::Vector3d& x) {
  const bool north = x.z() >= 0.0;
  const double a = north ? x.x() : -x.x();
  const double b = north ? x.y() : -x.y();
  const double c = north ? x.z() : -x.z();  // c >= 0
  const double k = 1.0 / (1.0 + c);
  Basis B;
  B.col(0) << 1.0 - a * a * k, -a * b * k, -a;
  B.col(1) << -a * b * k, 1.0 - b * b * k, -b;
  if (!north) B.col(1) = -B.col(1);
  return B;
}

S2::Point S2::boxplus(const Point& x, const Tangent& delta, Eigen::Matrix2d* J_delta) const {
  detail::requireFiniteNorm(delta, "S2::boxplus: delta");
  const Basis Bx = tangentBasis(x.vector());
  const Eigen::Vector3d w = Bx * delta;
  const Point z = UnitVector3::fromUnitUnchecked(so3::expQuaternion(w) * x.vector());
  if (J_delta) *J_delta = tangentBasis(z.vector()).transpose() * so3::leftJacobian(w) * Bx;
  return z;
}

S2::Tangent S2::boxminus(const Point& y, const Point& x) const {
  const Eigen::Vector3d& xv = x.vector();
  const Eigen::Vector3d u = xv.cross(y.vector());
  const double c = xv.dot(y.vector());
  const double s2 = u.squaredNorm();
  const Basis Bx = tangentBasis(xv);
  if (s2 < 1e-30) {
    if (c > 0.0) return Bx.transpose() * u;  // φ/|u| → 1
    return Tangent(std::numbers::pi, 0.0);   // antipode: any geodesic
  }
  const double s = std::sqrt(s2);
  return (std::atan2(s, c) / s) * (Bx.transpose() * u);
}

S2::Point S2::oplus(const Point& x, const Flow& v) const {
  detail::requireFiniteNorm(v, "S2::oplus: v");
  return UnitVector3::fromUnitUnchecked(so3::expQuaternion(v) * x.vector());
}

Eigen::Matrix2d S2::Gx(const Point& x, const Flow& v) const {
  const Eigen::Matrix3d Rv = so3::expMatrix(v);
  const Eigen::Vector3d y = Rv * x.vector();
  return tangentBasis(y).transpose() * Rv * tangentBasis(x.vector());
}

Eigen::Matrix<double, 2, 3> S2::Gf(const Point& x, const Flow& v) const {
  const Eigen::Vector3d y = so3::expMatrix(v) * x.vector();
  return tangentBasis(y).transpose() * so3::leftJacobian(v);
}

void S2::validate(const Point& x) const {
  detail::requireFinite(x.vector(), "S2 point");
  const double n = x.vector().norm();
  if (!(std::abs(n - 1.0) <= 1e-9)) {
    throw NotOnManifoldError("S2 point: norm " + std::to_string(n) + " is not 1");
  }
}

}  // namespace ommpc
