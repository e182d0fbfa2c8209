#pragma once
/// \file pendulum.hpp
/// The 3-D pendulum / pointing device of the paper (Sec. III-A): the direction q ∈ S² of a rod
/// (or of a pointing device's axis), its angular velocity ω ∈ R³, and the angular acceleration
/// u = α ∈ R³ as input. State S² × R³ (n = 5, l = 6, m = 3); the flow (what f means on each
/// primitive, docs/mpc.md) is
///   f(x, u) = (ω, u − γ q × e₃),
/// ω being the rotation-vector rate of q (q̇ = ω × q, x ⊕ Δt f = (Exp(Δt ω) q, ω + Δt ω̇)), and
/// γ = g / l ≥ 0 the gravity term of a rod of length l hanging along −e₃ (γ = 0: a pointing
/// device without gravity). The component of ω along q spins the rod about itself and does not
/// move q.
///
/// Jacobians (q ⊞ δ = Exp(B(q) δ) q, so ∂q/∂δ = −⌊q⌋ B(q)):
///   J_x = [[0, I₃], [−γ ⌊e₃⌋ ⌊q⌋ B(q), 0]],   J_u = [[0], [I₃]],
/// checked against automatic differentiation of flowLocal and central differences
/// (tests/system/test_system_suite.cpp).
#include <Eigen/Core>

#include "ommpc/manifold/product.hpp"
#include "ommpc/manifold/rn.hpp"
#include "ommpc/manifold/s2.hpp"

namespace ommpc::models {

class Pendulum {
 public:
  using State = Product<Named<"q", S2>, Named<"w", R3>>;
  using Point = State::Point;
  static constexpr int kInputDim = 3;
  using Input = Eigen::Vector3d;
  using Flow = State::Flow;

  /// γ = g / l (1/s²), finite and ≥ 0 (throws ConfigError otherwise).
  explicit Pendulum(double gravityOverLength = 0.0);

  const State& manifold() const { return M_; }
  double gravityOverLength() const { return gamma_; }

  Flow flow(const Point& x, const Input& u) const {
    const Eigen::Vector3d& q = x.get<"q">().vector();
    Flow f;
    f.head<3>() = x.get<"w">();
    f.tail<3>() = u - gamma_ * q.cross(Eigen::Vector3d::UnitZ());
    return f;
  }

  void flowJacobians(const Point& x, const Input& u, Eigen::Matrix<double, 6, 5>& Jx,
                     Eigen::Matrix<double, 6, 3>& Ju) const;

  /// f(x ⊞ δx, u) for a generic scalar (automatic differentiation): the generic ⊞ of the
  /// state gives q and ω at x ⊞ δx.
  template <class T>
  Eigen::Matrix<T, 6, 1> flowLocal(const Point& x, const Eigen::Matrix<T, 5, 1>& dx,
                                   const Eigen::Matrix<T, 3, 1>& u) const {
    const auto [q, w] = M_.boxplusT<T>(x, dx);
    Eigen::Matrix<T, 6, 1> f;
    f.template head<3>() = w;
    f.template tail<3>() = u - T(gamma_) * q.cross(Eigen::Matrix<T, 3, 1>::UnitZ());
    return f;
  }

  /// The input that holds ω̇ = α against gravity at q: α + γ q × e₃.
  Input inputFor(const Eigen::Vector3d& q, const Eigen::Vector3d& alpha) const {
    return alpha + gamma_ * q.cross(Eigen::Vector3d::UnitZ());
  }
  /// A validated state (throws for a non-unit or non-finite q, a non-finite ω).
  Point makeState(const Eigen::Vector3d& q, const Eigen::Vector3d& w) const;

 private:
  State M_{};
  double gamma_ = 0.0;
};

}  // namespace ommpc::models
