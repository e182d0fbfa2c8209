#pragma once
/// \file
/// Riccati-based primal-dual interior-point OCP-QP solver (Mehrotra predictor-corrector,
/// infeasible start).  Handles input bounds, state bounds and general stage-wise constraints.
/// Each iteration factors the barrier-augmented stage Hessians once (Riccati, O(N)) and solves
/// two right-hand sides.  Primal infeasibility is detected from an approximate Farkas
/// certificate built from the diverging multipliers.  See docs/qp.md.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "ommpc/qp/detail/common.hpp"
#include "ommpc/qp/detail/riccati.hpp"
#include "ommpc/qp/detail/row_pattern.hpp"
#include "ommpc/qp/detail/stage_ops.hpp"
#include "ommpc/qp/detail/verify.hpp"
#include "ommpc/qp/ocp_qp.hpp"

namespace ommpc::qp {

template <int NX, int NU>
class InteriorPointSolver {
 public:
  using Qp = OcpQp<NX, NU>;
  using Sol = Solution<NX, NU>;
  using VecX = typename Qp::VecX;
  using VecU = typename Qp::VecU;
  using MatXX = typename Qp::MatXX;
  using MatUX = typename Qp::MatUX;
  using MatUU = typename Qp::MatUU;
  using VecG = Eigen::VectorXd;

  SolverSettings settings;
  /// false: a Solved answer skips the final check, which the caller then runs with check()
  /// where it keeps that answer (qp::Solver does when its polish replaces it).
  bool finalCheck = true;

  InteriorPointSolver() = default;
  explicit InteriorPointSolver(int N, int ngMax = 0) { setup(N, ngMax); }

  /// Allocates the workspace; after this, solve() and warmStart() do not allocate.
  /// Throws ConfigError for N < 0 or ngMax < 0.
  void setup(int N, int ngMax = 0) {
    if (N < 0 || ngMax < 0) {
      throw ConfigError("InteriorPointSolver::setup: N and ngMax must be >= 0, got N = " +
                        std::to_string(N) + ", ngMax = " + std::to_string(ngMax));
    }
    N_ = N;
    ngMax_ = ngMax;
    const auto n = static_cast<std::size_t>(N) + 1;  // stage 0..N
    ric_.setup(N);
    Qt_.assign(n, MatXX::Zero());
    St_.assign(n, MatUX::Zero());
    Rt_.assign(n, MatUU::Zero());
    qt_.assign(n, VecX::Zero());
    rt_.assign(n, VecU::Zero());
    rb_.assign(n, VecX::Zero());
    x_.assign(n, VecX::Zero());
    u_.assign(n, VecU::Zero());
    lam_.assign(n, VecX::Zero());
    dx_.assign(n, VecX::Zero());
    du_.assign(n, VecU::Zero());
    dlam_.assign(n, VecX::Zero());
    ru_.assign(n, VecU::Zero());
    rx_.assign(n, VecX::Zero());
    bu_.assign(n, Box<NU>{});
    bx_.assign(n, Box<NX>{});
    gc_.assign(n, General{});
    for (auto& g : gc_) g.resize(ngMax_);
    rowPat_.setup(ngMax_);
    guessX_.assign(n, VecX::Zero());
    guessU_.assign(n, VecU::Zero());
    guessLam_.assign(n, VecX::Zero());
    haveGuess_ = false;
  }
  int N() const { return N_; }

  /// The final check of a Solved answer of the last solve() (detail/verify.hpp): null when
  /// `sol` is finite and a KKT point of `qp` to the tolerance, else what failed.
  const char* check(const Qp& qp, const Sol& sol) const {
    return detail::verifySolution(qp, sol, pattern_, settings.tolerance);
  }

  /// Start the next solve() from `prev` shifted by `shift` stages (last stage repeated):
  /// primal x, u and dynamics multipliers; slacks and bound multipliers are re-centred.
  /// Start from `prev` shifted by `shift` stages, linearly interpolated between stages for a
  /// fractional shift (clamped at the ends).
  void warmStart(const Sol& prev, double shift = 1.0);
  void coldStart() { haveGuess_ = false; }

  /// Throws ConfigError when the QP's horizon or stage arrays do not match the setup (whatever
  /// settings.validateInput says). Solved only after the final check (detail/verify.hpp); no
  /// status leaves a NaN in `sol`.
  Status solve(const Qp& qp, Sol& sol) {
    return detail::framedSolve(settings, SolverKind::InteriorPoint, qp, sol,
                               [&] { return solveImpl(qp, sol); });
  }

 private:
  using Ops = detail::StageOps<NX, NU>;

