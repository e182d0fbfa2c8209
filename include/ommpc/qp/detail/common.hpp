#pragma once
/// \file
/// Internal helpers shared by the solvers: input validation, flags, timing.
#include <chrono>
#include <cmath>
#include <cstdint>

#include "ommpc/qp/ocp_qp.hpp"

namespace ommpc::qp::detail {

inline std::int64_t nowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

template <class V>
inline bool boundsOk(const V& lb, const V& ub) {
  // no NaN, lb <= ub, lb < +inf, ub > -inf
  return (lb.array() <= ub.array()).all() && (lb.array() < kInf).all() &&
         (ub.array() > -kInf).all();
}

/// 0 when every entry of m is finite, NaN otherwise (x * 0 is NaN for NaN and +-inf).
template <class M>
inline double nonFinite(const M& m) {
  return (m.array() * 0.0).sum();
}

/// Single cheap pass over the data of an input-bounds-only QP: true when all checked data is
/// finite and the input bounds are valid.  False means "run the detailed checks".  Only the
/// diagonals of Q_k / R_k are read when the structure flags them diagonal (the solvers ignore
/// the rest); A_k, B_k are skipped when the caller already knows them finite (abFinite).
template <int NX, int NU>
bool quickValid(const OcpQp<NX, NU>& qp, int N, bool abFinite) {
  const QpStructure& s = qp.structure;
  double acc = nonFinite(qp.x0);
  bool ok = true;
  for (int k = 0; k < N; ++k) {
    acc += (s.diagonalQ ? nonFinite(qp.Q[k].diagonal()) : nonFinite(qp.Q[k])) +
           (s.diagonalR ? nonFinite(qp.R[k].diagonal()) : nonFinite(qp.R[k])) +
           nonFinite(qp.q[k]) + nonFinite(qp.r[k]);
    if (!abFinite) acc += nonFinite(qp.A[k]) + nonFinite(qp.B[k]);
    if (s.hasAffine) acc += nonFinite(qp.c[k]);
    if (s.hasCrossTerm) acc += nonFinite(qp.S[k]);
    ok = ok && boundsOk(qp.lbu[k], qp.ubu[k]);
  }
  acc += (s.diagonalQ ? nonFinite(qp.Q[N].diagonal()) : nonFinite(qp.Q[N])) + nonFinite(qp.q[N]);
  return ok && acc == 0.0;
}

/// Returns nullptr when the QP is valid for a solver set up with (N, ngMax), else a static
/// message.  Allocation free.  abFinite: the caller has checked that every A_k, B_k is finite.
template <int NX, int NU>
const char* validate(const OcpQp<NX, NU>& qp, int N, int ngMax, bool abFinite = false) {
  if (qp.N() != N) return "horizon N of the QP differs from the solver setup";
  const auto n = static_cast<std::size_t>(N);
  const QpStructure& s = qp.structure;
  if (qp.A.size() != n || qp.B.size() != n || qp.c.size() != n || qp.Q.size() != n + 1 ||
      qp.q.size() != n + 1 || qp.S.size() != n || qp.R.size() != n || qp.r.size() != n ||
      qp.lbu.size() != n || qp.ubu.size() != n || qp.lbx.size() != n + 1 ||
      qp.ubx.size() != n + 1 || qp.ng.size() != n + 1 || qp.C.size() != n + 1 ||
      qp.D.size() != n + 1 || qp.d.size() != n + 1)
    return "stage array sizes inconsistent with N (resized after setup?)";
  if (!s.hasStateBounds && !s.hasGeneralConstraints && quickValid(qp, N, abFinite))
    return nullptr;
  if (!qp.x0.allFinite()) return "x0 is not finite";
  for (int k = 0; k <= N; ++k) {
    const bool qFinite = s.diagonalQ ? qp.Q[k].diagonal().allFinite() : qp.Q[k].allFinite();
    if (!qFinite || !qp.q[k].allFinite()) return "Q_k or q_k is not finite";
    if (k >= 1 && s.hasStateBounds && !boundsOk(qp.lbx[k], qp.ubx[k]))
      return "state bounds invalid (NaN, lbx > ubx, lbx = +inf or ubx = -inf)";
    if (s.hasGeneralConstraints) {
      const int ngk = qp.ng[k];
      if (ngk < 0 || ngk > ngMax || ngk > static_cast<int>(qp.d[k].size()) ||
          ngk > static_cast<int>(qp.C[k].rows()) || ngk > static_cast<int>(qp.D[k].rows()))
        return "ng_k out of range [0, ngMax]";
      if (ngk > 0) {
        if (!qp.C[k].topRows(ngk).allFinite() || !qp.d[k].head(ngk).allFinite())
          return "C_k or d_k is not finite";
        if (k < N && !qp.D[k].topRows(ngk).allFinite()) return "D_k is not finite";
      }
    }
    if (k == N) break;
    if (!qp.A[k].allFinite() || !qp.B[k].allFinite()) return "A_k or B_k is not finite";
    if (s.hasAffine && !qp.c[k].allFinite()) return "c_k is not finite";
    const bool rFinite = s.diagonalR ? qp.R[k].diagonal().allFinite() : qp.R[k].allFinite();
    if (!rFinite || !qp.r[k].allFinite()) return "R_k or r_k is not finite";
    if (s.hasCrossTerm && !qp.S[k].allFinite()) return "S_k is not finite";
    if (!boundsOk(qp.lbu[k], qp.ubu[k]))
      return "input bounds invalid (NaN, lbu > ubu, lbu = +inf or ubu = -inf)";
  }
  return nullptr;
}

/// True when the QP (as flagged) has state bounds with a finite entry or general rows.
template <int NX, int NU>
bool hasNonInputConstraints(const OcpQp<NX, NU>& qp) {
  if (qp.structure.hasGeneralConstraints) {
    for (int k = 0; k <= qp.N(); ++k)
      if (qp.ng[k] > 0) return true;
  }
  if (qp.structure.hasStateBounds) {
    for (int k = 1; k <= qp.N(); ++k)
      if ((qp.lbx[k].array() > -kInf).any() || (qp.ubx[k].array() < kInf).any()) return true;
  }
  return false;
}

}  // namespace ommpc::qp::detail
