#pragma once
/// \file
/// State bounds and general rows on top of the Riccati active set: a proximal-free augmented
/// Lagrangian (method of multipliers) whose subproblems are input-box QPs solved exactly by
/// ActiveSetSolver.
///
/// Every scalar constraint j (a state bound lbx/ubx at stages 1..N, a general row C x + D u <= d
/// at stages 0..N) is written g_j(z) = s_j a_j'z_k - b_j <= 0. For multipliers y >= 0 and
/// penalties rho > 0 the augmented Lagrangian
///   L(z) = J(z) + sum_j 1/(2 rho_j) (max(0, y_j + rho_j g_j(z))^2 - y_j^2)
/// is minimized over the dynamics and the input boxes by semismooth Newton: the constraints with
/// y_j + rho_j g_j > 0 enter the stage cost as rho_j a_j a_j' (Q, S, R) and a linear term, the
/// input-box QP is solved by the active set, and an exact line search on the piecewise-quadratic
/// L along the step globalizes it (finite convergence: the minimizer is reached when the set no
/// longer changes). Then y <- max(0, y + rho g(z)); a constraint whose violation did not fall by 4x
/// gets a 10x penalty. Stationarity holds exactly at every outer iterate (the inner problem is
/// solved exactly), so the solve stops when |max(g_j, -y_j/rho_j)| (primal feasibility and
/// complementarity) is below the tolerance. Infeasibility is reported only with a certificate:
/// multipliers y >= 0 such that y'g(z) > 0 for every z that satisfies the dynamics and the input
/// boxes (checked in O(N) by an adjoint pass, when the violation stalls).
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "ommpc/qp/active_set_solver.hpp"
#include "ommpc/qp/detail/common.hpp"
#include "ommpc/qp/detail/stage_ops.hpp"
#include "ommpc/qp/detail/verify.hpp"
#include "ommpc/qp/ocp_qp.hpp"

namespace ommpc::qp {

template <int NX, int NU>
class AugmentedLagrangianSolver {
 public:
  using Qp = OcpQp<NX, NU>;
  using Sol = Solution<NX, NU>;
  using VecX = typename Qp::VecX;
  using VecU = typename Qp::VecU;
  using MatXX = typename Qp::MatXX;
  using MatUX = typename Qp::MatUX;
  using MatUU = typename Qp::MatUU;

  SolverSettings settings;
  int maxOuterIterations = 60;   ///< multiplier updates
  int maxInnerIterations = 200;  ///< semismooth Newton steps per multiplier update
  double initialPenalty = 1e3;   ///< rho_j = initialPenalty * h_k / |a_j|^2 (h_k: stage scale)
  double maxPenalty = 1e8;       ///< the same scaling (higher costs digits in the Riccati)

  AugmentedLagrangianSolver() = default;
  explicit AugmentedLagrangianSolver(int N, int ngMax = 0) { setup(N, ngMax); }

  /// Allocates the workspace; after this, solve() and warmStart() do not allocate.
  void setup(int N, int ngMax = 0) {
    if (N < 0 || ngMax < 0) {
      throw ConfigError("AugmentedLagrangianSolver::setup: N and ngMax must be >= 0, got N = " +
                        std::to_string(N) + ", ngMax = " + std::to_string(ngMax));
    }
    N_ = N;
    ngMax_ = ngMax;
    const auto n = static_cast<std::size_t>(N) + 1;
    inner_.setup(N, 0);
    work_.setup(N, 0);
    isol_.setup(N, 0);
    x_.assign(n, VecX::Zero());
    u_.assign(n, VecU::Zero());
    dx_.assign(n, VecX::Zero());
    du_.assign(n, VecU::Zero());
    wLx_.assign(n, VecX::Zero());
    wUx_.assign(n, VecX::Zero());
    wG_.assign(n, Eigen::VectorXd::Zero(ngMax));
    const std::size_t m = n * (2 * NX + static_cast<std::size_t>(ngMax));
    rows_.clear();
    rows_.reserve(m);
    y_.assign(m, 0.0);
    rho_.assign(m, 0.0);
    cap_.assign(m, 0.0);
    g_.assign(m, 0.0);
    e_.assign(m, 0.0);
    gam_.assign(m, 0.0);
    on_.assign(m, 0);
    cur_.assign(m, 0);
    events_.clear();
    events_.reserve(2 * m);
    haveGuess_ = false;
  }
  int N() const { return N_; }

