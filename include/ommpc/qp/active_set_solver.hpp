#pragma once
/// \file
/// Projected-Newton active-set OCP-QP solver for problems whose only inequalities are input
/// boxes lbu_k <= u_k <= ubu_k.  Each iteration is one Riccati recursion with the components in
/// the working set fixed at their bound (eliminated); the working set is re-estimated from the
/// gradient signs at the current feasible iterate, so many bounds can enter or leave at once.
/// Globalized by an Armijo search along the projection arc.  The final iterate is the exact
/// Riccati solution for the optimal active set (stationarity and complementarity exact up to
/// round-off).  See docs/qp.md.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "ommpc/qp/detail/common.hpp"
#include "ommpc/qp/detail/riccati.hpp"
#include "ommpc/qp/detail/stage_ops.hpp"
#include "ommpc/qp/detail/verify.hpp"
#include "ommpc/qp/ocp_qp.hpp"

namespace ommpc::qp {

template <int NX, int NU>
class ActiveSetSolver {
  static_assert(NU <= 32, "input dimension limited to 32 (bit masks)");

 public:
  using Qp = OcpQp<NX, NU>;
  using Sol = Solution<NX, NU>;
  using VecX = typename Qp::VecX;
  using VecU = typename Qp::VecU;

  SolverSettings settings;
  /// Projected-Newton (multi-change) steps before switching to one-change-per-iteration
  /// primal active-set steps (which terminate finitely).
  int maxNewtonSteps = 20;

  ActiveSetSolver() = default;
  explicit ActiveSetSolver(int N, int ngMax = 0) { setup(N, ngMax); }

  /// Allocates the workspace; after this, solve() and warmStart() do not allocate.
  /// Throws ConfigError for N < 0 or ngMax < 0.
  void setup(int N, int ngMax = 0) {
    if (N < 0 || ngMax < 0) {
      throw ConfigError("ActiveSetSolver::setup: N and ngMax must be >= 0, got N = " +
                        std::to_string(N) + ", ngMax = " + std::to_string(ngMax));
    }
    N_ = N;
    const auto n = static_cast<std::size_t>(N);
    ric_.setup(N);
    mask_.assign(n, 0u);
    low_.assign(n, 0u);
    up_.assign(n, 0u);
    fix_.assign(n, VecU::Zero());
    u_.assign(n, VecU::Zero());
    g_.assign(n, VecU::Zero());
    gh_.assign(n, VecU::Zero());
    du_.assign(n, VecU::Zero());
    ut_.assign(n, VecU::Zero());
    x_.assign(n + 1, VecX::Zero());
    dx_.assign(n + 1, VecX::Zero());
    lam_.assign(n, VecX::Zero());
    guessLow_.assign(n, 0u);
    guessUp_.assign(n, 0u);
    haveGuess_ = false;
  }
  int N() const { return N_; }

  /// Use the active set of `prev` (bound multipliers > 0), shifted by `shift` stages (the last
  /// stage repeated), as the initial working set of the next solve().
  /// Guess the active set from `prev` shifted by `shift` stages (fractional: the nearest stage,
  /// since an active set does not interpolate).
  void warmStart(const Sol& prev, double shift = 1.0);
  void coldStart() { haveGuess_ = false; }

  /// Throws ConfigError when the QP's horizon or stage arrays do not match the setup (whatever
  /// settings.validateInput says). Solved only after the final check (detail/verify.hpp); no
  /// status leaves a NaN in `sol`.
  Status solve(const Qp& qp, Sol& sol) {
    return detail::framedSolve(settings, SolverKind::ActiveSet, qp, sol,
                               [&] { return solveImpl(qp, sol); });
  }

 private:
  using Ops = detail::StageOps<NX, NU>;

  Status fail(Sol& sol, Status st, const char* msg) {
    sol.info.message = msg;
    return st;
  }
  // The final check of a solution about to be reported Solved.
  Status verified(const Qp& qp, Sol& sol) {
    if (const char* msg = detail::verifySolution(qp, sol, pattern_, settings.tolerance))
      return fail(sol, Status::NumericalFailure, msg);
    return Status::Solved;
  }

  Status solveImpl(const Qp& qp, Sol& sol);

  void rollout(const Qp& qp, const VecX* c) {
    x_[0] = qp.x0;
    for (int k = 0; k < N_; ++k) {
      x_[k + 1].setZero();
      pattern_.addA(qp.A[k], x_[k], x_[k + 1]);
      pattern_.addB(qp.B[k], u_[k], x_[k + 1]);
      if (c) x_[k + 1] += c[k];
    }
  }

