// Hostile input: extreme but finite data, structural mismatches with validation off, and
// malformed settings. A solve either reports Solved with a finite solution that satisfies the
// KKT conditions, or reports another status; it never reads or writes out of bounds.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>

#include "ommpc/errors.hpp"
#include "ommpc/models/instances.hpp"  // links the library's 9x4 and 3x2 solvers
#include "ommpc/qp/kkt.hpp"
#include "ommpc/qp/qp.hpp"
#include "random_qp.hpp"

using namespace ommpc::qp;

namespace {

OcpQp<3, 2> base(int N = 6, int ng = 0, bool stateBounds = false) {
  std::mt19937_64 rng(77);
  qptest::RandomQpOptions o;
  o.N = N;
  o.ng = ng;
  o.stateBounds = stateBounds;
  o.x0Scale = 0.2;
  OcpQp<3, 2> qp;
  qptest::randomQp(qp, rng, o);
  return qp;
}

template <int NX, int NU>
bool solutionFinite(const Solution<NX, NU>& s) {
  for (const auto& v : s.x)
    if (!v.allFinite()) return false;
  for (const auto& v : s.u)
    if (!v.allFinite()) return false;
  for (const auto& v : s.lam)
    if (!v.allFinite()) return false;
  for (int k = 0; k < s.N(); ++k)
    if (!s.lam_lbu[k].allFinite() || !s.lam_ubu[k].allFinite()) return false;
  return true;
}

// The KKT measures of kkt.hpp to 1e-6; complementarity (|μ s| / max(1, ‖μ‖∞)) relative to the
// bounds' magnitude, since an interior point's slack is exact only to tolerance × |bound|.
template <int NX, int NU>
bool kktOk(const OcpQp<NX, NU>& qp, const KktResiduals& r) {
  double bmax = 1.0;
  for (int k = 0; k < qp.N(); ++k)
    for (int i = 0; i < NU; ++i)
      for (double b : {qp.lbu[k][i], qp.ubu[k][i]})
        if (std::isfinite(b)) bmax = std::max(bmax, std::abs(b));
  return std::isfinite(r.max()) && r.stationarity <= 1e-6 && r.primal <= 1e-6 && r.dual <= 1e-6 &&
         r.complementarity <= 1e-6 * bmax;
}

// Solved must mean a finite KKT point.
void expectHonest(const OcpQp<3, 2>& qp, Status st, const Solution<3, 2>& sol, const char* what) {
  if (st != Status::Solved) return;
  EXPECT_TRUE(solutionFinite(sol)) << what << ": Solved with a non-finite solution";
  const KktResiduals r = kktResiduals(qp, sol);
  EXPECT_TRUE(kktOk(qp, r)) << what << ": Solved but KKT residual " << r.max();
}

}  // namespace

// Huge but finite data (entries of A_k or B_k, or x0, from 1e100 to 1e308): the active set used
// to return Solved with a NaN solution or one far from a KKT point.
template <int NX, int NU>
void hugeDataSweep(int& solved, int& dishonest) {
  for (int rep = 0; rep < 1500; ++rep) {
    std::mt19937_64 rng(rep);
    qptest::RandomQpOptions o;
    o.N = 1 + rep % 12;
    o.x0Scale = 0.5;
    o.zeroFraction = rep % 2 ? 0.6 : 0.0;
    o.boundScale = rep % 3 == 0 ? 1e6 : 0.6;
    OcpQp<NX, NU> q;
    qptest::randomQp(q, rng, o);
    const double big = std::pow(10.0, 100 + rep % 209);
    const int mode = (rep / 7) % 5;
    for (int k = 0; k < q.N(); ++k) {
      if (mode == 0) q.A[k](rep % NX, (rep / 3) % NX) = big;
      if (mode == 1) q.A[k] *= big;
      if (mode == 2) q.B[k] *= big;
      if (mode == 3 && k == 0) q.A[k](0, 0) = big;
    }
    if (mode == 4) q.x0 *= big;
    q.detectStructure();
    for (SolverKind kind : {SolverKind::ActiveSet, SolverKind::InteriorPoint}) {
      SolverSettings st;
      st.kind = kind;
      Solver<NX, NU> solver(q.N(), 0, st);
      Solution<NX, NU> sol(q.N());
      const Status s = solver.solve(q, sol);
      EXPECT_NE(s, Status::InvalidInput) << "finite data is valid: " << sol.info.message;
      if (!solutionFinite(sol)) {
        ++dishonest;
        ADD_FAILURE() << toString(kind) << " NX = " << NX << " rep " << rep << " mode " << mode
                      << ": " << toString(s) << " left NaN in the solution";
      }
      if (s != Status::Solved) continue;
      ++solved;
      const KktResiduals r = kktResiduals(q, sol);
      if (!solutionFinite(sol) || !kktOk(q, r)) {
        ++dishonest;
        ADD_FAILURE() << toString(kind) << " NX = " << NX << " rep " << rep << " mode " << mode
                      << ": Solved, finite = " << solutionFinite(sol) << ", KKT " << r.max();
        if (dishonest > 5) return;
      }
    }
  }
}

