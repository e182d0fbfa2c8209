#pragma once
/// \file
/// Internal: the final check of every solve that would report Solved. The returned solution must
/// be finite and satisfy the KKT conditions of the QP (conventions of ocp_qp.hpp) to
/// `kVerifyFactor · tolerance` (at least kVerifyFloor), each measure scaled by the magnitude of
/// the terms that make it up, so that a solution built from overflowed or cancelled numbers is
/// not reported as solved:
///   stationarity   ‖Hz + g + Eᵀλ + Gᵀμ‖∞ / max(1, ‖Hz + g‖∞, ‖Eᵀλ‖∞, ‖Gᵀμ‖∞)   (all stages)
///   dynamics       ‖A x + B u + c − x⁺‖∞ / max(1, ‖A x‖∞, ‖B u‖∞, ‖c‖∞, ‖x⁺‖∞)   (per stage;
///                  the terms, not their sum, which cancels when A x and B u are huge)
///   bounds / rows  max(0, −slack_i) / max(1, |b_i|, |value_i|)
///   multipliers    max(0, −μ_i) / max(1, ‖μ‖∞), and 0 on an infinite bound
///   complementarity |μ_i slack_i| / (max(1, ‖μ‖∞) · max(1, |b_i|, |value_i|))
/// Every intermediate vector enters a NaN-propagating sum, so a NaN or an overflow anywhere fails
/// the check. O(N) with the products over the detected nonzeros of A_k, B_k; allocation free.
#include <algorithm>
#include <cmath>

#include "ommpc/qp/detail/common.hpp"
#include "ommpc/qp/detail/riccati.hpp"
#include "ommpc/qp/detail/stage_ops.hpp"
#include "ommpc/qp/ocp_qp.hpp"

