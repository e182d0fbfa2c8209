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

/// out = G_x + dt G_f J (n×n), exploiting the block-diagonal G's of products and G = I of R^n.
template <Manifold M, class JX, class Out>
void assembleFx(const M& m, const typename M::Point& x, const typename M::Flow& v, double dt,
                const JX& J, Out& out) {
  if constexpr (IsProduct<M>::value) {
    out.setZero();
    forIndex<M::kCount>([&](auto I) {
      using Mi = typename M::template Component<I>;
      constexpr int ni = Mi::kDim, li = Mi::kFlowDim;
      const int r = m.template tangentOffset<I>(), fr = m.template flowOffset<I>();
      const auto& mi = m.template component<I>();
      const auto& xi = x.template get<I>();
      const auto vi = m.template flowSegment<I>(v);
      auto rows = out.template middleRows<ni>(r);
      if constexpr (IsRn<Mi>::value) {
        rows = dt * J.template middleRows<li>(fr);
        rows.template middleCols<ni>(r) += Eigen::Matrix<double, ni, ni>::Identity();
      } else {
        const typename Mi::Flow vin = vi;
        rows = dt * (mi.Gf(xi, vin) * J.template middleRows<li>(fr));
        rows.template middleCols<ni>(r) += mi.Gx(xi, vin);
      }
    });
  } else {
    out = m.Gx(x, v) + dt * (m.Gf(x, v) * J);
  }
}

/// out = dt G_f J (n×cols).
template <Manifold M, class JU, class Out>
void assembleFu(const M& m, const typename M::Point& x, const typename M::Flow& v, double dt,
                const JU& J, Out& out) {
  if constexpr (IsProduct<M>::value) {
    forIndex<M::kCount>([&](auto I) {
      using Mi = typename M::template Component<I>;
      constexpr int ni = Mi::kDim, li = Mi::kFlowDim;
      const int r = m.template tangentOffset<I>(), fr = m.template flowOffset<I>();
      auto rows = out.template middleRows<ni>(r);
      if constexpr (IsRn<Mi>::value) {
        rows = dt * J.template middleRows<li>(fr);
      } else {
        const typename Mi::Flow vin = m.template flowSegment<I>(v);
        rows = dt * (m.template component<I>().Gf(x.template get<I>(), vin) * J.template middleRows<li>(fr));
      }
    });
  } else {
    out = dt * (m.Gf(x, v) * J);
  }
}

/// Left-multiplies A and B by T = [∂⊞ at (base, c)]⁻¹ (identity blocks for R^n are skipped).
template <Manifold M, class MA, class MB>
void applyChartTransport(const M& m, const typename M::Point& base, const typename M::Tangent& c,
                         MA& A, MB& B) {
  if constexpr (IsProduct<M>::value) {
    forIndex<M::kCount>([&](auto I) {
      using Mi = typename M::template Component<I>;
      if constexpr (!IsRn<Mi>::value) {
        constexpr int ni = Mi::kDim;
        const int r = m.template tangentOffset<I>();
        const typename Mi::Tangent ci = m.template segment<I>(c);
        Eigen::Matrix<double, ni, ni> J;
        (void)m.template component<I>().boxplus(base.template get<I>(), ci, &J);
        const Eigen::Matrix<double, ni, ni> T = J.inverse();
        A.template middleRows<ni>(r) = (T * A.template middleRows<ni>(r)).eval();
        B.template middleRows<ni>(r) = (T * B.template middleRows<ni>(r)).eval();
      }
    });
  } else if constexpr (!IsRn<M>::value) {
    Eigen::Matrix<double, M::kDim, M::kDim> J;
    (void)m.boxplus(base, c, &J);
    const Eigen::Matrix<double, M::kDim, M::kDim> T = J.inverse();
    A = (T * A).eval();
    B = (T * B).eval();
  }
}

}  // namespace detail

/// Linearizes stage k of the error system along (x^d_k, u^d_k) → x^d_{k+1}.
template <System S>
void linearizeStage(const S& sys, const typename S::State::Point& xd, const typename S::Input& ud,
                    const typename S::State::Point& xdNext, double dt, DefectHandling defect,
                    StageLinearization<S>& out, JacobianMethod method = JacobianMethod::Best) {
  const auto& M = sys.manifold();
  const typename S::State::Flow v = dt * sys.flow(xd, ud);
  FlowJacobianX<S> Jx;
  FlowJacobianU<S> Ju;
  flowJacobians(sys, xd, ud, Jx, Ju, method);
  detail::assembleFx(M, xd, v, dt, Jx, out.A);
  detail::assembleFu(M, xd, v, dt, Ju, out.B);
  if (defect == DefectHandling::Exact) {
    out.c = M.boxminus(M.oplus(xd, v), xdNext);
    detail::applyChartTransport(M, xdNext, out.c, out.A, out.B);
  } else {
    out.c.setZero();
  }
}

}  // namespace ommpc
