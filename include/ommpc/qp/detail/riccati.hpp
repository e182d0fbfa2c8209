#pragma once
/// \file
/// Internal: Riccati recursion for the equality-constrained stage QP, with optional elimination
/// of input components fixed at given values (used by the active-set solver) and incremental
/// re-factorization (only stages at or below the highest stage whose fixed set changed).
#include <Eigen/Core>
#include <cmath>
#include <vector>

namespace ommpc::qp::detail {

/// Union of the nonzero patterns of the A_k and B_k of a QP, as row lists per column, so that
/// products with them skip structural zeros (the identity and zero blocks of a manifold error
/// system: the quadrotor's F_x has 24 nonzeros of 81, F_u 12 of 36). Detected from the data on
/// every solve (exact zero tests on Σ_k |A_k|), so it is always correct; a pattern denser than
/// `kMaxFill` leaves the dense products in use.
template <int NX, int NU>
struct StagePattern {
  static constexpr double kMaxFill = 0.6;
  bool sparse = false;
  bool finite = false;    ///< every entry of every A_k, B_k finite (Σ|.| finite: no NaN, no ±inf)
  int nA[NX] = {};        ///< nonzero rows in column j of A
  int rowA[NX][NX] = {};  ///< their indices
  int nB[NU] = {};
  int rowB[NU][NX] = {};

  template <class MatA, class MatB>
  void detect(const MatA* A, const MatB* B, int N) {
    // Column by column, so that each column's running sum stays in registers.
    Eigen::Matrix<double, NX, NX> sa;
    Eigen::Matrix<double, NX, NU> sb;
    for (int j = 0; j < NX; ++j) {
      Eigen::Matrix<double, NX, 1> s = Eigen::Matrix<double, NX, 1>::Zero();
      for (int k = 0; k < N; ++k) s += A[k].col(j).cwiseAbs();
      sa.col(j) = s;
    }
    for (int j = 0; j < NU; ++j) {
      Eigen::Matrix<double, NX, 1> s = Eigen::Matrix<double, NX, 1>::Zero();
      for (int k = 0; k < N; ++k) s += B[k].col(j).cwiseAbs();
      sb.col(j) = s;
    }
    // Branch-free compaction (117 data-dependent branches otherwise).
    int nnz = 0;
    for (int j = 0; j < NX; ++j) {
      int n = 0;
      for (int i = 0; i < NX; ++i) {
        rowA[j][n] = i;
        n += sa(i, j) != 0.0;  // NaN counts as nonzero
      }
      nA[j] = n;
      nnz += n;
    }
    for (int j = 0; j < NU; ++j) {
      int n = 0;
      for (int i = 0; i < NX; ++i) {
        rowB[j][n] = i;
        n += sb(i, j) != 0.0;
      }
      nB[j] = n;
      nnz += n;
    }
    sparse = nnz <= kMaxFill * NX * (NX + NU);
    // (a sum that overflows to inf only sends the caller to its entry-wise checks)
    finite = (sa.array() * 0.0).sum() + (sb.array() * 0.0).sum() == 0.0;
  }

  /// Out = S A and Out = S B over the nonzeros of A, B (sparse patterns only): column j of Out
  /// is the combination of the columns of S picked by column j's nonzeros, summed in registers.
  template <class MatA, class MatS, class MatO>
  void rightMulA(const MatS& S, const MatA& A, MatO& Out) const {
    rightMul<NX>(S, A, nA, rowA, Out);
  }
  template <class MatB, class MatS, class MatO>
  void rightMulB(const MatS& S, const MatB& B, MatO& Out) const {
    rightMul<NU>(S, B, nB, rowB, Out);
  }

