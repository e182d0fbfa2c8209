#pragma once
/// \file slung_load.hpp
/// A quadrotor carrying a point load on a cable of fixed length: state
/// R³ × R³ × SO(3) × S² × R³ = (p, v, R, q, ω) — the load's position and velocity, the
/// quadrotor's attitude, the cable direction q (from the quadrotor to the load) and its angular
/// velocity ω (the rotation-vector rate of q, q̇ = ω × q) — and the quadrotor's input
/// u = (a_T, Ω): the thrust per unit quadrotor mass and the body rate, as for models::Quadrotor
/// (ENU/FLU world and body, g = (0, 0, −|g|)). n = 14, l = 15, m = 4.
///
/// The quadrotor is at p_Q = p − L q. With the thrust F = m_Q a_T R e₃, the tension T of a taut
/// cable and ρ = m_Q / (m_Q + m_L), the point masses obey (Sreenath, Lee, Kumar, CDC 2013, with
/// the rate loop of the quadrotor model in place of the moment):
///   ṗ = v,
///   v̇ = g + ρ (a_T q·R e₃ − L |ω × q|²) q,            (the load: −T q / m_L + g)
///   Ṙ = R ⌊Ω⌋,
///   q̇ = ω × q,
///   ω̇ = −(a_T / L) q × R e₃,                            (gravity acts on both alike)
///   T = m_L ρ (L |ω × q|² − a_T q·R e₃)  (≥ 0 while the cable is taut).
/// The flow (what f means on each primitive, docs/mpc.md) is f = (v, v̇, Ω, ω, ω̇). The
/// Jacobians are analytic (flowJacobians); flowLocal (x ⊞ δx through the generic ⊞ of the
/// product) gives them by automatic differentiation too, and tests/system/test_system_suite.cpp
/// checks the two against each other and against central differences.
#include <Eigen/Core>

#include "ommpc/manifold/product.hpp"
#include "ommpc/manifold/rn.hpp"
#include "ommpc/manifold/s2.hpp"
#include "ommpc/manifold/so3.hpp"
#include "ommpc/manifold/so3_generic.hpp"

namespace ommpc::models {

struct SlungLoadParams {
  double gravity = 9.81;     ///< |g|, m/s²
  double quadMass = 1.0;     ///< m_Q, kg
  double loadMass = 0.4;     ///< m_L, kg
  double cableLength = 1.0;  ///< L, m
  double thrustMin = 0.5;    ///< a_T lower bound, m/s² (per unit quadrotor mass)
  double thrustMax = 39.0;   ///< a_T upper bound, m/s²
  double rateMax = 14.0;     ///< |Ω_i| bound, rad/s
  void validate() const;     ///< throws ConfigError naming the field
};

class SlungLoad {
 public:
  using State =
      Product<Named<"p", R3>, Named<"v", R3>, Named<"R", SO3>, Named<"q", S2>, Named<"w", R3>>;
  using Point = State::Point;
  static constexpr int kInputDim = 4;
  using Input = Eigen::Matrix<double, 4, 1>;
  using Flow = State::Flow;

  SlungLoad() : SlungLoad(SlungLoadParams{}) {}
  explicit SlungLoad(const SlungLoadParams& params);

  const State& manifold() const { return M_; }
  const SlungLoadParams& params() const { return params_; }
  Eigen::Vector3d gravityVector() const { return Eigen::Vector3d(0.0, 0.0, -params_.gravity); }
  /// ρ = m_Q / (m_Q + m_L).
  double massRatio() const { return rho_; }

  Flow flow(const Point& x, const Input& u) const {
    return rates<double>(x.get<"v">(), x.get<"R">().matrix(), x.get<"q">().vector(), x.get<"w">(),
                         u);
  }

  /// ∂f/∂δx and ∂f/∂δu (src/models/slung_load.cpp gives the derivation; checked against
  /// automatic differentiation of flowLocal and central differences).
  void flowJacobians(const Point& x, const Input& u, Eigen::Matrix<double, 15, 14>& Jx,
                     Eigen::Matrix<double, 15, 4>& Ju) const;

  /// f(x ⊞ δx, u) for a generic scalar (automatic differentiation).
  template <class T>
  Eigen::Matrix<T, 15, 1> flowLocal(const Point& x, const Eigen::Matrix<T, 14, 1>& dx,
                                    const Eigen::Matrix<T, 4, 1>& u) const {
    const auto [p, v, R, q, w] = M_.boxplusT<T>(x, dx);
    (void)p;
    return rates<T>(v, R, q, w, u);
  }

  /// The flow from the load velocity, the attitude matrix, the cable direction and rate.
  template <class T>
  Eigen::Matrix<T, 15, 1> rates(const Eigen::Matrix<T, 3, 1>& v, const Eigen::Matrix<T, 3, 3>& R,
                                const Eigen::Matrix<T, 3, 1>& q, const Eigen::Matrix<T, 3, 1>& w,
                                const Eigen::Matrix<T, 4, 1>& u) const {
    const Eigen::Matrix<T, 3, 1> z = R.col(2);
    const T along = u[0] * q.dot(z) - T(L_) * w.cross(q).squaredNorm();
    Eigen::Matrix<T, 15, 1> f;
    f.template segment<3>(0) = v;
    f.template segment<3>(3) = gravityVector().cast<T>() + (T(rho_) * along) * q;
    f.template segment<3>(6) = u.template tail<3>();
    f.template segment<3>(9) = w;
    f.template segment<3>(12) = (-u[0] / T(L_)) * q.cross(z);
    return f;
  }

  /// The quadrotor's position p − L q and velocity v − L ω × q.
  Eigen::Vector3d quadPosition(const Point& x) const {
    return x.get<"p">() - L_ * x.get<"q">().vector();
  }
  Eigen::Vector3d quadVelocity(const Point& x) const {
    return x.get<"v">() - L_ * x.get<"w">().cross(x.get<"q">().vector());
  }
  /// The cable tension T, N (negative: the rigid-link model pushes, a real cable goes slack).
  double tension(const Point& x, const Input& u) const;

  /// Hover with the load hanging: a_T = (m_Q + m_L) |g| / m_Q, Ω = 0.
  Input hoverInput() const { return Input(params_.gravity / rho_, 0.0, 0.0, 0.0); }
  Input inputLowerBound() const;
  Input inputUpperBound() const;
  /// A validated state from the load's position and velocity, the attitude, the cable direction
  /// and its rate (throws for non-finite values, a non-unit q).
  Point makeState(const Eigen::Vector3d& p, const Eigen::Vector3d& v, const Eigen::Matrix3d& R,
                  const Eigen::Vector3d& q, const Eigen::Vector3d& w) const;

 private:
  SlungLoadParams params_;
  State M_{};
  double rho_ = 1.0, L_ = 1.0;
};

}  // namespace ommpc::models