  // One side of a box: t = slack, l = multiplier, m = 1 where the bound is finite.
  template <int n>
  struct Side {
    using V = Eigen::Matrix<double, n, 1>;
    V b = V::Zero(), t = V::Ones(), l = V::Zero(), m = V::Zero(), rt = V::Zero(), rc = V::Zero(),
      dt = V::Zero(), dl = V::Zero();
  };
  template <int n>
  struct Box {
    Side<n> lo, up;
  };
  struct General {
    int ng = 0;
    VecG b, t, l, rt, rc, dt, dl, w;
    void resize(int m) {
      for (VecG* v : {&b, &t, &l, &rt, &rc, &dt, &dl, &w}) v->setZero(m);
    }
  };

  Status fail(Sol& sol, Status st, const char* msg) {
    sol.info.message = msg;
    return st;
  }

  // ---------------------------------------------------------------------------------------
  Status solveImpl(const Qp& qp, Sol& sol);

  template <int n>
  void setSide(Side<n>& sd, const Eigen::Matrix<double, n, 1>& bnd, double inf, bool lower) {
    for (int i = 0; i < n; ++i) {
      const bool fin = lower ? (bnd[i] > inf) : (bnd[i] < inf);
      sd.m[i] = fin ? 1.0 : 0.0;
      sd.b[i] = fin ? bnd[i] : 0.0;
      if (fin) ++nIneq_;
    }
  }

  // C_k.row(i) x + D_k.row(i) u over the row's nonzeros; stage 0 has no C term (C_0 x_0 is in
  // the row's bound b) and stage N no D term.
  double rowValue(const Qp& qp, int k, int i, const VecX& x, const VecU& u) const {
    double v = k >= 1 ? rowPat_.dotC(qp.C[k], i, x) : 0.0;
    if (k < N_) v += rowPat_.dotD(qp.D[k], i, u);
    return v;
  }

  // Slack t = max(h - Gz, thr) and a centred multiplier l = min(mu0 / t, lmax) (masked), so that
  // every product t l starts at mu0 where t >= mu0 / lmax = 0.3. On the constrained family
  // this took 9.3 Mehrotra iterations at N = 20 cold, 10.7 at N = 40, where a constant l = 10
  // took 10.3 and 12.2 (and t = l = 1 took 12.2 and 15.3); warm 5.0 / 5.5 / 5.5 against 6.0 / 6.1 /
  // 6.1 at N = 8 / 20 / 40.
  // mu0 from a sweep of 1 to 1000: 100-300 are best, 1 is worse than a constant l.
  static constexpr double kInitMu = 300.0, kInitLambdaMax = 1e3;
  template <class V>
  static V centred(const V& t, const V& mask) {
    return (kInitMu * t.cwiseInverse()).cwiseMin(kInitLambdaMax).cwiseProduct(mask);
  }
  void initSlacks(const Qp& qp) {
    constexpr double thr = 1e-2;
    for (int k = 0; k <= N_; ++k) {
      if (k < N_) {
        Box<NU>& b = bu_[k];
        b.lo.t = (u_[k] - b.lo.b).cwiseMax(thr).cwiseProduct(b.lo.m) + (VecU::Ones() - b.lo.m);
        b.up.t = (b.up.b - u_[k]).cwiseMax(thr).cwiseProduct(b.up.m) + (VecU::Ones() - b.up.m);
        b.lo.l = centred(b.lo.t, b.lo.m);
        b.up.l = centred(b.up.t, b.up.m);
      }
      Box<NX>& bx = bx_[k];
      bx.lo.t = (x_[k] - bx.lo.b).cwiseMax(thr).cwiseProduct(bx.lo.m) + (VecX::Ones() - bx.lo.m);
      bx.up.t = (bx.up.b - x_[k]).cwiseMax(thr).cwiseProduct(bx.up.m) + (VecX::Ones() - bx.up.m);
      bx.lo.l = centred(bx.lo.t, bx.lo.m);
      bx.up.l = centred(bx.up.t, bx.up.m);
      General& g = gc_[k];
      if (g.ng > 0) {
        const int m = g.ng;
        for (int i = 0; i < m; ++i) g.w[i] = rowValue(qp, k, i, x_[k], u_[k]);
        g.t.head(m) = (g.b.head(m) - g.w.head(m)).cwiseMax(thr);
        g.l.head(m) = (kInitMu * g.t.head(m).cwiseInverse()).cwiseMin(kInitLambdaMax);
      }
    }
  }

  struct Res {
    double stat = 0, prim = 0, comp = 0, mu = 0;
    bool infeasible = false;
  };