  /// Multipliers of `prev` (state bounds and rows, shifted by `shift` stages to the nearest
  /// stage) as the first estimate, and its input-bound active set for the inner solver.
  void warmStart(const Sol& prev, double shift = 1.0) {
    if (prev.N() != N_ || N_ <= 0 || !std::isfinite(shift)) return;
    // Multipliers below 1e-7 of the largest are taken as zero (an interior point's inactive
    // rows), so that they do not switch their penalty terms on.
    double lmax = 0.0;
    for (int k = 0; k <= N_; ++k)
      lmax = std::max({lmax, prev.lam_lbx[k].cwiseAbs().maxCoeff(),
                       prev.lam_ubx[k].cwiseAbs().maxCoeff(), detail::absMax(prev.lam_g[k])});
    thr_ = 1e-7 * std::max(1.0, lmax);
    for (int k = 0; k <= N_; ++k) {
      const int j =
          std::clamp(static_cast<int>(std::lround(std::clamp(k + shift, -1.0, 1.0 * N_))), 0, N_);
      wLx_[k] = prev.lam_lbx[j];
      wUx_[k] = prev.lam_ubx[j];
      const auto mg = std::min<Eigen::Index>(wG_[k].size(), prev.lam_g[j].size());
      wG_[k].setZero();
      wG_[k].head(mg) = prev.lam_g[j].head(mg);
    }
    inner_.warmStart(prev, shift);
    haveGuess_ = true;
  }
  void coldStart() {
    haveGuess_ = false;
    inner_.coldStart();
  }

  /// Solves a QP with any constraint types (one without state bounds or rows is one inner solve).
  Status solve(const Qp& qp, Sol& sol) {
    return detail::framedSolve(settings, SolverKind::ActiveSet, qp, sol,
                               [&] { return solveImpl(qp, sol); });
  }

 private:
  using Ops = detail::StageOps<NX, NU>;
  enum Kind : int { kLower, kUpper, kRow };
  struct Row {
    int k, i, kind;
    double s, b;      ///< g = s * value - b
    double z = kInf;  ///< L1 weight of a soft row (its multiplier's cap at s = 0); inf: hard
    double Z = 0.0;   ///< L2 weight of a soft row
    bool soft() const { return z < kInf; }
  };

  // Regime of a row for w = y + rho g: 0 off (w <= 0), 1 quadratic (0 < w <= z: the multiplier
  // is w), 2 a violated soft row (w > z: the multiplier is (Z w + rho z) / (Z + rho)).
  static char regime(const Row& r, double w) { return w <= 0.0 ? 0 : (w <= r.z ? 1 : 2); }
  // The multiplier for w in that regime (the gradient of the row's term in g).
  static double multiplier(const Row& r, double w, double rho) {
    if (w <= 0.0) return 0.0;
    if (w <= r.z) return w;
    return (r.Z * w + rho * r.z) / (r.Z + rho);
  }

  Status fail(Sol& sol, Status st, const char* msg) {
    sol.info.message = msg;
    return st;
  }

  double value(const Qp& qp, const Row& r, const std::vector<VecX>& x,
               const std::vector<VecU>& u) const {
    if (r.kind != kRow) return x[r.k][r.i];
    double v = qp.C[r.k].row(r.i).dot(x[r.k]);
    if (r.k < N_) v += qp.D[r.k].row(r.i).dot(u[r.k]);
    return v;
  }
  double normSq(const Qp& qp, const Row& r) const {
    if (r.kind != kRow) return 1.0;
    double n = qp.C[r.k].row(r.i).squaredNorm();
    if (r.k < N_) n += qp.D[r.k].row(r.i).squaredNorm();
    return std::max(n, 1e-300);
  }

