#pragma once
/// \file quadrotor_rate_loop.hpp
/// The quadrotor with its inner loop: state R³ × R³ × SO(3) × R³ × R = (p, v, R, ω, a_T), input
/// the commands u = (a_c, ω_c) the flight controller's rate loop takes.
///
/// The kinematic model (quadrotor.hpp) applies the commanded thrust and body rate at once. A
/// real vehicle reaches them through its rate controller and its motors; to first order,
///   ṗ = v,  v̇ = g + s a_T R e₃,  Ṙ = R⌊ω⌋,  ω̇ = T_ω⁻¹ (ω_c − ω),  ȧ_T = (a_c − a_T)/τ_T,
/// with T_ω = diag(τ_ω, τ_ω, τ_ψ) the closed rate loop's time constants (roll and pitch, yaw)
/// and τ_T the motors' (docs/tracking.md says how to identify them from a logged step response;
/// `ommpc identify` fits them). Yaw is the slow axis of a quadrotor: its torque comes from the
/// rotors' drag moment, and a mixer that saturates gives it what roll, pitch and thrust leave. An
/// MPC on this model plans through the lags it commands through. Frames and s as models::Quadrotor.
///
/// Jacobians (tangent order δp, δv, δθ, δω, δa; flow order the same):
///   ∂f/∂δx: rows v: −s a_T R⌊e₃⌋ (δθ), s R e₃ (δa); rows p: I (δv); rows θ: I (δω);
///           rows ω: −T_ω⁻¹ (δω); row a: −1/τ_T (δa);
///   ∂f/∂δu: rows ω: T_ω⁻¹ (δω_c); row a: 1/τ_T (δa_c).
/// With the kinematic model's rotor drag D (QuadrotorParams::drag) v̇ gains −R D Rᵀ v and its
/// rows v gain −R D Rᵀ (δv) and R (⌊D b⌋ − D ⌊b⌋) (δθ), b = Rᵀv, as in models::Quadrotor.
#include <Eigen/Core>

#include "ommpc/manifold/product.hpp"
#include "ommpc/manifold/rn.hpp"
#include "ommpc/manifold/so3.hpp"
#include "ommpc/manifold/so3_generic.hpp"
#include "ommpc/models/quadrotor.hpp"

namespace ommpc::models {

struct RateLoopParams {
  double tauRate = 0.03;    ///< τ_ω, s: closed rate loop (roll and pitch), first order
  double tauThrust = 0.02;  ///< τ_T, s: collective thrust (motor lag)
  double tauYaw = 0.0;      ///< τ_ψ, s: the yaw axis of the rate loop; 0: τ_ω
  /// (τ_ω, τ_ω, τ_ψ): the rate loop's time constant per body axis.
  Eigen::Vector3d rateTimeConstants() const {
    return {tauRate, tauRate, tauYaw > 0.0 ? tauYaw : tauRate};
  }
  void validate() const;  ///< throws ConfigError
};

class QuadrotorRateLoop {
 public:
  using State =
      Product<Named<"p", R3>, Named<"v", R3>, Named<"R", SO3>, Named<"w", R3>, Named<"a", R1>>;
  using Point = State::Point;
  static constexpr int kInputDim = 4;
  using Input = Eigen::Matrix<double, 4, 1>;
  using Flow = State::Flow;
  static constexpr int n = State::kDim;  // 13

  QuadrotorRateLoop() : QuadrotorRateLoop(Quadrotor{}, RateLoopParams{}) {}
  QuadrotorRateLoop(const Quadrotor& kinematic, const RateLoopParams& lag);

  const State& manifold() const { return state_; }
  const Quadrotor& kinematic() const { return kin_; }
  const RateLoopParams& lag() const { return lag_; }

  Flow flow(const Point& x, const Input& u) const {
    Flow f;
    const double a = x.get<"a">()[0];
    f.segment<3>(0) = x.get<"v">();
    f.segment<3>(3) = g_ + (s_ * a) * (x.get<"R">() * Eigen::Vector3d::UnitZ());
    if (kin_.hasDrag())
      f.segment<3>(3) += kin_.dragAcceleration(x.get<"R">().matrix(), x.get<"v">());
    f.segment<3>(6) = x.get<"w">();
    f.segment<3>(9) = (u.tail<3>() - x.get<"w">()).cwiseProduct(invTauW_);
    f[12] = (u[0] - a) * invTauT_;
    return f;
  }