  // Residuals r_z (ru_, rx_), dynamics rb_, slacks rt, complementarity, scaled measures,
  // Farkas test.
  Res residuals(const Qp& qp, const VecX* c) {
    const int N = N_;
    const QpStructure& s = qp.structure;
    double statAbs = 0, statScale = 1, primScaled = 0, compMax = 0, lmax = 0, sum = 0;
    double farkAbs = 0, farkDot = 0, nu = 0, zmax = 0;
    for (int k = 0; k <= N; ++k) {
      const General& g = gc_[k];
      const int m = g.ng;
      // ---- u_k stationarity
      if (k < N) {
        Box<NU>& b = bu_[k];
        VecU hz = Ops::Ru(qp, k, u_[k]) + qp.r[k];
        if (s.hasCrossTerm) hz.noalias() += qp.S[k].lazyProduct(x_[k]);
        VecU et = qp.B[k].transpose().lazyProduct(lam_[k]);
        VecU gl = b.up.l - b.lo.l;
        for (int i = 0; i < m; ++i) rowPat_.addDt(qp.D[k], i, g.l[i], gl);
        ru_[k] = hz + et + gl;
        statAbs = std::max(statAbs, ru_[k].cwiseAbs().maxCoeff());
        statScale = std::max({statScale, hz.cwiseAbs().maxCoeff(), et.cwiseAbs().maxCoeff(),
                              gl.cwiseAbs().maxCoeff()});
        farkAbs = std::max(farkAbs, (et + gl).cwiseAbs().maxCoeff());
        // slack residuals for u boxes
        b.lo.rt = (b.lo.t - (u_[k] - b.lo.b)).cwiseProduct(b.lo.m);
        b.up.rt = (b.up.t - (b.up.b - u_[k])).cwiseProduct(b.up.m);
        const double bs = std::max({1.0, b.lo.b.cwiseAbs().maxCoeff(), b.up.b.cwiseAbs().maxCoeff(),
                                    u_[k].cwiseAbs().maxCoeff()});
        primScaled =
            std::max(primScaled,
                     std::max(b.lo.rt.cwiseAbs().maxCoeff(), b.up.rt.cwiseAbs().maxCoeff()) / bs);
        compMax = std::max({compMax, b.lo.t.cwiseProduct(b.lo.l).maxCoeff(),
                            b.up.t.cwiseProduct(b.up.l).maxCoeff()});
        lmax = std::max({lmax, b.lo.l.maxCoeff(), b.up.l.maxCoeff()});
        sum += b.lo.t.dot(b.lo.l) + b.up.t.dot(b.up.l);
        farkDot += b.lo.l.dot(b.lo.b) - b.up.l.dot(b.up.b);  // -(h'l) part
        // dynamics residual
        VecX ax = qp.A[k].lazyProduct(x_[k]);
        ax.noalias() += (qp.B[k]).lazyProduct(u_[k]);
        if (c) ax += c[k];
        rb_[k] = ax - x_[k + 1];
        const double ds =
            std::max({1.0, x_[k + 1].cwiseAbs().maxCoeff(), ax.cwiseAbs().maxCoeff()});
        primScaled = std::max(primScaled, rb_[k].cwiseAbs().maxCoeff() / ds);
        VecX cp = c ? c[k] : VecX::Zero();
        if (k == 0) cp.noalias() += qp.A[0].lazyProduct(qp.x0);
        farkDot += lam_[k].dot(cp);
        nu = std::max(nu, lam_[k].cwiseAbs().maxCoeff());
        zmax = std::max(zmax, u_[k].cwiseAbs().maxCoeff());
      }
      // ---- x_k stationarity (k >= 1)
      if (k >= 1) {
        Box<NX>& b = bx_[k];
        VecX hz = Ops::Qx(qp, k, x_[k]) + qp.q[k];
        VecX et = -lam_[k - 1];
        if (k < N) {
          if (s.hasCrossTerm) hz.noalias() += qp.S[k].transpose().lazyProduct(u_[k]);
          et.noalias() += (qp.A[k].transpose()).lazyProduct(lam_[k]);
        }
        VecX gl = VecX::Zero();
        if (hasStateBounds_) gl = b.up.l - b.lo.l;
        for (int i = 0; i < m; ++i) rowPat_.addCt(qp.C[k], i, g.l[i], gl);
        rx_[k] = hz + et + gl;
        statAbs = std::max(statAbs, rx_[k].cwiseAbs().maxCoeff());
        statScale = std::max({statScale, hz.cwiseAbs().maxCoeff(), et.cwiseAbs().maxCoeff(),
                              gl.cwiseAbs().maxCoeff()});
        farkAbs = std::max(farkAbs, (et + gl).cwiseAbs().maxCoeff());
        zmax = std::max(zmax, x_[k].cwiseAbs().maxCoeff());
        if (hasStateBounds_) {
          b.lo.rt = (b.lo.t - (x_[k] - b.lo.b)).cwiseProduct(b.lo.m);
          b.up.rt = (b.up.t - (b.up.b - x_[k])).cwiseProduct(b.up.m);
          const double bs = std::max({1.0, b.lo.b.cwiseAbs().maxCoeff(),
                                      b.up.b.cwiseAbs().maxCoeff(), x_[k].cwiseAbs().maxCoeff()});
          primScaled =
              std::max(primScaled,
                       std::max(b.lo.rt.cwiseAbs().maxCoeff(), b.up.rt.cwiseAbs().maxCoeff()) / bs);
          compMax = std::max({compMax, b.lo.t.cwiseProduct(b.lo.l).maxCoeff(),
                              b.up.t.cwiseProduct(b.up.l).maxCoeff()});
          lmax = std::max({lmax, b.lo.l.maxCoeff(), b.up.l.maxCoeff()});
          sum += b.lo.t.dot(b.lo.l) + b.up.t.dot(b.up.l);
          farkDot += b.lo.l.dot(b.lo.b) - b.up.l.dot(b.up.b);
        }
      }
      // ---- general rows
      if (m > 0) {
        General& gg = gc_[k];
        for (int i = 0; i < m; ++i) gg.w[i] = rowValue(qp, k, i, x_[k], u_[k]);
        gg.rt.head(m) = gg.t.head(m) - (gg.b.head(m) - gg.w.head(m));
        const double bs =
            std::max({1.0, gg.b.head(m).cwiseAbs().maxCoeff(), gg.w.head(m).cwiseAbs().maxCoeff()});
        primScaled = std::max(primScaled, gg.rt.head(m).cwiseAbs().maxCoeff() / bs);
        compMax = std::max(compMax, gg.t.head(m).cwiseProduct(gg.l.head(m)).maxCoeff());
        lmax = std::max(lmax, gg.l.head(m).maxCoeff());
        sum += gg.t.head(m).dot(gg.l.head(m));
        farkDot -= gg.l.head(m).dot(gg.b.head(m));
      }
    }
    Res r;
    r.stat = statAbs / statScale;
    r.prim = primScaled;
    r.comp = compMax / std::max(1.0, lmax);
    r.mu = nIneq_ > 0 ? sum / nIneq_ : 0.0;
    nu = std::max(nu, lmax);
    // Farkas: E'lam + G'l ~ 0 relative to |(lam,l)|, and lam'c' - l'h > 0.
    if (nu > 1e6 * std::max(1.0, statScaleHz_) && farkDot > 0.0) {
      const double rho = farkAbs / nu;
      const double phi = farkDot / nu;
      if (rho * (1.0 + zmax) * (N_ * (NX + NU)) < phi) r.infeasible = true;
    }
    statScaleHz_ = std::max(1.0, std::min(statScale, 1e300));
    return r;
  }

