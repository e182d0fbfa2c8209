// Piecewise polynomials and min-snap trajectories: Horner against direct sums, derivatives
// against finite differences, interpolation, rest at the ends, continuity at the waypoints,
// optimality (perturbations and a brute-force dense KKT system), limits, heading modes,
// parameter validation and waypoint files.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <ommpc/errors.hpp>
#include <ommpc/reference/min_snap.hpp>
#include <ommpc/reference/spline.hpp>
#include <random>
#include <string>
#include <vector>

#include <unistd.h>

namespace ommpc::reference {
namespace {

using Coefficients = PiecewisePolynomial::Coefficients;
using Derivatives = PiecewisePolynomial::Derivatives;
constexpr double kPi = 3.14159265358979323846;

double factorialRatio(int k, int r) {  // k!/(k − r)!
  double f = 1.0;
  for (int i = 0; i < r; ++i) f *= k - i;
  return r <= k ? f : 0.0;
}

/// d^r/dτ^r of channel ch of a segment, as a direct power sum (not Horner).
double directDerivative(const Coefficients& c, int ch, int r, double tau) {
  double s = 0.0;
  for (int k = r; k <= kMaxPolynomialDegree; ++k) {
    s += factorialRatio(k, r) * c(k, ch) * std::pow(tau, k - r);
  }
  return s;
}

/// ∫ ‖snap‖² over the position channels by 5-point Gauss–Legendre per segment (exact for the
/// degree-6 integrand of a septic), from evaluate() only.
double quadratureSnapCost(const Trajectory& a, const Trajectory* b, const std::vector<double>& br,
                          double weightB = 1.0) {
  static const double x[5] = {-0.9061798459386640, -0.5384693101056831, 0.0, 0.5384693101056831,
                              0.9061798459386640};
  static const double w[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889,
                              0.4786286704993665, 0.2369268850561891};
  double J = 0.0;
  for (std::size_t i = 0; i + 1 < br.size(); ++i) {
    const double m = 0.5 * (br[i] + br[i + 1]), h = 0.5 * (br[i + 1] - br[i]);
    for (int q = 0; q < 5; ++q) {
      Eigen::Vector3d s = a.evaluate(m + h * x[q]).s;
      if (b != nullptr) s += weightB * b->evaluate(m + h * x[q]).s;
      J += w[q] * h * s.squaredNorm();
    }
  }
  return J;
}

// ---------------------------------------------------------------------------------------------
// PiecewisePolynomial

PiecewisePolynomial randomPolynomial(std::mt19937_64& rng, int segments) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), len(0.2, 1.5);
  std::vector<double> breaks{u(rng)};
  std::vector<Coefficients> c;
  for (int i = 0; i < segments; ++i) {
    breaks.push_back(breaks.back() + len(rng));
    Coefficients ci;
    for (int k = 0; k <= kMaxPolynomialDegree; ++k) {
      for (int ch = 0; ch < kFlatChannels; ++ch) ci(k, ch) = u(rng);
    }
    c.push_back(ci);
  }
  return PiecewisePolynomial(breaks, c);
}

TEST(PiecewisePolynomial, HornerEqualsDirectSumAndSegmentSearchIsRight) {
  std::mt19937_64 rng(1);
  const PiecewisePolynomial P = randomPolynomial(rng, 6);
  EXPECT_EQ(P.degree(), 9);
  std::uniform_real_distribution<double> ut(P.startTime(), P.endTime());
  for (int n = 0; n < 300; ++n) {
    const double t = ut(rng);
    int expected = 0;  // linear search
    while (expected + 1 < P.segmentCount() && P.breaks()[expected + 1] <= t) ++expected;
    ASSERT_EQ(P.segmentAt(t), expected);
    const Derivatives d = P.evaluate(t);
    for (int ch = 0; ch < kFlatChannels; ++ch) {
      for (int r = 0; r <= kMaxDerivative; ++r) {
        const double ref =
            directDerivative(P.coefficients(expected), ch, r, t - P.breaks()[expected]);
        EXPECT_NEAR(d(r, ch), ref, 1e-10 * (1.0 + std::abs(ref)));
      }
    }
  }
  // Breaks themselves belong to the segment on their right; the end to the last segment.
  for (int i = 0; i < P.segmentCount(); ++i) EXPECT_EQ(P.segmentAt(P.breaks()[i]), i);
  EXPECT_EQ(P.segmentAt(P.endTime()), P.segmentCount() - 1);
}

