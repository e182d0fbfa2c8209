#pragma once
/// \file
/// Linear rotor drag a = −R D Rᵀ v (D = diag(d_x, d_y, d_z), body frame, 1/s; Faessler et al.
/// 2018), written once for every model that carries it: the on-manifold quadrotor models and
/// the Euler-angle baselines (control/drag.hpp).
///
/// With b = Rᵀv: ∂a/∂v = −R D Rᵀ and, for a rotation perturbed on the right, R Exp(δθ),
/// R Exp(δθ) D Exp(−δθ) Rᵀ v ≈ R (D b + ⌊δθ⌋ D b − D ⌊δθ⌋ b), so ∂a/∂δθ = R (⌊D b⌋ − D ⌊b⌋).
#include <Eigen/Core>

#include "ommpc/manifold/so3.hpp"

namespace ommpc::models::rotor_drag {

/// −R D Rᵀ v for a generic scalar (automatic differentiation).
template <class T>
Eigen::Matrix<T, 3, 1> acceleration(const Eigen::Matrix<T, 3, 3>& R, const Eigen::Vector3d& D,
                                    const Eigen::Matrix<T, 3, 1>& v) {
  const Eigen::Matrix<T, 3, 1> b = R.transpose() * v;
  Eigen::Matrix<T, 3, 1> Db;
  for (int i = 0; i < 3; ++i) Db[i] = T(D[i]) * b[i];
  return -(R * Db);
}

/// ∂(−R D Rᵀ v)/∂v = −R D Rᵀ.
inline Eigen::Matrix3d velocityJacobian(const Eigen::Matrix3d& R, const Eigen::Vector3d& D) {
  return -(R * D.asDiagonal() * R.transpose());
}

/// ∂(−R D Rᵀ v)/∂δθ = R (⌊D b⌋ − D ⌊b⌋), b = Rᵀv, for the right perturbation R Exp(δθ).
inline Eigen::Matrix3d rotationJacobian(const Eigen::Matrix3d& R, const Eigen::Vector3d& D,
                                        const Eigen::Vector3d& v) {
  const Eigen::Vector3d b = R.transpose() * v;
  return R * (so3::hat(D.cwiseProduct(b)) - D.asDiagonal() * so3::hat(b));
}

}  // namespace ommpc::models::rotor_drag
