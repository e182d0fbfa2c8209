#pragma once
/// \file
/// Internal: Riccati recursion for the equality-constrained stage QP, with optional elimination
/// of input components fixed at given values (used by the active-set solver) and incremental
/// re-factorization (only stages at or below the highest stage whose fixed set changed).
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <vector>

namespace ommpc::qp::detail {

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
  };

  void setup(int N) {
    N_ = N;
    const auto n = static_cast<std::size_t>(N);
    P_.assign(n + 1, MatXX::Zero());
    Hxx_.assign(n, MatXX::Zero());
    Huu_.assign(n, MatUU::Zero());
    Hux_.assign(n, MatUX::Zero());
    K_.assign(n, MatUX::Zero());
    llt_.assign(n, Eigen::LLT<MatUU>());
    kff_.assign(n, VecU::Zero());
    hu_.assign(n, VecU::Zero());
    p_.assign(n + 1, VecX::Zero());
    x_.assign(n + 1, VecX::Zero());
    u_.assign(n, VecU::Zero());
    mask_.assign(n, 0u);
  }
  int N() const { return N_; }

  /// Matrix part for stages kTop..0 (stages above kTop must be valid from a previous call;
  /// kTop = N-1 does everything).  If hxxValid, the stored Hxx/Huu/Hux of stage kTop are reused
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
        P_[N_] = s.Q[N_];
      }
    }
    for (int k = kTop; k >= 0; --k) {
      const unsigned m = masks ? masks[k] : 0u;
      mask_[k] = m;
      MatUU& Huu = Huu_[k];
      MatUX& Hux = Hux_[k];
      if (!(hxxValid && k == kTop)) {
        const MatXX& P1 = P_[k + 1];
        const MatXX& A = s.A[k];
        const MatXU& B = s.B[k];
        MatXU PB;
        PB.noalias() = P1 * B;
        Huu.noalias() = B.transpose() * PB;
        if (s.diagR)
          Huu.diagonal() += s.R[k].diagonal();
        else
          Huu += s.R[k];
        Hux.noalias() = PB.transpose() * A;
        if (s.S) Hux += s.S[k];
        if (k > 0) {
          MatXX PA;
          PA.noalias() = P1 * A;
          MatXX& Hxx = Hxx_[k];
          Hxx.noalias() = A.transpose() * PA;
          if (s.diagQ)
            Hxx.diagonal() += s.Q[k].diagonal();
          else
            Hxx += s.Q[k];
        }
      }
      MatUX& K = K_[k];
      if (m == 0u) {
        llt_[k].compute(Huu);
        if (llt_[k].info() != Eigen::Success) return false;
        K = llt_[k].solve(Hux);
      } else {
        MatUU Hm = Huu;
        MatUX Hxm = Hux;
        for (int i = 0; i < NU; ++i) {
          if (m & (1u << i)) {
            Hm.row(i).setZero();
            Hm.col(i).setZero();
            Hm(i, i) = 1.0;
            Hxm.row(i).setZero();
          }
        }
        llt_[k].compute(Hm);
        if (llt_[k].info() != Eigen::Success) return false;
        K = llt_[k].solve(Hxm);
      }
      K = -K;
      if (k > 0) {
        MatXX& P = P_[k];
        P = Hxx_[k];
        P.noalias() += Hux.transpose() * K;
        // keep P symmetric
        P = 0.5 * (P + P.transpose()).eval();
      }
    }
    return true;
  }

  /// Vector part and forward simulation.  c may be null (no affine term).  fixedVal[k] holds
  /// the values of the fixed components (other entries ignored); may be null if no masks.
  void solve(const Stages& s, const VecX* q, const VecU* r, const VecX* c, const VecU* fixedVal,
             const VecX& x0) {
    const int N = N_;
    p_[N] = q[N];
    for (int k = N - 1; k >= 0; --k) {
      const MatXU& B = s.B[k];
      VecX pc = p_[k + 1];
      if (c) pc.noalias() += P_[k + 1] * c[k];
      VecU& hu = hu_[k];
      hu = r[k];
      hu.noalias() += B.transpose() * pc;
      const unsigned m = mask_[k];
      VecU hm = hu;
      if (m != 0u) {
        VecU b = VecU::Zero();
        for (int i = 0; i < NU; ++i)
          if (m & (1u << i)) b[i] = fixedVal[k][i];
        hm.noalias() += Huu_[k] * b;
        for (int i = 0; i < NU; ++i)
          if (m & (1u << i)) hm[i] = -b[i];
      }
      VecU& kf = kff_[k];
      kf = -llt_[k].solve(hm);
      if (k > 0) {
        VecX& p = p_[k];
        p = q[k];
        p.noalias() += s.A[k].transpose() * pc;
        p.noalias() += Hux_[k].transpose() * kf;
      }
    }
    x_[0] = x0;
    for (int k = 0; k < N; ++k) {
      u_[k] = kff_[k];
      u_[k].noalias() += K_[k] * x_[k];
      VecX& xn = x_[k + 1];
      xn.noalias() = s.A[k] * x_[k];
      xn.noalias() += s.B[k] * u_[k];
      if (c) xn += c[k];
    }
  }

  /// Multiplier of dynamics k (valid after solve()).
  VecX lambda(int k) const {
    VecX l = p_[k + 1];
    l.noalias() += P_[k + 1] * x_[k + 1];
    return l;
  }
  /// Gradient of the Lagrangian (without bound multipliers) w.r.t. u_k at the solve() point:
  /// R u + S x + r + B' lam_k.
  VecU inputGradient(int k) const {
    VecU g = hu_[k];
    g.noalias() += Huu_[k] * u_[k];
    g.noalias() += Hux_[k] * x_[k];
    return g;
  }

  const std::vector<VecX>& x() const { return x_; }
  const std::vector<VecU>& u() const { return u_; }

 private:
  int N_ = 0;
  std::vector<MatXX> P_, Hxx_;
  std::vector<MatUU> Huu_;
  std::vector<MatUX> Hux_, K_;
  std::vector<Eigen::LLT<MatUU>> llt_;
  std::vector<VecU> kff_, hu_;
  std::vector<VecX> p_;
  std::vector<VecX> x_;
  std::vector<VecU> u_;
  std::vector<unsigned> mask_;
};

}  // namespace ommpc::qp::detail