  void buildHessians(const Qp& qp) {
    const QpStructure& s = qp.structure;
    for (int k = 0; k <= N_; ++k) {
      MatXX& Q = Qt_[k];
      if (s.diagonalQ && !general_) {
        Q.diagonal() = qp.Q[k].diagonal();
      } else {
        Q = qp.Q[k];
        if (s.diagonalQ) {
          Q = MatXX(qp.Q[k].diagonal().asDiagonal());
        }
      }
      if (k >= 1 && hasStateBounds_) {
        const Box<NX>& b = bx_[k];
        Q.diagonal() += b.lo.l.cwiseQuotient(b.lo.t) + b.up.l.cwiseQuotient(b.up.t);
      }
      const General& g = gc_[k];
      const int m = g.ng;
      if (k < N_) {
        MatUU& R = Rt_[k];
        if (s.diagonalR && !dRows_) {
          R.diagonal() = qp.R[k].diagonal();
        } else {
          R = s.diagonalR ? MatUU(qp.R[k].diagonal().asDiagonal()) : qp.R[k];
        }
        const Box<NU>& b = bu_[k];
        R.diagonal() += b.lo.l.cwiseQuotient(b.lo.t) + b.up.l.cwiseQuotient(b.up.t);
        if (s.hasCrossTerm)
          St_[k] = qp.S[k];
        else if (dRows_)
          St_[k].setZero();
      }
      if (m > 0) {
        // Sigma-weighted rank-one terms over the rows' nonzeros
        for (int i = 0; i < m; ++i) {
          const double sg = g.l[i] / g.t[i];
          if (k >= 1) rowPat_.addCC(qp.C[k], i, sg, Qt_[k]);
          if (k < N_ && dRows_) {
            rowPat_.addDD(qp.D[k], i, sg, Rt_[k]);
            if (k >= 1) rowPat_.addDC(qp.D[k], qp.C[k], i, sg, St_[k]);
          }
        }
      }
    }
  }