TEST(PiecewisePolynomial, ClampsOutsideItsInterval) {
  std::mt19937_64 rng(2);
  const PiecewisePolynomial P = randomPolynomial(rng, 3);
  EXPECT_EQ(P.evaluate(P.startTime() - 5.0), P.evaluate(P.startTime()));
  EXPECT_EQ(P.evaluate(P.endTime() + 5.0), P.evaluate(P.endTime()));
  EXPECT_TRUE(P.evaluate(std::nan("")).allFinite());
  EXPECT_EQ(PiecewisePolynomial().evaluate(1.0), Derivatives::Zero());
}

TEST(PiecewisePolynomial, RejectsMalformedInput) {
  const std::vector<Coefficients> one(1, Coefficients::Zero());
  EXPECT_THROW(PiecewisePolynomial({0.0}, one), ConfigError);
  EXPECT_THROW(PiecewisePolynomial({1.0, 1.0}, one), ConfigError);
  EXPECT_THROW(PiecewisePolynomial({0.0, std::nan("")}, one), ConfigError);
  std::vector<Coefficients> bad = one;
  bad[0](3, 1) = INFINITY;
  EXPECT_THROW(PiecewisePolynomial({0.0, 1.0}, bad), ConfigError);
  try {
    PiecewisePolynomial({0.0, 2.0, 1.0}, std::vector<Coefficients>(2, Coefficients::Zero()));
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("increase"), std::string::npos) << e.what();
  }
}

TEST(HermiteSegment, MatchesItsEndDerivativesAndSnapCostIsTheIntegral) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (int order : {3, 4}) {
    for (int n = 0; n < 20; ++n) {
      Derivatives a, b;
      for (int r = 0; r <= kMaxDerivative; ++r) {
        for (int ch = 0; ch < kFlatChannels; ++ch) {
          a(r, ch) = u(rng);
          b(r, ch) = u(rng);
        }
      }
      const double T = 0.3 + std::abs(u(rng));
      const Coefficients c = hermiteSegment(a, b, T, order);
      for (int k = 2 * order + 2; k <= kMaxPolynomialDegree; ++k) EXPECT_EQ(c.row(k).norm(), 0.0);
      for (int ch = 0; ch < kFlatChannels; ++ch) {
        for (int r = 0; r <= order; ++r) {
          EXPECT_NEAR(directDerivative(c, ch, r, 0.0), a(r, ch), 1e-9 * (1 + std::abs(a(r, ch))));
          EXPECT_NEAR(directDerivative(c, ch, r, T), b(r, ch), 1e-8 * (1 + std::abs(b(r, ch))));
        }
      }
      // ∫ snap² by a fine midpoint rule.
      double J = 0.0;
      const int M = 4000;
      for (int m = 0; m < M; ++m) {
        const double tau = (m + 0.5) * T / M;
        for (int ch = 0; ch < 3; ++ch) J += std::pow(directDerivative(c, ch, 4, tau), 2) * T / M;
      }
      EXPECT_NEAR(segmentSnapCost(c, T), J, 1e-5 * J);
    }
  }
  EXPECT_THROW(hermiteSegment(Derivatives::Zero(), Derivatives::Zero(), 0.0, 3), ConfigError);
  EXPECT_THROW(hermiteSegment(Derivatives::Zero(), Derivatives::Zero(), 1.0, 5), ConfigError);
}

