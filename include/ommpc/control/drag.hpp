#pragma once
/// \file
/// Linear rotor drag −R D Rᵀ v (D = diag(d_x, d_y, d_z), body frame, models::QuadrotorParams::
/// drag) for the baselines whose attitude is a set of ZYX Euler angles (the attitude-command and
/// Euler-angle MPCs): the acceleration and its Jacobians of models/rotor_drag.hpp, and the
/// Jacobian in Euler angles.
///
/// With M = ∂(−R D Rᵀ v)/∂δθ for the right perturbation R Exp(δθ) (rotor_drag.hpp) and
/// R = R_z(ψ) R_y(θ) R_x(φ),
/// ∂R/∂φ = R ⌊e₁⌋, ∂R/∂θ = R ⌊R_xᵀ e₂⌋, ∂R/∂ψ = R ⌊Rᵀ e₃⌋, so ∂/∂(φ, θ, ψ) = M (e₁, R_xᵀ e₂, Rᵀ
/// e₃).
#include <Eigen/Core>
#include <cmath>

#include "ommpc/models/rotor_drag.hpp"

namespace ommpc::control::drag {

/// R_z(ψ) R_y(θ) R_x(φ) for a generic scalar (control::eulerToRotation is its double form).
template <class T>
Eigen::Matrix<T, 3, 3> zyx(const T& roll, const T& pitch, const T& yaw) {
  using std::cos;
  using std::sin;
  const T cf = cos(roll), sf = sin(roll), ct = cos(pitch), st = sin(pitch);
  const T cp = cos(yaw), sp = sin(yaw);
  Eigen::Matrix<T, 3, 3> R;
  R << cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf,  //
      sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf,   //
      -st, ct * sf, ct * cf;
  return R;
}

using models::rotor_drag::acceleration;
using models::rotor_drag::velocityJacobian;

/// ∂(−R D Rᵀ v)/∂(φ, θ, ψ) for R = zyx(φ, θ, ψ) (columns: roll, pitch, yaw).
inline Eigen::Matrix3d eulerJacobian(const Eigen::Matrix3d& R, const Eigen::Vector3d& D,
                                     const Eigen::Vector3d& v, double roll) {
  const Eigen::Matrix3d M = models::rotor_drag::rotationJacobian(R, D, v);
  Eigen::Matrix3d K;
  K.col(0) = Eigen::Vector3d::UnitX();
  K.col(1) = Eigen::Vector3d(0.0, std::cos(roll), -std::sin(roll));
  K.col(2) = R.row(2).transpose();
  return M * K;
}

}  // namespace ommpc::control::drag
