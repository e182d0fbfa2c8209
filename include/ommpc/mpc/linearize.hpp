#pragma once
/// \file linearize.hpp
/// The linearized error system along a reference (paper Sec. IV-A, eqs. 8–12).
///
/// With v_k = Δt f(x^d_k, u^d_k) and y_k = x^d_k ⊕ v_k, the error δx_k = x_k ⊟ x^d_k obeys
///   δx_{k+1} ≈ A_k δx_k + B_k δu_k + c_k,
///   F_x = G_x(x^d_k, v_k) + Δt G_f(x^d_k, v_k) J_x,   F_u = Δt G_f(x^d_k, v_k) J_u   (eqs. 10–11)
/// where J_x, J_u are the system's Jacobians. For a reference that satisfies the model
/// (y_k = x^d_{k+1}, the paper's assumption) A_k = F_x, B_k = F_u and c_k = 0.
///
/// Real references do not satisfy the discrete model exactly. With the defect handled
/// (`DefectHandling::Exact`, the default) the error is measured in the chart of x^d_{k+1}:
///   c_k = y_k ⊟ x^d_{k+1},   A_k = T_k F_x,   B_k = T_k F_u,
///   T_k = ∂((y_k ⊞ ε) ⊟ x^d_{k+1})/∂ε = [∂((x^d_{k+1} ⊞ (c_k + ε)) ⊟ (x^d_{k+1} ⊞ c_k))/∂ε]⁻¹,
/// which keeps the prediction exact to first order in δ for any reference. `Off` reproduces the
/// paper: c_k = 0, A_k = F_x, B_k = F_u.
#include <type_traits>

#include "ommpc/manifold/product.hpp"
#include "ommpc/manifold/rn.hpp"
#include "ommpc/system/jacobians.hpp"

namespace ommpc {

enum class DefectHandling {
  Off,    ///< the paper's error system (13): c_k = 0
  Exact,  ///< c_k = y_k ⊟ x^d_{k+1} and the chart transport T_k
};

template <System S>
struct StageLinearization {
  static constexpr int n = S::State::kDim, m = S::kInputDim;
  Eigen::Matrix<double, n, n> A;
  Eigen::Matrix<double, n, m> B;
  Eigen::Matrix<double, n, 1> c;
};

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

/// x ⊕ v with G_x and G_f; uses the manifold's fused `oplusWithJacobians` when it has one.
template <Manifold M>
typename M::Point oplusWithJacobians(const M& m, const typename M::Point& x,
                                     const typename M::Flow& v,
                                     Eigen::Matrix<double, M::kDim, M::kDim>& Gx,
                                     Eigen::Matrix<double, M::kDim, M::kFlowDim>& Gf) {
  if constexpr (requires { m.oplusWithJacobians(x, v, Gx, Gf); }) {
    return m.oplusWithJacobians(x, v, Gx, Gf);
  } else {
    Gx = m.Gx(x, v);
    Gf = m.Gf(x, v);
    return m.oplus(x, v);
  }
}

/// T = ∂((y ⊞ ε) ⊟ x)/∂ε at y = x ⊞ δ, the inverse of the ⊞ Jacobian.
template <Manifold M>
Eigen::Matrix<double, M::kDim, M::kDim> boxplusJacobianInverse(const M& m,
                                                               const typename M::Point& x,
                                                               const typename M::Tangent& d) {
  if constexpr (requires { m.boxplusJacobianInverse(x, d); }) {
    return m.boxplusJacobianInverse(x, d);
  } else {
    Eigen::Matrix<double, M::kDim, M::kDim> J(m.dim(), m.dim());
    (void)m.boxplus(x, d, &J);
    return J.inverse();
  }
}

/// Rows of A = G_x + dt G_f J_x and B = dt G_f J_u belonging to one primitive (rows r.., flow
/// rows fr..), and that primitive's part of y = x ⊕ v. R^n blocks need no G's at all.
template <Manifold Mi, class MX, class MU, class JX, class JU>
typename Mi::Point linearizeBlock(const Mi& mi, const typename Mi::Point& xi,
                                  const typename Mi::Flow& vi, double dt, const JX& Jx,
                                  const JU& Ju, int r, int fr, MX& A, MU& B) {
  constexpr int ni = Mi::kDim, li = Mi::kFlowDim;
  auto Ar = A.template middleRows<ni>(r);
  auto Br = B.template middleRows<ni>(r);
  if constexpr (IsRn<Mi>::value) {
    Ar = dt * Jx.template middleRows<li>(fr);
    Ar.template middleCols<ni>(r) += Eigen::Matrix<double, ni, ni>::Identity();
    Br = dt * Ju.template middleRows<li>(fr);
    return xi + vi;
  } else {
    Eigen::Matrix<double, ni, ni> Gx;
    Eigen::Matrix<double, ni, li> Gf;
    typename Mi::Point yi = oplusWithJacobians(mi, xi, vi, Gx, Gf);
    Ar.noalias() = dt * (Gf * Jx.template middleRows<li>(fr));
    Ar.template middleCols<ni>(r) += Gx;
    Br.noalias() = dt * (Gf * Ju.template middleRows<li>(fr));
    return yi;
  }
}

/// Left-multiplies rows of A and B by the chart transport T (identity for R^n: skipped).
template <Manifold Mi, class MX, class MU>
void transportBlock(const Mi& mi, const typename Mi::Point& base, const typename Mi::Tangent& ci,
                    int r, MX& A, MU& B) {
  if constexpr (!IsRn<Mi>::value) {
    constexpr int ni = Mi::kDim;
    const Eigen::Matrix<double, ni, ni> T = boxplusJacobianInverse(mi, base, ci);
    A.template middleRows<ni>(r) = (T * A.template middleRows<ni>(r)).eval();
    B.template middleRows<ni>(r) = (T * B.template middleRows<ni>(r)).eval();
  }
}

}  // namespace detail

