#pragma once
// Random MPC-like OCP-QPs for the tests.
#include <Eigen/Dense>
#include <random>

#include "ommpc/qp/ocp_qp.hpp"

namespace qptest {

struct RandomQpOptions {
  int N = 10;
  bool diagonal = true;     // diagonal Q, R and no S (MPC fast path)
  double boundScale = 0.6;  // input box half width relative to the unconstrained scale
  bool stateBounds = false;
  int ng = 0;  // general rows per stage
  double x0Scale = 1.0;
  // Fraction of the entries of A_k (off the diagonal) and B_k that are zero in every stage (one
  // pattern per QP, as a manifold error system has); with probability 0.3 one stage also has a
  // nonzero outside it.
  double zeroFraction = 0.0;
};

template <int NX, int NU>
void randomQp(ommpc::qp::OcpQp<NX, NU>& qp, std::mt19937_64& rng, const RandomQpOptions& o) {
  using namespace ommpc::qp;
  std::normal_distribution<double> nd(0.0, 1.0);
  std::uniform_real_distribution<double> ud(0.0, 1.0);
  auto rmat = [&](int r, int c) {
    Eigen::MatrixXd m(r, c);
    for (int i = 0; i < r; ++i)
      for (int j = 0; j < c; ++j) m(i, j) = nd(rng);
    return m;
  };
  const int N = o.N;
  qp.setup(N, o.ng);
  Eigen::Matrix<double, NX, NX> maskA = Eigen::Matrix<double, NX, NX>::Ones();
  Eigen::Matrix<double, NX, NU> maskB = Eigen::Matrix<double, NX, NU>::Ones();
  if (o.zeroFraction > 0.0) {
    for (int i = 0; i < NX; ++i) {
      for (int j = 0; j < NX; ++j)
        if (i != j && ud(rng) < o.zeroFraction) maskA(i, j) = 0.0;
      for (int j = 0; j < NU; ++j)
        if (ud(rng) < o.zeroFraction) maskB(i, j) = 0.0;
    }
  }
  const int extraStage =
      (o.zeroFraction > 0.0 && ud(rng) < 0.3) ? static_cast<int>(ud(rng) * N) : -1;
  for (int i = 0; i < NX; ++i) qp.x0[i] = o.x0Scale * (2.0 * ud(rng) - 1.0);
  for (int k = 0; k <= N; ++k) {
    if (o.diagonal) {
      qp.Q[k].setZero();
      for (int i = 0; i < NX; ++i) qp.Q[k](i, i) = 0.5 + 5.0 * ud(rng);
    } else {
      const Eigen::MatrixXd L = rmat(NX, NX);
      qp.Q[k] = L * L.transpose() / NX + 0.1 * Eigen::MatrixXd::Identity(NX, NX);
      qp.q[k] = 0.3 * rmat(NX, 1);
    }
    if (k == N) qp.Q[k] *= 3.0;
    if (k < N) {
      qp.A[k] = Eigen::MatrixXd::Identity(NX, NX) + 0.15 * rmat(NX, NX);
      qp.B[k] = 0.5 * rmat(NX, NU);
      if (k != extraStage) {
        qp.A[k] = qp.A[k].cwiseProduct(maskA);
        qp.B[k] = qp.B[k].cwiseProduct(maskB);
      }
      if (o.diagonal) {
        qp.R[k].setZero();
        for (int i = 0; i < NU; ++i) qp.R[k](i, i) = 0.05 + 0.5 * ud(rng);
      } else {
        const Eigen::MatrixXd L = rmat(NU, NU);
        qp.R[k] = L * L.transpose() / NU + 0.2 * Eigen::MatrixXd::Identity(NU, NU);
        // cross term small enough to keep [Q S'; S R] positive definite
        qp.S[k] = 0.05 * rmat(NU, NX);
        qp.r[k] = 0.3 * rmat(NU, 1);
        qp.c[k] = 0.1 * rmat(NX, 1);
      }
      for (int i = 0; i < NU; ++i) {
        const double mid = 0.2 * nd(rng);
        const double w = o.boundScale * (0.3 + ud(rng));
        qp.lbu[k][i] = mid - w;
        qp.ubu[k][i] = mid + w;
        if (ud(rng) < 0.1) qp.lbu[k][i] = -kInf;
        if (ud(rng) < 0.1) qp.ubu[k][i] = kInf;
      }
    }
    if (o.stateBounds && k >= 1) {
      for (int i = 0; i < NX; ++i) {
        if (ud(rng) < 0.5) qp.lbx[k][i] = -0.25 - 0.5 * ud(rng);
        if (ud(rng) < 0.5) qp.ubx[k][i] = 0.25 + 0.5 * ud(rng);
      }
    }
    for (int i = 0; i < o.ng; ++i) {
      qp.ng[k] = o.ng;
      qp.C[k].row(i) = rmat(1, NX);
      if (k < N) qp.D[k].row(i) = rmat(1, NU);
      qp.d[k][i] = 0.2 + 0.5 * ud(rng);
    }
  }
  qp.detectStructure();
}

}  // namespace qptest