namespace ommpc::qp::detail {

/// The check passes when every measure is <= max(kVerifyFactor * tolerance, kVerifyFloor).
inline constexpr double kVerifyFactor = 1e3;
inline constexpr double kVerifyFloor = 1e-6;

template <class V>
inline double absMax(const V& v) {
  return v.size() == 0 ? 0.0 : v.cwiseAbs().maxCoeff();
}

/// nullptr when `s` passes the final check for `qp`, else a static message.
template <int NX, int NU>
const char* verifySolution(const OcpQp<NX, NU>& qp, const Solution<NX, NU>& s,
                           const StagePattern<NX, NU>& pat, double tolerance) {
  using Ops = StageOps<NX, NU>;
  using VecX = typename OcpQp<NX, NU>::VecX;
  using VecU = typename OcpQp<NX, NU>::VecU;
  const int N = qp.N();
  const QpStructure& f = qp.structure;
  double fin = nonFinite(s.x[0] - qp.x0);  // NaN-propagating: 0 while everything is finite
  double st = 0.0, sts = 1.0, pr = absMax(s.x[0] - qp.x0) / std::max(1.0, absMax(qp.x0));
  // Dual and complementarity measures before their division by max(1, ‖μ‖∞), a global factor
  // applied at the end (one pass).
  double neg = 0.0, stray = 0.0, cpRaw = 0.0, lmax = 1.0;
  auto side = [&](double lam, double slack, double bnd, double val) {
    const double sc = std::max(1.0, std::max(std::abs(bnd), std::abs(val)));
    fin += (lam + slack) * 0.0;
    neg = std::max(neg, -lam);
    lmax = std::max(lmax, std::abs(lam));
    pr = std::max(pr, -slack / sc);
    cpRaw = std::max(cpRaw, std::abs(lam * slack) / sc);
  };
  // A soft side (weights w1 = z, w2 = Z not both 0): violation v = max(0, -slack) allowed, the
  // multiplier in [0, z + Z v], complementary to the slack and (where violated) to the cap.
  auto soft = [&](double lam, double slack, double bnd, double val, double w1, double w2) {
    if (!(w1 > 0.0 || w2 > 0.0)) return side(lam, slack, bnd, val);
    const double sc = std::max(1.0, std::max(std::abs(bnd), std::abs(val)));
    const double v = std::max(0.0, -slack), cap = w1 + w2 * v;
    fin += (lam + slack) * 0.0;
    neg = std::max(neg, std::max(-lam, lam - cap));
    lmax = std::max(lmax, std::abs(lam));
    cpRaw = std::max(
        cpRaw, std::max(std::abs(lam * std::max(0.0, slack)), std::abs((cap - lam) * v)) / sc);
  };
  const bool softOn = f.hasSoftConstraints;
  auto box = [&](const auto& lb, const auto& ub, const auto& z, const auto& ll, const auto& lu,
                 const VecX* w1, const VecX* w2) {
    for (int i = 0; i < z.size(); ++i) {
      const double a = w1 ? (*w1)[i] : 0.0, b = w2 ? (*w2)[i] : 0.0;
      if (lb[i] > -kInf)
        soft(ll[i], z[i] - lb[i], lb[i], z[i], a, b);
      else
        stray = std::max(stray, std::abs(ll[i])) + ll[i] * 0.0;
      if (ub[i] < kInf)
        soft(lu[i], ub[i] - z[i], ub[i], z[i], a, b);
      else
        stray = std::max(stray, std::abs(lu[i])) + lu[i] * 0.0;
    }
  };
  // max(|a|, |b|, |c|) over the entries, in one reduction.
  auto absMax3 = [](const auto& a, const auto& b, const auto& c) {
    return a.cwiseAbs().cwiseMax(b.cwiseAbs()).cwiseMax(c.cwiseAbs()).maxCoeff();
  };
  for (int k = 0; k <= N; ++k) {
    const int m = f.hasGeneralConstraints ? qp.ng[k] : 0;
    if (k < N) {
      const VecU& u = s.u[k];
      VecU hz = Ops::Ru(qp, k, u) + qp.r[k];
      if (f.hasCrossTerm) hz.noalias() += qp.S[k].lazyProduct(s.x[k]);
      VecU et = VecU::Zero();
      pat.addBt(qp.B[k], s.lam[k], et);
      VecU gl = s.lam_ubu[k] - s.lam_lbu[k];
      if (m > 0) gl.noalias() += qp.D[k].topRows(m).transpose().lazyProduct(s.lam_g[k].head(m));
      const VecU ru = hz + et + gl;
      fin += nonFinite(ru);
      st = std::max(st, absMax(ru));
      sts = std::max(sts, absMax3(hz, et, gl));
      box(qp.lbu[k], qp.ubu[k], u, s.lam_lbu[k], s.lam_ubu[k], nullptr, nullptr);
      VecX ax = VecX::Zero(), bu = VecX::Zero();
      pat.addA(qp.A[k], s.x[k], ax);
      pat.addB(qp.B[k], u, bu);
      VecX e = ax + bu - s.x[k + 1];
      double sc = absMax3(ax, bu, s.x[k + 1]);
      if (f.hasAffine) {
        e += qp.c[k];
        sc = std::max(sc, absMax(qp.c[k]));
      }
      fin += nonFinite(e);
      pr = std::max(pr, absMax(e) / std::max(1.0, sc));
    }
    if (k >= 1) {
      const VecX& x = s.x[k];
      VecX hz = Ops::Qx(qp, k, x) + qp.q[k];
      VecX et = -s.lam[k - 1];
      if (k < N) {
        if (f.hasCrossTerm) hz.noalias() += qp.S[k].transpose().lazyProduct(s.u[k]);
        pat.addAt(qp.A[k], s.lam[k], et);
      }
      VecX gl = VecX::Zero();
      if (f.hasStateBounds) {
        gl = s.lam_ubx[k] - s.lam_lbx[k];
        box(qp.lbx[k], qp.ubx[k], x, s.lam_lbx[k], s.lam_ubx[k], softOn ? &qp.zx[k] : nullptr,
            softOn ? &qp.Zx[k] : nullptr);
      }
      if (m > 0) gl.noalias() += qp.C[k].topRows(m).transpose().lazyProduct(s.lam_g[k].head(m));
      const VecX rx = hz + et + gl;
      fin += nonFinite(rx);
      st = std::max(st, absMax(rx));
      sts = std::max(sts, absMax3(hz, et, gl));
    }
    for (int i = 0; i < m; ++i) {
      double v = qp.C[k].row(i).dot(s.x[k]);
      if (k < N) v += qp.D[k].row(i).dot(s.u[k]);
      soft(s.lam_g[k][i], qp.d[k][i] - v, qp.d[k][i], v, softOn ? qp.zg[k][i] : 0.0,
           softOn ? qp.Zg[k][i] : 0.0);
    }
  }
  const double du = std::max(neg / lmax, stray), cp = cpRaw / lmax;
  if (!(fin == 0.0)) return "final check: the solution is not finite or its KKT terms overflow";
  const double lim = std::max(kVerifyFactor * tolerance, kVerifyFloor);
  if (!(pr <= lim)) return "final check: primal residual above tolerance";
  if (!(st <= lim * sts)) return "final check: stationarity residual above tolerance";
  if (!(du <= lim)) return "final check: negative or stray multiplier";
  if (!(cp <= lim)) return "final check: complementarity above tolerance";
  return nullptr;
}

}  // namespace ommpc::qp::detail