  void collectRows(const Qp& qp) {
    rows_.clear();
    const QpStructure& f = qp.structure;
    for (int k = 0; k <= N_; ++k) {
      const bool soft = f.hasSoftConstraints;
      auto weights = [&](Row r, double z, double Z) {
        if (soft && (z > 0.0 || Z > 0.0)) {
          r.z = z;
          r.Z = Z;
        }
        return r;
      };
      if (f.hasStateBounds && k >= 1) {
        for (int i = 0; i < NX; ++i) {
          const double z = qp.zx[k][i], Z = qp.Zx[k][i];
          if (qp.lbx[k][i] > -kInf)
            rows_.push_back(weights({k, i, kLower, -1.0, -qp.lbx[k][i]}, z, Z));
          if (qp.ubx[k][i] < kInf)
            rows_.push_back(weights({k, i, kUpper, 1.0, qp.ubx[k][i]}, z, Z));
        }
      }
      const int m = f.hasGeneralConstraints ? qp.ng[k] : 0;
      for (int i = 0; i < m; ++i)
        rows_.push_back(weights({k, i, kRow, 1.0, qp.d[k][i]}, qp.zg[k][i], qp.Zg[k][i]));
    }
  }

  // Stage cost of the inner QP: the QP's own plus the penalty terms of the rows in on_.
  void buildInner(const Qp& qp) {
    const QpStructure& f = qp.structure;
    for (int k = 0; k <= N_; ++k) {
      if (f.diagonalQ)
        work_.Q[k] = qp.Q[k].diagonal().asDiagonal();
      else
        work_.Q[k] = qp.Q[k];
      work_.q[k] = qp.q[k];
      if (k == N_) break;
      if (f.diagonalR)
        work_.R[k] = qp.R[k].diagonal().asDiagonal();
      else
        work_.R[k] = qp.R[k];
      if (f.hasCrossTerm)
        work_.S[k] = qp.S[k];
      else
        work_.S[k].setZero();
      work_.r[k] = qp.r[k];
    }
    for (std::size_t j = 0; j < rows_.size(); ++j) {
      if (!on_[j]) continue;
      const Row& r = rows_[j];
      // regime 1: 1/2 rho g^2 + y g; regime 2: 1/2 rho' g^2 + c g (rho' = rho Z / (rho + Z),
      // c = (Z y + rho z) / (Z + rho)), g = s a'z - b: Hessian rho a a', linear s a (c - rho b).
      double rho = rho_[j], c0 = y_[j];
      if (on_[j] == 2) {
        c0 = (r.Z * y_[j] + rho * r.z) / (r.Z + rho);
        rho = rho * r.Z / (rho + r.Z);
        if (rho == 0.0 && c0 == 0.0) continue;
      }
      const double lin = r.s * (c0 - rho * r.b);
      if (r.kind != kRow) {
        work_.Q[r.k](r.i, r.i) += rho;
        work_.q[r.k][r.i] += lin;
        continue;
      }
      const auto c = qp.C[r.k].row(r.i);
      work_.Q[r.k].noalias() += rho * c.transpose() * c;
      work_.q[r.k] += lin * c.transpose();
      if (r.k < N_) {
        const auto d = qp.D[r.k].row(r.i);
        work_.R[r.k].noalias() += rho * d.transpose() * d;
        work_.S[r.k].noalias() += rho * d.transpose() * c;
        work_.r[r.k] += lin * d.transpose();
      }
    }
  }

