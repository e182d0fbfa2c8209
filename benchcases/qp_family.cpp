#include "qp_family.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "ommpc/manifold/so3.hpp"
#include "ommpc/models/instances.hpp"  // links the library's 9x4 and 3x2 solvers
#include "ommpc/qp/solver.hpp"

namespace ommpc::bench {

namespace {
const Eigen::Matrix<double, 9, 1> kQdiag =
    (Eigen::Matrix<double, 9, 1>() << 15000, 15000, 15000, 40, 40, 40, 80, 80, 80).finished();
const Eigen::Vector4d kRdiag(0.5, 0.6, 0.6, 0.6);
const Eigen::Vector4d kUmin(0.5, -12, -12, -12);
const Eigen::Vector4d kUmax(39, 12, 12, 12);
}  // namespace

QpFamily::QpFamily(int N, std::uint64_t seed, bool constrained)
    : N_(N), constrained_(constrained), rng_(seed) {}

void QpFamily::setupQp(FamilyQp& qp) const {
  qp.setup(N_, constrained_ ? kRows : 0);
  // family cost x'Qx + u'Ru  ->  1/2 convention: Q = 2 diag(Q), R = 2 diag(R)
  for (int k = 0; k <= N_; ++k) qp.Q[k] = (2.0 * kQdiag).asDiagonal();
  for (int k = 0; k < N_; ++k) qp.R[k] = (2.0 * kRdiag).asDiagonal();
  qp.structure.diagonalQ = true;
  qp.structure.diagonalR = true;
  qp.structure.hasCrossTerm = false;
  qp.structure.hasAffine = false;
  qp.structure.hasStateBounds = false;
  qp.structure.hasGeneralConstraints = false;
  if (!constrained_) return;
  qp.structure.hasStateBounds = true;
  qp.structure.hasGeneralConstraints = true;
  for (int k = 1; k <= N_; ++k) {
    qp.lbx[k].segment<3>(3).setConstant(-3.0);
    qp.ubx[k].segment<3>(3).setConstant(3.0);
    // +-(dth_x + dth_y) <= 0.6, +-(dth_x - dth_y) <= 0.6
    const double rows[kRows][2] = {{1, 1}, {-1, -1}, {1, -1}, {-1, 1}};
    qp.ng[k] = kRows;
    for (int i = 0; i < kRows; ++i) {
      qp.C[k](i, 6) = rows[i][0];
      qp.C[k](i, 7) = rows[i][1];
      qp.d[k][i] = 0.6;
    }
  }
}

void QpFamily::fillStages(FamilyQp& qp, const QpReference& ref) const {
  const double dt = kDt;
  const Eigen::Vector3d e3(0, 0, 1);
  Eigen::Matrix3d Rk = ref.R0;
  for (int k = 0; k < N_; ++k) {
    const int kk = ref.k0 + k;
    const double aT = std::clamp(ref.aT0 + kk * ref.da, 2.0, 35.0);
    Eigen::Vector3d w;
    for (int i = 0; i < 3; ++i) w[i] = std::clamp(ref.w0[i] + kk * ref.dw[i], -10.0, 10.0);
    auto& A = qp.A[k];
    A.setIdentity();
    A.block<3, 3>(0, 3) = dt * Eigen::Matrix3d::Identity();
    A.block<3, 3>(3, 6) = dt * aT * Rk * so3::hat(e3);
    A.block<3, 3>(6, 6) = so3::expMatrix(-dt * w);
    auto& B = qp.B[k];
    B.setZero();
    B.block<3, 1>(3, 0) = -dt * Rk * e3;
    B.block<3, 3>(6, 1) = dt * so3::rightJacobian(dt * w);
    const Eigen::Vector4d ud(aT, w[0], w[1], w[2]);
    qp.lbu[k] = kUmin - ud;
    qp.ubu[k] = kUmax - ud;
    Rk = Rk * so3::expMatrix(dt * w);
  }
}

void QpFamily::drawCold(FamilyQp& qp, QpReference& ref) {
  std::normal_distribution<double> nd(0.0, 1.0);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  auto U = [&](double a, double b) { return a + (b - a) * u01(rng_); };
  Eigen::Quaterniond qr(nd(rng_), nd(rng_), nd(rng_), nd(rng_));
  qr.normalize();
  ref.R0 = qr.toRotationMatrix();
  ref.aT0 = U(2, 35);
  for (int i = 0; i < 3; ++i) ref.w0[i] = U(-10, 10);
  ref.da = U(-1, 1);
  for (int i = 0; i < 3; ++i) ref.dw[i] = U(-0.5, 0.5);
  ref.k0 = 0;
  fillStages(qp, ref);
  for (int i = 0; i < 3; ++i) qp.x0[i] = U(-0.5, 0.5);
  for (int i = 3; i < 6; ++i) qp.x0[i] = U(-1, 1);
  const double th = constrained_ ? 0.2 : 0.5;
  for (int i = 6; i < 9; ++i) qp.x0[i] = U(-th, th);
}

void QpFamily::advanceWarm(FamilyQp& qp, QpReference& ref, const Eigen::Matrix<double, 9, 1>& x1) {
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  auto U = [&](double a) { return a * (2.0 * u01(rng_) - 1.0); };
  // R_1 = R_0 Exp(dt w_0)
  Eigen::Vector3d w;
  for (int i = 0; i < 3; ++i) w[i] = std::clamp(ref.w0[i] + ref.k0 * ref.dw[i], -10.0, 10.0);
  ref.R0 = ref.R0 * so3::expMatrix(kDt * w);
  ref.k0 += 1;
  fillStages(qp, ref);
  for (int i = 0; i < 3; ++i) qp.x0[i] = x1[i] + U(0.005);
  for (int i = 3; i < 6; ++i) qp.x0[i] = x1[i] + U(0.01);
  for (int i = 6; i < 9; ++i) qp.x0[i] = x1[i] + U(0.005);
}

void loadChangingData(const FamilyQp& src, FamilyQp& dst) {
  const int N = src.N();
  for (int k = 0; k < N; ++k) {
    dst.A[k] = src.A[k];
    dst.B[k] = src.B[k];
    dst.lbu[k] = src.lbu[k];
    dst.ubu[k] = src.ubu[k];
  }
  dst.x0 = src.x0;
}

QpFamilyStats runQpFamilyCase(int N, bool warm, qp::SolverKind kind, int count, std::uint64_t seed,
                              bool constrained) {
  QpFamily fam(N, seed, constrained);
  FamilyQp src, dst;
  fam.setupQp(src);
  fam.setupQp(dst);
  qp::SolverSettings st;
  st.kind = kind;
  const int ng = constrained ? QpFamily::kRows : 0;
  qp::Solver<9, 4> solver(N, ng, st);
  qp::Solution<9, 4> sol(N, ng);
  std::vector<double> times;
  times.reserve(static_cast<std::size_t>(count));
  QpFamilyStats out;
  out.N = N;
  out.warm = warm;
  out.solver = kind;
  out.count = count;
  long iters = 0;
  int activeQps = 0, stateActiveQps = 0;
  QpReference ref;
  constexpr int kEpisode = 100;
  auto timedSolve = [&]() {
    const auto t0 = std::chrono::steady_clock::now();
    loadChangingData(src, dst);
    const qp::Status s = solver.solve(dst, sol);
    const auto t1 = std::chrono::steady_clock::now();
    if (s == qp::Status::Infeasible) {
      ++out.infeasible;
      return;
    }
    times.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    if (s == qp::Status::Solved) ++out.solved;
    iters += sol.info.iterations;
    out.iters_max = std::max(out.iters_max, sol.info.iterations);
    bool act = false;
    for (int k = 0; k < N && !act; ++k)
      act = (sol.lam_lbu[k].array() > 1e-9).any() || (sol.lam_ubu[k].array() > 1e-9).any();
    activeQps += act ? 1 : 0;
    bool sact = false;
    for (int k = 1; k <= N && constrained && !sact; ++k)
      sact = (sol.lam_lbx[k].array() > 1e-9).any() || (sol.lam_ubx[k].array() > 1e-9).any() ||
             (sol.lam_g[k].array() > 1e-9).any();
    stateActiveQps += sact ? 1 : 0;
  };
  int done = 0;
  while (done < count) {
    fam.drawCold(src, ref);
    solver.coldStart();
    if (!warm) {
      timedSolve();
      ++done;
      continue;
    }
    // untimed episode start
    loadChangingData(src, dst);
    solver.solve(dst, sol);
    for (int s = 0; s < kEpisode && done < count; ++s) {
      fam.advanceWarm(src, ref, sol.x[1]);
      solver.warmStart(sol, 1);
      timedSolve();
      ++done;
    }
  }
  out.count = static_cast<int>(times.size());
  std::vector<double> sorted = times;
  std::sort(sorted.begin(), sorted.end());
  const auto n = std::max<std::size_t>(1, sorted.size());
  if (sorted.empty()) sorted.push_back(0.0);
  auto pct = [&](double p) {
    const double idx = p * static_cast<double>(n - 1);
    const auto lo = static_cast<std::size_t>(std::floor(idx));
    const auto hi = std::min(n - 1, lo + 1);
    return sorted[lo] + (idx - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
  };
  out.median_us = pct(0.5);
  out.p99_us = pct(0.99);
  out.max_us = sorted.back();
  double sum = 0;
  for (double t : times) sum += t;
  out.mean_us = sum / static_cast<double>(n);
  out.iters_mean = static_cast<double>(iters) / static_cast<double>(n);
  out.active_fraction = static_cast<double>(activeQps) / static_cast<double>(n);
  out.state_active_fraction = static_cast<double>(stateActiveQps) / static_cast<double>(n);
  return out;
}

}  // namespace ommpc::bench
