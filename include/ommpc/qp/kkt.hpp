#pragma once
/// \file
/// Stage-wise evaluation of the scaled KKT residuals of a primal-dual OCP-QP solution
/// (conventions of ocp_qp.hpp).  Each measure is an infinity norm divided by
/// max(1, largest infinity norm of the terms it is made of); complementarity is
/// max_i |lam_i * slack_i| / max(1, max_i lam_i).  O(N), allocation free.
#include <algorithm>
#include <cmath>

#include "ommpc/qp/detail/stage_ops.hpp"
#include "ommpc/qp/ocp_qp.hpp"

namespace ommpc::qp {

struct KktResiduals {
  double stationarity = 0.0;
  double primal = 0.0;  ///< dynamics and inequality violation
  double dual = 0.0;    ///< most negative inequality multiplier
  double complementarity = 0.0;
  double max() const { return std::max({stationarity, primal, dual, complementarity}); }
};

template <int NX, int NU>
KktResiduals kktResiduals(const OcpQp<NX, NU>& qp, const Solution<NX, NU>& s) {
  using Ops = detail::StageOps<NX, NU>;
  using VecX = typename OcpQp<NX, NU>::VecX;
  using VecU = typename OcpQp<NX, NU>::VecU;
  const int N = qp.N();
  const QpStructure& f = qp.structure;
  double st = 0, sts = 1, pr = 0, du = 0, cp = 0, lmax = 1;
  auto side = [&](double lam, double slack, double bnd, double val) {
    du = std::max(du, -lam);
    lmax = std::max(lmax, std::abs(lam));
    pr = std::max(pr, std::max(0.0, -slack) / std::max({1.0, std::abs(bnd), std::abs(val)}));
    cp = std::max(cp, std::abs(lam * slack));
  };
  for (int k = 0; k <= N; ++k) {
    const int m = f.hasGeneralConstraints ? qp.ng[k] : 0;
    if (k < N) {
      VecU hz = Ops::Ru(qp, k, s.u[k]) + qp.r[k];
      if (f.hasCrossTerm) hz += qp.S[k] * s.x[k];
      const VecU et = qp.B[k].transpose() * s.lam[k];
      VecU gl = s.lam_ubu[k] - s.lam_lbu[k];
      if (m > 0) gl += qp.D[k].topRows(m).transpose() * s.lam_g[k].head(m);
      st = std::max(st, (hz + et + gl).cwiseAbs().maxCoeff());
      sts = std::max(
          {sts, hz.cwiseAbs().maxCoeff(), et.cwiseAbs().maxCoeff(), gl.cwiseAbs().maxCoeff()});
      for (int i = 0; i < NU; ++i) {
        if (qp.lbu[k][i] > -kInf)
          side(s.lam_lbu[k][i], s.u[k][i] - qp.lbu[k][i], qp.lbu[k][i], s.u[k][i]);
        else
          du = std::max(du, std::abs(s.lam_lbu[k][i]));
        if (qp.ubu[k][i] < kInf)
          side(s.lam_ubu[k][i], qp.ubu[k][i] - s.u[k][i], qp.ubu[k][i], s.u[k][i]);
        else
          du = std::max(du, std::abs(s.lam_ubu[k][i]));
      }
      // Scaled by the terms A x, B u, c, x⁺ (docs/qp.md), not by their sum, which cancels when
      // A x and B u are huge and opposite.
      const VecX Ax = qp.A[k] * s.x[k], Bu = qp.B[k] * s.u[k];
      VecX e = Ax + Bu - s.x[k + 1];
      double sc = std::max({1.0, Ax.cwiseAbs().maxCoeff(), Bu.cwiseAbs().maxCoeff(),
                            s.x[k + 1].cwiseAbs().maxCoeff()});
      if (f.hasAffine) {
        e += qp.c[k];
        sc = std::max(sc, qp.c[k].cwiseAbs().maxCoeff());
      }
      pr = std::max(pr, e.cwiseAbs().maxCoeff() / sc);
    }
    if (k >= 1) {
      VecX hz = Ops::Qx(qp, k, s.x[k]) + qp.q[k];
      VecX et = -s.lam[k - 1];
      if (k < N) {
        if (f.hasCrossTerm) hz += qp.S[k].transpose() * s.u[k];
        et += qp.A[k].transpose() * s.lam[k];
      }
      VecX gl = VecX::Zero();
      if (f.hasStateBounds) gl = s.lam_ubx[k] - s.lam_lbx[k];
      if (m > 0) gl += qp.C[k].topRows(m).transpose() * s.lam_g[k].head(m);
      st = std::max(st, (hz + et + gl).cwiseAbs().maxCoeff());
      sts = std::max(
          {sts, hz.cwiseAbs().maxCoeff(), et.cwiseAbs().maxCoeff(), gl.cwiseAbs().maxCoeff()});
      if (f.hasStateBounds) {
        for (int i = 0; i < NX; ++i) {
          if (qp.lbx[k][i] > -kInf)
            side(s.lam_lbx[k][i], s.x[k][i] - qp.lbx[k][i], qp.lbx[k][i], s.x[k][i]);
          if (qp.ubx[k][i] < kInf)
            side(s.lam_ubx[k][i], qp.ubx[k][i] - s.x[k][i], qp.ubx[k][i], s.x[k][i]);
        }
      }
    }
    for (int i = 0; i < m; ++i) {
      double v = qp.C[k].row(i).dot(s.x[k]);
      if (k < N) v += qp.D[k].row(i).dot(s.u[k]);
      side(s.lam_g[k][i], qp.d[k][i] - v, qp.d[k][i], v);
    }
  }
  KktResiduals r;
  r.stationarity = st / sts;
  r.primal = pr;
  r.dual = du / lmax;
  r.complementarity = cp / lmax;
  return r;
}

}  // namespace ommpc::qp
