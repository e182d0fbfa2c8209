#pragma once
/// \file
/// Structured optimal-control QP (OCP-QP) data, solution and status types.
///
/// Problem (stages k = 0..N-1, terminal stage N; x_0 is given, not a decision variable):
///
///   min  sum_{k<N} [ 1/2 x_k' Q_k x_k + x_k' S_k' u_k + 1/2 u_k' R_k u_k + q_k' x_k + r_k' u_k ]
///        + 1/2 x_N' Q_N x_N + q_N' x_N
///   s.t. x_{k+1} = A_k x_k + B_k u_k + c_k            (k < N)       multiplier lam[k]
///        lbu_k <= u_k <= ubu_k                        (k < N)       lam_lbu[k], lam_ubu[k]
///        lbx_k <= x_k <= ubx_k                        (k = 1..N)    lam_lbx[k], lam_ubx[k]
///        C_k x_k + D_k u_k <= d_k   (ng[k] rows)      (k = 0..N; D_N unused) lam_g[k]
///
/// SOFT CONSTRAINTS: a state-bound component (both of its sides) or a general row with a positive
/// weight zx/Zx (zg/Zg) is soft: its violation s = max(0, value - bound) >= 0 is allowed and costs
/// z s + 1/2 Z s^2 (L1 + L2, like acados' zl/Zl). With z above the multiplier the hard constraint
/// would have, the L1 term is exact: s = 0 whenever the hard problem is feasible. A soft row's
/// multiplier lies in [0, z + Z s] (= z + Z s where it is violated). The active set solves them;
/// the interior point does not (InvalidInput).
///
/// COST CONVENTION: the 1/2 factor applies to Q and R (not to S, q, r). A cost written as
/// x'Wx + u'Vu must be passed as Q = 2W, R = 2V.  S is NU x NX (the cross term is x'S'u = u'Sx).
/// Bounds may be +-infinity per component (use ommpc::qp::kInf).
///
/// Lagrangian sign convention of the returned multipliers (all inequality multipliers >= 0):
///   L = J + sum_k lam_k'(A_k x_k + B_k u_k + c_k - x_{k+1}) + lam_ubu'(u - ubu) + lam_lbu'(lbu -
///   u)
///         + lam_ubx'(x - ubx) + lam_lbx'(lbx - x) + lam_g'(C x + D u - d)
/// so that e.g. grad_u_k L = R u + S x + r + B' lam_k + lam_ubu - lam_lbu + D' lam_g = 0 and
/// lam_{k-1} = Q_k x_k + S_k' u_k + q_k + A_k' lam_k + lam_ubx - lam_lbx + C_k' lam_g (k >= 1).
#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "ommpc/errors.hpp"

namespace ommpc::qp {

inline constexpr double kInf = std::numeric_limits<double>::infinity();

enum class Status { Solved, MaxIterations, Infeasible, NumericalFailure, InvalidInput };
const char* toString(Status s) noexcept;

enum class SolverKind {
  InteriorPoint,  ///< Riccati-based Mehrotra primal-dual IPM; every constraint type.
  /// Riccati-based projected-Newton active set on the input boxes; state bounds and general rows
  /// by an augmented-Lagrangian outer loop whose subproblems it solves exactly (alm_solver.hpp).
  ActiveSet,
  Auto  ///< ActiveSet, and the interior point where it fails (never after it proved infeasibility)
};
const char* toString(SolverKind s) noexcept;

/// Structure hints.  Solvers read only what the flags allow, so a flag that is false/true
/// "wrongly" changes the problem (e.g. diagonalQ ignores off-diagonal entries of Q_k).
struct QpStructure {
  bool diagonalQ = false;             ///< Q_k (all k) diagonal: off-diagonals ignored.
  bool diagonalR = false;             ///< R_k diagonal: off-diagonals ignored.
  bool hasCrossTerm = true;           ///< false: S_k treated as zero.
  bool hasAffine = true;              ///< false: c_k treated as zero.
  bool hasStateBounds = true;         ///< false: lbx/ubx ignored.
  bool hasGeneralConstraints = true;  ///< false: C/D/d ignored.
  bool hasSoftConstraints = true;     ///< false: the soft weights zx/Zx/zg/Zg ignored (all hard).
};

template <int NX, int NU>
struct OcpQp {
  static_assert(NX > 0 && NU > 0, "state and input dimensions must be positive");
  static constexpr int nx = NX;
  static constexpr int nu = NU;
  using VecX = Eigen::Matrix<double, NX, 1>;
  using VecU = Eigen::Matrix<double, NU, 1>;
  using MatXX = Eigen::Matrix<double, NX, NX>;
  using MatXU = Eigen::Matrix<double, NX, NU>;
  using MatUX = Eigen::Matrix<double, NU, NX>;
  using MatUU = Eigen::Matrix<double, NU, NU>;
  using MatGX = Eigen::Matrix<double, Eigen::Dynamic, NX>;
  using MatGU = Eigen::Matrix<double, Eigen::Dynamic, NU>;
  using VecG = Eigen::VectorXd;

