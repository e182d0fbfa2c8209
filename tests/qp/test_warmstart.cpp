// Warm starting from the shifted previous solution cuts iterations on neighbouring QPs.
#include <gtest/gtest.h>

#include <random>

#include "dense_kkt.hpp"
#include "ommpc/models/instances.hpp"  // links the library's 9x4 and 3x2 solvers
#include "ommpc/qp/qp.hpp"
#include "random_qp.hpp"

using namespace ommpc::qp;

namespace {

// Receding-horizon sequence: time-invariant system, x0 of the next QP = x_1 of the previous
// solution (plus a small disturbance); warm start shifts the previous solution by one stage.
void sequence(SolverKind kind, double& coldMean, double& warmMean, bool stateBounds = false) {
  std::mt19937_64 rng(31);
  qptest::RandomQpOptions o;
  o.N = 25;
  o.boundScale = 0.08;
  o.x0Scale = 3.0;
  OcpQp<3, 2> qp;
  qptest::randomQp(qp, rng, o);
  for (int k = 1; k < o.N; ++k) {  // time invariant
    qp.A[k] = qp.A[0];
    qp.B[k] = qp.B[0];
    qp.lbu[k] = qp.lbu[0];
    qp.ubu[k] = qp.ubu[0];
  }
  for (int k = 0; k < o.N; ++k) qp.A[k] *= 0.9;
  if (stateBounds) {  // loose state boxes: the facade runs the outer loop over the active set
    qp.structure.hasStateBounds = true;
    for (int k = 1; k <= o.N; ++k) {
      qp.lbx[k].setConstant(-1e3);
      qp.ubx[k].setConstant(1e3);
    }
  }
  SolverSettings st;
  st.kind = kind;
  // Auto runs the interior point on a cold constrained solve (from kAutoInteriorPointN): the
  // cold reference is then the active set, and so is every warm-started Auto step.
  SolverSettings sc0 = st;
  if (kind == SolverKind::Auto) sc0.kind = SolverKind::ActiveSet;
  Solver<3, 2> cold(o.N, 0, sc0), warm(o.N, 0, st);
  Solution<3, 2> sc(o.N), sw(o.N);
  std::normal_distribution<double> nd(0.0, 0.01);
  long itc = 0, itw = 0;
  const int steps = 60;
  for (int t = 0; t < steps; ++t) {
    ASSERT_EQ(cold.solve(qp, sc), Status::Solved);
    ASSERT_EQ(warm.solve(qp, sw), Status::Solved);
    const bool autoCold = kind == SolverKind::Auto && t == 0 && stateBounds &&
                          o.N >= Solver<3, 2>::kAutoInteriorPointN;
    ASSERT_EQ(sw.info.solver, kind == SolverKind::InteriorPoint || autoCold
                                  ? SolverKind::InteriorPoint
                                  : SolverKind::ActiveSet)
        << "step " << t;
    ASSERT_LE((qptest::DenseBuilder<3, 2>::check(qp, sw).max()), 1e-8);
    ASSERT_LE((sc.u[0] - sw.u[0]).cwiseAbs().maxCoeff(), 1e-6);
    if (t > 0) {  // the first solve is cold for both
      itc += sc.info.iterations;
      itw += sw.info.iterations;
    }
    warm.warmStart(sw, 1);
    for (int i = 0; i < 3; ++i) qp.x0[i] = sw.x[1][i] + nd(rng);
    if (t % 20 == 19) qp.x0 *= -3.0;  // occasional large disturbance
  }
  coldMean = static_cast<double>(itc) / (steps - 1);
  warmMean = static_cast<double>(itw) / (steps - 1);
}

}  // namespace

TEST(QpWarmStart, ActiveSetCutsIterations) {
  double c = 0, w = 0;
  sequence(SolverKind::ActiveSet, c, w);
  EXPECT_LT(w, c) << "cold " << c << " warm " << w;
}

TEST(QpWarmStart, InteriorPointNotWorse) {
  // IPM warm start only reuses the primal/dynamics-dual guess; it must not hurt.
  double c = 0, w = 0;
  sequence(SolverKind::InteriorPoint, c, w);
  EXPECT_LE(w, c + 0.5) << "cold " << c << " warm " << w;
}

TEST(QpWarmStart, AutoWithStateBoundsRunsTheActiveSetAndMatchesCold) {
  // Auto on QPs with state bounds runs the augmented-Lagrangian active set on every warm-started
  // step (the polished interior point on the first, cold one; asserted in sequence()); every
  // warm solution passes the KKT check and matches the cold active set's, in fewer inner
  // iterations.
  double c = 0, w = 0;
  sequence(SolverKind::Auto, c, w, true);
  EXPECT_LT(w, c) << "cold " << c << " warm " << w;
}