  // Exact minimizer t in [0, 1] of L(z + t d) (d = dx_, du_): the root of the nondecreasing,
  // piecewise-linear derivative.
  double lineSearch(const Qp& qp) {
    double c0 = 0.0, c1 = 0.0;
    const QpStructure& f = qp.structure;
    for (int k = 1; k <= N_; ++k) {
      VecX gx = Ops::Qx(qp, k, x_[k]) + qp.q[k];
      if (k < N_ && f.hasCrossTerm) gx.noalias() += qp.S[k].transpose() * u_[k];
      c0 += gx.dot(dx_[k]);
    }
    for (int k = 0; k < N_; ++k) {
      VecU gu = Ops::Ru(qp, k, u_[k]) + qp.r[k];
      if (f.hasCrossTerm) gu.noalias() += qp.S[k] * x_[k];
      c0 += gu.dot(du_[k]);
      c1 += 2.0 * Ops::quad(qp, k, dx_[k], du_[k]);
    }
    c1 += 2.0 * Ops::quad(qp, N_, dx_[N_], VecU::Zero());
    // Each row adds mu(w(t)) gam to the derivative, w(t) = al + be t, mu piecewise linear in w
    // (regimes above); an event is a t in (0, 1) where w crosses 0 or z.
    events_.clear();
    auto piece = [&](std::size_t j, char reg, double& a0, double& a1) {
      const Row& r = rows_[j];
      const double al = y_[j] + rho_[j] * g_[j], be = rho_[j] * gam_[j], gam = gam_[j];
      a0 = a1 = 0.0;
      if (reg == 1) {
        a0 = al * gam;
        a1 = be * gam;
      } else if (reg == 2) {
        const double den = r.Z + rho_[j];
        a0 = (r.Z * al + rho_[j] * r.z) / den * gam;
        a1 = r.Z * be / den * gam;
      }
    };
    for (std::size_t j = 0; j < rows_.size(); ++j) {
      const Row& r = rows_[j];
      const double gam = r.s * value(qp, r, dx_, du_);
      const double al = y_[j] + rho_[j] * g_[j], be = rho_[j] * gam;
      gam_[j] = gam;
      const char reg = regime(r, al);
      double a0, a1;
      piece(j, reg, a0, a1);
      c0 += a0;
      c1 += a1;
      if (be == 0.0) continue;
      for (double level : {0.0, r.z}) {
        if (!(level < kInf)) continue;
        const double t = (level - al) / be;
        if (t > 0.0 && t < 1.0) events_.push_back({t, static_cast<int>(j)});
      }
    }
    std::sort(events_.begin(), events_.end(),
              [](const Event& a, const Event& b) { return a.t < b.t; });
    // the regime of each row along the walk starts at its t = 0 regime (stored in e_'s sign-free
    // twin: cur_), and moves by one per event in the direction of be
    for (std::size_t j = 0; j < rows_.size(); ++j)
      cur_[j] = regime(rows_[j], y_[j] + rho_[j] * g_[j]);
    double tPrev = 0.0;
    for (const Event& ev : events_) {
      // root in [tPrev, ev.t] ?
      if (c0 + c1 * ev.t >= 0.0) return c1 > 0.0 ? std::clamp(-c0 / c1, tPrev, ev.t) : tPrev;
      const std::size_t j = static_cast<std::size_t>(ev.j);
      double a0, a1;
      piece(j, cur_[j], a0, a1);
      c0 -= a0;
      c1 -= a1;
      const char next = static_cast<char>(cur_[j] + (gam_[j] > 0.0 ? 1 : -1));
      cur_[j] = std::clamp<char>(next, 0, rows_[j].soft() ? 2 : 1);
      piece(j, cur_[j], a0, a1);
      c0 += a0;
      c1 += a1;
      tPrev = ev.t;
    }
    if (c0 + c1 >= 0.0 && c1 > 0.0) return std::clamp(-c0 / c1, tPrev, 1.0);
    return 1.0;
  }