  /// y += A x, y += A' x, y += B u, y += B' x (over the nonzeros when sparse).
  template <class MatA, class V, class W>
  void addA(const MatA& A, const V& x, W& y) const {
    add<NX>(A, nA, rowA, x, y);
  }
  template <class MatA, class V, class W>
  void addAt(const MatA& A, const V& x, W& y) const {
    addT<NX>(A, nA, rowA, x, y);
  }
  template <class MatB, class V, class W>
  void addB(const MatB& B, const V& u, W& y) const {
    add<NU>(B, nB, rowB, u, y);
  }
  template <class MatB, class V, class W>
  void addBt(const MatB& B, const V& x, W& y) const {
    addT<NU>(B, nB, rowB, x, y);
  }

 private:
  // y += M x and y += M' x for M = A (Cols = NX) or B (Cols = NU), with M's column lists.
  template <int Cols, class MatM, class V, class W>
  void add(const MatM& M, const int* n, const int (*rows)[NX], const V& x, W& y) const {
    if (!sparse) {
      y.noalias() += M.lazyProduct(x);
      return;
    }
    for (int j = 0; j < Cols; ++j)
      for (int t = 0; t < n[j]; ++t) y[rows[j][t]] += M(rows[j][t], j) * x[j];
  }
  template <int Cols, class MatM, class V, class W>
  void addT(const MatM& M, const int* n, const int (*rows)[NX], const V& x, W& y) const {
    if (!sparse) {
      y.noalias() += M.transpose().lazyProduct(x);
      return;
    }
    for (int j = 0; j < Cols; ++j) {
      double v = 0.0;
      for (int t = 0; t < n[j]; ++t) v += M(rows[j][t], j) * x[rows[j][t]];
      y[j] += v;
    }
  }
  template <int Cols, class MatS, class MatM, class MatO>
  static void rightMul(const MatS& S, const MatM& M, const int* n, const int (*rows)[NX],
                       MatO& Out) {
    using Col = Eigen::Matrix<double, MatS::RowsAtCompileTime, 1>;
    for (int j = 0; j < Cols; ++j) {
      Col h = Col::Zero();
      for (int t = 0; t < n[j]; ++t) h.noalias() += M(rows[j][t], j) * S.col(rows[j][t]);
      Out.col(j) = h;
    }
  }
};

template <int NX, int NU>
class Riccati {
 public:
  using VecX = Eigen::Matrix<double, NX, 1>;
  using VecU = Eigen::Matrix<double, NU, 1>;
  using MatXX = Eigen::Matrix<double, NX, NX>;
  using MatXU = Eigen::Matrix<double, NX, NU>;
  using MatUX = Eigen::Matrix<double, NU, NX>;
  using MatUU = Eigen::Matrix<double, NU, NU>;

  /// Stage Hessians and dynamics.  S may be null (no cross term).
  struct Stages {
    const MatXX* A = nullptr;
    const MatXU* B = nullptr;
    const MatXX* Q = nullptr;  ///< N+1 entries
    const MatUX* S = nullptr;
    const MatUU* R = nullptr;
    bool diagQ = false;
    bool diagR = false;
    const StagePattern<NX, NU>* pattern = nullptr;  ///< nonzeros of A, B (null: dense)
  };

  void setup(int N) {
    N_ = N;
    const auto n = static_cast<std::size_t>(N);
    P_.assign(n + 1, MatXX::Zero());
    Hxx_.assign(n, MatXX::Zero());
    Huu_.assign(n, MatUU::Zero());
    Hxu_.assign(n, MatXU::Zero());
    Kt_.assign(n, MatXU::Zero());
    L_.assign(n, MatUU::Identity());
    dinv_.assign(n, VecU::Ones());
    kff_.assign(n, VecU::Zero());
    hu_.assign(n, VecU::Zero());
    p_.assign(n + 1, VecX::Zero());
    x_.assign(n + 1, VecX::Zero());
    u_.assign(n, VecU::Zero());
    mask_.assign(n, 0u);
  }
  int N() const { return N_; }

