#pragma once
/// \file
/// Internal: per-stage products that honour the structure flags (diagonal Q/R, no S, no c).
#include "ommpc/qp/ocp_qp.hpp"

namespace ommpc::qp::detail {

template <int NX, int NU>
struct StageOps {
  using Qp = OcpQp<NX, NU>;
  using VecX = typename Qp::VecX;
  using VecU = typename Qp::VecU;

  static VecX Qx(const Qp& qp, int k, const VecX& x) {
    if (qp.structure.diagonalQ) return qp.Q[k].diagonal().cwiseProduct(x);
    VecX y;
    y.noalias() = (qp.Q[k]).lazyProduct(x);
    return y;
  }
  static VecU Ru(const Qp& qp, int k, const VecU& u) {
    if (qp.structure.diagonalR) return qp.R[k].diagonal().cwiseProduct(u);
    VecU y;
    y.noalias() = (qp.R[k]).lazyProduct(u);
    return y;
  }
  /// 1/2 x'Qx + x'S'u + 1/2 u'Ru (no linear terms); k = N: terminal (u ignored).
  static double quad(const Qp& qp, int k, const VecX& x, const VecU& u) {
    double v = 0.5 * x.dot(Qx(qp, k, x));
    if (k == qp.N()) return v;
    v += 0.5 * u.dot(Ru(qp, k, u));
    if (qp.structure.hasCrossTerm) v += u.dot((qp.S[k]).lazyProduct(x));
    return v;
  }
  static double objective(const Qp& qp, const std::vector<VecX>& x, const std::vector<VecU>& u) {
    const int N = qp.N();
    double f = 0.0;
    for (int k = 0; k < N; ++k)
      f += quad(qp, k, x[k], u[k]) + qp.q[k].dot(x[k]) + qp.r[k].dot(u[k]);
    f += quad(qp, N, x[N], VecU::Zero()) + qp.q[N].dot(x[N]);
    return f;
  }
};

}  // namespace ommpc::qp::detail
