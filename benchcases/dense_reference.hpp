#pragma once
/// \file
/// An independent dense reference for OCP-QP answers (benchmark and test code, not the library).
///
/// The QP is condensed onto the inputs (x_k = M_k u + v_k, u = (u_0, ..., u_{N-1})), giving
///   min 1/2 u'Hu + g'u  s.t.  G u <= h   (input boxes, state bounds, general rows),
/// and solved from a guessed active set W by dense equality-constrained solves with a
/// complete orthogonal decomposition: rows violated at the solution are added, rows with negative
/// multipliers dropped, until the point is feasible with nonnegative multipliers (then it is the
/// unique optimum of the strictly convex QP) or the iteration limit is reached (unverified).
/// Soft state bounds and rows (weights zx/Zx/zg/Zg) become explicit slack variables s >= 0 with
/// cost z s + 1/2 Z s^2 and rows a'u - s <= b.
/// Nothing here shares code with the solvers of ommpc::qp: it reads the QP's stage data only.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <vector>

#include "ommpc/qp/ocp_qp.hpp"

namespace ommpc::bench {

struct DenseReference {
  bool verified = false;  ///< the returned u is a KKT point: feasible, multipliers >= 0
  int iterations = 0;
  Eigen::VectorXd u;  ///< stacked optimal inputs
};

template <int NX, int NU>
class DenseReferenceSolver {
 public:
  using Qp = qp::OcpQp<NX, NU>;

  explicit DenseReferenceSolver(const Qp& qp) { condense(qp); }

  int rows() const { return static_cast<int>(G_.rows()); }
  const Eigen::MatrixXd& G() const { return G_; }
  const Eigen::VectorXd& h() const { return h_; }

  /// Solves from the active set of `uGuess` (rows within `actTol` of their bound, scaled).
  DenseReference solve(const Eigen::VectorXd& uGuess, double actTol = 1e-7, int maxIt = 60) const {
    const int m = rows(), n = static_cast<int>(H_.rows());
    std::vector<char> W(static_cast<std::size_t>(m), 0);
    Eigen::VectorXd zGuess = Eigen::VectorXd::Zero(n);
    zGuess.head(nu_) = uGuess;
    for (std::size_t i = 0; i < softRow_.size(); ++i)  // slack = the guess's violation
      zGuess[nu_ + static_cast<int>(i)] =
          std::max(0.0, G_.row(softRow_[i]).head(nu_).dot(uGuess) - h_[softRow_[i]]);
    const Eigen::VectorXd s0 = h_ - G_ * zGuess;
    for (int i = 0; i < m; ++i) W[i] = s0[i] <= actTol * scale(i) ? 1 : 0;
    DenseReference out;
    for (int it = 1; it <= maxIt; ++it) {
      out.iterations = it;
      std::vector<int> idx;
      for (int i = 0; i < m; ++i)
        if (W[i]) idx.push_back(i);
      const int a = static_cast<int>(idx.size());
      Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n + a, n + a);
      Eigen::VectorXd rhs(n + a);
      K.topLeftCorner(n, n) = H_;
      rhs.head(n) = -g_;
      for (int j = 0; j < a; ++j) {
        K.block(n + j, 0, 1, n) = G_.row(idx[j]);
        K.block(0, n + j, n, 1) = G_.row(idx[j]).transpose();
        rhs[n + j] = h_[idx[j]];
      }
      const Eigen::VectorXd sol = K.completeOrthogonalDecomposition().solve(rhs);
      const Eigen::VectorXd u = sol.head(n);
      const Eigen::VectorXd mu = sol.tail(a);
      const Eigen::VectorXd slack = h_ - G_ * u;
      const double mmax = std::max(1.0, a ? mu.cwiseAbs().maxCoeff() : 0.0);
      int worstAdd = -1, worstDrop = -1;
      double vAdd = 0.0, vDrop = 0.0;
      for (int i = 0; i < m; ++i) {
        const double v = -slack[i] / scale(i);
        if (!W[i] && v > 1e-9 && v > vAdd) vAdd = v, worstAdd = i;
      }
      for (int j = 0; j < a; ++j) {
        const double v = -mu[j] / mmax;
        if (v > 1e-9 && v > vDrop) vDrop = v, worstDrop = idx[j];
      }
      out.u = u.head(nu_);
      if (worstAdd < 0 && worstDrop < 0) {
        out.verified = true;
        return out;
      }
      // Add every violated row at once (fast when the guess is close), drop the worst negative.
      if (worstAdd >= 0) {
        for (int i = 0; i < m; ++i)
          if (!W[i] && -slack[i] / scale(i) > 1e-9) W[i] = 1;
      } else {
        W[worstDrop] = 0;
      }
    }
    return out;
  }

  /// u_0 of a stacked input vector.
  static Eigen::Matrix<double, NU, 1> firstInput(const Eigen::VectorXd& u) { return u.head<NU>(); }

  template <class Sol>
  static Eigen::VectorXd stack(const Sol& s, int N) {
    Eigen::VectorXd u(N * NU);
    for (int k = 0; k < N; ++k) u.segment<NU>(k * NU) = s.u[k];
    return u;
  }

 private:
  double scale(int i) const { return std::max(1.0, std::abs(h_[i])); }