  /// Matrix part for stages kTop..0 (stages above kTop must be valid from a previous call;
  /// kTop = N-1 does everything).  If hxxValid, the stored Hxx/Huu/Hxu of stage kTop are reused
  /// (only its fixed set changed).  masks[k] bit i set = u_k[i] fixed.  Returns false when a
  /// reduced Hessian is not positive definite.
  bool factor(const Stages& s, const unsigned* masks, int kTop, bool hxxValid = false) {
    if (kTop >= N_ - 1) {
      kTop = N_ - 1;
      hxxValid = false;
      if (s.diagQ) {
        P_[N_].setZero();
        P_[N_].diagonal() = s.Q[N_].diagonal();
      } else {
        P_[N_] = 0.5 * (s.Q[N_] + s.Q[N_].transpose());  // the products rely on P symmetric
      }
    }
    for (int k = kTop; k >= 0; --k) {
      const unsigned m = masks ? masks[k] : 0u;
      mask_[k] = m;
      MatUU& Huu = Huu_[k];
      MatXU& Hxu = Hxu_[k];
      if (!(hxxValid && k == kTop)) formStage(s, k);
      MatXU& Kt = Kt_[k];
      MatUU& L = L_[k];
      VecU& dinv = dinv_[k];
      // Column j of Vt (= V') holds row j of V = L^{-1} Hxm; the transposed storage makes every
      // substitution below a 9-long column axpy instead of a strided row update.
      MatXU Vt = Hxu;
      L = Huu;
      if (m != 0u) {
        for (int i = 0; i < NU; ++i) {
          if (m & (1u << i)) {
            L.row(i).setZero();
            L.col(i).setZero();
            L(i, i) = 1.0;
            Vt.col(i).setZero();
          }
        }
      }
      // Hm = L D L' (L unit lower; no square roots on the critical path of the recursion).
      if (!ldlt(L, dinv)) return false;
      // V = L^{-1} Hxm (forward substitution), Y = D^{-1} V
      for (int i = 0; i < NU; ++i)
        for (int j = 0; j < i; ++j) Vt.col(i) -= L(i, j) * Vt.col(j);
      MatXU Yt;
      for (int i = 0; i < NU; ++i) Yt.col(i) = dinv[i] * Vt.col(i);
      // K = -L^{-T} Y (backward substitution), stored transposed
      Kt = Yt;
      for (int i = NU - 1; i >= 0; --i)
        for (int j = i + 1; j < NU; ++j) Kt.col(i) -= L(j, i) * Kt.col(j);
      Kt = -Kt;
      if (k > 0) {
        // P = Hxx - Hxm' Hm^{-1} Hxm = Hxx - V'Y, its lower triangle mirrored (exactly
        // symmetric)
        MatXX& P = P_[k];
        const MatUX V = Vt.transpose(), Y = Yt.transpose();
        const MatXX& Hxx = Hxx_[k];
        for (int j = 0; j < NX; ++j) {
          for (int i = j; i < NX; ++i) {
            const double v = Hxx(i, j) - V.col(i).dot(Y.col(j));
            P(i, j) = v;
            P(j, i) = v;
          }
        }
      }
    }
    return true;
  }