  OcpQp() = default;
  explicit OcpQp(int N, int ngMax = 0) { setup(N, ngMax); }

  /// Allocates all stage arrays (the only allocation) and resets the data to: zero matrices and
  /// vectors, infinite bounds, ng = 0, all structure flags at their generic defaults.
  /// Throws ConfigError for N < 0 or ngMax < 0.
  void setup(int N, int ngMax = 0) {
    if (N < 0 || ngMax < 0) {
      throw ConfigError("OcpQp::setup: N and ngMax must be >= 0, got N = " + std::to_string(N) +
                        ", ngMax = " + std::to_string(ngMax));
    }
    N_ = N;
    ngMax_ = ngMax;
    const auto n = static_cast<std::size_t>(N_);
    x0.setZero();
    A.assign(n, MatXX::Zero());
    B.assign(n, MatXU::Zero());
    c.assign(n, VecX::Zero());
    Q.assign(n + 1, MatXX::Zero());
    q.assign(n + 1, VecX::Zero());
    S.assign(n, MatUX::Zero());
    R.assign(n, MatUU::Zero());
    r.assign(n, VecU::Zero());
    lbu.assign(n, VecU::Constant(-kInf));
    ubu.assign(n, VecU::Constant(kInf));
    lbx.assign(n + 1, VecX::Constant(-kInf));
    ubx.assign(n + 1, VecX::Constant(kInf));
    ng.assign(n + 1, 0);
    C.assign(n + 1, MatGX::Zero(ngMax_, NX));
    D.assign(n + 1, MatGU::Zero(ngMax_, NU));
    d.assign(n + 1, VecG::Zero(ngMax_));
    zx.assign(n + 1, VecX::Zero());
    Zx.assign(n + 1, VecX::Zero());
    zg.assign(n + 1, VecG::Zero(ngMax_));
    Zg.assign(n + 1, VecG::Zero(ngMax_));
    structure = QpStructure{};
  }

  int N() const noexcept { return N_; }
  int ngMax() const noexcept { return ngMax_; }

  /// Sets the structure flags from the data (exact zero tests); O(N) and allocation free.
  void detectStructure() noexcept {
    QpStructure s;
    s.diagonalQ = s.diagonalR = true;
    s.hasCrossTerm = s.hasAffine = s.hasStateBounds = s.hasGeneralConstraints = false;
    s.hasSoftConstraints = false;
    for (int k = 0; k <= N_; ++k) {
      if ((zx[k].array() != 0.0).any() || (Zx[k].array() != 0.0).any() ||
          (zg[k].head(ng[k]).array() != 0.0).any() || (Zg[k].head(ng[k]).array() != 0.0).any())
        s.hasSoftConstraints = true;
      const MatXX& Qk = Q[k];
      if (!(Qk - MatXX(Qk.diagonal().asDiagonal())).isZero(0.0)) s.diagonalQ = false;
      if (k >= 1 && ((lbx[k].array() > -kInf).any() || (ubx[k].array() < kInf).any()))
        s.hasStateBounds = true;
      if (ng[k] > 0) s.hasGeneralConstraints = true;
      if (k == N_) break;
      if (!(R[k] - MatUU(R[k].diagonal().asDiagonal())).isZero(0.0)) s.diagonalR = false;
      if (!S[k].isZero(0.0)) s.hasCrossTerm = true;
      if (!c[k].isZero(0.0)) s.hasAffine = true;
    }
    structure = s;
  }

  VecX x0 = VecX::Zero();
  std::vector<MatXX> A;   ///< k = 0..N-1
  std::vector<MatXU> B;   ///< k = 0..N-1
  std::vector<VecX> c;    ///< k = 0..N-1
  std::vector<MatXX> Q;   ///< k = 0..N (Q_0 only enters the objective value: x_0 is fixed)
  std::vector<VecX> q;    ///< k = 0..N
  std::vector<MatUX> S;   ///< k = 0..N-1
  std::vector<MatUU> R;   ///< k = 0..N-1
  std::vector<VecU> r;    ///< k = 0..N-1
  std::vector<VecU> lbu;  ///< k = 0..N-1
  std::vector<VecU> ubu;  ///< k = 0..N-1
  std::vector<VecX> lbx;  ///< k = 0..N (index 0 ignored)
  std::vector<VecX> ubx;  ///< k = 0..N (index 0 ignored)
  std::vector<int> ng;    ///< rows used of C/D/d at stage k, 0 <= ng[k] <= ngMax
  std::vector<MatGX> C;   ///< k = 0..N, ngMax rows allocated
  std::vector<MatGU> D;   ///< k = 0..N (D_N ignored), ngMax rows allocated
  std::vector<VecG> d;    ///< k = 0..N, ngMax rows allocated
  std::vector<VecX> zx;   ///< k = 0..N: L1 weight of state-bound component i (0: hard)
  std::vector<VecX> Zx;   ///< k = 0..N: L2 weight of state-bound component i (0: hard)
  std::vector<VecG> zg;   ///< k = 0..N: L1 weight of general row i (0: hard)
  std::vector<VecG> Zg;   ///< k = 0..N: L2 weight of general row i (0: hard)
  QpStructure structure;