  // rc = t.*l (+ so dt.*dl - sigma mu if corrector), masked; so scales Mehrotra's second-order
  // term (0: a pure centring step).
  void setComplementarityRhs(double sigma, double mu, bool corr, double so = 1.0) {
    auto side = [&](auto& sd) {
      sd.rc = sd.t.cwiseProduct(sd.l);
      if (corr) sd.rc += (so * sd.dt.cwiseProduct(sd.dl)).cwiseProduct(sd.m) - (sigma * mu) * sd.m;
    };
    for (int k = 0; k <= N_; ++k) {
      if (k < N_) {
        side(bu_[k].lo);
        side(bu_[k].up);
      }
      if (k >= 1 && hasStateBounds_) {
        side(bx_[k].lo);
        side(bx_[k].up);
      }
      General& g = gc_[k];
      const int m = g.ng;
      if (m > 0) {
        for (int i = 0; i < m; ++i) {
          g.rc[i] = g.t[i] * g.l[i];
          if (corr) g.rc[i] += so * g.dt[i] * g.dl[i] - sigma * mu;
        }
      }
    }
  }

  // Solve the Newton system for the current rc; fills dx_, du_, dlam_, dt, dl.
  void newtonStep(const Qp& qp, const typename detail::Riccati<NX, NU>::Stages& st) {
    const int N = N_;
    // Linear terms: r_z + G'((l.*rt - rc)./t)
    for (int k = 0; k <= N; ++k) {
      const General& g = gc_[k];
      const int m = g.ng;
      if (k < N) {
        const Box<NU>& b = bu_[k];
        VecU v = ru_[k];
        v -= (b.lo.l.cwiseProduct(b.lo.rt) - b.lo.rc).cwiseQuotient(b.lo.t).cwiseProduct(b.lo.m);
        v += (b.up.l.cwiseProduct(b.up.rt) - b.up.rc).cwiseQuotient(b.up.t).cwiseProduct(b.up.m);
        rt_[k] = v;
      }
      VecX w = (k >= 1) ? rx_[k] : VecX::Zero();
      if (k >= 1 && hasStateBounds_) {
        const Box<NX>& b = bx_[k];
        w -= (b.lo.l.cwiseProduct(b.lo.rt) - b.lo.rc).cwiseQuotient(b.lo.t).cwiseProduct(b.lo.m);
        w += (b.up.l.cwiseProduct(b.up.rt) - b.up.rc).cwiseQuotient(b.up.t).cwiseProduct(b.up.m);
      }
      if (m > 0) {
        General& gg = gc_[k];
        for (int i = 0; i < m; ++i) {
          const double wi = (gg.l[i] * gg.rt[i] - gg.rc[i]) / gg.t[i];
          if (k >= 1) rowPat_.addCt(qp.C[k], i, wi, w);
          if (k < N) rowPat_.addDt(qp.D[k], i, wi, rt_[k]);
        }
      }
      qt_[k] = w;
    }
    ric_.solve(st, qt_.data(), rt_.data(), rb_.data(), nullptr, VecX::Zero());
    const auto& xs = ric_.x();
    const auto& us = ric_.u();
    for (int k = 0; k <= N; ++k) {
      dx_[k] = xs[k];
      if (k < N) {
        du_[k] = us[k];
        dlam_[k] = ric_.lambda(k);
        Box<NU>& b = bu_[k];
        b.lo.dt = (-b.lo.rt + du_[k]).cwiseProduct(b.lo.m);
        b.up.dt = (-b.up.rt - du_[k]).cwiseProduct(b.up.m);
        b.lo.dl =
            -(b.lo.rc + b.lo.l.cwiseProduct(b.lo.dt)).cwiseQuotient(b.lo.t).cwiseProduct(b.lo.m);
        b.up.dl =
            -(b.up.rc + b.up.l.cwiseProduct(b.up.dt)).cwiseQuotient(b.up.t).cwiseProduct(b.up.m);
      }
      if (k >= 1 && hasStateBounds_) {
        Box<NX>& b = bx_[k];
        b.lo.dt = (-b.lo.rt + dx_[k]).cwiseProduct(b.lo.m);
        b.up.dt = (-b.up.rt - dx_[k]).cwiseProduct(b.up.m);
        b.lo.dl =
            -(b.lo.rc + b.lo.l.cwiseProduct(b.lo.dt)).cwiseQuotient(b.lo.t).cwiseProduct(b.lo.m);
        b.up.dl =
            -(b.up.rc + b.up.l.cwiseProduct(b.up.dt)).cwiseQuotient(b.up.t).cwiseProduct(b.up.m);
      }
      General& g = gc_[k];
      const int m = g.ng;
      if (m > 0) {
        for (int i = 0; i < m; ++i) {
          const double v = -g.rt[i] - rowValue(qp, k, i, dx_[k], du_[k]);
          g.dt[i] = v;
          g.dl[i] = -(g.rc[i] + g.l[i] * v) / g.t[i];
        }
      }
    }
  }