  /// Stage k's Hessian blocks from P_{k+1}: Huu = B'PB + R, Hxu = A'PB (+ S'), and for k > 0
  /// Hxx = A'PA + Q. With a sparse pattern every product runs over the nonzeros of A and B as
  /// column axpys: G = PA, then with Gt = G' (= A'P, P symmetric) Hxx = Gt A and Hxu = Gt B.
  void formStage(const Stages& s, int k) {
    MatUU& Huu = Huu_[k];
    MatXU& Hxu = Hxu_[k];
    const MatXX& P1 = P_[k + 1];
    const MatXX& A = s.A[k];
    const MatXU& B = s.B[k];
    const StagePattern<NX, NU>* sp = s.pattern && s.pattern->sparse ? s.pattern : nullptr;
    MatXU PB;
    if (sp) {
      sp->rightMulB(P1, B, PB);
      // Huu = B'PB from PBt = (PB)' = B'P, its lower triangle mirrored (exactly symmetric)
      const MatUX PBt = PB.transpose();
      sp->rightMulB(PBt, B, Huu);
      for (int j = 0; j < NU; ++j)
        for (int i = j + 1; i < NU; ++i) Huu(j, i) = Huu(i, j);
      if (k > 0) {
        MatXX G;
        sp->rightMulA(P1, A, G);
        const MatXX Gt = G.transpose();  // = A'P
        sp->rightMulA(Gt, A, Hxx_[k]);
        sp->rightMulB(Gt, B, Hxu);
      } else {  // stage 0 needs no Hxx: Hxu' = PBt A
        MatUX Hux;
        sp->rightMulA(PBt, A, Hux);
        Hxu = Hux.transpose();
      }
    } else {
      PB.noalias() = P1.lazyProduct(B);
      Huu.noalias() = B.transpose().lazyProduct(PB);
      Hxu.noalias() = A.transpose().lazyProduct(PB);
      if (k > 0) {
        const MatXX G = P1.lazyProduct(A);
        MatXX& Hxx = Hxx_[k];
        for (int j = 0; j < NX; ++j)  // lower triangle only (all that is used)
          for (int i = j; i < NX; ++i) Hxx(i, j) = A.col(i).dot(G.col(j));
      }
    }
    if (s.diagR)
      Huu.diagonal() += s.R[k].diagonal();
    else
      Huu += s.R[k];
    if (s.S) Hxu += s.S[k].transpose();
    if (k > 0) {
      MatXX& Hxx = Hxx_[k];
      if (s.diagQ) {
        Hxx.diagonal() += s.Q[k].diagonal();
      } else {
        const MatXX& Q = s.Q[k];
        for (int j = 0; j < NX; ++j)
          for (int i = j; i < NX; ++i) Hxx(i, j) += 0.5 * (Q(i, j) + Q(j, i));
      }
    }
  }

  /// Vector part and forward simulation.  c may be null (no affine term).  fixedVal[k] holds
  /// the values of the fixed components (other entries ignored); may be null if no masks.
  void solve(const Stages& s, const VecX* q, const VecU* r, const VecX* c, const VecU* fixedVal,
             const VecX& x0) {
    const int N = N_;
    const StagePattern<NX, NU>* sp = s.pattern && s.pattern->sparse ? s.pattern : nullptr;
    p_[N] = q[N];
    for (int k = N - 1; k >= 0; --k) {
      const MatXU& B = s.B[k];
      VecX pc = p_[k + 1];
      if (c) pc.noalias() += (P_[k + 1]).lazyProduct(c[k]);
      VecU& hu = hu_[k];
      hu = r[k];
      if (sp)
        sp->addBt(B, pc, hu);
      else
        hu.noalias() += (B.transpose()).lazyProduct(pc);
      const unsigned m = mask_[k];
      VecU hm = hu;
      if (m != 0u) {
        VecU b = VecU::Zero();
        for (int i = 0; i < NU; ++i)
          if (m & (1u << i)) b[i] = fixedVal[k][i];
        hm.noalias() += (Huu_[k]).lazyProduct(b);
        for (int i = 0; i < NU; ++i)
          if (m & (1u << i)) hm[i] = -b[i];
      }
      if (k > 0) {
        // p = q + A'pc + Hxu kf with Hxu kf = K'hm_free + Hxu b (K = -Hm^{-1} Hxu' vanishes on
        // the fixed components): the substitutions for kf stay off the recursion's critical path.
        VecX& p = p_[k];
        p = q[k];
        if (sp)
          sp->addAt(s.A[k], pc, p);
        else
          p.noalias() += (s.A[k].transpose()).lazyProduct(pc);
        if (m == 0u) {
          p.noalias() += (Kt_[k]).lazyProduct(hu);
        } else {
          VecU hf = hm, b = VecU::Zero();
          for (int i = 0; i < NU; ++i) {
            if (m & (1u << i)) {
              hf[i] = 0.0;
              b[i] = fixedVal[k][i];
            }
          }
          p.noalias() += (Kt_[k]).lazyProduct(hf);
          p.noalias() += (Hxu_[k]).lazyProduct(b);
        }
      }
      VecU& kf = kff_[k];
      cholSolve(L_[k], dinv_[k], hm);
      kf = -hm;
    }
    x_[0] = x0;
    for (int k = 0; k < N; ++k) {
      u_[k] = kff_[k];
      u_[k].noalias() += (Kt_[k].transpose()).lazyProduct(x_[k]);
      VecX& xn = x_[k + 1];
      if (sp) {
        xn.setZero();
        sp->addA(s.A[k], x_[k], xn);
        sp->addB(s.B[k], u_[k], xn);
      } else {
        xn.noalias() = (s.A[k]).lazyProduct(x_[k]);
        xn.noalias() += (s.B[k]).lazyProduct(u_[k]);
      }
      if (c) xn += c[k];
    }
  }