 private:
  int N_ = 0;
  int ngMax_ = 0;
};

/// Solve statistics.  Residuals are the scaled infinity-norm KKT measures described in
/// docs/qp.md (each divided by max(1, magnitude of the terms that make it up)).
struct SolveInfo {
  Status status = Status::InvalidInput;
  const char* message = "not solved";  ///< static string, never owned
  int stage = -1;  ///< InvalidInput: the stage k of the offending data (-1: none, or not a stage's)
  SolverKind solver = SolverKind::Auto;  ///< solver that actually ran
  int iterations = 0;
  double primalResidual = 0.0;
  double dualResidual = 0.0;
  double complementarity = 0.0;
  double objective = 0.0;
  std::int64_t solveTimeNs = 0;
};

template <int NX, int NU>
struct Solution {
  using VecX = Eigen::Matrix<double, NX, 1>;
  using VecU = Eigen::Matrix<double, NU, 1>;

  Solution() = default;
  explicit Solution(int N, int ngMax = 0) { setup(N, ngMax); }
  void setup(int N, int ngMax = 0) {
    if (N < 0 || ngMax < 0) {
      throw ConfigError("Solution::setup: N and ngMax must be >= 0, got N = " + std::to_string(N) +
                        ", ngMax = " + std::to_string(ngMax));
    }
    N_ = N;
    const auto n = static_cast<std::size_t>(N_);
    x.assign(n + 1, VecX::Zero());
    u.assign(n, VecU::Zero());
    lam.assign(n, VecX::Zero());
    lam_lbu.assign(n, VecU::Zero());
    lam_ubu.assign(n, VecU::Zero());
    lam_lbx.assign(n + 1, VecX::Zero());
    lam_ubx.assign(n + 1, VecX::Zero());
    lam_g.assign(n + 1, Eigen::VectorXd::Zero(ngMax));
    info = SolveInfo{};
  }
  int N() const noexcept { return N_; }

  std::vector<VecX> x;                 ///< k = 0..N (x[0] = x0)
  std::vector<VecU> u;                 ///< k = 0..N-1
  std::vector<VecX> lam;               ///< k = 0..N-1, dynamics x_{k+1} = A_k x_k + B_k u_k + c_k
  std::vector<VecU> lam_lbu;           ///< >= 0
  std::vector<VecU> lam_ubu;           ///< >= 0
  std::vector<VecX> lam_lbx;           ///< >= 0, k = 0..N (index 0 always zero)
  std::vector<VecX> lam_ubx;           ///< >= 0
  std::vector<Eigen::VectorXd> lam_g;  ///< >= 0, first ng[k] rows meaningful
  SolveInfo info;

 private:
  int N_ = 0;
};

struct SolverSettings {
  SolverKind kind = SolverKind::Auto;
  int maxIterations = 100;  ///< IPM iterations / active-set Newton iterations, >= 1
  double tolerance = 1e-9;  ///< on every scaled KKT measure, in (0, 1)
  /// Finite data, lb <= ub, 0 <= ng_k <= ngMax. The horizon and stage-array sizes are checked on
  /// every solve whatever this says (a mismatch throws ConfigError).
  bool validateInput = true;
  /// Fill SolveInfo::solveTimeNs (two clock reads per solve, ~30 ns each on a VM). A caller that
  /// times the solve itself (the MPC controller) turns it off; solveTimeNs is then 0.
  bool measureTime = true;

  /// nullptr when the settings are usable, else a static message naming the field.
  const char* error() const noexcept {
    if (std::isnan(tolerance)) return "SolverSettings::tolerance is NaN";
    if (!(tolerance > 0.0 && tolerance < 1.0))
      return "SolverSettings::tolerance must be in (0, 1): a scaled KKT tolerance";
    if (maxIterations < 1) return "SolverSettings::maxIterations must be >= 1";
    if (kind != SolverKind::InteriorPoint && kind != SolverKind::ActiveSet &&
        kind != SolverKind::Auto)
      return "SolverSettings::kind is not a SolverKind";
    return nullptr;
  }
  /// Throws ConfigError naming the field and its value unless error() is nullptr.
  void validate() const {
    if (const char* msg = error()) {
      char values[96];
      std::snprintf(values, sizeof values, " (tolerance = %g, maxIterations = %d)", tolerance,
                    maxIterations);
      throw ConfigError(std::string(msg) + values);
    }
  }
};

}  // namespace ommpc::qp