  // Dynamics multipliers at (x, u) from stationarity in x (the adjoint recursion, over the
  // nonzeros of A_k): lam_{N-1} = Q_N x_N + q_N, lam_{k-1} = Q_k x_k + q_k + S_k'u_k + A_k'lam_k.
  // At the Riccati point this equals p_{k+1} + P_{k+1} x_{k+1} without its dense P x.
  void multipliers(const Qp& qp, const std::vector<VecX>& x, const std::vector<VecU>& u,
                   std::vector<VecX>& lam) const {
    const int N = N_;
    lam[N - 1] = Ops::Qx(qp, N, x[N]) + qp.q[N];
    for (int k = N - 1; k >= 1; --k) {
      VecX l = Ops::Qx(qp, k, x[k]) + qp.q[k];
      pattern_.addAt(qp.A[k], lam[k], l);
      if (qp.structure.hasCrossTerm) l.noalias() += (qp.S[k].transpose()).lazyProduct(u[k]);
      lam[k - 1] = l;
    }
  }

  // Gradient of the reduced cost at (x_, u_) and dynamics multipliers.
  void adjoint(const Qp& qp) {
    multipliers(qp, x_, u_, lam_);
    for (int k = 0; k < N_; ++k) {
      VecU g = Ops::Ru(qp, k, u_[k]) + qp.r[k];
      pattern_.addBt(qp.B[k], lam_[k], g);
      if (qp.structure.hasCrossTerm) g.noalias() += (qp.S[k]).lazyProduct(x_[k]);
      g_[k] = g;
    }
  }

  // Armijo search along the projection arc u(a) = P[u + a (uhat - u)].
  bool arcSearch(const Qp& qp) {
    const int N = N_;
    const auto& uh = ric_.u();
    constexpr double sigma = 1e-4;
    double alpha = 1.0;
    for (int ls = 0; ls < 60; ++ls) {
      double lin = 0.0, quad = 0.0, dmax = 0.0;
      dx_[0].setZero();
      for (int k = 0; k < N; ++k) {
        ut_[k] = (u_[k] + alpha * (uh[k] - u_[k])).cwiseMax(qp.lbu[k]).cwiseMin(qp.ubu[k]);
        du_[k] = ut_[k] - u_[k];
        dmax = std::max(dmax, du_[k].cwiseAbs().maxCoeff());
        lin += g_[k].dot(du_[k]);
        quad += Ops::quad(qp, k, dx_[k], du_[k]);
        dx_[k + 1].setZero();
        pattern_.addA(qp.A[k], dx_[k], dx_[k + 1]);
        pattern_.addB(qp.B[k], du_[k], dx_[k + 1]);
      }
      quad += Ops::quad(qp, N, dx_[N], VecU::Zero());
      if (dmax == 0.0) return true;  // nothing moves: working set update will handle it
      if (lin + quad <= sigma * lin) {
        for (int k = 0; k < N; ++k) {
          u_[k] = ut_[k];
          x_[k + 1] += dx_[k + 1];
        }
        return true;
      }
      alpha *= 0.5;
    }
    return false;
  }

  void finalizeRiccati(const Qp& qp, Sol& sol, int it, double dualRes) {
    const int N = N_;
    const auto& ux = ric_.u();
    const auto& xx = ric_.x();
    double pres = 0.0;
    for (int k = 0; k < N; ++k) {
      const VecU v = ux[k].cwiseMax(qp.lbu[k]).cwiseMin(qp.ubu[k]);
      pres = std::max(
          pres, (v - ux[k]).cwiseAbs().maxCoeff() / std::max(1.0, ux[k].cwiseAbs().maxCoeff()));
      sol.u[k] = v;
      sol.x[k] = xx[k];
      setBoundMultipliers(qp, sol, k, mask_[k] ? gh_[k] : VecU::Zero());
    }
    sol.x[N] = xx[N];
    multipliers(qp, xx, ux, sol.lam);
    finishInfo(qp, sol, it, pres, dualRes);
  }

  void finalizeIterate(const Qp& qp, Sol& sol, int it) {
    const int N = N_;
    for (int k = 0; k < N; ++k) {
      sol.u[k] = u_[k];
      sol.x[k] = x_[k];
      sol.lam[k] = lam_[k];
      VecU g = VecU::Zero();
      for (int i = 0; i < NU; ++i)
        if (u_[k][i] <= qp.lbu[k][i] || u_[k][i] >= qp.ubu[k][i]) g[i] = g_[k][i];
      setBoundMultipliers(qp, sol, k, g);
    }
    sol.x[N] = x_[N];
    finishInfo(qp, sol, it, 0.0, 0.0);
  }