/// Linearizes stage k of the error system along (x^d_k, u^d_k) → x^d_{k+1} into A, B, c (the
/// controller writes straight into its QP's stage arrays).
template <System S>
void linearizeStage(const S& sys, const typename S::State::Point& xd, const typename S::Input& ud,
                    const typename S::State::Point& xdNext, double dt, DefectHandling defect,
                    Eigen::Matrix<double, S::State::kDim, S::State::kDim>& A,
                    Eigen::Matrix<double, S::State::kDim, S::kInputDim>& B,
                    Eigen::Matrix<double, S::State::kDim, 1>& c,
                    JacobianMethod method = JacobianMethod::Best);

/// Linearizes stage k of the error system along (x^d_k, u^d_k) → x^d_{k+1}.
template <System S>
void linearizeStage(const S& sys, const typename S::State::Point& xd, const typename S::Input& ud,
                    const typename S::State::Point& xdNext, double dt, DefectHandling defect,
                    StageLinearization<S>& out, JacobianMethod method = JacobianMethod::Best) {
  linearizeStage(sys, xd, ud, xdNext, dt, defect, out.A, out.B, out.c, method);
}

template <System S>
void linearizeStage(const S& sys, const typename S::State::Point& xd, const typename S::Input& ud,
                    const typename S::State::Point& xdNext, double dt, DefectHandling defect,
                    Eigen::Matrix<double, S::State::kDim, S::State::kDim>& A,
                    Eigen::Matrix<double, S::State::kDim, S::kInputDim>& B,
                    Eigen::Matrix<double, S::State::kDim, 1>& c, JacobianMethod method) {
  using M = typename S::State;
  const M& man = sys.manifold();
  typename M::Flow f;
  FlowJacobianX<S> Jx;
  FlowJacobianU<S> Ju;
  if constexpr (requires { sys.flowAndJacobians(xd, ud, f, Jx, Ju); }) {
    if (method == JacobianMethod::Best || method == JacobianMethod::Analytic) {
      sys.flowAndJacobians(xd, ud, f, Jx, Ju);
    } else {
      f = sys.flow(xd, ud);
      flowJacobians(sys, xd, ud, Jx, Ju, method);
    }
  } else {
    f = sys.flow(xd, ud);
    flowJacobians(sys, xd, ud, Jx, Ju, method);
  }
  const typename M::Flow v = dt * f;
  typename M::Point y;
  if constexpr (detail::IsProduct<M>::value) {
    A.setZero();
    detail::forIndex<M::kCount>([&](auto I) {
      const typename M::template Component<I>::Flow vi = man.template flowSegment<I>(v);
      y.template get<I>() = detail::linearizeBlock(
          man.template component<I>(), xd.template get<I>(), vi, dt, Jx, Ju,
          man.template tangentOffset<I>(), man.template flowOffset<I>(), A, B);
    });
  } else {
    A.setZero();
    y = detail::linearizeBlock(man, xd, v, dt, Jx, Ju, 0, 0, A, B);
  }
  if (defect == DefectHandling::Exact) {
    c = man.boxminus(y, xdNext);
    if constexpr (detail::IsProduct<M>::value) {
      detail::forIndex<M::kCount>([&](auto I) {
        const typename M::template Component<I>::Tangent ci = man.template segment<I>(c);
        detail::transportBlock(man.template component<I>(), xdNext.template get<I>(), ci,
                               man.template tangentOffset<I>(), A, B);
      });
    } else {
      detail::transportBlock(man, xdNext, c, 0, A, B);
    }
  } else {
    c.setZero();
  }
}

}  // namespace ommpc
