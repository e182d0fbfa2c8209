// The built-in trajectories: the registry, the flat outputs' derivatives against finite
// differences, start and end at rest, clamping, the geometric properties each one promises,
// parameter validation, and evaluate() without heap allocation.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <new>
#include <ommpc/errors.hpp>
#include <ommpc/reference/library.hpp>
#include <random>
#include <string>

#include "support/count_allocations.hpp"

namespace ommpc::reference {
namespace {

constexpr double kPi = 3.14159265358979323846;
const Eigen::Vector3d kGravity(0.0, 0.0, -9.81);

TEST(Registry, NamesAndUnknownName) {
  const std::vector<std::string> names = libraryNames();
  const std::vector<std::string> expected = {
      "helix-flips", "vertical-circle-flips", "accelerating-circle", "hover", "step", "polynomial"};
  EXPECT_EQ(names, expected);
  for (const std::string& n : names) {
    const TrajectoryPtr t = makeLibraryTrajectory(n);
    ASSERT_TRUE(t);
    EXPECT_EQ(t->name(), n);
    EXPECT_GT(t->duration(), 0.0);
  }
  try {
    makeLibraryTrajectory("loop-the-loop");
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("loop-the-loop"), std::string::npos) << msg;
    for (const std::string& n : names) EXPECT_NE(msg.find(n), std::string::npos) << msg;
  }
}

// Each derivative of the flat output against a central difference of the one below it.
TEST(Library, DerivativesMatchFiniteDifferences) {
  for (const std::string& n : libraryNames()) {
    const TrajectoryPtr traj = makeLibraryTrajectory(n);
    const double T = traj->duration();
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> ut(0.01, T - 0.01);
    const double h = 1e-5;
    for (int i = 0; i < 150; ++i) {
      const double t = ut(rng);
      if (n == "step" && std::abs(t - 1.0) < 2 * h) continue;  // the step itself
      const FlatOutput f = traj->evaluate(t);
      const FlatOutput a = traj->evaluate(t + h), b = traj->evaluate(t - h);
      auto check = [&](const Eigen::Vector3d& d, const Eigen::Vector3d& hi,
                       const Eigen::Vector3d& lo, const char* what) {
        const Eigen::Vector3d fd = (hi - lo) / (2 * h);
        EXPECT_LE((fd - d).norm(), 1e-6 * (1.0 + d.norm()) + 1e-10 * hi.norm() / h)
            << n << " " << what << " at t = " << t;
      };
      check(f.v, a.p, b.p, "v = ṗ");
      check(f.a, a.v, b.v, "a = v̇");
      check(f.j, a.a, b.a, "j = ȧ");
      check(f.s, a.j, b.j, "s = j̇");
      EXPECT_NEAR(f.headingRate, (a.heading - b.heading) / (2 * h), 1e-6) << n << " t = " << t;
    }
  }
}

// A time-scaled trajectory is the base at s·t with each derivative consistent with its own
// position (finite differences of the scaled p), its duration T/s and its name base@s.
TEST(Library, TimeScaledDerivativesMatchFiniteDifferences) {
  for (const double scale : {0.5, 1.4, 2.0}) {
    const TrajectoryPtr base = makeLibraryTrajectory("helix-flips");
    const TimeScaled traj(base, scale);
    EXPECT_EQ(traj.name(), "helix-flips@" + std::string(scale == 0.5   ? "0.5"
                                                        : scale == 1.4 ? "1.4"
                                                                       : "2"));
    EXPECT_DOUBLE_EQ(traj.duration(), base->duration() / scale);
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> ut(0.01, traj.duration() - 0.01);
    const double h = 1e-5;
    for (int i = 0; i < 100; ++i) {
      const double t = ut(rng);
      const FlatOutput f = traj.evaluate(t), a = traj.evaluate(t + h), b = traj.evaluate(t - h);
      EXPECT_LE((f.p - base->evaluate(scale * t).p).norm(), 1e-15);
      auto check = [&](const Eigen::Vector3d& d, const Eigen::Vector3d& hi,
                       const Eigen::Vector3d& lo, const char* what) {
        const Eigen::Vector3d fd = (hi - lo) / (2 * h);
        EXPECT_LE((fd - d).norm(), 1e-6 * (1.0 + d.norm()) + 1e-10 * hi.norm() / h)
            << "scale " << scale << " " << what << " at t = " << t;
      };
      check(f.v, a.p, b.p, "v = ṗ");
      check(f.a, a.v, b.v, "a = v̇");
      check(f.j, a.a, b.a, "j = ȧ");
      check(f.s, a.j, b.j, "s = j̇");
      EXPECT_NEAR(f.headingRate, (a.heading - b.heading) / (2 * h), 1e-6);
    }
  }
  EXPECT_THROW(TimeScaled(nullptr, 1.0), ConfigError);
  EXPECT_THROW(TimeScaled(makeLibraryTrajectory("hover"), 0.0), ConfigError);
  EXPECT_THROW(TimeScaled(makeLibraryTrajectory("hover"), std::nan("")), ConfigError);
}

TEST(Library, ClampedOutsideTheInterval) {
  for (const std::string& n : libraryNames()) {
    const TrajectoryPtr traj = makeLibraryTrajectory(n);
    const FlatOutput a = traj->evaluate(-1.0), b = traj->evaluate(0.0);
    const FlatOutput c = traj->evaluate(traj->duration() + 5.0),
                     d = traj->evaluate(traj->duration());
    EXPECT_EQ(a.p, b.p) << n;
    EXPECT_EQ(a.v, b.v) << n;
    EXPECT_EQ(a.heading, b.heading) << n;
    EXPECT_EQ(c.p, d.p) << n;
    EXPECT_EQ(c.v, d.v) << n;
    EXPECT_EQ(c.s, d.s) << n;
    const FlatOutput e = traj->evaluate(std::nan(""));
    EXPECT_TRUE(e.p.allFinite()) << n;
  }
}

// Smooth start from hover and (except the accelerating circle) smooth end at rest.
TEST(Library, StartAndEndAtRest) {
  for (const std::string& n : libraryNames()) {
    const TrajectoryPtr traj = makeLibraryTrajectory(n);
    for (double t : {0.0, traj->duration()}) {
      if (n == "accelerating-circle" && t > 0.0) continue;  // ends at 5 m/s on purpose
      const FlatOutput f = traj->evaluate(t);
      EXPECT_LE(f.v.norm() + f.a.norm() + f.j.norm() + f.s.norm(), 1e-9) << n << " t = " << t;
      EXPECT_LE(std::abs(f.headingRate), 1e-9) << n;
    }
  }
}

TEST(Library, FlipsStayOnTheirCircles) {
  const VerticalCircleFlips vc;
  const auto& p = vc.params();
  EXPECT_GE(vc.duration(), 10.0);
  EXPECT_LE(vc.duration(), 20.0);
  for (double t = 0.0; t <= vc.duration(); t += 0.01) {
    const FlatOutput f = vc.evaluate(t);
    EXPECT_NEAR((f.p - p.centre).norm(), p.radius, 1e-12) << t;
    EXPECT_NEAR(f.p.y(), p.centre.y(), 1e-12) << t;  // pitch loops: in the x–z plane (ψ = 0)
  }
  // the thrust vector a − g points down over the top (|a| > g there)
  const double tTop = p.hoverTime + p.rampTime + kPi / p.loopRate * 3.0;
  double best = 1.0;
  for (double t = tTop - 0.5; t < tTop + 0.5; t += 1e-3) {
    const FlatOutput f = vc.evaluate(t);
    best = std::min(best, (f.a - kGravity).normalized().z());
  }
  EXPECT_LE(best, -0.999);

  const HelixFlips hx;
  EXPECT_GE(hx.duration(), 10.0);
  EXPECT_LE(hx.duration(), 20.0);
  // the loop plane turns: the largest horizontal offset from the centre in the first and in
  // the last loops points in directions planeTurn apart (up to the slow turn within a loop)
  auto widest = [&](double t0, double t1) {
    Eigen::Vector2d best = Eigen::Vector2d::Zero();
    for (double t = t0; t < t1; t += 1e-3) {
      const Eigen::Vector2d d = (hx.evaluate(t).p - hx.params().centre).head<2>();
      if (d.norm() > best.norm()) best = d;
    }
    return best;
  };
  const double loopTime = 2.0 * kPi / hx.params().loopRate;
  const double t0 = hx.params().hoverTime + hx.params().rampTime;
  const double t1 = hx.duration() - t0;
  const Eigen::Vector2d d0 = widest(t0, t0 + loopTime), d1 = widest(t1 - loopTime, t1);
  const double turn = std::atan2(d0.x() * d1.y() - d0.y() * d1.x(), d0.dot(d1));
  const double line = std::abs(turn) > 0.5 * kPi ? kPi - std::abs(turn) : std::abs(turn);
  EXPECT_NEAR(line, hx.params().planeTurn, 0.4);  // offsets ±h(θ): compare lines
  // and the centre climbs in the middle
  double zmax = -1e9;
  for (double t = 0.0; t < hx.duration(); t += 0.01) zmax = std::max(zmax, hx.evaluate(t).p.z());
  EXPECT_GE(zmax, hx.params().centre.z() + hx.params().radius + 0.5 * hx.params().climb);
}

TEST(Library, AcceleratingCircle) {
  const AcceleratingCircle ac;
  const auto& p = ac.params();
  EXPECT_EQ(p.radius, 1.3);
  const double T = ac.duration();
  for (double t = 0.0; t <= T; t += 0.05) {
    const FlatOutput f = ac.evaluate(t);
    EXPECT_NEAR((f.p - p.centre).norm(), p.radius, 1e-12);
    EXPECT_NEAR(f.p.z(), p.centre.z(), 1e-15);
  }
  const double tb = ac.brakeStart();
  const FlatOutput top = ac.evaluate(tb);
  EXPECT_NEAR(top.v.norm(), 5.0, 1e-9);
  EXPECT_GE(top.a.norm(), 1.9 * 9.81);  // ≈ 2 g centripetal
  // then braking to rest on the circle: at rest at the end, never backwards
  const FlatOutput end = ac.evaluate(T);
  EXPECT_LE(end.v.norm(), 1e-9);
  EXPECT_LE(end.a.norm(), 1e-9);
  double vmax = 0.0;
  for (double t = tb; t <= T; t += 0.01) {
    const FlatOutput f = ac.evaluate(t);
    const Eigen::Vector3d tangent(-(f.p.y() - p.centre.y()), f.p.x() - p.centre.x(), 0.0);
    EXPECT_GE(f.v.dot(tangent), -1e-9) << t;
    vmax = std::max(vmax, f.v.norm());
  }
  EXPECT_LE(vmax, 5.0 + 0.5 * ac.tangentialAcceleration() * p.brakeRamp + 1e-9);
  AcceleratingCircle::Params np = p;
  np.brakeDeceleration = 0.0;  // no braking: ends moving at maxSpeed
  const AcceleratingCircle moving(np);
  EXPECT_NEAR(moving.evaluate(moving.duration()).v.norm(), 5.0, 1e-9);
  // speed linear in time after the ramp
  const double t1 = p.hoverTime + p.rampTime + 0.5, t2 = tb - 0.5;
  const double s1 = ac.evaluate(t1).v.norm(), s2 = ac.evaluate(t2).v.norm();
  EXPECT_NEAR((s2 - s1) / (t2 - t1), ac.tangentialAcceleration(), 1e-9);
  const double tm = 0.5 * (t1 + t2);
  EXPECT_NEAR(ac.evaluate(tm).v.norm(), 0.5 * (s1 + s2), 1e-9);
  // along-path heading: the body x axis follows the velocity
  const FlatOutput mid = ac.evaluate(tm);
  EXPECT_NEAR(std::remainder(mid.heading - std::atan2(mid.v.y(), mid.v.x()), 2 * kPi), 0.0, 1e-9);
}

TEST(Library, HoverAndStep) {
  const Hover hv;
  for (double t : {0.0, 1.0, 4.9}) {
    const FlatOutput f = hv.evaluate(t);
    EXPECT_EQ(f.p, hv.params().position);
    EXPECT_EQ(f.v.norm() + f.a.norm(), 0.0);
  }
  const Step st;
  const auto& p = st.params();
  EXPECT_EQ(st.evaluate(p.stepTime - 1e-9).p, p.position);
  EXPECT_EQ(st.evaluate(p.stepTime).p, Eigen::Vector3d(p.position + p.step));
  EXPECT_EQ(st.evaluate(p.stepTime + 1e-9).v.norm(), 0.0);
}

TEST(Library, PolynomialIsModerate) {
  const Polynomial poly;
  double vmax = 0.0, tilt = 0.0;
  for (double t = 0.0; t <= poly.duration(); t += 0.01) {
    const FlatOutput f = poly.evaluate(t);
    vmax = std::max(vmax, f.v.norm());
    tilt = std::max(tilt, std::acos((f.a - kGravity).normalized().z()));
  }
  EXPECT_GE(vmax, 2.0);
  EXPECT_LE(vmax, 3.0);
  EXPECT_LE(tilt, 30.0 * kPi / 180.0);
  const auto& p = poly.params();
  EXPECT_LE((poly.evaluate(poly.duration()).p - (p.start + p.displacement)).norm(), 1e-12);
  EXPECT_LE((poly.evaluate(0.0).p - p.start).norm(), 1e-15);
}

TEST(Library, ParametersAreValidated) {
  auto expectError = [](auto make, const char* field) {
    try {
      make();
      ADD_FAILURE() << "expected ConfigError for " << field;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  const double nan = std::nan("");
  {
    HelixFlips::Params p;
    p.radius = nan;
    expectError([&] { HelixFlips h(p); }, "radius");
    p = {};
    p.loops = 0;
    expectError([&] { HelixFlips h(p); }, "loops");
    p = {};
    p.rampTime = -1.0;
    expectError([&] { HelixFlips h(p); }, "rampTime");
    p = {};
    p.centre.x() = nan;
    expectError([&] { HelixFlips h(p); }, "centre");
    p = {};
    p.loops = 1;
    p.rampTime = 5.0;
    expectError([&] { HelixFlips h(p); }, "rampTime");
    p = {};
    p.climb = std::numeric_limits<double>::infinity();
    expectError([&] { HelixFlips h(p); }, "climb");
  }
  {
    VerticalCircleFlips::Params p;
    p.loopRate = 0.0;
    expectError([&] { VerticalCircleFlips v(p); }, "loopRate");
    p = {};
    p.hoverTime = nan;
    expectError([&] { VerticalCircleFlips v(p); }, "VerticalCircleFlips");
  }
  {
    AcceleratingCircle::Params p;
    p.maxSpeed = -5.0;
    expectError([&] { AcceleratingCircle a(p); }, "maxSpeed");
    p = {};
    p.rampTime = 20.0;
    expectError([&] { AcceleratingCircle a(p); }, "rampTime");
    p = {};
    p.radius = nan;
    expectError([&] { AcceleratingCircle a(p); }, "radius");
  }
  {
    Hover::Params p;
    p.duration = -1.0;
    expectError([&] { Hover h(p); }, "duration");
    Step::Params s;
    s.stepTime = 10.0;
    expectError([&] { Step st(s); }, "stepTime");
    s = {};
    s.step.z() = nan;
    expectError([&] { Step st(s); }, "step");
    Polynomial::Params q;
    q.duration = 0.0;
    expectError([&] { Polynomial pl(q); }, "duration");
    q = {};
    q.bump.y() = nan;
    expectError([&] { Polynomial pl(q); }, "bump");
  }
  expectError(
      [] {
        makeFormulaTrajectory("f", std::nan(""),
                              [](const TimeJet&, TimeJet&, TimeJet&, TimeJet&, TimeJet&) {});
      },
      "duration");
}

TEST(Library, EvaluateDoesNotAllocate) {
  std::vector<TrajectoryPtr> all;
  for (const std::string& n : libraryNames()) all.push_back(makeLibraryTrajectory(n));
  const TrajectoryPtr formula = makeFormulaTrajectory(
      "formula", 2.0, [](const TimeJet& t, TimeJet& x, TimeJet& y, TimeJet& z, TimeJet& psi) {
        x = cos(t);
        y = sin(t);
        z = 1.0 + 0.1 * t * t;
        psi = atan2(y, x);
      });
  all.push_back(formula);
  double sum = 0.0;
  const long before = g_allocations.load();
  for (const TrajectoryPtr& t : all) {
    for (int i = 0; i < 500; ++i) sum += t->evaluate(i * 0.031).s.norm();
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_TRUE(std::isfinite(sum));
}

TEST(Library, FormulaTrajectoryGivesExactDerivatives) {
  const TrajectoryPtr tr = makeFormulaTrajectory(
      "spiral", 3.0, [](const TimeJet& t, TimeJet& x, TimeJet& y, TimeJet& z, TimeJet& psi) {
        x = 2.0 * cos(1.5 * t);
        y = 2.0 * sin(1.5 * t);
        z = 0.5 * t;
        psi = 0.3 * t;
      });
  EXPECT_EQ(tr->name(), "spiral");
  const FlatOutput f = tr->evaluate(1.0);
  EXPECT_NEAR(f.s.x(), 2.0 * std::pow(1.5, 4) * std::cos(1.5), 1e-12);
  EXPECT_NEAR(f.j.y(), -2.0 * std::pow(1.5, 3) * std::cos(1.5), 1e-12);
  EXPECT_NEAR(f.v.z(), 0.5, 1e-15);
  EXPECT_NEAR(f.headingRate, 0.3, 1e-15);
}

}  // namespace
}  // namespace ommpc::reference