TEST(QpHostile, HugeDataIsNeverSolvedWithGarbage) {
  int solved = 0, dishonest = 0;
  hugeDataSweep<3, 2>(solved, dishonest);
  hugeDataSweep<9, 4>(solved, dishonest);
  EXPECT_EQ(dishonest, 0);
  EXPECT_GT(solved, 50);  // the check does not reject everything
}

TEST(QpHostile, InteriorPointHugeInitialStateIsNotSolvedWithNaN) {
  SolverSettings st;
  st.kind = SolverKind::InteriorPoint;
  for (double big : {1e150, 1e200, 1e300}) {
    for (bool stateBounds : {false, true}) {
      auto q = base(6, 1, stateBounds);
      q.x0.setConstant(big);
      Solver<3, 2> solver(q.N(), q.ngMax(), st);
      Solution<3, 2> sol(q.N(), q.ngMax());
      const Status s = solver.solve(q, sol);
      expectHonest(q, s, sol, "interior point, x0 = big");
      EXPECT_TRUE(solutionFinite(sol)) << toString(s) << " left NaN in the solution";
    }
  }
  // And the active set with the same x0 (no state bounds / rows: it runs).
  st.kind = SolverKind::ActiveSet;
  auto q = base();
  q.x0.setConstant(1e300);
  Solver<3, 2> solver(q.N(), 0, st);
  Solution<3, 2> sol(q.N());
  const Status s = solver.solve(q, sol);
  expectHonest(q, s, sol, "active set, x0 = big");
}

// The final check also accepts what it should: ordinary QPs are still Solved, by both solvers.
TEST(QpHostile, FinalCheckKeepsOrdinarySolves) {
  std::mt19937_64 rng(5);
  int solved = 0;
  for (int rep = 0; rep < 200; ++rep) {
    qptest::RandomQpOptions o;
    o.N = 1 + rep % 30;
    o.diagonal = rep % 2 == 0;
    o.stateBounds = rep % 3 == 0;
    o.ng = rep % 5 == 0 ? 1 : 0;
    o.x0Scale = 0.3;
    o.zeroFraction = rep % 4 == 0 ? 0.5 : 0.0;
    OcpQp<3, 2> q;
    qptest::randomQp(q, rng, o);
    for (SolverKind kind : {SolverKind::ActiveSet, SolverKind::InteriorPoint}) {
      SolverSettings st;
      st.kind = kind;
      Solver<3, 2> solver(q.N(), q.ngMax(), st);
      Solution<3, 2> sol(q.N(), q.ngMax());
      const Status s = solver.solve(q, sol);
      if (!o.stateBounds && o.ng == 0) {
        EXPECT_EQ(s, Status::Solved) << sol.info.message;
      }
      solved += s == Status::Solved;
      expectHonest(q, s, sol, "random");
    }
  }
  EXPECT_GT(solved, 300);
}

// With validateInput = false the structure is still checked: a QP of another horizon must not
// be read (it overflowed the active set's workspace).
TEST(QpHostile, HorizonMismatchWithoutValidationIsAnError) {
  for (SolverKind kind : {SolverKind::ActiveSet, SolverKind::InteriorPoint, SolverKind::Auto}) {
    SolverSettings st;
    st.kind = kind;
    st.validateInput = false;
    const auto q = base(4);
    Solver<3, 2> solver(8, 0, st);
    Solution<3, 2> sol(8);
    try {
      solver.solve(q, sol);
      FAIL() << "no exception for " << toString(kind);
    } catch (const ommpc::ConfigError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find("4"), std::string::npos) << msg;
      EXPECT_NE(msg.find("8"), std::string::npos) << msg;
    }
    // The concrete solvers as well.
    ActiveSetSolver<3, 2> as(8);
    as.settings = st;
    EXPECT_THROW(as.solve(q, sol), ommpc::ConfigError);
    InteriorPointSolver<3, 2> ipm(8);
    ipm.settings = st;
    EXPECT_THROW(ipm.solve(q, sol), ommpc::ConfigError);
    // A stage array resized after setup.
    auto q8 = base(8);
    q8.B.resize(3);
    EXPECT_THROW(solver.solve(q8, sol), ommpc::ConfigError) << toString(kind);
  }
}

