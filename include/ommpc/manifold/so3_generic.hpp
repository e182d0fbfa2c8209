#pragma once
/// \file so3_generic.hpp
/// hat and Exp for a generic scalar (e.g. Eigen::AutoDiffScalar), so that a system can write
/// f(x ⊞ δx, u) once for automatic differentiation. The small-angle branch is the second-order
/// Taylor polynomial, which is exact in value and first derivative at δ = 0.
#include <Eigen/Core>
#include <cmath>
#include <limits>

#include "ommpc/errors.hpp"

namespace ommpc::so3 {

template <class T>
Eigen::Matrix<T, 3, 3> hatT(const Eigen::Matrix<T, 3, 1>& w) {
  Eigen::Matrix<T, 3, 3> W;
  W << T(0), -w.z(), w.y(), w.z(), T(0), -w.x(), -w.y(), w.x(), T(0);
  return W;
}

template <class T>
Eigen::Matrix<T, 3, 3> expMatrixT(const Eigen::Matrix<T, 3, 1>& w) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  const T t2 = w.squaredNorm();
  // NaN, or |w|² overflows (|w| > ~1e154): no representable angle, never a NaN matrix
  if (!(t2 <= T(std::numeric_limits<double>::max())))
    detail::throwNonFiniteNorm("so3::expMatrixT: the rotation vector");
  const Eigen::Matrix<T, 3, 3> W = hatT(w);
  const Eigen::Matrix<T, 3, 3> I = Eigen::Matrix<T, 3, 3>::Identity();
  if (t2 < 1e-12) return I + W + T(0.5) * W * W;
  const T t = sqrt(t2);
  return I + (sin(t) / t) * W + ((T(1) - cos(t)) / t2) * W * W;
}

}  // namespace ommpc::so3
