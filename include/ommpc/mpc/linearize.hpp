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
#include "ommpc/manifold/boxminus_jacobian.hpp"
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

/// x ⊕ v with G_x and G_f; uses the manifold's fused `oplusWithJacobians` when it has one.
template <Manifold M>
typename M::Point oplusWithJacobians(const M& m, const typename M::Point& x,
                                     const typename M::Flow& v,
                                     Eigen::Matrix<double, M::kDim, M::kDim>& Gx,
                                     Eigen::Matrix<double, M::kDim, M::kFlowDim>& Gf) {
  if constexpr (HasFusedOplusJacobians<M>) {
    return m.oplusWithJacobians(x, v, Gx, Gf);
  } else {
    Gx = m.Gx(x, v);
    Gf = m.Gf(x, v);
    return m.oplus(x, v);
  }
}

/// Stage rows of one primitive (rows r.., flow rows fr..): its part y_i of y = x ⊕ v, its defect
/// c_i = y_i ⊟ x^d_{k+1,i} and its rows of A = T (G_x + dt G_f J_x), B = dt T G_f J_u, with the
/// chart transport T folded into G_x and G_f before the products (T = I, c_i = 0 without the
/// defect). R^n blocks need no G's and no T. Flow rows of J_x that are all zero (a flow that does
/// not depend on the state, as the quadrotor's ω) skip their product.
template <Manifold Mi, class MX, class MU, class VC, class JX, class JU>
void linearizeBlock(const Mi& mi, const typename Mi::Point& xi, const typename Mi::Flow& vi,
                    const typename Mi::Point& xNext, double dt, bool exact, const JX& Jx,
                    const JU& Ju, int r, int fr, MX& A, MU& B, VC& c) {
  constexpr int ni = Mi::kDim, li = Mi::kFlowDim;
  auto Ar = A.template middleRows<ni>(r);
  auto Br = B.template middleRows<ni>(r);
  auto ci = c.template segment<ni>(r);
  const auto Jxr = Jx.template middleRows<li>(fr);
  const auto Jur = Ju.template middleRows<li>(fr);
  if constexpr (IsRn<Mi>::value) {
    Ar = dt * Jxr;
    Ar.template middleCols<ni>(r) += Eigen::Matrix<double, ni, ni>::Identity();
    Br = dt * Jur;
    if (exact)
      ci = mi.boxminus(typename Mi::Point(xi + vi), xNext);
    else
      ci.setZero();
  } else {
    Eigen::Matrix<double, ni, ni> Gx;
    Eigen::Matrix<double, ni, li> Gf;
    const typename Mi::Point yi = oplusWithJacobians(mi, xi, vi, Gx, Gf);
    if (exact) {
      ci = mi.boxminus(yi, xNext);
      const Eigen::Matrix<double, ni, ni> T = boxplusJacobianInverse(mi, xNext, ci);
      Gx = (T * Gx).eval();
      Gf = (T * Gf).eval();
    } else {
      ci.setZero();
    }
    if ((Jxr.array() == 0.0).all()) {  // NaN compares unequal: it takes the product
      Ar.setZero();
    } else {
      Ar.noalias() = dt * (Gf * Jxr);
    }
    Ar.template middleCols<ni>(r) += Gx;
    Br.noalias() = dt * (Gf * Jur);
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
                    JacobianMethod method = JacobianMethod::Best,
                    Discretization scheme = Discretization::Euler);

/// Linearizes stage k of the error system along (x^d_k, u^d_k) → x^d_{k+1}.
template <System S>
void linearizeStage(const S& sys, const typename S::State::Point& xd, const typename S::Input& ud,
                    const typename S::State::Point& xdNext, double dt, DefectHandling defect,
                    StageLinearization<S>& out, JacobianMethod method = JacobianMethod::Best,
                    Discretization scheme = Discretization::Euler) {
  linearizeStage(sys, xd, ud, xdNext, dt, defect, out.A, out.B, out.c, method, scheme);
}

namespace detail {

/// f(x, u) and its Jacobians J_x, J_u by `method` (the system's fused call when it has one).
template <System S>
void flowWithJacobians(const S& sys, const typename S::State::Point& x, const typename S::Input& u,
                       typename S::State::Flow& f, FlowJacobianX<S>& Jx, FlowJacobianU<S>& Ju,
                       JacobianMethod method) {
  if constexpr (HasFusedFlowJacobians<S>) {
    if (method == JacobianMethod::Best || method == JacobianMethod::Analytic) {
      sys.flowAndJacobians(x, u, f, Jx, Ju);
      return;
    }
  }
  f = sys.flow(x, u);
  flowJacobians(sys, x, u, Jx, Ju, method);
}

}  // namespace detail

/// The mean flow f̄ of one step of `scheme` (x_{k+1} = x ⊕ Δt f̄(x, u), see discreteStep) and
/// its Jacobians J̄_x = ∂f̄(x ⊞ δx, u)/∂δx, J̄_u = ∂f̄/∂δu. Euler: f̄ = f. Midpoint, with
/// h = Δt/2, x_m = x ⊕ h f(x, u):  f̄ = f(x_m, u),
///   J̄_x = J_x(x_m) (G_x(x, h f) + h G_f(x, h f) J_x(x)),
///   J̄_u = J_x(x_m) h G_f(x, h f) J_u(x) + J_u(x_m),
/// the chain rule through the half step (its error-state Jacobians, eqs. 10–11).
template <System S>
void meanFlowAndJacobians(const S& sys, const typename S::State::Point& x,
                          const typename S::Input& u, double dt, Discretization scheme,
                          typename S::State::Flow& f, FlowJacobianX<S>& Jx, FlowJacobianU<S>& Ju,
                          JacobianMethod method = JacobianMethod::Best) {
  detail::flowWithJacobians(sys, x, u, f, Jx, Ju, method);
  if (scheme == Discretization::Euler) return;
  using M = typename S::State;
  const M& man = sys.manifold();
  const double h = 0.5 * dt;
  const typename M::Flow vh = h * f;
  Eigen::Matrix<double, M::kDim, M::kDim> Gx;
  Eigen::Matrix<double, M::kDim, M::kFlowDim> Gf;
  const typename M::Point xm = detail::oplusWithJacobians(man, x, vh, Gx, Gf);
  // Half-step error Jacobians (F_x, F_u of the half step).
  const Eigen::Matrix<double, M::kDim, M::kDim> Fx = Gx + h * (Gf * Jx);
  const Eigen::Matrix<double, M::kDim, S::kInputDim> Fu = h * (Gf * Ju);
  FlowJacobianX<S> JxM;
  FlowJacobianU<S> JuM;
  detail::flowWithJacobians(sys, xm, u, f, JxM, JuM, method);
  Jx.noalias() = JxM * Fx;
  Ju = JuM;
  Ju.noalias() += JxM * Fu;
}

template <System S>
void linearizeStage(const S& sys, const typename S::State::Point& xd, const typename S::Input& ud,
                    const typename S::State::Point& xdNext, double dt, DefectHandling defect,
                    Eigen::Matrix<double, S::State::kDim, S::State::kDim>& A,
                    Eigen::Matrix<double, S::State::kDim, S::kInputDim>& B,
                    Eigen::Matrix<double, S::State::kDim, 1>& c, JacobianMethod method,
                    Discretization scheme) {
  using M = typename S::State;
  const M& man = sys.manifold();
  typename M::Flow f;
  FlowJacobianX<S> Jx;
  FlowJacobianU<S> Ju;
  meanFlowAndJacobians(sys, xd, ud, dt, scheme, f, Jx, Ju, method);
  const typename M::Flow v = dt * f;
  const bool exact = defect == DefectHandling::Exact;
  if constexpr (detail::IsProduct<M>::value) {
    detail::forIndex<M::kCount>([&](auto I) {
      const typename M::template Component<I>::Flow vi = man.template flowSegment<I>(v);
      detail::linearizeBlock(
          man.template component<I>(), xd.template get<I>(), vi, xdNext.template get<I>(), dt,
          exact, Jx, Ju, man.template tangentOffset<I>(), man.template flowOffset<I>(), A, B, c);
    });
  } else {
    detail::linearizeBlock(man, xd, v, xdNext, dt, exact, Jx, Ju, 0, 0, A, B, c);
  }
}

}  // namespace ommpc
