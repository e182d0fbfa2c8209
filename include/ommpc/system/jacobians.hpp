#pragma once
/// \file jacobians.hpp
/// J_x = ∂f(x ⊞ δx, u)/∂δx and J_u = ∂f(x, u + δu)/∂δu of any system, by the method asked for.
///
/// | method   | needs                        | accuracy                                    |
/// |----------|------------------------------|---------------------------------------------|
/// | Analytic | `flowJacobians(x, u, Jx, Ju)` | exact                                       |
/// | AutoDiff | `flowLocal<T>(x, δx, u)`     | exact (forward mode, fixed-size, no heap)   |
/// | Numeric  | `flow(x, u)` only            | central differences, step h = 1e-6·max(1,|·|), |
/// |          |                              | error ~1e-9 relative for smooth f           |
/// | Best     | —                            | the first of the three the system supports  |
#include <string>
#include <unsupported/Eigen/AutoDiff>

#include "ommpc/errors.hpp"

#include "ommpc/system/system.hpp"

namespace ommpc {

enum class JacobianMethod { Best, Analytic, AutoDiff, Numeric };

inline const char* toString(JacobianMethod m) {
  switch (m) {
    case JacobianMethod::Best:
      return "best";
    case JacobianMethod::Analytic:
      return "analytic";
    case JacobianMethod::AutoDiff:
      return "autodiff";
    case JacobianMethod::Numeric:
      return "numeric";
  }
  return "?";
}

/// The method JacobianMethod::Best picks for S: analytic (flowJacobians or flowAndJacobians),
/// else automatic differentiation (flowLocal), else central differences.
template <System S>
constexpr JacobianMethod bestJacobianMethod() {
  if constexpr (HasAnalyticJacobians<S> || HasFusedFlowJacobians<S>) {
    return JacobianMethod::Analytic;
  } else if constexpr (HasLocalFlow<S>) {
    return JacobianMethod::AutoDiff;
  } else {
    return JacobianMethod::Numeric;
  }
}

/// Whether S can use `method` (Best and Numeric always; Analytic with a closed-form hook,
/// AutoDiff with flowLocal).
template <System S>
constexpr bool supportsJacobianMethod(JacobianMethod method) {
  switch (method) {
    case JacobianMethod::Analytic:
      return HasAnalyticJacobians<S> || HasFusedFlowJacobians<S>;
    case JacobianMethod::AutoDiff:
      return HasLocalFlow<S>;
    default:
      return true;
  }
}

namespace detail {

template <System S>
void autodiffJacobians(const S& s, const typename S::State::Point& x, const typename S::Input& u,
                       FlowJacobianX<S>& Jx, FlowJacobianU<S>& Ju) {
  constexpr int n = S::State::kDim, m = S::kInputDim, l = S::State::kFlowDim;
  static_assert(n != Eigen::Dynamic && m != Eigen::Dynamic, "autodiff needs fixed dimensions");
  using Deriv = Eigen::Matrix<double, n + m, 1>;
  using AD = AutoDiffScalar<S>;
  Eigen::Matrix<AD, n, 1> dx;
  Eigen::Matrix<AD, m, 1> ua;
  for (int i = 0; i < n; ++i) dx[i] = AD(0.0, Deriv::Unit(i));
  for (int j = 0; j < m; ++j) ua[j] = AD(u[j], Deriv::Unit(n + j));
  const Eigen::Matrix<AD, l, 1> f = s.template flowLocal<AD>(x, dx, ua);
  for (int r = 0; r < l; ++r) {
    Jx.row(r) = f[r].derivatives().template head<n>().transpose();
    Ju.row(r) = f[r].derivatives().template tail<m>().transpose();
  }
}

template <System S>
void numericJacobians(const S& s, const typename S::State::Point& x, const typename S::Input& u,
                      FlowJacobianX<S>& Jx, FlowJacobianU<S>& Ju) {
  const auto& M = s.manifold();
  const int n = M.dim(), m = static_cast<int>(u.size());
  Jx.resize(M.flowDim(), n);
  Ju.resize(M.flowDim(), m);
  for (int i = 0; i < n; ++i) {
    typename S::State::Tangent e = S::State::Tangent::Zero(n);
    const double h = 1e-6;
    e[i] = h;
    Jx.col(i) = (s.flow(M.boxplus(x, e), u) - s.flow(M.boxplus(x, (-e).eval()), u)) / (2 * h);
  }
  for (int j = 0; j < m; ++j) {
    const double h = 1e-6 * std::max(1.0, std::abs(u[j]));
    typename S::Input up = u, um = u;
    up[j] += h;
    um[j] -= h;
    Ju.col(j) = (s.flow(x, up) - s.flow(x, um)) / (2 * h);
  }
}

}  // namespace detail

/// Computes J_x and J_u by `method`; a method the system cannot support (supportsJacobianMethod)
/// is a ConfigError, and a hook declared with the wrong signature a compile error.
template <System S>
void flowJacobians(const S& s, const typename S::State::Point& x, const typename S::Input& u,
                   FlowJacobianX<S>& Jx, FlowJacobianU<S>& Ju,
                   JacobianMethod method = JacobianMethod::Best) {
  static_assert(checkSystemHooks<S>());
  switch (method) {
    case JacobianMethod::Analytic:
      if constexpr (HasAnalyticJacobians<S>) {
        s.flowJacobians(x, u, Jx, Ju);
        return;
      } else if constexpr (HasFusedFlowJacobians<S>) {
        typename S::State::Flow f;
        s.flowAndJacobians(x, u, f, Jx, Ju);
        return;
      }
      break;
    case JacobianMethod::AutoDiff:
      if constexpr (HasLocalFlow<S>) {
        detail::autodiffJacobians(s, x, u, Jx, Ju);
        return;
      }
      break;
    case JacobianMethod::Numeric:
      detail::numericJacobians(s, x, u, Jx, Ju);
      return;
    case JacobianMethod::Best:
      if constexpr (HasAnalyticJacobians<S>) {
        s.flowJacobians(x, u, Jx, Ju);
      } else if constexpr (HasFusedFlowJacobians<S>) {
        typename S::State::Flow f;
        s.flowAndJacobians(x, u, f, Jx, Ju);
      } else if constexpr (HasLocalFlow<S>) {
        detail::autodiffJacobians(s, x, u, Jx, Ju);
      } else {
        detail::numericJacobians(s, x, u, Jx, Ju);
      }
      return;
  }
  throw ConfigError(std::string("flowJacobians: the system does not provide what the ") +
                    toString(method) +
                    " Jacobian method needs (analytic: flowJacobians or flowAndJacobians; "
                    "autodiff: flowLocal)");
}

}  // namespace ommpc
