#pragma once
// Independent dense KKT checker for OCP-QP solutions (test code only).  Builds the stacked
// dense QP  min 1/2 z'Hz + g'z  s.t.  Ez + e = 0,  Gz <= h  over z = (u_0, x_1, u_1, ..., x_N)
// from the stage data and evaluates the scaled KKT measures of a primal-dual point.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <vector>

#include "ommpc/qp/ocp_qp.hpp"

namespace qptest {

struct DenseQp {
  Eigen::MatrixXd H, E, G;
  Eigen::VectorXd g, e, h;
  int nz = 0;
};

struct DenseKkt {
  double stationarity = 0, primal = 0, dual = 0, complementarity = 0;
  double max() const { return std::max({stationarity, primal, dual, complementarity}); }
};

template <int NX, int NU>
struct DenseBuilder {
  using Qp = ommpc::qp::OcpQp<NX, NU>;
  static int uOff(int k) { return k * (NX + NU); }
  static int xOff(int k) { return (k - 1) * (NX + NU) + NU; }  // k >= 1

  // Returns the dense QP; the inequality rows are ordered stage by stage:
  // [lbu (finite), ubu (finite)] for k<N, [lbx, ubx] for k>=1, general rows.
  static DenseQp build(const Qp& qp) {
    const int N = qp.N();
    const auto& f = qp.structure;
    DenseQp d;
    d.nz = N * (NX + NU);
    d.H.setZero(d.nz, d.nz);
    d.g.setZero(d.nz);
    auto Qm = [&](int k) -> Eigen::MatrixXd {
      if (f.diagonalQ) return Eigen::MatrixXd(qp.Q[k].diagonal().asDiagonal());
      return qp.Q[k];
    };
    auto Rm = [&](int k) -> Eigen::MatrixXd {
      if (f.diagonalR) return Eigen::MatrixXd(qp.R[k].diagonal().asDiagonal());
      return qp.R[k];
    };
    for (int k = 0; k <= N; ++k) {
      if (k >= 1) {
        d.H.block(xOff(k), xOff(k), NX, NX) += Qm(k);
        d.g.segment(xOff(k), NX) += qp.q[k];
      }
      if (k < N) {
        d.H.block(uOff(k), uOff(k), NU, NU) += Rm(k);
        d.g.segment(uOff(k), NU) += qp.r[k];
        if (f.hasCrossTerm) {
          if (k == 0) {
            d.g.segment(uOff(0), NU) += qp.S[0] * qp.x0;
          } else {
            d.H.block(uOff(k), xOff(k), NU, NX) += qp.S[k];
            d.H.block(xOff(k), uOff(k), NX, NU) += qp.S[k].transpose();
          }
        }
      }
    }
    // dynamics: A x_k + B u_k + c_k - x_{k+1} = 0  ->  E z + e = 0
    d.E.setZero(N * NX, d.nz);
    d.e.setZero(N * NX);
    for (int k = 0; k < N; ++k) {
      const int row = k * NX;
      d.E.block(row, uOff(k), NX, NU) = qp.B[k];
      d.E.block(row, xOff(k + 1), NX, NX) = -Eigen::MatrixXd::Identity(NX, NX);
      if (k >= 1)
        d.E.block(row, xOff(k), NX, NX) = qp.A[k];
      else
        d.e.segment(row, NX) += qp.A[0] * qp.x0;
      if (f.hasAffine) d.e.segment(row, NX) += qp.c[k];
    }
    std::vector<Eigen::VectorXd> rows;
    std::vector<double> rhs;
    auto add = [&](const Eigen::VectorXd& gr, double hv) {
      rows.push_back(gr);
      rhs.push_back(hv);
    };
    for (int k = 0; k <= N; ++k) {
      if (k < N) {
        for (int i = 0; i < NU; ++i) {
          Eigen::VectorXd gr = Eigen::VectorXd::Zero(d.nz);
          gr[uOff(k) + i] = -1.0;
          if (std::isfinite(qp.lbu[k][i])) add(gr, -qp.lbu[k][i]);
          gr[uOff(k) + i] = 1.0;
          if (std::isfinite(qp.ubu[k][i])) add(gr, qp.ubu[k][i]);
        }
      }
      if (k >= 1 && f.hasStateBounds) {
        for (int i = 0; i < NX; ++i) {
          Eigen::VectorXd gr = Eigen::VectorXd::Zero(d.nz);
          gr[xOff(k) + i] = -1.0;
          if (std::isfinite(qp.lbx[k][i])) add(gr, -qp.lbx[k][i]);
          gr[xOff(k) + i] = 1.0;
          if (std::isfinite(qp.ubx[k][i])) add(gr, qp.ubx[k][i]);
        }
      }
      const int m = f.hasGeneralConstraints ? qp.ng[k] : 0;
      for (int i = 0; i < m; ++i) {
        Eigen::VectorXd gr = Eigen::VectorXd::Zero(d.nz);
        double hv = qp.d[k][i];
        if (k >= 1)
          gr.segment(xOff(k), NX) = qp.C[k].row(i).transpose();
        else
          hv -= qp.C[0].row(i).dot(qp.x0);
        if (k < N) gr.segment(uOff(k), NU) = qp.D[k].row(i).transpose();
        add(gr, hv);
      }
    }
    const int m = static_cast<int>(rows.size());
    d.G.setZero(m, d.nz);
    d.h.setZero(m);
    for (int i = 0; i < m; ++i) {
      d.G.row(i) = rows[i].transpose();
      d.h[i] = rhs[i];
    }
    return d;
  }