  void condense(const Qp& qp) {
    const int N = qp.N(), n = N * NU;
    const auto& f = qp.structure;
    auto Qm = [&](int k) -> Eigen::Matrix<double, NX, NX> {
      if (f.diagonalQ) return qp.Q[k].diagonal().asDiagonal();
      return qp.Q[k];
    };
    auto Rm = [&](int k) -> Eigen::Matrix<double, NU, NU> {
      if (f.diagonalR) return qp.R[k].diagonal().asDiagonal();
      return qp.R[k];
    };
    H_.setZero(n, n);
    g_.setZero(n);
    Eigen::MatrixXd M = Eigen::MatrixXd::Zero(NX, n);  // x_k = M u + v
    Eigen::Matrix<double, NX, 1> v = qp.x0;
    std::vector<Eigen::VectorXd> rows;
    std::vector<double> rhs, w1, w2;
    const bool softOn = f.hasSoftConstraints;
    auto add = [&](const Eigen::VectorXd& r, double b, double z = 0.0, double Z = 0.0) {
      rows.push_back(r);
      rhs.push_back(b);
      w1.push_back(softOn ? z : 0.0);
      w2.push_back(softOn ? Z : 0.0);
    };
    for (int k = 0; k <= N; ++k) {
      if (k >= 1) {
        const Eigen::Matrix<double, NX, NX> Q = Qm(k);
        H_ += M.transpose() * Q * M;
        g_ += M.transpose() * (Q * v + qp.q[k]);
        if (f.hasStateBounds) {
          for (int i = 0; i < NX; ++i) {
            const double z = qp.zx[k][i], Z = qp.Zx[k][i];
            if (std::isfinite(qp.lbx[k][i])) add(-M.row(i).transpose(), v[i] - qp.lbx[k][i], z, Z);
            if (std::isfinite(qp.ubx[k][i])) add(M.row(i).transpose(), qp.ubx[k][i] - v[i], z, Z);
          }
        }
      }
      const int ng = f.hasGeneralConstraints ? qp.ng[k] : 0;
      for (int i = 0; i < ng; ++i) {
        Eigen::VectorXd r = (k >= 1) ? Eigen::VectorXd(M.transpose() * qp.C[k].row(i).transpose())
                                     : Eigen::VectorXd::Zero(n);
        if (k < N) r.segment<NU>(k * NU) += qp.D[k].row(i).transpose();
        add(r, qp.d[k][i] - qp.C[k].row(i).dot(v), qp.zg[k][i], qp.Zg[k][i]);
      }
      if (k == N) break;
      H_.block<NU, NU>(k * NU, k * NU) += Rm(k);
      g_.segment<NU>(k * NU) += qp.r[k];
      if (f.hasCrossTerm) {
        const Eigen::MatrixXd SM = qp.S[k] * M;  // NU x n
        H_.middleRows(k * NU, NU) += SM;
        H_.middleCols(k * NU, NU) += SM.transpose();
        g_.segment<NU>(k * NU) += qp.S[k] * v;
      }
      for (int i = 0; i < NU; ++i) {
        Eigen::VectorXd r = Eigen::VectorXd::Zero(n);
        r[k * NU + i] = 1.0;
        if (std::isfinite(qp.ubu[k][i])) add(r, qp.ubu[k][i]);
        r[k * NU + i] = -1.0;
        if (std::isfinite(qp.lbu[k][i])) add(r, -qp.lbu[k][i]);
      }
      // x_{k+1} = A x_k + B u_k + c
      Eigen::MatrixXd Mn = qp.A[k] * M;
      Mn.middleCols(k * NU, NU) += qp.B[k];
      M = Mn;
      v = qp.A[k] * v;
      if (f.hasAffine) v += qp.c[k];
    }
    // soft rows: one slack each, a'u - s <= b, -s <= 0, cost z s + 1/2 Z s^2
    nu_ = n;
    softRow_.clear();
    for (std::size_t i = 0; i < rows.size(); ++i)
      if (w1[i] > 0.0 || w2[i] > 0.0) softRow_.push_back(static_cast<int>(i));
    const int ns = static_cast<int>(softRow_.size());
    const int mr = static_cast<int>(rows.size());
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n + ns, n + ns);
    H.topLeftCorner(n, n) = H_;
    Eigen::VectorXd g = Eigen::VectorXd::Zero(n + ns);
    g.head(n) = g_;
    G_.setZero(mr + ns, n + ns);
    h_.setZero(mr + ns);
    for (int i = 0; i < mr; ++i) {
      G_.row(i).head(n) = rows[static_cast<std::size_t>(i)].transpose();
      h_[i] = rhs[static_cast<std::size_t>(i)];
    }
    for (int j = 0; j < ns; ++j) {
      const auto i = static_cast<std::size_t>(softRow_[static_cast<std::size_t>(j)]);
      G_(softRow_[static_cast<std::size_t>(j)], n + j) = -1.0;
      G_(mr + j, n + j) = -1.0;
      H(n + j, n + j) = w2[i];
      g[n + j] = w1[i];
    }
    H_ = H;
    g_ = g;
  }

  int nu_ = 0;                ///< input variables (the slacks follow them)
  std::vector<int> softRow_;  ///< rows with a slack, in slack order

  Eigen::MatrixXd H_, G_;
  Eigen::VectorXd g_, h_;
};

}  // namespace ommpc::bench