TEST(MinSnapSpline, RejectsUndeterminedAndMalformedKnots) {
  std::vector<SplineKnot> knots(4);
  for (int k = 0; k < 4; ++k) knots[k].t = k;
  // Nothing fixed: the positions are not determined.
  EXPECT_THROW(solveMinSnapSpline(knots, 3), ConfigError);
  for (SplineKnot& k : knots) k.fixed.row(0).setConstant(true);
  EXPECT_NO_THROW(solveMinSnapSpline(knots, 3));
  EXPECT_THROW(solveMinSnapSpline(knots, 2), ConfigError);
  EXPECT_THROW(solveMinSnapSpline({knots[0]}, 3), ConfigError);
  knots[2].t = 1.0;
  EXPECT_THROW(solveMinSnapSpline(knots, 3), ConfigError);
  knots[2].t = 2.0;
  knots[1].value(0, 2) = std::nan("");
  EXPECT_THROW(solveMinSnapSpline(knots, 3), ConfigError);
}

TEST(MinSnapSpline, ReproducesPolynomialsOfItsDegree) {
  // Any septic fits the knot data exactly (it is a spline with zero cost on the free part only
  // if it is optimal: a single septic is C^∞ and satisfies the optimality conditions).
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Coefficients c = Coefficients::Zero();
  for (int k = 0; k <= 7; ++k) {
    for (int ch = 0; ch < kFlatChannels; ++ch) c(k, ch) = u(rng);
  }
  const std::vector<double> t = {0.0, 0.3, 1.1, 1.2, 2.0, 3.5};
  std::vector<SplineKnot> knots(t.size());
  for (std::size_t k = 0; k < t.size(); ++k) {
    knots[k].t = t[k];
    for (int ch = 0; ch < kFlatChannels; ++ch) {
      for (int r = 0; r <= 3; ++r) knots[k].value(r, ch) = directDerivative(c, ch, r, t[k]);
    }
    knots[k].fixed.row(0).setConstant(true);
    if (k == 0 || k + 1 == t.size()) knots[k].fixed.topRows<4>().setConstant(true);
  }
  const PiecewisePolynomial P = solveMinSnapSpline(knots, 3);
  for (double tt = 0.0; tt <= 3.5; tt += 0.05) {
    const Derivatives d = P.evaluate(tt);
    for (int ch = 0; ch < kFlatChannels; ++ch) {
      for (int r = 0; r <= 4; ++r) {
        const double ref = directDerivative(c, ch, r, tt);
        EXPECT_NEAR(d(r, ch), ref, 1e-7 * (1 + std::abs(ref))) << "t " << tt << " r " << r;
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// min-snap

struct Case {
  std::vector<Eigen::Vector3d> points;
  std::vector<double> times;
};

Case randomCase(std::mt19937_64& rng, int n) {
  std::uniform_real_distribution<double> u(-2.0, 2.0), d(0.5, 2.0);
  Case c;
  double t = 0.0;
  for (int i = 0; i < n; ++i) {
    c.points.emplace_back(u(rng), u(rng), u(rng));
    c.times.push_back(t);
    t += d(rng);
  }
  return c;
}

TEST(MinSnap, PassesThroughWaypointsAtRestAtEndsAndIsC6AtWaypoints) {
  std::mt19937_64 rng(5);
  for (int n : {2, 3, 5, 8}) {
    const Case c = randomCase(rng, n);
    const PiecewisePolynomial P = minSnapThrough(c.points, c.times);
    ASSERT_EQ(P.segmentCount(), n - 1);
    EXPECT_LE(P.degree(), 7);
    for (int i = 0; i < n; ++i) {
      EXPECT_LT((P.evaluate(c.times[i]).block<1, 3>(0, 0).transpose() - c.points[i]).norm(), 1e-9);
    }
    for (double t : {c.times.front(), c.times.back()}) {
      EXPECT_LT(P.evaluate(t).middleRows(1, 3).leftCols(3).norm(), 1e-9)
          << "not at rest at t = " << t;
    }
    for (int i = 1; i + 1 < n; ++i) {
      const double T = c.times[i] - c.times[i - 1];
      const Coefficients& L = P.coefficients(i - 1);
      const Coefficients& R = P.coefficients(i);
      for (int r = 0; r <= 6; ++r) {
        for (int ch = 0; ch < 3; ++ch) {
          const double left = directDerivative(L, ch, r, T), right = directDerivative(R, ch, r, 0);
          EXPECT_NEAR(left, right, 1e-7 * (1 + std::abs(left))) << "derivative " << r;
        }
      }
      // Also through evaluate() just left and right of the waypoint.
      const Derivatives dl = P.evaluate(c.times[i] - 1e-9), dr = P.evaluate(c.times[i] + 1e-9);
      EXPECT_LT((dl - dr).cwiseAbs().maxCoeff(), 1e-6 * (1 + dl.cwiseAbs().maxCoeff()));
    }
  }
}

/// A C³ piecewise septic that vanishes at the breaks and has zero derivatives 1..3 at the two
/// ends: an admissible change of a min-snap solution (same waypoints, still at rest).
PiecewisePolynomial randomPerturbation(std::mt19937_64& rng, const std::vector<double>& t) {
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<Derivatives> knot(t.size(), Derivatives::Zero());
  for (std::size_t k = 1; k + 1 < t.size(); ++k) {
    for (int r = 1; r <= 3; ++r) {
      for (int ch = 0; ch < 3; ++ch) knot[k](r, ch) = g(rng);
    }
  }
  std::vector<Coefficients> c;
  for (std::size_t i = 0; i + 1 < t.size(); ++i) {
    c.push_back(hermiteSegment(knot[i], knot[i + 1], t[i + 1] - t[i], 3));
  }
  return PiecewisePolynomial(t, c);
}

TEST(MinSnap, NoAdmissiblePerturbationLowersTheSnapCost) {
  std::mt19937_64 rng(6);
  for (int n : {3, 6}) {
    const Case c = randomCase(rng, n);
    const PolynomialTrajectory sol("sol", minSnapThrough(c.points, c.times));
    const double J = quadratureSnapCost(sol, nullptr, c.times);
    EXPECT_NEAR(snapCost(sol.polynomial()), J, 1e-9 * J);
    for (int trial = 0; trial < 20; ++trial) {
      const PolynomialTrajectory d("delta", randomPerturbation(rng, c.times));
      // The perturbation is admissible: zero at the waypoints, zero end derivatives, C³.
      for (std::size_t k = 0; k < c.times.size(); ++k) {
        ASSERT_LT(d.evaluate(c.times[k]).p.norm(), 1e-9);
      }
      ASSERT_LT(d.evaluate(c.times.front()).v.norm() + d.evaluate(c.times.back()).j.norm(), 1e-9);
      const double Jd = quadratureSnapCost(d, nullptr, c.times);
      for (double eps : {1e-3, 1e-1, 1.0}) {
        const double Jp = quadratureSnapCost(sol, &d, c.times, eps);
        const double Jm = quadratureSnapCost(sol, &d, c.times, -eps);
        EXPECT_GE(Jp, J * (1 - 1e-12));
        EXPECT_GE(Jm, J * (1 - 1e-12));
        // First-order optimality: J(x ± εd) = J ± 2ε⟨x, d⟩ + ε² J(d) with ⟨x, d⟩ = 0.
        const double cross = (Jp - Jm) / (4 * eps);
        EXPECT_LT(std::abs(cross), 1e-7 * std::sqrt(J * Jd)) << "eps " << eps;
        EXPECT_NEAR(Jp - J, eps * eps * Jd, 1e-7 * (J + eps * eps * Jd));
      }
    }
  }
}

TEST(MinSnap, EqualsABruteForceDenseKktSolution) {
  // Mellinger & Kumar's QP over all coefficients: minimise Σ∫ snap², subject to the waypoints,
  // rest at the ends and continuity of derivatives 1..3 only; KKT system solved densely.
  std::mt19937_64 rng(7);
  for (int n : {3, 5}) {
    const Case c = randomCase(rng, n);
    const int S = n - 1, V = 8 * S;
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(V, V);
    std::vector<Eigen::VectorXd> rows;
    std::vector<Eigen::Vector3d> rhs;
    auto deriv = [&](int seg, int r, double tau) {  // row of d^r p/dτ^r in the coefficients
      Eigen::VectorXd a = Eigen::VectorXd::Zero(V);
      for (int k = r; k < 8; ++k) a(8 * seg + k) = factorialRatio(k, r) * std::pow(tau, k - r);
      return a;
    };
    for (int i = 0; i < S; ++i) {
      const double T = c.times[i + 1] - c.times[i];
      for (int j = 4; j < 8; ++j) {
        for (int k = 4; k < 8; ++k) {
          H(8 * i + j, 8 * i + k) =
              factorialRatio(j, 4) * factorialRatio(k, 4) * std::pow(T, j + k - 7) / (j + k - 7);
        }
      }
      rows.push_back(deriv(i, 0, 0.0));
      rhs.push_back(c.points[i]);
      rows.push_back(deriv(i, 0, T));
      rhs.push_back(c.points[i + 1]);
      if (i + 1 < S) {
        for (int r = 1; r <= 3; ++r) {
          rows.push_back(deriv(i, r, T) - deriv(i + 1, r, 0.0));
          rhs.push_back(Eigen::Vector3d::Zero());
        }
      }
    }
    for (int r = 1; r <= 3; ++r) {
      rows.push_back(deriv(0, r, 0.0));
      rhs.push_back(Eigen::Vector3d::Zero());
      rows.push_back(deriv(S - 1, r, c.times[S] - c.times[S - 1]));
      rhs.push_back(Eigen::Vector3d::Zero());
    }
    const int C = static_cast<int>(rows.size());
    Eigen::MatrixXd KKT = Eigen::MatrixXd::Zero(V + C, V + C);
    KKT.topLeftCorner(V, V) = 2 * H;
    for (int q = 0; q < C; ++q) {
      KKT.block(V + q, 0, 1, V) = rows[q].transpose();
      KKT.block(0, V + q, V, 1) = rows[q];
    }
    const PolynomialTrajectory sol("sol", minSnapThrough(c.points, c.times));
    const Eigen::FullPivLU<Eigen::MatrixXd> lu(KKT);
    ASSERT_EQ(lu.rank(), V + C) << "V " << V << " C " << C;
    for (int ax = 0; ax < 3; ++ax) {
      Eigen::VectorXd b = Eigen::VectorXd::Zero(V + C);
      for (int q = 0; q < C; ++q) b(V + q) = rhs[q](ax);
      const Eigen::VectorXd x = lu.solve(b).head(V);
      for (int i = 0; i < S; ++i) {
        const double T = c.times[i + 1] - c.times[i];
        for (double f : {0.1, 0.37, 0.5, 0.9}) {
          const FlatOutput o = sol.evaluate(c.times[i] + f * T);
          const double refP = deriv(i, 0, f * T).dot(x), refS = deriv(i, 4, f * T).dot(x);
          EXPECT_NEAR(o.p(ax), refP, 1e-7 * (1 + std::abs(refP)));
          EXPECT_NEAR(o.s(ax), refS, 1e-6 * (1 + std::abs(refS)));
        }
      }
    }
  }
}

void expectDerivativesMatchFiniteDifferences(const Trajectory& tr) {
  const double h = 1e-5, T = tr.duration();
  for (int n = 1; n < 60; ++n) {
    const double t = T * n / 60.0 + 1e-3;
    const FlatOutput m = tr.evaluate(t - h), o = tr.evaluate(t), p = tr.evaluate(t + h);
    auto near = [&](const Eigen::Vector3d& fd, const Eigen::Vector3d& an, const char* what) {
      EXPECT_LT((fd - an).norm(), 1e-5 * (1 + an.norm())) << what << " at t = " << t;
    };
    near((p.p - m.p) / (2 * h), o.v, "v");
    near((p.v - m.v) / (2 * h), o.a, "a");
    near((p.a - m.a) / (2 * h), o.j, "j");
    near((p.j - m.j) / (2 * h), o.s, "s");
    EXPECT_NEAR((p.heading - m.heading) / (2 * h), o.headingRate,
                1e-5 * (1 + std::abs(o.headingRate)));
  }
}

TEST(MinSnap, DefaultCourseRespectsTheLimitsAndIsUpright) {
  const MinSnapTrajectory tr;
  EXPECT_EQ(tr.name(), "min-snap");
  const MinSnapParams def;
  ASSERT_GE(tr.waypoints().size(), 6u);
  ASSERT_LE(tr.waypoints().size(), 8u);
  double vmax = 0, amax = 0, thrustMax = 0, minUp = 1e9;
  const int M = 4000;
  for (int k = 0; k <= M; ++k) {
    const FlatOutput o = tr.evaluate(tr.duration() * k / M);
    vmax = std::max(vmax, o.v.norm());
    amax = std::max(amax, o.a.norm());
    const Eigen::Vector3d thrust = o.a + Eigen::Vector3d(0, 0, 9.81);
    thrustMax = std::max(thrustMax, thrust.norm());
    minUp = std::min(minUp, thrust.z());
  }
  EXPECT_LE(vmax, def.maxSpeed * (1 + 1e-3));
  EXPECT_LE(amax, def.maxAcceleration * (1 + 1e-3));
  // The tighter limit is met (aggressive): within 1 %.
  EXPECT_GT(std::max(vmax / def.maxSpeed, amax / def.maxAcceleration), 0.99);
  EXPECT_GT(vmax, 2.5);
  EXPECT_LE(thrustMax, 2.0 * 9.81);
  EXPECT_GT(minUp, 0.0);  // thrust always points up
  EXPECT_NEAR(tr.peakSpeed(), vmax, 1e-3 * vmax);
  expectDerivativesMatchFiniteDifferences(tr);
  for (std::size_t i = 0; i < tr.waypoints().size(); ++i) {
    EXPECT_LT((tr.evaluate(tr.waypointTimes()[i]).p - tr.waypoints()[i].p).norm(), 1e-9);
  }
  const FlatOutput s = tr.evaluate(0.0), e = tr.evaluate(tr.duration());
  EXPECT_LT(s.v.norm() + s.a.norm() + s.j.norm() + e.v.norm() + e.a.norm() + e.j.norm(), 1e-9);
}

TEST(MinSnap, TimeRefinementLowersTheCostAtEqualDuration) {
  MinSnapParams p;
  p.duration = 12.0;
  p.timeRefinementIterations = 0;
  const MinSnapTrajectory plain(p);
  p.timeRefinementIterations = 30;
  const MinSnapTrajectory refined(p);
  EXPECT_NEAR(plain.duration(), 12.0, 1e-12);
  EXPECT_NEAR(refined.duration(), 12.0, 1e-12);
  EXPECT_LT(refined.snapCost(), plain.snapCost());
  // And it is a local minimum in the time ratios: moving time between two segments costs.
  std::vector<double> T;
  for (std::size_t i = 0; i + 1 < refined.waypointTimes().size(); ++i) {
    T.push_back(refined.waypointTimes()[i + 1] - refined.waypointTimes()[i]);
  }
  std::vector<Eigen::Vector3d> pts;
  for (const Waypoint& w : refined.waypoints()) pts.push_back(w.p);
  for (std::size_t i = 0; i + 1 < T.size(); ++i) {
    for (double d : {-0.05, 0.05}) {
      std::vector<double> Tn = T;
      Tn[i] += d;
      Tn[i + 1] -= d;
      std::vector<double> t{0.0};
      for (double x : Tn) t.push_back(t.back() + x);
      EXPECT_GT(snapCost(minSnapThrough(pts, t)), refined.snapCost() * (1 - 1e-4));
    }
  }
}

TEST(MinSnap, ExplicitTimesAndWaypointHeadings) {
  MinSnapParams p;
  p.waypoints = {{Eigen::Vector3d(0, 0, 1), 3.0, 10.0},
                 {Eigen::Vector3d(1, 0, 1), -3.0, 11.0},  // +0.28 rad the short way round
                 {Eigen::Vector3d(1, 1, 2), 1.0, 12.5},
                 {Eigen::Vector3d(1, 1, 2), 1.0, 14.0}};  // hover: same point, given times
  const MinSnapTrajectory tr(p);
  const std::vector<double> expected = {0.0, 1.0, 2.5, 4.0};
  ASSERT_EQ(tr.waypointTimes().size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_DOUBLE_EQ(tr.waypointTimes()[i], expected[i]);
    const FlatOutput o = tr.evaluate(expected[i]);
    EXPECT_LT((o.p - p.waypoints[i].p).norm(), 1e-9);
    EXPECT_NEAR(std::remainder(o.heading - *p.waypoints[i].heading, 2 * kPi), 0.0, 1e-9);
  }
  // The short way round: heading stays within [3, 2π − 3] between the first two waypoints.
  for (double t = 0.0; t <= 1.0; t += 0.01) {
    EXPECT_GT(tr.evaluate(t).heading, 2.9);
    EXPECT_LT(tr.evaluate(t).heading, 2 * kPi - 2.9);
  }
  EXPECT_NEAR(tr.evaluate(0.0).headingRate, 0.0, 1e-9);
  EXPECT_NEAR(tr.evaluate(4.0).headingRate, 0.0, 1e-9);
  expectDerivativesMatchFiniteDifferences(tr);
}

TEST(MinSnap, HeadingAlongVelocity) {
  MinSnapParams p;
  p.headingMode = HeadingMode::Velocity;
  const MinSnapTrajectory tr(p);
  expectDerivativesMatchFiniteDifferences(tr);
  double peak = 0.0;
  for (int k = 0; k <= 1000; ++k) {
    peak = std::max(peak, tr.evaluate(tr.duration() * k / 1000).v.head<2>().norm());
  }
  int checked = 0;
  for (int k = 0; k <= 1000; ++k) {
    const FlatOutput o = tr.evaluate(tr.duration() * k / 1000);
    if (o.v.head<2>().norm() < 0.5 * peak) continue;
    ++checked;
    EXPECT_LT(std::abs(std::remainder(o.heading - std::atan2(o.v.y(), o.v.x()), 2 * kPi)), 0.05);
  }
  EXPECT_GT(checked, 300);
  EXPECT_NEAR(tr.evaluate(0.0).headingRate, 0.0, 1e-9);
  EXPECT_NEAR(tr.evaluate(tr.duration()).headingRate, 0.0, 1e-9);
  // The position is the same as with a constant heading.
  p.headingMode = HeadingMode::Constant;
  p.heading = 0.7;
  const MinSnapTrajectory c(p);
  for (int k = 0; k <= 50; ++k) {
    const double t = tr.duration() * k / 50;
    EXPECT_LT((tr.evaluate(t).p - c.evaluate(t).p).norm(), 1e-9);
    EXPECT_LT((tr.evaluate(t).s - c.evaluate(t).s).norm(), 1e-6);
    EXPECT_DOUBLE_EQ(c.evaluate(t).heading, 0.7);
    EXPECT_DOUBLE_EQ(c.evaluate(t).headingRate, 0.0);
  }
}

void expectConfigError(const MinSnapParams& p, const std::string& fragment) {
  try {
    MinSnapTrajectory tr(p);
    FAIL() << "no error for " << fragment;
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(MinSnap, ParametersAreValidated) {
  MinSnapParams p;
  p.maxSpeed = 0.0;
  expectConfigError(p, "maxSpeed");
  p = {};
  p.maxAcceleration = std::nan("");
  expectConfigError(p, "maxAcceleration");
  p = {};
  p.duration = -1.0;
  expectConfigError(p, "duration");
  p = {};
  p.timeRefinementIterations = -1;
  expectConfigError(p, "timeRefinementIterations");
  p = {};
  p.waypoints = {Waypoint{}};
  expectConfigError(p, "at least 2 waypoints");
  p.waypoints = {Waypoint{}, Waypoint{}};
  expectConfigError(p, "coincides");
  p.waypoints = {{Eigen::Vector3d(0, 0, 0), {}, 0.0}, {Eigen::Vector3d(1, 0, 0), {}, {}}};
  expectConfigError(p, "waypoint 1 has no time");
  p.waypoints = {{Eigen::Vector3d(0, 0, 0), {}, 1.0}, {Eigen::Vector3d(1, 0, 0), {}, 1.0}};
  expectConfigError(p, "not after");
  p.waypoints = {{Eigen::Vector3d(0, 0, 0), {}, {}}, {Eigen::Vector3d(1, NAN, 0), {}, {}}};
  expectConfigError(p, "waypoint 1: position is not finite");
  p.waypoints = {{Eigen::Vector3d(0, 0, 0), {}, {}}, {Eigen::Vector3d(1, 0, 0), {}, {}}};
  p.headingMode = HeadingMode::Waypoints;
  expectConfigError(p, "heading at every waypoint");
  p.headingMode = HeadingMode::Auto;
  p.waypoints[0].t = 0.0;
  p.waypoints[1].t = 1.0;
  p.duration = 3.0;
  expectConfigError(p, "duration cannot be combined");
}

// ---------------------------------------------------------------------------------------------
// Waypoint files

class WaypointFile : public ::testing::Test {
 protected:
  std::string write(const std::string& text) {
    const std::string path =
        (std::filesystem::temp_directory_path() /
         ("ommpc_wp_" + std::to_string(::getpid()) + "_" + std::to_string(counter_++) + ".csv"))
            .string();
    std::ofstream(path) << text;
    files_.push_back(path);
    return path;
  }
  void TearDown() override {
    for (const std::string& f : files_) std::filesystem::remove(f);
  }
  void expectError(const std::string& text, const std::string& fragment) {
    const std::string path = write(text);
    try {
      readWaypointFile(path);
      FAIL() << "no error for " << fragment;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(path + fragment), std::string::npos) << e.what();
    }
  }
  std::vector<std::string> files_;
  int counter_ = 0;
};

TEST_F(WaypointFile, ReadsPositionsHeadingsAndTimes) {
  const std::string path =
      write("# a comment\nx, y, z, yaw, t\n0,0,1,0,2\n\n1,0,1.5,0.5,3\n2,1,1,1,5\n");
  const std::vector<Waypoint> w = readWaypointFile(path);
  ASSERT_EQ(w.size(), 3u);
  EXPECT_EQ(w[1].p, Eigen::Vector3d(1, 0, 1.5));
  EXPECT_EQ(*w[2].heading, 1.0);
  EXPECT_EQ(*w[0].t, 2.0);
  MinSnapParams p;
  p.waypoints = w;
  const MinSnapTrajectory tr(p);
  EXPECT_DOUBLE_EQ(tr.duration(), 3.0);
  EXPECT_NEAR(tr.evaluate(1.0).heading, 0.5, 1e-9);  // HeadingMode::Auto uses the headings
}

TEST_F(WaypointFile, ErrorsNameFileAndLine) {
  expectError("x,y\n0,0\n1,1\n", ":1: missing required column 'z'");
  expectError("x,y,z,speed\n0,0,0,1\n1,1,1,1\n", ":1: unknown column 'speed'");
  expectError("x,y,z,p.x\n0,0,0,0\n1,1,1,1\n", ":1: duplicate column");
  expectError("x,y,z\n0,0,0\n", ": 1 waypoint(s); at least 2 are needed");
  expectError("x,y,z,t\n0,0,0,0\n1,0,0,1\n2,0,0,1\n", ":4: time 1 is not after");
  expectError("x,y,z\n0,0,0\n\n0,0,0\n", ":4: waypoint coincides");
  expectError("x,y,z\n0,0,0\n1,zero,0\n", ":3: column 'y': 'zero' is not a number");
  expectError("x,y,z\n0,0,0\n1,0\n", ":3: 2 field(s), expected 3");
  try {
    readWaypointFile("/nonexistent/ommpc/waypoints.csv");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/ommpc/waypoints.csv: cannot open"),
              std::string::npos)
        << e.what();
  }
}

TEST_F(WaypointFile, TheExampleFileGivesAFeasibleTrajectory) {
  const std::filesystem::path file =
      std::filesystem::path(__FILE__).parent_path().parent_path().parent_path() / "examples" /
      "trajectories" / "waypoints.csv";
  MinSnapParams p;
  p.waypoints = readWaypointFile(file.string());
  EXPECT_GE(p.waypoints.size(), 4u);
  const MinSnapTrajectory tr(p);
  EXPECT_LE(tr.peakSpeed(), p.maxSpeed * (1 + 1e-3));
  EXPECT_LE(tr.peakAcceleration(), p.maxAcceleration * (1 + 1e-3));
}

}  // namespace
}  // namespace ommpc::reference