  template <class V>
  static void stepSide(double& a, const V& v, const V& dv) {
    for (int i = 0; i < v.size(); ++i)
      if (dv[i] < 0.0) a = std::min(a, -v[i] / dv[i]);
  }
  double maxStep() const {
    double a = 1.0;
    for (int k = 0; k <= N_; ++k) {
      if (k < N_) {
        const Box<NU>& b = bu_[k];
        stepSide(a, b.lo.t, b.lo.dt);
        stepSide(a, b.up.t, b.up.dt);
        stepSide(a, b.lo.l, b.lo.dl);
        stepSide(a, b.up.l, b.up.dl);
      }
      if (k >= 1 && hasStateBounds_) {
        const Box<NX>& b = bx_[k];
        stepSide(a, b.lo.t, b.lo.dt);
        stepSide(a, b.up.t, b.up.dt);
        stepSide(a, b.lo.l, b.lo.dl);
        stepSide(a, b.up.l, b.up.dl);
      }
      const General& g = gc_[k];
      for (int i = 0; i < g.ng; ++i) {
        if (g.dt[i] < 0.0) a = std::min(a, -g.t[i] / g.dt[i]);
        if (g.dl[i] < 0.0) a = std::min(a, -g.l[i] / g.dl[i]);
      }
    }
    return a;
  }
  double trialMu(double a) const {
    if (nIneq_ == 0) return 0.0;
    double sum = 0.0;
    auto side = [&](const auto& sd) {
      sum += ((sd.t + a * sd.dt).cwiseProduct(sd.l + a * sd.dl)).cwiseProduct(sd.m).sum();
    };
    for (int k = 0; k <= N_; ++k) {
      if (k < N_) {
        side(bu_[k].lo);
        side(bu_[k].up);
      }
      if (k >= 1 && hasStateBounds_) {
        side(bx_[k].lo);
        side(bx_[k].up);
      }
      const General& g = gc_[k];
      for (int i = 0; i < g.ng; ++i) sum += (g.t[i] + a * g.dt[i]) * (g.l[i] + a * g.dl[i]);
    }
    return sum / nIneq_;
  }
  void update(double a) {
    auto side = [&](auto& sd) {
      sd.t += a * sd.dt;
      sd.l += a * sd.dl;
    };
    for (int k = 0; k <= N_; ++k) {
      if (k >= 1) x_[k] += a * dx_[k];
      if (k < N_) {
        u_[k] += a * du_[k];
        lam_[k] += a * dlam_[k];
        side(bu_[k].lo);
        side(bu_[k].up);
      }
      if (k >= 1 && hasStateBounds_) {
        side(bx_[k].lo);
        side(bx_[k].up);
      }
      General& g = gc_[k];
      const int m = g.ng;
      if (m > 0) {
        g.t.head(m) += a * g.dt.head(m);
        g.l.head(m) += a * g.dl.head(m);
      }
    }
  }

  Status finish(const Qp& qp, Sol& sol, int it, const Res& res, Status st, const char* msg) {
    const int N = N_;
    for (int k = 0; k <= N; ++k) {
      sol.x[k] = x_[k];
      if (k < N) {
        sol.u[k] = u_[k];
        sol.lam[k] = lam_[k];
        sol.lam_lbu[k] = bu_[k].lo.l.cwiseProduct(bu_[k].lo.m);
        sol.lam_ubu[k] = bu_[k].up.l.cwiseProduct(bu_[k].up.m);
      }
      if (k >= 1 && hasStateBounds_) {
        sol.lam_lbx[k] = bx_[k].lo.l.cwiseProduct(bx_[k].lo.m);
        sol.lam_ubx[k] = bx_[k].up.l.cwiseProduct(bx_[k].up.m);
      } else {
        sol.lam_lbx[k].setZero();
        sol.lam_ubx[k].setZero();
      }
      const int m = gc_[k].ng;
      if (sol.lam_g[k].size() > 0) sol.lam_g[k].setZero();
      if (m > 0 && sol.lam_g[k].size() >= m) sol.lam_g[k].head(m) = gc_[k].l.head(m);
    }
    sol.x[0] = qp.x0;
    sol.info.iterations = it;
    sol.info.primalResidual = res.prim;
    sol.info.dualResidual = res.stat;
    sol.info.complementarity = res.comp;
    sol.info.objective = Ops::objective(qp, sol.x, sol.u);
    sol.info.message = msg;
    return st;
  }

