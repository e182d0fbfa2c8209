#pragma once
/// \file
/// Internal helpers shared by the solvers: input validation, flags, timing.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <string>

#include "ommpc/errors.hpp"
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
           (s.diagonalR ? nonFinite(qp.R[k].diagonal()) : nonFinite(qp.R[k])) + nonFinite(qp.q[k]) +
           nonFinite(qp.r[k]);
    if (!abFinite) acc += nonFinite(qp.A[k]) + nonFinite(qp.B[k]);
    if (s.hasAffine) acc += nonFinite(qp.c[k]);
    if (s.hasCrossTerm) acc += nonFinite(qp.S[k]);
    ok = ok && boundsOk(qp.lbu[k], qp.ubu[k]);
  }
  acc += (s.diagonalQ ? nonFinite(qp.Q[N].diagonal()) : nonFinite(qp.Q[N])) + nonFinite(qp.q[N]);
  return ok && acc == 0.0;
}

[[noreturn, gnu::cold, gnu::noinline]] inline void throwStructure(const char* who, const char* what,
                                                                  long got, long expected) {
  throw ConfigError(std::string(who) + ": " + what + " is " + std::to_string(got) + ", expected " +
                    std::to_string(expected) +
                    " (set the QP, the solver and the solution up with the same N)");
}

/// The structural check done on every solve, whatever validateInput says (O(1)): the QP's horizon
/// equals the solver's N and every stage array has the size of that horizon (none resized after
/// OcpQp::setup). Throws ConfigError naming both dimensions: a mismatch is a programming error,
/// and reading on would run past the solver's buffers.
template <int NX, int NU>
void requireStructure(const OcpQp<NX, NU>& qp, int N, const char* who) {
  if (qp.N() != N) [[unlikely]]
    throwStructure(who, "the QP's horizon N", qp.N(), N);
  const auto n = static_cast<std::size_t>(N);
  auto check = [&](std::size_t size, std::size_t expected, const char* name) {
    if (size != expected) [[unlikely]]
      throwStructure(who, name, static_cast<long>(size), static_cast<long>(expected));
  };
  check(qp.A.size(), n, "the size of the QP's stage array A");
  check(qp.B.size(), n, "the size of the QP's stage array B");
  check(qp.c.size(), n, "the size of the QP's stage array c");
  check(qp.Q.size(), n + 1, "the size of the QP's stage array Q");
  check(qp.q.size(), n + 1, "the size of the QP's stage array q");
  check(qp.S.size(), n, "the size of the QP's stage array S");
  check(qp.R.size(), n, "the size of the QP's stage array R");
  check(qp.r.size(), n, "the size of the QP's stage array r");
  check(qp.lbu.size(), n, "the size of the QP's stage array lbu");
  check(qp.ubu.size(), n, "the size of the QP's stage array ubu");
  check(qp.lbx.size(), n + 1, "the size of the QP's stage array lbx");
  check(qp.ubx.size(), n + 1, "the size of the QP's stage array ubx");
  check(qp.ng.size(), n + 1, "the size of the QP's stage array ng");
  check(qp.C.size(), n + 1, "the size of the QP's stage array C");
  check(qp.D.size(), n + 1, "the size of the QP's stage array D");
  check(qp.d.size(), n + 1, "the size of the QP's stage array d");
  check(qp.zx.size(), n + 1, "the size of the QP's stage array zx");
  check(qp.Zx.size(), n + 1, "the size of the QP's stage array Zx");
  check(qp.zg.size(), n + 1, "the size of the QP's stage array zg");
  check(qp.Zg.size(), n + 1, "the size of the QP's stage array Zg");
}

/// True when the QP (as flagged) has a soft state bound or row (a positive weight).
template <int NX, int NU>
bool hasSoftConstraints(const OcpQp<NX, NU>& qp) {
  const QpStructure& s = qp.structure;
  if (!s.hasSoftConstraints) return false;
  for (int k = 0; k <= qp.N(); ++k) {
    if (s.hasStateBounds && k >= 1 &&
        ((qp.zx[k].array() != 0.0) || (qp.Zx[k].array() != 0.0)).any())
      return true;
    const int m = s.hasGeneralConstraints ? std::min<int>(qp.ng[k], qp.zg[k].size()) : 0;
    if (m > 0 && ((qp.zg[k].head(m).array() != 0.0) || (qp.Zg[k].head(m).array() != 0.0)).any())
      return true;
  }
  return false;
}

/// True when stage k's row count fits its arrays and the solver's ngMax.
template <int NX, int NU>
bool rowsInRange(const OcpQp<NX, NU>& qp, int k, int ngMax) {
  const int ngk = qp.ng[k];
  return ngk >= 0 && ngk <= ngMax && ngk <= static_cast<int>(qp.d[k].size()) &&
         ngk <= static_cast<int>(qp.C[k].rows()) && ngk <= static_cast<int>(qp.D[k].rows()) &&
         ngk <= static_cast<int>(qp.zg[k].size()) && ngk <= static_cast<int>(qp.Zg[k].size());
}

template <class V>
inline const char* boundsError(const V& lb, const V& ub, const char* nan, const char* crossed,
                               const char* infinite) {
  if (lb.hasNaN() || ub.hasNaN()) return nan;
  if (!(lb.array() <= ub.array()).all()) return crossed;
  return infinite;  // boundsOk failed otherwise: lb = +inf or ub = -inf
}