  // g = gradient of L without bound terms at fixed components (0 elsewhere).
  void setBoundMultipliers(const Qp& qp, Sol& sol, int k, const VecU& g) {
    for (int i = 0; i < NU; ++i) {
      const double gi = g[i];
      const bool atLo = (low_[k] & (1u << i)) || qp.lbu[k][i] == qp.ubu[k][i];
      const bool atUp = (up_[k] & (1u << i)) || qp.lbu[k][i] == qp.ubu[k][i];
      sol.lam_lbu[k][i] = atLo ? std::max(gi, 0.0) : 0.0;
      sol.lam_ubu[k][i] = atUp ? std::max(-gi, 0.0) : 0.0;
    }
  }

  void finishInfo(const Qp& qp, Sol& sol, int it, double pres, double dres) {
    for (int k = 0; k <= N_; ++k) {
      sol.lam_lbx[k].setZero();
      sol.lam_ubx[k].setZero();
      sol.lam_g[k].setZero();
    }
    sol.info.iterations = it;
    sol.info.primalResidual = pres;
    sol.info.dualResidual = dres;
    sol.info.complementarity = 0.0;
    sol.info.objective = Ops::objective(qp, sol.x, sol.u);
    sol.info.message = "solved";
  }

  int N_ = 0;
  detail::Riccati<NX, NU> ric_;
  detail::StagePattern<NX, NU> pattern_;
  std::vector<unsigned> mask_, low_, up_, guessLow_, guessUp_;
  std::vector<VecU> fix_, u_, g_, gh_, du_, ut_;
  std::vector<VecX> x_, dx_, lam_;
  bool haveGuess_ = false;
};

template <int NX, int NU>
void ActiveSetSolver<NX, NU>::warmStart(const Sol& prev, double shift) {
  if (prev.N() != N_ || N_ <= 0 || !std::isfinite(shift)) return;
  double lmax = 0.0;
  for (int k = 0; k < N_; ++k)
    lmax = std::max(
        {lmax, prev.lam_lbu[k].cwiseAbs().maxCoeff(), prev.lam_ubu[k].cwiseAbs().maxCoeff()});
  const double thr = 1e-7 * std::max(1.0, lmax);
  for (int k = 0; k < N_; ++k) {
    const int j =
        std::clamp(static_cast<int>(std::lround(std::clamp(k + shift, -1.0, 1.0 * N_))), 0, N_ - 1);
    unsigned lo = 0u, hi = 0u;
    for (int i = 0; i < NU; ++i) {
      if (prev.lam_lbu[j][i] > thr) lo |= 1u << i;
      if (prev.lam_ubu[j][i] > thr) hi |= 1u << i;
    }
    guessLow_[k] = lo;
    guessUp_[k] = hi & ~lo;
  }
  haveGuess_ = true;
}

template <int NX, int NU>
Status ActiveSetSolver<NX, NU>::solveImpl(const Qp& qp, Sol& sol) {
  sol.info = SolveInfo{};
  sol.info.iterations = 0;
  const int N = N_;
  if (const char* msg = settings.error()) return fail(sol, Status::InvalidInput, msg);
  if (N <= 0) return fail(sol, Status::InvalidInput, "solver not set up (N must be >= 1)");
  detail::requireStructure(qp, N, "ActiveSetSolver::solve");
  // The sparsity pattern's Σ|A_k|, Σ|B_k| also tells whether A and B are finite.
  pattern_.detect(qp.A.data(), qp.B.data(), N);
  if (settings.validateInput) {
    if (const char* msg = detail::validate(qp, N, qp.ngMax(), pattern_.finite, sol.info.stage))
      return fail(sol, Status::InvalidInput, msg);
  }
  if (detail::hasNonInputConstraints(qp))
    return fail(sol, Status::InvalidInput,
                "ActiveSet solver handles input bounds only (use InteriorPoint)");
  if (sol.N() != N) sol.setup(N, qp.ngMax());

  typename detail::Riccati<NX, NU>::Stages st;
  st.A = qp.A.data();
  st.B = qp.B.data();
  st.Q = qp.Q.data();
  st.S = qp.structure.hasCrossTerm ? qp.S.data() : nullptr;
  st.R = qp.R.data();
  st.diagQ = qp.structure.diagonalQ;
  st.diagR = qp.structure.diagonalR;
  st.pattern = &pattern_;
  const VecX* c = qp.structure.hasAffine ? qp.c.data() : nullptr;

  // Initial working set.
  for (int k = 0; k < N; ++k) {
    const VecU& lb = qp.lbu[k];
    const VecU& ub = qp.ubu[k];
    unsigned lo = haveGuess_ ? guessLow_[k] : 0u;
    unsigned hi = haveGuess_ ? guessUp_[k] : 0u;
    for (int i = 0; i < NU; ++i) {
      const unsigned bit = 1u << i;
      if (lb[i] == ub[i]) {
        lo |= bit;
        hi &= ~bit;
      }
      if ((lo & bit) && !(lb[i] > -kInf)) lo &= ~bit;
      if ((hi & bit) && !(ub[i] < kInf)) hi &= ~bit;
      fix_[k][i] = (lo & bit) ? lb[i] : ub[i];
    }
    low_[k] = lo;
    up_[k] = hi;
    mask_[k] = lo | hi;
  }
  haveGuess_ = false;

  const int maxIt = std::max(settings.maxIterations, 20 + 2 * N * NU);
  if (!ric_.factor(st, mask_.data(), N - 1))
    return fail(sol, Status::NumericalFailure, "reduced Hessian not positive definite");
  ric_.solve(st, qp.q.data(), qp.r.data(), c, fix_.data(), qp.x0);
  int it = 1;
  bool first = true;
  int pnSteps = 0;
  for (;;) {
    // ---- optimality test of the Riccati point (working set fixed at bounds)
    const auto& uh = ric_.u();
    double pviol = 0.0;
    for (int k = 0; k < N && pviol == 0.0; ++k) {
      const unsigned m = mask_[k];
      for (int i = 0; i < NU; ++i) {
        if (m & (1u << i)) continue;
        const double lb = qp.lbu[k][i], ub = qp.ubu[k][i];
        const double v = uh[k][i];
        const double tl = 1e-11 * std::max(1.0, std::abs(lb));
        const double tu = 1e-11 * std::max(1.0, std::abs(ub));
        if (v < lb - tl || v > ub + tu) {
          pviol = 1.0;
          break;
        }
      }
    }
    if (pviol == 0.0) {
      double gmax = 1.0, neg = 0.0;
      for (int k = 0; k < N; ++k) {
        if (mask_[k] == 0u) continue;
        gh_[k] = ric_.inputGradient(k);
        for (int i = 0; i < NU; ++i) {
          const unsigned bit = 1u << i;
          if (!(mask_[k] & bit)) continue;
          const double gi = gh_[k][i];
          gmax = std::max(gmax, std::abs(gi));
          if (qp.lbu[k][i] == qp.ubu[k][i]) continue;
          if (low_[k] & bit) neg = std::max(neg, -gi);
          if (up_[k] & bit) neg = std::max(neg, gi);
        }
      }
      if (neg <= 0.1 * settings.tolerance * gmax) {
        finalizeRiccati(qp, sol, it, neg / gmax);
        return verified(qp, sol);
      }
    }
    if (it >= maxIt) {
      finalizeRiccati(qp, sol, it, 0.0);
      sol.info.primalResidual = std::max(sol.info.primalResidual, pviol);
      return fail(sol, Status::MaxIterations, "maximum number of iterations reached");
    }
    // ---- primal active-set phase (after maxNewtonSteps projected-Newton steps):
    // one working-set change per iteration, finite termination.
    if (!first && pnSteps >= maxNewtonSteps) {
      int kc = -1, ic = -1;
      if (pviol == 0.0) {
        // feasible Riccati point: move there, drop the most negative multiplier
        double worst = 0.0;
        for (int k = 0; k < N; ++k) {
          for (int i = 0; i < NU; ++i) {
            const unsigned bit = 1u << i;
            if (!(mask_[k] & bit) || qp.lbu[k][i] == qp.ubu[k][i]) continue;
            const double lamv = (low_[k] & bit) ? gh_[k][i] : -gh_[k][i];
            if (lamv < worst) {
              worst = lamv;
              kc = k;
              ic = i;
            }
          }
        }
        for (int k = 0; k < N; ++k) u_[k] = uh[k].cwiseMax(qp.lbu[k]).cwiseMin(qp.ubu[k]);
        const auto& xh = ric_.x();
        for (int k = 0; k <= N; ++k) x_[k] = xh[k];
        if (kc >= 0) {
          const unsigned bit = 1u << ic;
          low_[kc] &= ~bit;
          up_[kc] &= ~bit;
          mask_[kc] &= ~bit;
        }
      } else {
        // ratio test towards the Riccati point, add the first blocking bound
        double amin = 1.0;
        bool lower = false;
        for (int k = 0; k < N; ++k) {
          for (int i = 0; i < NU; ++i) {
            if (mask_[k] & (1u << i)) continue;
            const double v = uh[k][i], u0 = u_[k][i];
            const double lb = qp.lbu[k][i], ub = qp.ubu[k][i];
            if (v < lb && u0 > v) {
              const double a = std::max(0.0, (lb - u0) / (v - u0));
              if (a < amin || kc < 0) amin = a, kc = k, ic = i, lower = true;
            } else if (v > ub && v > u0) {
              const double a = std::max(0.0, (ub - u0) / (v - u0));
              if (a < amin || kc < 0) amin = a, kc = k, ic = i, lower = false;
            }
          }
        }
        const auto& xh = ric_.x();
        for (int k = 0; k < N; ++k) {
          u_[k] += amin * (uh[k] - u_[k]);
          u_[k] = u_[k].cwiseMax(qp.lbu[k]).cwiseMin(qp.ubu[k]);
        }
        for (int k = 1; k <= N; ++k) x_[k] += amin * (xh[k] - x_[k]);
        if (kc >= 0) {
          const unsigned bit = 1u << ic;
          if (lower) {
            low_[kc] |= bit;
            u_[kc][ic] = qp.lbu[kc][ic];
            fix_[kc][ic] = qp.lbu[kc][ic];
          } else {
            up_[kc] |= bit;
            u_[kc][ic] = qp.ubu[kc][ic];
            fix_[kc][ic] = qp.ubu[kc][ic];
          }
          mask_[kc] |= bit;
        }
      }
      if (kc < 0) {  // cannot happen for a consistent state; stop safely
        finalizeRiccati(qp, sol, it, 0.0);
        return fail(sol, Status::NumericalFailure, "active-set step without working-set change");
      }
      if (!ric_.factor(st, mask_.data(), kc, kc < N - 1))
        return fail(sol, Status::NumericalFailure, "reduced Hessian not positive definite");
      ric_.solve(st, qp.q.data(), qp.r.data(), c, fix_.data(), qp.x0);
      ++it;
      continue;
    }
    ++pnSteps;
    // ---- new feasible iterate
    if (first) {
      for (int k = 0; k < N; ++k) u_[k] = uh[k].cwiseMax(qp.lbu[k]).cwiseMin(qp.ubu[k]);
      rollout(qp, c);
      first = false;
    } else {
      if (!arcSearch(qp)) {
        finalizeIterate(qp, sol, it);
        return fail(sol, Status::NumericalFailure, "line search failed");
      }
    }
    adjoint(qp);
    // ---- projected-gradient stationarity (safeguard) and new working set
    double pg = 0.0, us = 1.0, gs = 1.0;
    bool changed = false;
    int kTop = -1;
    for (int k = 0; k < N; ++k) {
      const VecU& lb = qp.lbu[k];
      const VecU& ub = qp.ubu[k];
      unsigned lo = 0u, hi = 0u;
      for (int i = 0; i < NU; ++i) {
        const unsigned bit = 1u << i;
        const double ui = u_[k][i], gi = g_[k][i];
        us = std::max(us, std::abs(ui));
        gs = std::max(gs, std::abs(gi));
        const double proj = std::clamp(ui - gi, lb[i], ub[i]);
        pg = std::max(pg, std::abs(proj - ui));
        if (lb[i] == ub[i]) {
          lo |= bit;
        } else if (ui <= lb[i] && gi > 0.0) {
          lo |= bit;
        } else if (ui >= ub[i] && gi < 0.0) {
          hi |= bit;
        }
      }
      for (int i = 0; i < NU; ++i) fix_[k][i] = (lo & (1u << i)) ? lb[i] : ub[i];
      if ((lo | hi) != mask_[k]) {
        changed = true;
        kTop = k;
      }
      low_[k] = lo;
      up_[k] = hi;
      mask_[k] = lo | hi;
    }
    if (pg <= 1e-14 * us * gs) {
      finalizeIterate(qp, sol, it);
      return verified(qp, sol);
    }
    if (changed) {
      if (!ric_.factor(st, mask_.data(), kTop, kTop < N - 1))
        return fail(sol, Status::NumericalFailure, "reduced Hessian not positive definite");
    }
    ric_.solve(st, qp.q.data(), qp.r.data(), c, fix_.data(), qp.x0);
    ++it;
  }
}

}  // namespace ommpc::qp
