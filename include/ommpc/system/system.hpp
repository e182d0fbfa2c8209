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
#include <cstddef>
#include <type_traits>
#include <unsupported/Eigen/AutoDiff>
#include <utility>

#include "ommpc/manifold/concepts.hpp"

namespace ommpc {

/// The required part of a system: its state manifold, its input type and dimension, and f.
template <class S>
concept SystemInterface = requires(const S& s, const typename S::State::Point& x,
                                   const typename S::Input& u) {
  typename S::State;
  requires Manifold<typename S::State>;
  typename S::Input;
  { S::kInputDim } -> std::convertible_to<int>;
  { s.manifold() } -> std::convertible_to<const typename S::State&>;
  { s.flow(x, u) } -> std::convertible_to<typename S::State::Flow>;
};

namespace detail {
template <class V>
constexpr int rowsOf() {
  if constexpr (requires { V::RowsAtCompileTime; }) {
    return V::RowsAtCompileTime;
  } else {
    return -2;  // not an Eigen vector
  }
}
constexpr bool sameDim(int a, int b) {
  return a == b || a == Eigen::Dynamic || b == Eigen::Dynamic;
}
template <class S>
using FlowResult = std::remove_cvref_t<decltype(std::declval<const S&>().flow(
    std::declval<const typename S::State::Point&>(), std::declval<const typename S::Input&>()))>;
}  // namespace detail

/// f(x, u) has the flow dimension l of the state manifold (an Eigen vector with l rows: a flow
/// of the wrong size would otherwise convert, and fail at run time or deep inside Eigen).
template <class S>
concept SystemFlowHasStateFlowDim = SystemInterface<S> &&
    detail::sameDim(detail::rowsOf<detail::FlowResult<S>>(), S::State::kFlowDim);
/// The input is an Eigen vector of kInputDim rows.
template <class S>
concept SystemInputHasInputDim = SystemInterface<S> &&
    detail::sameDim(detail::rowsOf<typename S::Input>(),
                    S::kInputDim) && detail::rowsOf<typename S::Input>()
!= -2;

/// A system (paper Sec. III-A): see the file comment. A type that misses one of the parts names
/// the failed part in the compiler's message (SystemInterface, SystemFlowHasStateFlowDim, ...).
template <class S>
concept System = SystemInterface<S> && SystemFlowHasStateFlowDim<S> && SystemInputHasInputDim<S>;

template <System S>
using FlowJacobianX = Eigen::Matrix<double, S::State::kFlowDim, S::State::kDim>;
template <System S>
using FlowJacobianU = Eigen::Matrix<double, S::State::kFlowDim, S::kInputDim>;

// Optional hooks of a system (docs/adding-a-robot.md, "Hooks"). A hook that is declared with a
// signature the library cannot call is a compile error naming the expected signature
// (checkSystemHooks below), never silently ignored.

/// `void flowJacobians(const Point& x, const Input& u, Eigen::Matrix<double, l, n>& Jx,
///                     Eigen::Matrix<double, l, m>& Ju) const`: J_x, J_u in closed form.
template <class S>
concept HasAnalyticJacobians = System<S> &&
    requires(const S& s, const typename S::State::Point& x, const typename S::Input& u,
             FlowJacobianX<S>& Jx, FlowJacobianU<S>& Ju) {
  s.flowJacobians(x, u, Jx, Ju);
};

/// `void flowAndJacobians(const Point& x, const Input& u, Flow& f, Eigen::Matrix<double, l, n>&
/// Jx, Eigen::Matrix<double, l, m>& Ju) const`: f and its Jacobians in one pass (what the
/// linearization calls when it exists).
template <class S>
concept HasFusedFlowJacobians = System<S> &&
    requires(const S& s, const typename S::State::Point& x, const typename S::Input& u,
             typename S::State::Flow& f, FlowJacobianX<S>& Jx, FlowJacobianU<S>& Ju) {
  s.flowAndJacobians(x, u, f, Jx, Ju);
};

/// The forward-mode scalar the library differentiates `flowLocal` with.
template <System S>
using AutoDiffScalar =
    Eigen::AutoDiffScalar<Eigen::Matrix<double, S::State::kDim + S::kInputDim, 1>>;

/// `template <class T> Eigen::Matrix<T, l, 1> flowLocal(const Point& x,
///  const Eigen::Matrix<T, n, 1>& dx, const Eigen::Matrix<T, m, 1>& u) const`: f(x ⊞ δx, u) for
/// a generic scalar T, differentiated by automatic differentiation. The state's boxplusT gives
/// x ⊞ δx in generic form (manifold/concepts.hpp, HasGenericBoxplus).
namespace detail {
/// Converts to const T& and to nothing else (two user conversions are never chained): a
/// parameter declared as another type (an Eigen matrix of double where the AutoDiff scalar is
/// passed, which Eigen's converting constructor accepts only to fail inside) does not match.
template <class T>
struct Exactly {
  const T& value;
  operator const T&() const { return value; }  // NOLINT: implicit on purpose
};
}  // namespace detail

template <class S>
concept HasLocalFlow = System<S> &&
    requires(const S& s, const typename S::State::Point& x,
             const Eigen::Matrix<double, S::State::kDim, 1>& dx, const typename S::Input& u,
             detail::Exactly<Eigen::Matrix<AutoDiffScalar<S>, S::State::kDim, 1>> dxa,
             detail::Exactly<Eigen::Matrix<AutoDiffScalar<S>, S::kInputDim, 1>> ua) {
  { s.template flowLocal<double>(x, dx, u) } -> std::convertible_to<typename S::State::Flow>;
  {
    s.template flowLocal<AutoDiffScalar<S>>(x, dxa, ua)
    } -> std::convertible_to<Eigen::Matrix<AutoDiffScalar<S>, S::State::kFlowDim, 1>>;
};

namespace detail {
template <class S>
concept DeclaresFlowJacobians = requires {
  &S::flowJacobians;
};
template <class S>
concept DeclaresFlowAndJacobians = requires {
  &S::flowAndJacobians;
};
template <class S>
concept DeclaresFlowLocal = requires {
  &S::template flowLocal<double>;
};
}  // namespace detail

namespace detail {
template <class M>
concept DeclaresOplusWithJacobians = requires {
  &M::oplusWithJacobians;
};
template <class M>
concept DeclaresBoxplusJacobianInverse = requires {
  &M::boxplusJacobianInverse;
};

/// The manifold hooks of M and, for a product, of each component (the linearization calls them
/// component by component).
template <class M>
consteval bool checkManifoldHooks() {
  static_assert(!DeclaresOplusWithJacobians<M> || HasFusedOplusJacobians<M>,
                "ommpc: a manifold's oplusWithJacobians has the wrong signature; expected "
                "`Point oplusWithJacobians(const Point& x, const Flow& v, "
                "Eigen::Matrix<double, n, n>& Gx, Eigen::Matrix<double, n, l>& Gf) const` "
                "(see docs/adding-a-manifold.md)");
  static_assert(!DeclaresBoxplusJacobianInverse<M> || HasBoxplusJacobianInverse<M>,
                "ommpc: a manifold's boxplusJacobianInverse has the wrong signature; expected "
                "`Eigen::Matrix<double, n, n> boxplusJacobianInverse(const Point& x, "
                "const Tangent& delta) const` (see docs/adding-a-manifold.md)");
  if constexpr (requires { M::kCount; }) {
    return []<std::size_t... I>(std::index_sequence<I...>) {
      return (checkManifoldHooks<typename M::template Component<I>>() && ...);
    }
    (std::make_index_sequence<M::kCount>{});
  } else {
    return true;
  }
}
}  // namespace detail

/// Compile-time check of the optional hooks a system and its state manifold declare: each must
/// have the signature the library calls (a hook that does not match would otherwise be ignored).
/// Used by flowJacobians() and OnManifoldMpc; call it in your own code with
/// `static_assert(ommpc::checkSystemHooks<MySystem>());`.
template <System S>
consteval bool checkSystemHooks() {
  static_assert(detail::checkManifoldHooks<typename S::State>());
  static_assert(!detail::DeclaresFlowJacobians<S> || HasAnalyticJacobians<S>,
                "ommpc: the system's flowJacobians has the wrong signature; expected "
                "`void flowJacobians(const Point& x, const Input& u, "
                "Eigen::Matrix<double, l, n>& Jx, Eigen::Matrix<double, l, m>& Ju) const` "
                "(l = State::kFlowDim, n = State::kDim, m = kInputDim; see "
                "docs/adding-a-robot.md)");
  static_assert(!detail::DeclaresFlowAndJacobians<S> || HasFusedFlowJacobians<S>,
                "ommpc: the system's flowAndJacobians has the wrong signature; expected "
                "`void flowAndJacobians(const Point& x, const Input& u, Flow& f, "
                "Eigen::Matrix<double, l, n>& Jx, Eigen::Matrix<double, l, m>& Ju) const` "
                "(see docs/adding-a-robot.md)");
  static_assert(!detail::DeclaresFlowLocal<S> || HasLocalFlow<S>,
                "ommpc: the system's flowLocal cannot be called with the automatic-"
                "differentiation scalar; expected `template <class T> Eigen::Matrix<T, l, 1> "
                "flowLocal(const Point& x, const Eigen::Matrix<T, n, 1>& dx, "
                "const Eigen::Matrix<T, m, 1>& u) const` (every argument but x in T; see "
                "docs/adding-a-robot.md)");
  return true;
}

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