  static Eigen::VectorXd stackPrimal(const ommpc::qp::Solution<NX, NU>& s) {
    const int N = s.N();
    Eigen::VectorXd z(N * (NX + NU));
    for (int k = 0; k < N; ++k) {
      z.segment(uOff(k), NU) = s.u[k];
      z.segment(xOff(k + 1), NX) = s.x[k + 1];
    }
    return z;
  }

  // Inequality multipliers in the row order of build().
  static Eigen::VectorXd stackIneqDual(const Qp& qp, const ommpc::qp::Solution<NX, NU>& s) {
    const int N = qp.N();
    const auto& f = qp.structure;
    std::vector<double> mu;
    for (int k = 0; k <= N; ++k) {
      if (k < N) {
        for (int i = 0; i < NU; ++i) {
          if (std::isfinite(qp.lbu[k][i])) mu.push_back(s.lam_lbu[k][i]);
          if (std::isfinite(qp.ubu[k][i])) mu.push_back(s.lam_ubu[k][i]);
        }
      }
      if (k >= 1 && f.hasStateBounds) {
        for (int i = 0; i < NX; ++i) {
          if (std::isfinite(qp.lbx[k][i])) mu.push_back(s.lam_lbx[k][i]);
          if (std::isfinite(qp.ubx[k][i])) mu.push_back(s.lam_ubx[k][i]);
        }
      }
      const int m = f.hasGeneralConstraints ? qp.ng[k] : 0;
      for (int i = 0; i < m; ++i) mu.push_back(s.lam_g[k][i]);
    }
    return Eigen::Map<Eigen::VectorXd>(mu.data(), static_cast<Eigen::Index>(mu.size()));
  }

  static DenseKkt check(const Qp& qp, const ommpc::qp::Solution<NX, NU>& s) {
    const DenseQp d = build(qp);
    const Eigen::VectorXd z = stackPrimal(s);
    Eigen::VectorXd lam(qp.N() * NX);
    for (int k = 0; k < qp.N(); ++k) lam.segment(k * NX, NX) = s.lam[k];
    const Eigen::VectorXd mu = stackIneqDual(qp, s);
    auto inf = [](const Eigen::VectorXd& v) { return v.size() ? v.cwiseAbs().maxCoeff() : 0.0; };
    const Eigen::VectorXd Hz = d.H * z, El = d.E.transpose() * lam;
    const Eigen::VectorXd Gm =
        d.G.rows() ? Eigen::VectorXd(d.G.transpose() * mu) : Eigen::VectorXd::Zero(d.nz);
    DenseKkt r;
    r.stationarity = inf(Hz + d.g + El + Gm) / std::max({1.0, inf(Hz), inf(d.g), inf(El), inf(Gm)});
    const Eigen::VectorXd Ez = d.E * z;
    r.primal = inf(Ez + d.e) / std::max({1.0, inf(Ez), inf(d.e)});
    const double mmax = std::max(1.0, inf(mu));
    for (int i = 0; i < d.G.rows(); ++i) {
      const double gz = d.G.row(i).dot(z);
      const double slack = d.h[i] - gz;
      r.primal = std::max(r.primal,
                          std::max(0.0, -slack) / std::max({1.0, std::abs(d.h[i]), std::abs(gz)}));
      r.dual = std::max(r.dual, std::max(0.0, -mu[i]) / mmax);
      r.complementarity = std::max(r.complementarity, std::abs(mu[i] * slack) / mmax);
    }
    return r;
  }
};

}  // namespace qptest