  // Infeasibility certificate: with w = y (>= 0), the affine function w'g(z(u)) of the inputs,
  // minimized over the input boxes, is positive: then no z satisfies g(z) <= 0.
  bool certifiesInfeasible(const Qp& qp) {
    // p_k: adjoint of the state part; gradient in u_k, value at the current iterate.
    double val = 0.0, scale = 0.0;
    for (std::size_t j = 0; j < rows_.size(); ++j) {
      if (rows_[j].soft()) continue;
      val += y_[j] * g_[j];
      scale = std::max(scale, y_[j] * std::max(1.0, std::abs(rows_[j].b)));
    }
    if (!(scale > 0.0)) return false;
    for (int k = 0; k <= N_; ++k) {
      dx_[k].setZero();
      du_[k].setZero();
    }
    for (std::size_t j = 0; j < rows_.size(); ++j) {
      const Row& r = rows_[j];
      if (r.soft()) continue;  // a soft row can always hold
      const double w = y_[j] * r.s;
      if (w == 0.0) continue;
      if (r.kind != kRow) {
        dx_[r.k][r.i] += w;
        continue;
      }
      dx_[r.k] += w * qp.C[r.k].row(r.i).transpose();
      if (r.k < N_) du_[r.k] += w * qp.D[r.k].row(r.i).transpose();
    }
    VecX p = dx_[N_];
    double lower = val;
    for (int k = N_ - 1; k >= 0; --k) {
      const VecU gu = du_[k] + qp.B[k].transpose() * p;
      for (int i = 0; i < NU; ++i) {
        const double gi = gu[i];
        if (gi == 0.0) continue;
        const double bound = gi > 0.0 ? qp.lbu[k][i] : qp.ubu[k][i];
        if (!std::isfinite(bound)) return false;
        lower += gi * (bound - u_[k][i]);
      }
      p = dx_[k] + qp.A[k].transpose() * p;
    }
    return lower > 1e-9 * scale;
  }

  Status solveImpl(const Qp& qp, Sol& sol);

  struct Event {
    double t;
    int j;
  };

