#pragma once
/// \file concepts.hpp
/// What a manifold type must provide (paper Sec. II–III, eq. 12). See docs/adding-a-manifold.md.
#include <Eigen/Core>
#include <concepts>
#include <cstddef>
#include <random>

namespace ommpc {

/// A manifold M with chart dimension n = kDim and flow dimension l = kFlowDim (Eigen::Dynamic
/// when known only at run time, then dim()/flowDim() tell). Points are values of M::Point;
/// tangent vectors δ ∈ Rⁿ, flow vectors v ∈ Rˡ. The manifold object itself may carry data (a
/// surface's height function, a dynamic dimension) and is passed wherever points are combined.
template <class M>
concept Manifold = requires(const M& m, const typename M::Point& x, const typename M::Tangent& d,
                            const typename M::Flow& v, std::mt19937_64& rng,
                            Eigen::Matrix<double, M::kDim, M::kDim>* J) {
  typename M::Point;
  typename M::Tangent;
  typename M::Flow;
  typename M::Ambient;
  { M::kDim } -> std::convertible_to<int>;
  { M::kFlowDim } -> std::convertible_to<int>;
  { M::kAmbientDim } -> std::convertible_to<int>;
  { m.dim() } -> std::convertible_to<int>;
  { m.flowDim() } -> std::convertible_to<int>;
  { m.chartRadius() } -> std::convertible_to<double>;
  { m.identity() } -> std::same_as<typename M::Point>;
  { m.random(rng) } -> std::same_as<typename M::Point>;
  { m.boxplus(x, d) } -> std::same_as<typename M::Point>;
  // x ⊞ δ with its Jacobian J = ∂(x ⊞ (δ + ε))/∂ε written to *J when J is not null (products,
  // the linearization and the constraints call this form).
  { m.boxplus(x, d, J) } -> std::same_as<typename M::Point>;
  { m.boxminus(x, x) } -> std::same_as<typename M::Tangent>;
  { m.oplus(x, v) } -> std::same_as<typename M::Point>;
  // G_x (n×n) and G_f (n×l) of eq. (12), in closed form.
  { m.Gx(x, v) } -> std::convertible_to<Eigen::Matrix<double, M::kDim, M::kDim>>;
  { m.Gf(x, v) } -> std::convertible_to<Eigen::Matrix<double, M::kDim, M::kFlowDim>>;
  // An embedding of the point in a vector space, used to compare points independently of ⊟.
  { m.ambient(x) } -> std::convertible_to<typename M::Ambient>;
  m.validate(x);  // throws ommpc::Error when x is not a valid point
};

// Optional hooks of a manifold (docs/adding-a-robot.md, "Hooks"). The library calls each one
// when the manifold has it and falls back to the required members otherwise.

/// y = x ⊕ v with G_x and G_f in one call (shares Exp(v) and the like); else oplus, Gx, Gf.
template <class M>
concept HasFusedOplusJacobians = Manifold<M> &&
    requires(const M& m, const typename M::Point& x, const typename M::Flow& v,
             Eigen::Matrix<double, M::kDim, M::kDim>& Gx,
             Eigen::Matrix<double, M::kDim, M::kFlowDim>& Gf) {
  { m.oplusWithJacobians(x, v, Gx, Gf) } -> std::same_as<typename M::Point>;
};

/// ∂((y ⊞ ε) ⊟ x)/∂ε at y = x ⊞ δ in closed form; else the inverse of boxplus's Jacobian.
template <class M>
concept HasBoxplusJacobianInverse = Manifold<M> &&
    requires(const M& m, const typename M::Point& x, const typename M::Tangent& d) {
  {
    m.boxplusJacobianInverse(x, d)
    } -> std::convertible_to<Eigen::Matrix<double, M::kDim, M::kDim>>;
};

/// x ⊞ δ and x ⊕ v for a generic scalar T (e.g. Eigen::AutoDiffScalar) with x a double point:
/// what a state-dependent `flowLocal` needs. The result is the point in the manifold's natural
/// generic form: R^n a vector, SO(2) the angle, SO(3) the rotation matrix, S² the unit vector,
/// a surface its (x, y), a product a std::tuple of its components' forms.
template <class M>
concept HasGenericBoxplus = Manifold<M> &&
    requires(const M& m, const typename M::Point& x, const Eigen::Matrix<double, M::kDim, 1>& d,
             const Eigen::Matrix<double, M::kFlowDim, 1>& v) {
  m.template boxplusT<double>(x, d);
  m.template oplusT<double>(x, v);
};

}  // namespace ommpc
