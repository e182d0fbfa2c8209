#pragma once
/// \file boxminus_jacobian.hpp
/// The Jacobian of ⊟ in its first argument: T = ∂((y ⊞ ε) ⊟ x)/∂ε at y = x ⊞ δ, for any
/// manifold, fixed-size and allocation free.
///
/// It is what a cost ‖y ⊟ x^d‖² needs when y moves (Gauss–Newton about a point that is not the
/// reference) and what carries an error from the chart of one point into another's (the defect
/// of linearize.hpp). From the ⊞ axioms, (x ⊞ (δ + J⁻¹ε + o(ε))) = (x ⊞ δ) ⊞ ε with
/// J = ∂((x ⊞ (δ + ε)) ⊟ (x ⊞ δ))/∂ε the ⊞ Jacobian, so T = J⁻¹: a manifold's closed form
/// (`boxplusJacobianInverse`, SO(3)), else the inverse of its ⊞ Jacobian; identity on R^n; block
/// diagonal on a product.
#include <type_traits>

#include "ommpc/manifold/concepts.hpp"
#include "ommpc/manifold/product.hpp"
#include "ommpc/manifold/rn.hpp"

namespace ommpc {

namespace detail {

template <class M>
struct IsRn : std::false_type {};
template <int N>
struct IsRn<Rn<N>> : std::true_type {};
template <FixedString Name, int N>
struct IsRn<Named<Name, Rn<N>>> : std::true_type {};

template <class M>
struct IsProduct : std::false_type {};
template <class... Ms>
struct IsProduct<Product<Ms...>> : std::true_type {};

/// T = ∂((y ⊞ ε) ⊟ x)/∂ε at y = x ⊞ d of one primitive: its closed form, else J⁻¹.
template <Manifold M>
Eigen::Matrix<double, M::kDim, M::kDim> boxplusJacobianInverse(const M& m,
                                                               const typename M::Point& x,
                                                               const typename M::Tangent& d) {
  if constexpr (HasBoxplusJacobianInverse<M>) {
    return m.boxplusJacobianInverse(x, d);
  } else {
    Eigen::Matrix<double, M::kDim, M::kDim> J(m.dim(), m.dim());
    (void)m.boxplus(x, d, &J);
    return J.inverse();
  }
}

}  // namespace detail

/// T = ∂((y ⊞ ε) ⊟ x)/∂ε at y = x ⊞ d (d = y ⊟ x): the Jacobian of ⊟ in its first argument,
/// block by block on a product (identity on R^n blocks).
template <Manifold M>
void boxminusJacobian(const M& m, const typename M::Point& x, const typename M::Tangent& d,
                      Eigen::Matrix<double, M::kDim, M::kDim>& T) {
  if constexpr (detail::IsProduct<M>::value) {
    T.setZero();
    detail::forIndex<M::kCount>([&](auto I) {
      using Mi = typename M::template Component<I>;
      auto blk = m.template block<I, I, false>(T);
      if constexpr (detail::IsRn<Mi>::value) {
        blk.setIdentity();
      } else {
        const auto di = m.template segment<I>(d);
        blk = detail::boxplusJacobianInverse(m.template component<I>(), x.template get<I>(),
                                             typename Mi::Tangent(di));
      }
    });
  } else if constexpr (detail::IsRn<M>::value) {
    T.setIdentity();
  } else {
    T = detail::boxplusJacobianInverse(m, x, d);
  }
}

}  // namespace ommpc