  int N_ = 0, ngMax_ = 0, nIneq_ = 0;
  bool general_ = false, hasStateBounds_ = false;
  bool dRows_ = false;  ///< a general row has a nonzero D entry (R then not diagonal, S nonzero)
  detail::RowPattern<NX, NU> rowPat_;
  double statScaleHz_ = 1.0;
  detail::Riccati<NX, NU> ric_;
  detail::StagePattern<NX, NU> pattern_;
  std::vector<MatXX> Qt_;
  std::vector<MatUX> St_;
  std::vector<MatUU> Rt_;
  std::vector<VecX> qt_, rb_, x_, lam_, dx_, dlam_, rx_, guessX_, guessLam_;
  std::vector<VecU> rt_, u_, du_, ru_, guessU_;
  std::vector<Box<NU>> bu_;
  std::vector<Box<NX>> bx_;
  std::vector<General> gc_;
  bool haveGuess_ = false;
};

template <int NX, int NU>
void InteriorPointSolver<NX, NU>::warmStart(const Sol& prev, double shift) {
  if (prev.N() != N_ || N_ <= 0 || !std::isfinite(shift)) return;
  for (int k = 0; k <= N_; ++k) {
    const double s = std::clamp(k + shift, 0.0, 1.0 * N_);
    const int j = std::min(static_cast<int>(s), N_);
    const int j1 = std::min(j + 1, N_);
    const double a = s - j;
    guessX_[k] = (1.0 - a) * prev.x[j] + a * prev.x[j1];
    if (k < N_) {
      const int ju = std::min(j, N_ - 1), ju1 = std::min(j1, N_ - 1);
      guessU_[k] = (1.0 - a) * prev.u[ju] + a * prev.u[ju1];
      guessLam_[k] = (1.0 - a) * prev.lam[ju] + a * prev.lam[ju1];
    }
  }
  haveGuess_ = true;
}

template <int NX, int NU>
Status InteriorPointSolver<NX, NU>::solveImpl(const Qp& qp, Sol& sol) {
  sol.info = SolveInfo{};
  const int N = N_;
  if (const char* msg = settings.error()) return fail(sol, Status::InvalidInput, msg);
  if (N <= 0) return fail(sol, Status::InvalidInput, "solver not set up (N must be >= 1)");
  detail::requireStructure(qp, N, "InteriorPointSolver::solve");
  if (settings.validateInput) {
    if (const char* msg = detail::validate(qp, N, ngMax_, false, sol.info.stage))
      return fail(sol, Status::InvalidInput, msg);
  }
  if (detail::hasSoftConstraints(qp))
    return fail(sol, Status::InvalidInput,
                "soft constraints need the active set (SolverKind::ActiveSet or Auto)");
  if (sol.N() != N) sol.setup(N, ngMax_);
  const QpStructure& s = qp.structure;
  general_ = false;
  hasStateBounds_ = s.hasStateBounds;

  // ---- constraint bookkeeping and initial point
  nIneq_ = 0;
  for (int k = 0; k <= N; ++k) {
    if (k < N) {
      Box<NU>& b = bu_[k];
      setSide(b.lo, qp.lbu[k], -kInf, true);
      setSide(b.up, qp.ubu[k], kInf, false);
    }
    Box<NX>& bx = bx_[k];
    if (k >= 1 && s.hasStateBounds) {
      setSide(bx.lo, qp.lbx[k], -kInf, true);
      setSide(bx.up, qp.ubx[k], kInf, false);
    } else {
      setSide(bx.lo, VecX(VecX::Constant(-kInf)), -kInf, true);
      setSide(bx.up, VecX(VecX::Constant(kInf)), kInf, false);
    }
    General& g = gc_[k];
    // (always checked: the row count indexes this solver's buffers of ngMax rows)
    if (s.hasGeneralConstraints && !detail::rowsInRange(qp, k, ngMax_)) {
      sol.info.stage = k;
      return fail(sol, Status::InvalidInput, "ng_k out of range [0, ngMax]");
    }
    g.ng = s.hasGeneralConstraints ? qp.ng[k] : 0;
    if (g.ng > 0) {
      general_ = true;
      g.b.head(g.ng) = qp.d[k].head(g.ng);
      if (k == 0) g.b.head(g.ng).noalias() -= qp.C[0].topRows(g.ng).lazyProduct(qp.x0);
      nIneq_ += g.ng;
    }
  }
  dRows_ = false;
  if (general_) {
    rowPat_.detect(qp.C.data(), qp.D.data(), qp.ng.data(), N);
    dRows_ = rowPat_.anyD();
  }
  const VecX* c = s.hasAffine ? qp.c.data() : nullptr;
  x_[0] = qp.x0;
  for (int k = 0; k < N; ++k) {
    u_[k] = haveGuess_ ? guessU_[k] : VecU::Zero();
    // move strictly inside finite boxes
    for (int i = 0; i < NU; ++i) {
      const double lb = qp.lbu[k][i], ub = qp.ubu[k][i];
      double v = u_[k][i];
      if (lb > -kInf && ub < kInf) {
        const double w = ub - lb;
        v = std::clamp(v, lb + 0.1 * w, ub - 0.1 * w);
        if (w == 0.0) v = lb;
      } else if (lb > -kInf) {
        v = std::max(v, lb + 1.0);
      } else if (ub < kInf) {
        v = std::min(v, ub - 1.0);
      }
      u_[k][i] = v;
    }
    lam_[k] = haveGuess_ ? guessLam_[k] : VecX::Zero();
  }
  if (haveGuess_) {
    for (int k = 1; k <= N; ++k) x_[k] = guessX_[k];
  } else {
    for (int k = 0; k < N; ++k) {
      x_[k + 1].noalias() = qp.A[k].lazyProduct(x_[k]);
      x_[k + 1].noalias() += qp.B[k].lazyProduct(u_[k]);
      if (c) x_[k + 1] += c[k];
    }
  }
  haveGuess_ = false;
  initSlacks(qp);

  typename detail::Riccati<NX, NU>::Stages st;
  st.A = qp.A.data();
  st.B = qp.B.data();
  st.Q = Qt_.data();
  st.S = (s.hasCrossTerm || dRows_) ? St_.data() : nullptr;
  st.R = Rt_.data();
  st.diagQ = s.diagonalQ && !general_;
  st.diagR = s.diagonalR && !dRows_;
  pattern_.detect(qp.A.data(), qp.B.data(), N);
  st.pattern = &pattern_;

  const int maxIt = std::max(1, settings.maxIterations);
  const double tol = settings.tolerance;
  int it = 0;
  double alpha = 1.0;
  int smallSteps = 0;
  for (;; ++it) {
    const Res res = residuals(qp, c);
    if (!std::isfinite(res.stat + res.prim + res.comp + res.mu))
      return finish(qp, sol, it, res, Status::NumericalFailure, "non-finite iterate");
    if (res.stat <= tol && res.prim <= tol && res.comp <= tol) {
      finish(qp, sol, it, res, Status::Solved, "solved");
      if (!finalCheck) return Status::Solved;
      if (const char* msg = check(qp, sol)) return fail(sol, Status::NumericalFailure, msg);
      return Status::Solved;
    }
    if (res.infeasible)
      return finish(qp, sol, it, res, Status::Infeasible,
                    "primal infeasible (Farkas certificate from the multipliers)");
    if (it >= maxIt)
      return finish(qp, sol, it, res, Status::MaxIterations,
                    "maximum number of iterations reached");
    if (smallSteps >= 5)
      return finish(qp, sol, it, res,
                    res.prim > tol ? Status::Infeasible : Status::NumericalFailure,
                    res.prim > tol ? "primal infeasible (no progress on the constraints)"
                                   : "no progress (step length ~ 0)");

    buildHessians(qp);
    if (!ric_.factor(st, nullptr, N - 1))
      return finish(qp, sol, it, res, Status::NumericalFailure,
                    "barrier Hessian not positive definite");
    // predictor
    setComplementarityRhs(0.0, 0.0, false);
    newtonStep(qp, st);
    const double aAff = maxStep();
    const double muAff = trialMu(aAff);
    const double mu = res.mu;
    double sigma = mu > 0.0 ? std::pow(std::max(0.0, muAff) / mu, 3) : 0.0;
    sigma = std::min(sigma, 1.0);
    // corrector; after a short predictor step (< 0.1) its second-order term extrapolates a bad
    // direction and can trap the iterates in a cycle (mu alternating 0.014 / 0.031 for 100
    // iterations on a random 3x2 QP with the centred start): centre only
    setComplementarityRhs(sigma, mu, true, aAff < 0.1 ? 0.0 : 1.0);
    newtonStep(qp, st);
    const double amax = maxStep();
    // fraction to the boundary 0.995, closer to 1 as mu -> 0 (9.9 against 10.3 iterations at
    // N = 20 cold: the last iterations take nearly full steps)
    alpha = std::min(1.0, std::max(0.995, 1.0 - mu) * amax);
    if (nIneq_ == 0) alpha = 1.0;
    smallSteps = alpha < 1e-9 ? smallSteps + 1 : 0;
    update(alpha);
  }
}

}  // namespace ommpc::qp