/// Returns nullptr when the QP's data is valid for a solver set up with (N, ngMax), else a static
/// message naming the field, with the stage in `stage` (-1 when the fault is not a stage's).
/// Allocation free. abFinite: the caller has checked that every A_k, B_k is finite. The caller
/// has done requireStructure.
template <int NX, int NU>
const char* validate(const OcpQp<NX, NU>& qp, int N, int ngMax, bool abFinite, int& stage) {
  stage = -1;
  const QpStructure& s = qp.structure;
  if (!s.hasStateBounds && !s.hasGeneralConstraints && quickValid(qp, N, abFinite)) return nullptr;
  if (!qp.x0.allFinite()) return "x0 is not finite";
  for (int k = 0; k <= N; ++k) {
    stage = k;
    const bool qFinite = s.diagonalQ ? qp.Q[k].diagonal().allFinite() : qp.Q[k].allFinite();
    if (!qFinite || !qp.q[k].allFinite()) return "Q_k or q_k is not finite";
    if (k >= 1 && s.hasStateBounds && !boundsOk(qp.lbx[k], qp.ubx[k]))
      return boundsError(qp.lbx[k], qp.ubx[k], "state bound lbx_k or ubx_k is NaN",
                         "state bounds crossed: lbx_k > ubx_k",
                         "state bound lbx_k = +inf or ubx_k = -inf");
    if (s.hasSoftConstraints && k >= 1 && s.hasStateBounds &&
        !((qp.zx[k].array() >= 0.0).all() && (qp.Zx[k].array() >= 0.0).all() &&
          qp.zx[k].allFinite() && qp.Zx[k].allFinite()))
      return "soft-constraint weight zx_k or Zx_k is negative or not finite";
    if (s.hasGeneralConstraints) {
      const int ngk = qp.ng[k];
      if (!rowsInRange(qp, k, ngMax)) return "ng_k out of range [0, ngMax]";
      if (ngk > 0) {
        if (!qp.C[k].topRows(ngk).allFinite() || !qp.d[k].head(ngk).allFinite())
          return "C_k or d_k is not finite";
        if (k < N && !qp.D[k].topRows(ngk).allFinite()) return "D_k is not finite";
        if (s.hasSoftConstraints &&
            !((qp.zg[k].head(ngk).array() >= 0.0).all() &&
              (qp.Zg[k].head(ngk).array() >= 0.0).all() && qp.zg[k].head(ngk).allFinite() &&
              qp.Zg[k].head(ngk).allFinite()))
          return "soft-constraint weight zg_k or Zg_k is negative or not finite";
      }
    }
    if (k == N) break;
    if (!qp.A[k].allFinite() || !qp.B[k].allFinite()) return "A_k or B_k is not finite";
    if (s.hasAffine && !qp.c[k].allFinite()) return "c_k is not finite";
    const bool rFinite = s.diagonalR ? qp.R[k].diagonal().allFinite() : qp.R[k].allFinite();
    if (!rFinite || !qp.r[k].allFinite()) return "R_k or r_k is not finite";
    if (s.hasCrossTerm && !qp.S[k].allFinite()) return "S_k is not finite";
    if (!boundsOk(qp.lbu[k], qp.ubu[k]))
      return boundsError(qp.lbu[k], qp.ubu[k], "input bound lbu_k or ubu_k is NaN",
                         "input bounds crossed: lbu_k > ubu_k",
                         "input bound lbu_k = +inf or ubu_k = -inf");
  }
  stage = -1;
  return nullptr;
}

/// True when every vector of the solution is finite (NaN-propagating sums, O(N)).
template <int NX, int NU>
bool solutionFinite(const Solution<NX, NU>& s) {
  double acc = 0.0;
  const int N = s.N();
  for (int k = 0; k <= N; ++k) {
    acc += nonFinite(s.x[k]) + nonFinite(s.lam_lbx[k]) + nonFinite(s.lam_ubx[k]) +
           nonFinite(s.lam_g[k]);
    if (k < N)
      acc += nonFinite(s.u[k]) + nonFinite(s.lam[k]) + nonFinite(s.lam_lbu[k]) +
             nonFinite(s.lam_ubu[k]);
  }
  return acc == 0.0;
}

/// After a failed solve whose iterate is not finite: a defined, finite solution (x_0 = x0, every
/// other value 0), so that no status ever leaves a NaN in `s`.
template <int NX, int NU>
void clearNonFinite(const OcpQp<NX, NU>& qp, Solution<NX, NU>& s) {
  if (solutionFinite(s)) return;
  const int N = s.N();
  for (int k = 0; k <= N; ++k) {
    s.x[k].setZero();
    s.lam_lbx[k].setZero();
    s.lam_ubx[k].setZero();
    s.lam_g[k].setZero();
    if (k < N) {
      s.u[k].setZero();
      s.lam[k].setZero();
      s.lam_lbu[k].setZero();
      s.lam_ubu[k].setZero();
    }
  }
  if (N >= 0 && qp.x0.allFinite()) s.x[0] = qp.x0;
  s.info.objective = 0.0;
}

/// The frame of every solver's solve(): runs `impl` (the solver's solveImpl), clears what a
/// failed solve left non-finite, and stamps status, solver and time into sol.info.
template <int NX, int NU, class Impl>
Status framedSolve(const SolverSettings& settings, SolverKind kind, const OcpQp<NX, NU>& qp,
                   Solution<NX, NU>& sol, Impl&& impl) {
  const std::int64_t t0 = settings.measureTime ? nowNs() : 0;
  const Status st = impl();
  if (st != Status::Solved) clearNonFinite(qp, sol);
  sol.info.status = st;
  sol.info.solver = kind;
  sol.info.solveTimeNs = settings.measureTime ? nowNs() - t0 : 0;
  return st;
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
