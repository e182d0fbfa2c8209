#pragma once
/// \file numeric.hpp
/// Central finite differences of the definitions in eq. (12) and of ⊞, for checking the
/// closed-form Jacobians of any manifold (the generic test suite and `ommpc check` use them).
#include "ommpc/manifold/concepts.hpp"

namespace ommpc::numeric {

/// ∂/∂δ [((x ⊞ δ) ⊕ v) ⊟ (x ⊕ v)] at δ = 0, by central differences with step h.
template <Manifold M>
Eigen::Matrix<double, M::kDim, M::kDim> Gx(const M& m, const typename M::Point& x,
                                           const typename M::Flow& v, double h = 1e-6) {
  const int n = m.dim();
  const typename M::Point y = m.oplus(x, v);
  Eigen::Matrix<double, M::kDim, M::kDim> G(n, n);
  for (int i = 0; i < n; ++i) {
    typename M::Tangent e = M::Tangent::Zero(n);
    e[i] = h;
    G.col(i) = (m.boxminus(m.oplus(m.boxplus(x, e), v), y) -
                m.boxminus(m.oplus(m.boxplus(x, (-e).eval()), v), y)) /
               (2.0 * h);
  }
  return G;
}

/// ∂/∂δ [(x ⊕ (v + δ)) ⊟ (x ⊕ v)] at δ = 0, by central differences with step h.
template <Manifold M>
Eigen::Matrix<double, M::kDim, M::kFlowDim> Gf(const M& m, const typename M::Point& x,
                                               const typename M::Flow& v, double h = 1e-6) {
  const int n = m.dim(), l = m.flowDim();
  const typename M::Point y = m.oplus(x, v);
  Eigen::Matrix<double, M::kDim, M::kFlowDim> G(n, l);
  for (int j = 0; j < l; ++j) {
    typename M::Flow e = M::Flow::Zero(l);
    e[j] = h;
    G.col(j) =
        (m.boxminus(m.oplus(x, (v + e).eval()), y) - m.boxminus(m.oplus(x, (v - e).eval()), y)) /
        (2.0 * h);
  }
  return G;
}

/// ∂/∂ε [(x ⊞ (δ + ε)) ⊟ (x ⊞ δ)] at ε = 0: the Jacobian of ⊞ in the chart at x ⊞ δ.
template <Manifold M>
Eigen::Matrix<double, M::kDim, M::kDim> boxplusJacobian(const M& m, const typename M::Point& x,
                                                        const typename M::Tangent& d,
                                                        double h = 1e-6) {
  const int n = m.dim();
  const typename M::Point z = m.boxplus(x, d);
  Eigen::Matrix<double, M::kDim, M::kDim> J(n, n);
  for (int i = 0; i < n; ++i) {
    typename M::Tangent e = M::Tangent::Zero(n);
    e[i] = h;
    J.col(i) = (m.boxminus(m.boxplus(x, (d + e).eval()), z) -
                m.boxminus(m.boxplus(x, (d - e).eval()), z)) /
               (2.0 * h);
  }
  return J;
}

}  // namespace ommpc::numeric