  void flowJacobians(const Point& x, const Input& u, Eigen::Matrix<double, n, n>& Jx,
                     Eigen::Matrix<double, n, 4>& Ju) const {
    (void)u;
    const Eigen::Matrix3d R = x.get<"R">().matrix();
    const double a = x.get<"a">()[0];
    Jx.setZero();
    Jx.block<3, 3>(0, 3).setIdentity();
    Jx.block<3, 1>(3, 6) = (-s_ * a) * R.col(1);
    Jx.block<3, 1>(3, 7) = (s_ * a) * R.col(0);
    Jx.block<3, 1>(3, 12) = s_ * R.col(2);
    if (kin_.hasDrag())
      kin_.addDragJacobians(R, x.get<"v">(), Jx.block<3, 3>(3, 3), Jx.block<3, 3>(3, 6));
    Jx.block<3, 3>(6, 9).setIdentity();
    Jx.block<3, 3>(9, 9).diagonal() = -invTauW_;
    Jx(12, 12) = -invTauT_;
    Ju.setZero();
    Ju(12, 0) = invTauT_;
    Ju.block<3, 3>(9, 1).diagonal() = invTauW_;
  }

  void flowAndJacobians(const Point& x, const Input& u, Flow& f, Eigen::Matrix<double, n, n>& Jx,
                        Eigen::Matrix<double, n, 4>& Ju) const {
    flowJacobians(x, u, Jx, Ju);
    f = flow(x, u);
  }

  /// f(x ⊞ δx, u) for a generic scalar (automatic differentiation; tests).
  template <class T>
  Eigen::Matrix<T, n, 1> flowLocal(const Point& x, const Eigen::Matrix<T, n, 1>& dx,
                                   const Eigen::Matrix<T, 4, 1>& u) const {
    const Eigen::Matrix<T, 3, 3> R =
        x.get<"R">().matrix().cast<T>() * so3::expMatrixT<T>(dx.template segment<3>(6));
    const Eigen::Matrix<T, 3, 1> w = x.get<"w">().cast<T>() + dx.template segment<3>(9);
    const T a = T(x.get<"a">()[0]) + dx[12];
    Eigen::Matrix<T, n, 1> f;
    const Eigen::Matrix<T, 3, 1> v = x.get<"v">().cast<T>() + dx.template segment<3>(3);
    f.template segment<3>(0) = v;
    f.template segment<3>(3) = g_.cast<T>() + (T(s_) * a) * R.col(2);
    if (kin_.hasDrag()) f.template segment<3>(3) += kin_.dragAccelerationT<T>(R, v);
    f.template segment<3>(6) = w;
    f.template segment<3>(9) = (u.template tail<3>() - w).cwiseProduct(invTauW_.cast<T>());
    f[12] = (u[0] - a) * T(invTauT_);
    return f;
  }

  /// The full state from the kinematic one and the lag states.
  static Point extend(const Quadrotor::Point& x, const Eigen::Vector3d& w, double a) {
    return Point(x.get<"p">(), x.get<"v">(), x.get<"R">(), w, Eigen::Matrix<double, 1, 1>(a));
  }
  /// The command that makes the lag states follow a reference (ω^d, a_T^d) with derivatives
  /// (ω̇^d, ȧ_T^d): ω_c = ω^d + T_ω ω̇^d, a_c = a_T^d + τ_T ȧ_T^d.
  Input referenceCommand(const Eigen::Vector3d& w, const Eigen::Vector3d& wDot, double a,
                         double aDot) const {
    Input u;
    u[0] = a + lag_.tauThrust * aDot;
    u.tail<3>() = w + lag_.rateTimeConstants().cwiseProduct(wDot);
    return u;
  }

 private:
  Quadrotor kin_;
  RateLoopParams lag_;
  State state_{};
  Eigen::Vector3d g_;
  double s_ = 1.0;
  Eigen::Vector3d invTauW_ = Eigen::Vector3d::Ones();
  double invTauT_ = 1.0;
};

}  // namespace ommpc::models
