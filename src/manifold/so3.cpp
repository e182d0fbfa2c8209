#include "ommpc/manifold/so3.hpp"

#include <cmath>
#include <string>

namespace ommpc {
namespace so3 {

Eigen::Matrix3d hat(const Eigen::Vector3d& w) {
  Eigen::Matrix3d W;
  W << 0.0, -w.z(), w.y(), w.z(), 0.0, -w.x(), -w.y(), w.x(), 0.0;
  return W;
}

Eigen::Vector3d vee(const Eigen::Matrix3d& W) {
  return 0.5 * Eigen::Vector3d(W(2, 1) - W(1, 2), W(0, 2) - W(2, 0), W(1, 0) - W(0, 1));
}

namespace {
// c0 I + c1 ⌊w⌋ + c2 ⌊w⌋² with ⌊w⌋² = w wᵀ − |w|² I (t2 = |w|²): no 3×3 product.
Eigen::Matrix3d hatPolynomial(const Eigen::Vector3d& w, double t2, double c0, double c1,
                              double c2) {
  const double x = w.x(), y = w.y(), z = w.z();
  const double xy = c2 * x * y, xz = c2 * x * z, yz = c2 * y * z;
  const double d = c0 - c2 * t2;
  Eigen::Matrix3d M;
  M << d + c2 * x * x, xy - c1 * z, xz + c1 * y,  //
      xy + c1 * z, d + c2 * y * y, yz - c1 * x,   //
      xz - c1 * y, yz + c1 * x, d + c2 * z * z;
  return M;
}

// Below θ² = kSeriesT2 (θ < 0.1: the rotation of an MPC step and a small error usually are) the
// trigonometric coefficients come from their Taylor series in θ², truncated where the first
// omitted term is below 3e-18 of the sum (no sin/cos: a few fused multiply-adds instead).
constexpr double kSeriesT2 = 1e-2;

// On the sin/cos path (t2 >= kSeriesT2, or NaN): |w|² must be finite (see so3.hpp).
[[noreturn, gnu::cold, gnu::noinline]] void throwHugeAngle(const char* op) {
  throw NonFiniteError(std::string(op) +
                       ": the rotation vector is not finite or too large (|w|² overflows, "
                       "|w| > ~1.3e154)");
}
inline void requireFiniteAngle(double t2, const char* op) {
  if (!std::isfinite(t2)) [[unlikely]]
    throwHugeAngle(op);
}

// cos(θ/2) and sin(θ/2)/θ.
void halfAngle(double t2, double& c, double& s, const char* op) {
  if (t2 < kSeriesT2) {
    c = 1.0 + t2 * (-1.0 / 8.0 + t2 * (1.0 / 384.0 + t2 * (-1.0 / 46080.0 + t2 / 10321920.0)));
    s = 0.5 + t2 * (-1.0 / 48.0 + t2 * (1.0 / 3840.0 + t2 * (-1.0 / 645120.0 + t2 / 185794560.0)));
  } else {
    requireFiniteAngle(t2, op);
    const double t = std::sqrt(t2);
    const double sh = std::sin(0.5 * t);
    c = std::cos(0.5 * t);
    s = sh / t;
  }
}

// a = sin θ / θ, b = (1 − cos θ) / θ², d = (θ − sin θ) / θ³.
struct Coefficients {
  double a, b, d;
};
Coefficients seriesCoefficients(double t2) {
  return {1.0 + t2 * (-1.0 / 6.0 + t2 * (1.0 / 120.0 + t2 * (-1.0 / 5040.0 + t2 / 362880.0))),
          0.5 + t2 * (-1.0 / 24.0 + t2 * (1.0 / 720.0 + t2 * (-1.0 / 40320.0 + t2 / 3628800.0))),
          1.0 / 6.0 +
              t2 * (-1.0 / 120.0 + t2 * (1.0 / 5040.0 + t2 * (-1.0 / 362880.0 + t2 / 39916800.0)))};
}
Coefficients coefficients(double t2, const char* op) {
  if (t2 < kSeriesT2) return seriesCoefficients(t2);
  requireFiniteAngle(t2, op);
  const double t = std::sqrt(t2);
  const double s = std::sin(t);
  const double h = std::sin(0.5 * t);
  return {s / t, 2.0 * h * h / t2, (t - s) / (t2 * t)};
}
}  // namespace

Eigen::Quaterniond expQuaternion(const Eigen::Vector3d& w) {
  double c, s;  // c = cos(θ/2), s = sin(θ/2)/θ
  halfAngle(w.squaredNorm(), c, s, "so3::expQuaternion");
  return Eigen::Quaterniond(c, s * w.x(), s * w.y(), s * w.z());
}

Eigen::Matrix3d expMatrix(const Eigen::Vector3d& w) {
  const Coefficients k = coefficients(w.squaredNorm(), "so3::expMatrix");
  return hatPolynomial(w, w.squaredNorm(), 1.0, k.a, k.b);
}

Eigen::Vector3d logQuaternion(const Eigen::Quaterniond& q) {
  // Representative with w >= 0 so that the angle lies in [0, π].
  const double sign = q.w() < 0.0 ? -1.0 : 1.0;
  const double w = sign * q.w();
  const Eigen::Vector3d v = sign * q.vec();
  const double n2 = v.squaredNorm();
  double scale;  // θ / |v|
  if (n2 < 1e-3 * w * w) {
    // θ = 2 atan(z) with z = n / w (z² < 1e-3, θ < 0.064): scale = (2 / w) atan(z) / z, series
    // in z² to z^10 (first omitted term below 1e-19).
    const double z2 = n2 / (w * w);
    scale = 2.0 / w *
            (1.0 + z2 * (-1.0 / 3.0 +
                         z2 * (1.0 / 5.0 + z2 * (-1.0 / 7.0 + z2 * (1.0 / 9.0 - z2 / 11.0)))));
  } else {
    const double n = std::sqrt(n2);
    scale = 2.0 * std::atan2(n, w) / n;
  }
  return scale * v;
}

Eigen::Vector3d logMatrix(const Eigen::Matrix3d& R) {
  return logQuaternion(Eigen::Quaterniond(R).normalized());
}

Eigen::Matrix3d rightJacobian(const Eigen::Vector3d& w) {
  const Coefficients k = coefficients(w.squaredNorm(), "so3::rightJacobian");
  return hatPolynomial(w, w.squaredNorm(), 1.0, -k.b, k.d);
}

Eigen::Matrix3d leftJacobian(const Eigen::Vector3d& w) {
  return rightJacobian(-w);
}

Eigen::Matrix3d rightJacobianInverse(const Eigen::Vector3d& w) {
  const double t2 = w.squaredNorm();
  double e;  // 1/θ² − cot(θ/2) / (2θ)
  if (t2 < kSeriesT2) {
    // Series of (1 − (θ/2) cot(θ/2)) / θ² (no sin/cos for the small defects the MPC transports);
    // the first omitted term is below 1e-18 of the sum for θ < 0.1.
    e = 1.0 / 12.0 +
        t2 * (1.0 / 720.0 + t2 * (1.0 / 30240.0 + t2 * (1.0 / 1209600.0 + t2 / 47900160.0)));
  } else {
    requireFiniteAngle(t2, "so3::rightJacobianInverse");
    const double t = std::sqrt(t2);
    e = 1.0 / t2 - std::cos(0.5 * t) / (2.0 * t * std::sin(0.5 * t));
  }
  return hatPolynomial(w, t2, 1.0, 0.5, e);
}

Eigen::Matrix3d leftJacobianInverse(const Eigen::Vector3d& w) {
  return rightJacobianInverse(-w);
}

void expWithRightJacobian(const Eigen::Vector3d& w, Eigen::Quaterniond& q, Eigen::Matrix3d& R,
                          Eigen::Matrix3d& Jr) {
  const double t2 = w.squaredNorm();
  double c, s;  // quaternion: cos(θ/2), sin(θ/2)/θ
  Coefficients k;
  if (t2 < kSeriesT2) {
    halfAngle(t2, c, s, "so3::expWithRightJacobian");
    k = seriesCoefficients(t2);
  } else {
    requireFiniteAngle(t2, "so3::expWithRightJacobian");
    const double t = std::sqrt(t2);
    const double sh = std::sin(0.5 * t), ch = std::cos(0.5 * t);
    const double st = 2.0 * sh * ch;  // sin θ
    c = ch;
    s = sh / t;
    k = {st / t, 2.0 * sh * sh / t2, (t - st) / (t2 * t)};
  }
  q = Eigen::Quaterniond(c, s * w.x(), s * w.y(), s * w.z());
  R = hatPolynomial(w, t2, 1.0, k.a, k.b);
  Jr = hatPolynomial(w, t2, 1.0, -k.b, k.d);
}

}  // namespace so3

Rotation Rotation::fromQuaternion(const Eigen::Quaterniond& q, double tol) {
  detail::requireFinite(q.coeffs(), "Rotation::fromQuaternion: quaternion");
  const double n = q.norm();
  if (!(std::abs(n - 1.0) <= tol)) {
    throw NotOnManifoldError("Rotation::fromQuaternion: quaternion norm is " + std::to_string(n) +
                             ", not 1 (tolerance " + std::to_string(tol) + ")");
  }
  return fromUnitQuaternionUnchecked(q);
}

Rotation Rotation::fromMatrix(const Eigen::Matrix3d& R, double tol) {
  detail::requireFinite(R, "Rotation::fromMatrix: matrix");
  const double err = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (!(err <= tol)) {
    throw NotOnManifoldError("Rotation::fromMatrix: matrix is not orthonormal (max |RᵀR − I| = " +
                             std::to_string(err) + ", tolerance " + std::to_string(tol) + ")");
  }
  const double det = R.determinant();
  if (!(det > 0.0)) {
    throw NotOnManifoldError("Rotation::fromMatrix: det R = " + std::to_string(det) +
                             " (a reflection, not a rotation)");
  }
  return fromUnitQuaternionUnchecked(Eigen::Quaterniond(R));
}

Rotation Rotation::exp(const Eigen::Vector3d& w) {
  detail::requireFiniteNorm(w, "Rotation::exp: rotation vector");
  return fromUnitQuaternionUnchecked(so3::expQuaternion(w));
}

void SO3::validate(const Point& x) const {
  detail::requireFinite(x.quaternion().coeffs(), "SO3 point");
  const double n = x.quaternion().norm();
  if (!(std::abs(n - 1.0) <= 1e-9)) {
    throw NotOnManifoldError("SO3 point: quaternion norm " + std::to_string(n) + " is not 1");
  }
}

}  // namespace ommpc
