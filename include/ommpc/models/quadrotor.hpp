#pragma once
/// \file quadrotor.hpp
/// The quadrotor of paper Sec. VI-A: state R³ × R³ × SO(3) = (p, v, R), input u = (a_T, ω).
///
/// Frames. p and v are in the world frame, R maps body to world, ω is the body rate, a_T ≥ 0
/// the collective thrust per unit mass along the thrust axis.
/// * Library default, `FrameConvention::EnuFlu` (ROS REP-103): world east-north-up, body
///   forward-left-up, gravity g = (0, 0, −9.81), thrust along +z_body:
///       ṗ = v,  v̇ = g + a_T R e₃,  Ṙ = R⌊ω⌋.
/// * The paper's convention, `FrameConvention::NedFrd`: world north-east-down, body
///   forward-right-down, g = (0, 0, +9.81), thrust along −z_body: v̇ = g − a_T R e₃ (eq. 14).
/// Both are `v̇ = g + s a_T R e₃` with s = +1 (ENU/FLU) or −1 (NED/FRD); `toNedFrd`/`toEnuFlu`
/// convert states and inputs between them.
///
/// f(x, u) = [v; g + s a_T R e₃; ω] (eq. 15c) and the Jacobians of eq. (16):
///   ∂f/∂δx = [[0, I, 0], [0, 0, −s a_T R⌊e₃⌋], [0, 0, 0]],
///   ∂f/∂δu = [[0, 0], [s R e₃, 0], [0, I]].
///
/// Optional linear rotor drag (QuadrotorParams::drag, D = diag(d_x, d_y, d_z) in the body
/// frame, Faessler et al. 2018): v̇ = g + s a_T R e₃ − R D Rᵀ v. With b = Rᵀv and the right
/// perturbation R Exp(δθ) (R Exp(δθ) D Exp(−δθ) Rᵀ v ≈ R (D b + ⌊δθ⌋ D b − D ⌊δθ⌋ b)) the
/// velocity rows of ∂f/∂δx gain −R D Rᵀ (δv) and R (⌊D b⌋ − D ⌊b⌋) (δθ). D = 0 (the default)
/// skips the term: the numbers are those of the model without drag, bit for bit.
#include <Eigen/Core>

#include "ommpc/manifold/product.hpp"
#include "ommpc/manifold/rn.hpp"
#include "ommpc/manifold/so3.hpp"
#include "ommpc/manifold/so3_generic.hpp"
#include "ommpc/models/rotor_drag.hpp"

namespace ommpc::models {

enum class FrameConvention { EnuFlu, NedFrd };

struct QuadrotorParams {
  double gravity = 9.81;  ///< |g|, m/s²
  FrameConvention frame = FrameConvention::EnuFlu;
  double thrustMin = 0.5;   ///< a_T lower bound, m/s²
  double thrustMax = 39.0;  ///< a_T upper bound, m/s² (≈ 4 g)
  double rateMax = 14.0;    ///< |ω_i| bound, rad/s (≈ 800°/s)
  double hoverThrottle =
      0.5;  ///< normalized throttle at hover: throttle = k_T a_T, k_T = thr_h/|g|
  /// Linear rotor drag D = diag(d_x, d_y, d_z), 1/s per unit mass, body frame, each >= 0:
  /// the acceleration −R D Rᵀ v. Zero: no drag (the paper's model).
  Eigen::Vector3d drag = Eigen::Vector3d::Zero();
  void validate() const;  ///< throws ConfigError
};

class Quadrotor {
 public:
  using State = Product<Named<"p", R3>, Named<"v", R3>, Named<"R", SO3>>;
  using Point = State::Point;
  static constexpr int kInputDim = 4;
  using Input = Eigen::Matrix<double, 4, 1>;
  using Flow = State::Flow;

  Quadrotor() = default;
  explicit Quadrotor(const QuadrotorParams& params);

  const State& manifold() const { return state_; }
  const QuadrotorParams& params() const { return params_; }
  /// The gravity vector in the world frame and the thrust-axis sign s.
  Eigen::Vector3d gravityVector() const { return g_; }
  double thrustSign() const { return s_; }
  /// The drag diagonal D (body frame) and whether any of it is nonzero.
  const Eigen::Vector3d& drag() const { return params_.drag; }
  bool hasDrag() const { return hasDrag_; }

  /// The drag acceleration −R D Rᵀ v (models/rotor_drag.hpp).
  Eigen::Vector3d dragAcceleration(const Eigen::Matrix3d& R, const Eigen::Vector3d& v) const {
    return rotor_drag::acceleration<double>(R, params_.drag, v);
  }
  /// Its Jacobians: ∂/∂δv = −R D Rᵀ, ∂/∂δθ = R (⌊D b⌋ − D ⌊b⌋), b = Rᵀv (added to Jv, Jth).
  void addDragJacobians(const Eigen::Matrix3d& R, const Eigen::Vector3d& v,
                        Eigen::Ref<Eigen::Matrix3d> Jv, Eigen::Ref<Eigen::Matrix3d> Jth) const {
    Jv.noalias() += rotor_drag::velocityJacobian(R, params_.drag);
    Jth.noalias() += rotor_drag::rotationJacobian(R, params_.drag, v);
  }