  /// Multiplier of dynamics k (valid after solve()).
  VecX lambda(int k) const {
    VecX l = p_[k + 1];
    l.noalias() += (P_[k + 1]).lazyProduct(x_[k + 1]);
    return l;
  }
  /// Gradient of the Lagrangian (without bound multipliers) w.r.t. u_k at the solve() point:
  /// R u + S x + r + B' lam_k.
  VecU inputGradient(int k) const {
    VecU g = hu_[k];
    g.noalias() += (Huu_[k]).lazyProduct(u_[k]);
    g.noalias() += (Hxu_[k].transpose()).lazyProduct(x_[k]);
    return g;
  }

  const std::vector<VecX>& x() const { return x_; }
  const std::vector<VecU>& u() const { return u_; }

 private:
  // In-place LDL' factorization of the fixed-size H (lower triangle used): the strictly lower
  // part of H becomes L (unit diagonal implied), dinv = 1/diag(D). False unless D > 0.
  static bool ldlt(MatUU& H, VecU& dinv) {
    double ld[NU][NU];  // ld[j][p] = L(j, p) D_p
    for (int j = 0; j < NU; ++j) {
      double d = H(j, j);
      for (int p = 0; p < j; ++p) d -= H(j, p) * ld[j][p];
      if (!(d > 0.0)) return false;
      const double inv = 1.0 / d;
      dinv[j] = inv;
      H(j, j) = 1.0;
      for (int i = j + 1; i < NU; ++i) {
        double v = H(i, j);
        for (int p = 0; p < j; ++p) v -= ld[i][p] * H(j, p);
        ld[i][j] = v;  // L(i, j) D_j
        H(i, j) = v * inv;
      }
    }
    return true;
  }
  // b <- (L D L')^{-1} b
  static void cholSolve(const MatUU& L, const VecU& dinv, VecU& b) {
    for (int i = 0; i < NU; ++i) {
      double v = b[i];
      for (int j = 0; j < i; ++j) v -= L(i, j) * b[j];
      b[i] = v;
    }
    for (int i = 0; i < NU; ++i) b[i] *= dinv[i];
    for (int i = NU - 1; i >= 0; --i) {
      double v = b[i];
      for (int j = i + 1; j < NU; ++j) v -= L(j, i) * b[j];
      b[i] = v;
    }
  }

  int N_ = 0;
  std::vector<MatXX> P_, Hxx_;
  std::vector<MatUU> Huu_;
  std::vector<MatXU> Hxu_;  ///< A'PB + S' (the transposed cross Hessian)
  std::vector<MatXU> Kt_;   ///< feedback gains K, transposed
  std::vector<MatUU> L_;    ///< LDL' factors (unit lower L) of the reduced Huu
  std::vector<VecU> dinv_;  ///< 1 / diag(D)
  std::vector<VecU> kff_, hu_;
  std::vector<VecX> p_;
  std::vector<VecX> x_;
  std::vector<VecU> u_;
  std::vector<unsigned> mask_;
};

}  // namespace ommpc::qp::detail