  int N_ = 0, ngMax_ = 0;
  ActiveSetSolver<NX, NU> inner_;
  Qp work_;
  Sol isol_;
  detail::StagePattern<NX, NU> pattern_;
  std::vector<VecX> x_, dx_, wLx_, wUx_;
  std::vector<VecU> u_, du_;
  std::vector<Eigen::VectorXd> wG_;
  std::vector<Row> rows_;
  std::vector<double> y_, rho_, cap_, g_, e_, gam_;
  std::vector<char> on_, cur_;  ///< regimes: of the subproblem, along the line search
  std::vector<Event> events_;
  double thr_ = 0.0;  ///< warm-start multipliers at or below it count as zero
  bool haveGuess_ = false;
};

template <int NX, int NU>
Status AugmentedLagrangianSolver<NX, NU>::solveImpl(const Qp& qp, Sol& sol) {
  sol.info = SolveInfo{};
  const int N = N_;
  if (const char* msg = settings.error()) return fail(sol, Status::InvalidInput, msg);
  if (N <= 0) return fail(sol, Status::InvalidInput, "solver not set up (N must be >= 1)");
  detail::requireStructure(qp, N, "AugmentedLagrangianSolver::solve");
  pattern_.detect(qp.A.data(), qp.B.data(), N);
  if (settings.validateInput) {
    if (const char* msg = detail::validate(qp, N, qp.ngMax(), pattern_.finite, sol.info.stage))
      return fail(sol, Status::InvalidInput, msg);
  }
  // (always checked: the row count sizes this solver's buffers, set up for ngMax_ rows)
  if (qp.structure.hasGeneralConstraints) {
    for (int k = 0; k <= N; ++k) {
      if (!detail::rowsInRange(qp, k, ngMax_)) {
        sol.info.stage = k;
        return fail(sol, Status::InvalidInput, "ng_k out of range [0, ngMax]");
      }
    }
  }
  if (sol.N() != N) sol.setup(N, qp.ngMax());
  if (!haveGuess_) inner_.coldStart();  // (the last solve leaves its own final guess there)
  inner_.settings = settings;
  inner_.settings.measureTime = false;
  inner_.settings.validateInput = false;

  // The inner QP: the dynamics and input boxes of qp, its cost plus the active penalty terms.
  const QpStructure& f = qp.structure;
  work_.x0 = qp.x0;
  for (int k = 0; k < N; ++k) {
    work_.A[k] = qp.A[k];
    work_.B[k] = qp.B[k];
    if (f.hasAffine) work_.c[k] = qp.c[k];
    work_.lbu[k] = qp.lbu[k];
    work_.ubu[k] = qp.ubu[k];
  }
  collectRows(qp);
  bool rowsCoupleStates = false, rowsHaveInputs = false;
  for (const Row& r : rows_) {
    if (r.kind != kRow) continue;
    rowsCoupleStates = rowsCoupleStates || (qp.C[r.k].row(r.i).array() != 0.0).count() > 1;
    rowsHaveInputs = rowsHaveInputs || (r.k < N && !qp.D[r.k].row(r.i).isZero(0.0));
  }
  QpStructure ws = f;
  ws.hasStateBounds = ws.hasGeneralConstraints = false;
  ws.diagonalQ = f.diagonalQ && !rowsCoupleStates;
  ws.diagonalR = f.diagonalR && !rowsHaveInputs;
  ws.hasCrossTerm = f.hasCrossTerm || rowsHaveInputs;
  work_.structure = ws;

  // Penalties scaled to the stage Hessian; multipliers from the warm start.
  const std::size_t m = rows_.size();
  for (std::size_t j = 0; j < m; ++j) {
    const Row& r = rows_[j];
    const double h = std::max({1.0, qp.Q[r.k].diagonal().cwiseAbs().maxCoeff(),
                               r.k < N ? qp.R[r.k].diagonal().cwiseAbs().maxCoeff() : 0.0});
    rho_[j] = initialPenalty * h / normSq(qp, r);
    cap_[j] = std::max(rho_[j], maxPenalty * h / normSq(qp, r));
    double y0 = 0.0;
    if (haveGuess_) {
      if (r.kind == kLower) y0 = wLx_[r.k][r.i];
      if (r.kind == kUpper) y0 = wUx_[r.k][r.i];
      if (r.kind == kRow && r.i < wG_[r.k].size()) y0 = wG_[r.k][r.i];
    }
    y_[j] = std::isfinite(y0) && y0 > thr_ ? y0 : 0.0;
    e_[j] = kInf;
    on_[j] = regime(r, y_[j]);
  }
  haveGuess_ = false;

  const double tol = settings.tolerance;
  // Constraint violation is driven well below the KKT tolerance: with the penalties high, one
  // more multiplier update costs one inner solve, and the optimum of these ill-conditioned QPs
  // (state bounds reached through a chain of integrators) moves ~1e4x the violation.
  const double eTol = std::max(1e-3 * tol, 1e-13);
  int totalInner = 0, stalls = 0;
  double ePrevMax = kInf;
  bool haveZ = false;
  for (int outer = 1; outer <= maxOuterIterations; ++outer) {
    // ---- minimize the augmented Lagrangian for fixed y, rho
    bool converged = false;
    for (int it = 0; it < maxInnerIterations; ++it) {
      buildInner(qp);
      const Status is = inner_.solve(work_, isol_);
      totalInner += isol_.info.iterations;  // reported: Riccati iterations over all subproblems
      if (is != Status::Solved) {
        sol.info.iterations = totalInner;
        return fail(sol,
                    is == Status::MaxIterations ? Status::MaxIterations : Status::NumericalFailure,
                    "augmented Lagrangian: inner input-box QP not solved");
      }
      inner_.warmStart(isol_, 0.0);
      // The set at the inner solution z+ is the one it was built with: z+ minimizes the model,
      // which equals L near z+, over the box, so it minimizes the convex L (exactly).
      bool same = true;
      for (std::size_t j = 0; j < m && same; ++j) {
        const double gj = rows_[j].s * value(qp, rows_[j], isol_.x, isol_.u) - rows_[j].b;
        same = regime(rows_[j], y_[j] + rho_[j] * gj) == on_[j];
      }
      double t = 1.0;
      if (haveZ && !same) {
        for (int k = 0; k <= N; ++k) dx_[k] = isol_.x[k] - x_[k];
        for (int k = 0; k < N; ++k) du_[k] = isol_.u[k] - u_[k];
        t = lineSearch(qp);
        if (!(t > 0.0)) t = 1.0;  // no decrease found (round-off at the minimizer): Newton step
      }
      if (t >= 1.0) {
        for (int k = 0; k <= N; ++k) x_[k] = isol_.x[k];
        for (int k = 0; k < N; ++k) u_[k] = isol_.u[k];
      } else {
        for (int k = 0; k <= N; ++k) x_[k] += t * dx_[k];
        for (int k = 0; k < N; ++k) u_[k] += t * du_[k];
      }
      haveZ = true;
      for (std::size_t j = 0; j < m; ++j) {
        g_[j] = rows_[j].s * value(qp, rows_[j], x_, u_) - rows_[j].b;
        on_[j] = regime(rows_[j], y_[j] + rho_[j] * g_[j]);
      }
      if (same) {
        converged = true;
        break;
      }
    }
    if (!converged) {
      sol.info.iterations = totalInner;
      return fail(sol, Status::MaxIterations, "augmented Lagrangian: subproblem did not converge");
    }
    // ---- multiplier update and the remaining KKT measures (feasibility, complementarity)
    double eMax = 0.0;
    for (std::size_t j = 0; j < m; ++j) {
      const double yn = multiplier(rows_[j], y_[j] + rho_[j] * g_[j], rho_[j]);
      // |y+ - y| / rho: for a hard row |max(g, -y / rho)| (feasibility and complementarity)
      const double ej = std::abs(yn - y_[j]) / rho_[j] / std::max(1.0, std::abs(rows_[j].b));
      if (ej > 0.25 * e_[j]) rho_[j] = std::min(10.0 * rho_[j], cap_[j]);
      e_[j] = ej;
      eMax = std::max(eMax, ej);
      y_[j] = yn;
      on_[j] = regime(rows_[j], yn + rho_[j] * g_[j]);
    }
    if (eMax <= eTol) {
      for (int k = 0; k <= N; ++k) {
        sol.x[k] = isol_.x[k];
        sol.lam_lbx[k].setZero();
        sol.lam_ubx[k].setZero();
        sol.lam_g[k].setZero();
        if (k == N) break;
        sol.u[k] = isol_.u[k];
        sol.lam[k] = isol_.lam[k];
        sol.lam_lbu[k] = isol_.lam_lbu[k];
        sol.lam_ubu[k] = isol_.lam_ubu[k];
      }
      for (std::size_t j = 0; j < m; ++j) {
        const Row& r = rows_[j];
        if (r.kind == kLower) sol.lam_lbx[r.k][r.i] = y_[j];
        if (r.kind == kUpper) sol.lam_ubx[r.k][r.i] = y_[j];
        if (r.kind == kRow) sol.lam_g[r.k][r.i] = y_[j];
      }
      sol.info.iterations = totalInner;
      sol.info.primalResidual = eMax;
      sol.info.objective = Ops::objective(qp, sol.x, sol.u);
      sol.info.message = "solved";
      if (const char* msg = detail::verifySolution(qp, sol, pattern_, tol))
        return fail(sol, Status::NumericalFailure, msg);
      return Status::Solved;
    }
    stalls = eMax > 0.5 * ePrevMax ? stalls + 1 : 0;
    ePrevMax = eMax;
    if (stalls >= 3 && certifiesInfeasible(qp)) {
      sol.info.iterations = totalInner;
      for (int k = 0; k <= N; ++k) sol.x[k] = x_[k];
      for (int k = 0; k < N; ++k) sol.u[k] = u_[k];
      return fail(sol, Status::Infeasible,
                  "state bounds / general rows cannot hold with the dynamics and input bounds");
    }
  }
  sol.info.iterations = totalInner;
  for (int k = 0; k <= N; ++k) sol.x[k] = x_[k];
  for (int k = 0; k < N; ++k) sol.u[k] = u_[k];
  return fail(sol, Status::MaxIterations, "augmented Lagrangian: maximum outer iterations");
}

}  // namespace ommpc::qp