  Flow flow(const Point& x, const Input& u) const {
    Flow f;
    f.segment<3>(0) = x.get<"v">();
    f.segment<3>(3) = g_ + (s_ * u[0]) * (x.get<"R">() * Eigen::Vector3d::UnitZ());
    if (hasDrag_) f.segment<3>(3) += dragAcceleration(x.get<"R">().matrix(), x.get<"v">());
    f.segment<3>(6) = u.tail<3>();
    return f;
  }

  void flowJacobians(const Point& x, const Input& u, Eigen::Matrix<double, 9, 9>& Jx,
                     Eigen::Matrix<double, 9, 4>& Ju) const {
    const Eigen::Matrix3d R = x.get<"R">().matrix();
    Jx.setZero();
    Jx.block<3, 3>(0, 3).setIdentity();
    // −s a_T R ⌊e₃⌋: columns (−s a_T)(R e₂, −R e₁, 0)
    Jx.block<3, 1>(3, 6) = (-s_ * u[0]) * R.col(1);
    Jx.block<3, 1>(3, 7) = (s_ * u[0]) * R.col(0);
    if (hasDrag_) addDragJacobians(R, x.get<"v">(), Jx.block<3, 3>(3, 3), Jx.block<3, 3>(3, 6));
    Ju.setZero();
    Ju.block<3, 1>(3, 0) = s_ * R.col(2);
    Ju.block<3, 3>(6, 1).setIdentity();
  }

  /// f and its Jacobians in one pass (what the linearization calls).
  void flowAndJacobians(const Point& x, const Input& u, Flow& f, Eigen::Matrix<double, 9, 9>& Jx,
                        Eigen::Matrix<double, 9, 4>& Ju) const {
    flowJacobians(x, u, Jx, Ju);
    f.segment<3>(0) = x.get<"v">();
    f.segment<3>(3) = g_ + u[0] * Ju.block<3, 1>(3, 0);  // Ju(3:6, 0) = s R e3
    if (hasDrag_) f.segment<3>(3) += dragAcceleration(x.get<"R">().matrix(), x.get<"v">());
    f.segment<3>(6) = u.tail<3>();
  }

  /// f(x ⊞ δx, u) for a generic scalar (automatic differentiation).
  template <class T>
  Eigen::Matrix<T, 9, 1> flowLocal(const Point& x, const Eigen::Matrix<T, 9, 1>& dx,
                                   const Eigen::Matrix<T, 4, 1>& u) const {
    const Eigen::Matrix<T, 3, 3> R =
        x.get<"R">().matrix().cast<T>() * so3::expMatrixT<T>(dx.template segment<3>(6));
    Eigen::Matrix<T, 9, 1> f;
    const Eigen::Matrix<T, 3, 1> v = x.get<"v">().cast<T>() + dx.template segment<3>(3);
    f.template segment<3>(0) = v;
    f.template segment<3>(3) = g_.cast<T>() + (T(s_) * u[0]) * R.col(2);
    if (hasDrag_) f.template segment<3>(3) += dragAccelerationT<T>(R, v);
    f.template segment<3>(6) = u.template tail<3>();
    return f;
  }

  /// −R D Rᵀ v for a generic scalar.
  template <class T>
  Eigen::Matrix<T, 3, 1> dragAccelerationT(const Eigen::Matrix<T, 3, 3>& R,
                                           const Eigen::Matrix<T, 3, 1>& v) const {
    return rotor_drag::acceleration<T>(R, params_.drag, v);
  }

  /// Hover input (a_T = |g|, ω = 0).
  Input hoverInput() const { return Input(params_.gravity, 0.0, 0.0, 0.0); }
  Input inputLowerBound() const;
  Input inputUpperBound() const;
  /// Normalized throttle for a thrust acceleration (paper Sec. VI-A-4: thr = k_T a_T).
  double throttle(double thrustAcceleration) const {
    return params_.hoverThrottle * thrustAcceleration / params_.gravity;
  }
  /// A state from position, velocity and rotation, validated (throws on NaN).
  Point makeState(const Eigen::Vector3d& p, const Eigen::Vector3d& v, const Rotation& R) const;

 private:
  QuadrotorParams params_{};
  State state_{};
  Eigen::Vector3d g_ = Eigen::Vector3d(0.0, 0.0, -9.81);
  double s_ = 1.0;
  bool hasDrag_ = false;
};

/// The paper's MPC weights for its trajectories (a) and (b) (Sec. VI-A-4), in the error
/// coordinates (δp, δv, δθ) and (δa_T, δω): Q = P = diag(15000×3, 40×3, 80×3),
/// R = diag(0.5, 0.6, 0.6, 0.6).
inline Eigen::Matrix<double, 9, 9> paperStateWeight() {
  return (Eigen::Matrix<double, 9, 1>() << 15000, 15000, 15000, 40, 40, 40, 80, 80, 80)
      .finished()
      .asDiagonal();
}
inline Eigen::Matrix4d paperInputWeight() {
  return Eigen::Vector4d(0.5, 0.6, 0.6, 0.6).asDiagonal();
}

/// Converts a state or an input between the ENU/FLU and NED/FRD conventions (an involution:
/// the same map goes both ways). World: (x, y, z) ↦ (y, x, −z); body: (x, y, z) ↦ (x, −y, −z).
Quadrotor::Point convertFrames(const Quadrotor::Point& x);
Quadrotor::Input convertFrames(const Quadrotor::Input& u);

}  // namespace ommpc::models
