#pragma once
/// \file system.hpp
/// What a system provides (paper Sec. III-A, V): its state manifold, its input dimension m and
/// its flow f(x, u) ∈ Rˡ, so that the discrete model is the canonical form of eq. (4),
///   x_{k+1} = x_k ⊕ Δt f(x_k, u_k).
/// Optionally, the system-specific Jacobians of eqs. (10)–(11),
///   J_x = ∂f(x ⊞ δx, u)/∂δx (l×n)   and   J_u = ∂f(x, u + δu)/∂δu (l×m),
/// as `void flowJacobians(x, u, J_x&, J_u&) const`. Without them the library differentiates
/// `template <class T> Matrix<T, l, 1> flowLocal(x, δx, u) const` — f(x ⊞ δx, u) written for a
/// generic scalar — by forward-mode automatic differentiation (Eigen's AutoDiffScalar), or, when
/// the system has neither, by central differences (see flowJacobians below).
#include <Eigen/Core>
#include <concepts>

#include "ommpc/manifold/concepts.hpp"

namespace ommpc {

template <class S>
concept System = requires(const S& s, const typename S::State::Point& x,
                          const typename S::Input& u) {
  typename S::State;
  requires Manifold<typename S::State>;
  typename S::Input;
  { S::kInputDim } -> std::convertible_to<int>;
  { s.manifold() } -> std::convertible_to<const typename S::State&>;
  { s.flow(x, u) } -> std::convertible_to<typename S::State::Flow>;
};

template <System S>
using FlowJacobianX = Eigen::Matrix<double, S::State::kFlowDim, S::State::kDim>;
template <System S>
using FlowJacobianU = Eigen::Matrix<double, S::State::kFlowDim, S::kInputDim>;

template <class S>
concept HasAnalyticJacobians = System<S> &&
    requires(const S& s, const typename S::State::Point& x, const typename S::Input& u,
             FlowJacobianX<S>& Jx, FlowJacobianU<S>& Ju) {
  s.flowJacobians(x, u, Jx, Ju);
};

template <class S>
concept HasLocalFlow = System<S> &&
    requires(const S& s, const typename S::State::Point& x,
             const Eigen::Matrix<double, S::State::kDim, 1>& dx, const typename S::Input& u) {
  { s.template flowLocal<double>(x, dx, u) } -> std::convertible_to<typename S::State::Flow>;
};

/// The discrete model of the prediction.
///  * `Euler`: the paper's canonical form (eq. 4), x_{k+1} = x_k ⊕ Δt f(x_k, u_k), first order.
///  * `Midpoint`: the explicit midpoint rule on the manifold (second-order Runge–Kutta–Munthe-Kaas
///    / Crouch–Grossman; for order 2 the two coincide and need no dexp⁻¹ correction):
///    x_{k+1} = x_k ⊕ Δt f(x_k ⊕ (Δt/2) f(x_k, u_k), u_k). Its local error is O(Δt³); on the
///    quadrotor it integrates p exactly for a constant thrust direction (p + Δt v + ½Δt² a).
enum class Discretization { Euler, Midpoint };

/// The mean flow f̄ of one step: x_{k+1} = x_k ⊕ Δt f̄(x_k, u_k).
template <System S>
typename S::State::Flow meanFlow(const S& s, const typename S::State::Point& x,
                                 const typename S::Input& u, double dt,
                                 Discretization scheme = Discretization::Euler) {
  const typename S::State::Flow f = s.flow(x, u);
  if (scheme == Discretization::Euler) return f;
  return s.flow(s.manifold().oplus(x, (0.5 * dt * f).eval()), u);
}

/// One step of the discrete model: x ⊕ Δt f̄(x, u) (Euler: eq. 4).
template <System S>
typename S::State::Point discreteStep(const S& s, const typename S::State::Point& x,
                                      const typename S::Input& u, double dt,
                                      Discretization scheme = Discretization::Euler) {
  return s.manifold().oplus(x, (dt * meanFlow(s, x, u, dt, scheme)).eval());
}

}  // namespace ommpc