TEST(QpHostile, RowCountOutOfRangeWithoutValidation) {
  for (SolverKind kind : {SolverKind::InteriorPoint, SolverKind::ActiveSet, SolverKind::Auto}) {
    SolverSettings st;
    st.kind = kind;
    st.validateInput = false;
    auto q = base(6, 1);
    Solver<3, 2> solver(q.N(), 1, st);
    Solution<3, 2> sol(q.N(), 1);
    q.ng[2] = 7;  // > ngMax
    EXPECT_EQ(solver.solve(q, sol), Status::InvalidInput) << toString(kind);
    q.ng[2] = -3;
    EXPECT_EQ(solver.solve(q, sol), Status::InvalidInput) << toString(kind);
    // Rows that fit the QP's arrays but not the solver's setup (ngMax 0): with every state bound
    // finite too, more constraints than the active set's buffers were sized for.
    auto big = base(6, 4);
    for (int k = 0; k <= big.N(); ++k) {
      big.ng[k] = 4;
      big.C[k].setOnes();
      big.d[k].setConstant(10.0);
      big.lbx[k].setConstant(-10.0);
      big.ubx[k].setConstant(10.0);
    }
    big.structure.hasGeneralConstraints = big.structure.hasStateBounds = true;
    Solver<3, 2> small(big.N(), 0, st);
    Solution<3, 2> sol0(big.N(), 0);
    EXPECT_EQ(small.solve(big, sol0), Status::InvalidInput) << toString(kind);
  }
}

TEST(QpHostile, SettingsAreValidated) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto expectBad = [](const SolverSettings& s, const char* field) {
    try {
      Solver<3, 2> solver(6, 0, s);
      FAIL() << "no exception for " << field;
    } catch (const ommpc::ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
    Solver<3, 2> solver(6);
    EXPECT_THROW(solver.setSettings(s), ommpc::ConfigError) << field;
    // The concrete solvers' public settings are checked when solving.
    const auto q = base();
    Solution<3, 2> sol(6);
    ActiveSetSolver<3, 2> as(6);
    as.settings = s;
    EXPECT_EQ(as.solve(q, sol), Status::InvalidInput) << field;
    EXPECT_NE(std::strstr(sol.info.message, field), nullptr) << sol.info.message;
    InteriorPointSolver<3, 2> ipm(6);
    ipm.settings = s;
    EXPECT_EQ(ipm.solve(q, sol), Status::InvalidInput) << field;
    EXPECT_NE(std::strstr(sol.info.message, field), nullptr) << sol.info.message;
  };
  for (double tol : {nan, -1e-9, 0.0, std::numeric_limits<double>::infinity(), 2.0}) {
    SolverSettings s;
    s.tolerance = tol;
    expectBad(s, "tolerance");
  }
  for (int it : {0, -5}) {
    SolverSettings s;
    s.maxIterations = it;
    expectBad(s, "maxIterations");
  }
  EXPECT_THROW((Solver<3, 2>(-1)), ommpc::ConfigError);
  EXPECT_THROW((Solver<3, 2>(6, -2)), ommpc::ConfigError);
  EXPECT_NO_THROW((Solver<3, 2>(6, 0, SolverSettings{})));
}

TEST(QpHostile, NanBoundsNameTheStageAndField) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (SolverKind kind : {SolverKind::ActiveSet, SolverKind::InteriorPoint}) {
    SolverSettings st;
    st.kind = kind;
    auto q = base();
    Solver<3, 2> solver(q.N(), 0, st);
    Solution<3, 2> sol(q.N());
    q.lbu[3][1] = nan;
    EXPECT_EQ(solver.solve(q, sol), Status::InvalidInput);
    EXPECT_EQ(sol.info.stage, 3);
    EXPECT_NE(std::strstr(sol.info.message, "lbu"), nullptr) << sol.info.message;
    q = base();
    q.ubu[5][0] = nan;
    EXPECT_EQ(solver.solve(q, sol), Status::InvalidInput);
    EXPECT_EQ(sol.info.stage, 5);
    EXPECT_NE(std::strstr(sol.info.message, "ubu"), nullptr) << sol.info.message;
    q = base(6, 0, true);
    q.ubx[2][1] = nan;
    EXPECT_EQ(solver.solve(q, sol), Status::InvalidInput);
    EXPECT_EQ(sol.info.stage, 2);
    EXPECT_NE(std::strstr(sol.info.message, "ubx"), nullptr) << sol.info.message;
    q = base();
    q.A[4](0, 0) = nan;
    EXPECT_EQ(solver.solve(q, sol), Status::InvalidInput);
    EXPECT_EQ(sol.info.stage, 4);
    // and a valid solve clears it
    q = base();
    EXPECT_EQ(solver.solve(q, sol), Status::Solved);
    EXPECT_EQ(sol.info.stage, -1);
  }
}
