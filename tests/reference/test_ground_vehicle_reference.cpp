// The ground-vehicle reference: it satisfies the model (ṗ_xy = α d v_x and ψ̇ = β ω_z by finite
// differences on several surfaces), its one-step Euler defect is O(Δt²), the 3-D speed along
// the surface is the commanded speed, the duration matches closed forms (plane, constant slope,
// ramp), the heading is continuous, sampling does not allocate, and bad input is an error.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <new>
#include <numbers>
#include <ommpc/errors.hpp>
#include <ommpc/models/ground_vehicle.hpp>
#include <ommpc/reference/ground_vehicle_reference.hpp>
#include <ommpc/surfaces/analytic.hpp>
#include <string>
#include <vector>

#include "support/count_allocations.hpp"

namespace ommpc::reference {
namespace {

using models::GroundVehicle;
using Ref = GroundVehicleReference;
constexpr double kPi = std::numbers::pi;
constexpr double kSpeed = 2.4;  // the paper's v_x^d

GroundVehicle vehicle(const std::string& surface) {
  if (surface == "saddle-20") {  // the saddle on a box the figure eight fits in
    surfaces::SaddleParams p;
    p.domain = surfaces::squareBox(-20.0, 20.0);
    return GroundVehicle(Surface(std::make_shared<surfaces::SaddleSurface>(p)));
  }
  return GroundVehicle(Surface(surfaces::makeAnalyticSurface(surface)));
}

struct Case {
  std::string surface, path;
  double ramp = 0.0;
};

std::vector<Case> cases() {
  return {{"road", "road-loop", 0.0},
          {"hills", "figure-eight", 2.0},
          {"hills", "s-curve", 0.0},
          {"saddle-20", "figure-eight", 0.0},
          {"plane", "s-curve", 1.5}};
}

// The reference of each case, built once for all tests (construction integrates s(t)).
const Ref& make(const Case& c) {
  static std::map<std::string, std::unique_ptr<const Ref>> cache;
  const std::string key = c.surface + "/" + c.path + "/" + std::to_string(c.ramp);
  std::unique_ptr<const Ref>& r = cache[key];
  if (!r) {
    Ref::Options o;
    o.rampUpTime = c.ramp;
    r = std::make_unique<const Ref>(makePath(c.path), vehicle(c.surface), kSpeed, o);
  }
  return *r;
}

// Times strictly inside (0, duration), away from the ends by `margin`.
std::vector<double> times(const Ref& r, int n, double margin) {
  std::vector<double> t;
  for (int i = 0; i < n; ++i) t.push_back(margin + (r.duration() - 2 * margin) * (i + 0.29) / n);
  return t;
}

TEST(GroundVehicleReference, SatisfiesTheModel) {
  for (const Case& c : cases()) {
    SCOPED_TRACE(c.surface + " / " + c.path);
    const Ref& r = make(c);
    const GroundVehicle& m = r.model();
    for (double t : times(r, 80, 0.01)) {
      Ref::Point x, xa, xb;
      Ref::Input u, ua, ub;
      const double h = 1e-4;
      r.sample(t, x, u);
      r.sample(t - h, xa, ua);
      r.sample(t + h, xb, ub);
      const GroundVehicle::Flow f = m.flow(x, u);  // (α d v_x, β ω_z)
      const Eigen::Vector2d pDot = (xb.get<"p">().xy() - xa.get<"p">().xy()) / (2 * h);
      const double psiDot = (r.heading(t + h) - r.heading(t - h)) / (2 * h);
      EXPECT_LT((pDot - f.head<2>()).norm(), 1e-7 * kSpeed) << "t = " << t;
      EXPECT_NEAR(psiDot, f[2], 1e-7) << "t = " << t;
      // the pieces: α d v_x with d along the heading, and ψ̇ = β ω_z
      const Eigen::Vector2d g = m.surface().local(x.get<"p">()).gradient;
      const double psi = x.get<"R">().radians();
      const Eigen::Vector2d d(std::cos(psi), std::sin(psi));
      const double alpha = 1.0 / std::sqrt(1.0 + std::pow(g.dot(d), 2));
      const double beta = 1.0 / std::sqrt(1.0 + g.squaredNorm());
      EXPECT_LT((pDot - alpha * u[0] * d).norm(), 1e-7 * kSpeed) << "t = " << t;
      EXPECT_NEAR(psiDot, beta * u[1], 1e-7) << "t = " << t;
      // the state lies on the surface
      EXPECT_NO_THROW(m.manifold().validate(x));
      EXPECT_NEAR(x.get<"p">().z(), m.surface().function().height(x.get<"p">().xy()), 1e-12);
      EXPECT_NEAR(u[0], r.speedAt(t), 1e-15);
    }
  }
}

TEST(GroundVehicleReference, OneStepDefectIsSecondOrder) {
  for (const Case& c : cases()) {
    SCOPED_TRACE(c.surface + " / " + c.path);
    const Ref& r = make(c);
    const GroundVehicle& m = r.model();
    auto defect = [&](double dt) {
      double sum = 0.0;
      for (double t : times(r, 40, 0.5)) {
        Ref::Point x0, x1;
        Ref::Input u0, u1;
        r.sample(t, x0, u0);
        r.sample(t + dt, x1, u1);
        const Ref::Point pred = m.manifold().oplus(x0, dt * m.flow(x0, u0));
        sum += m.manifold().boxminus(x1, pred).norm();
      }
      return sum;
    };
    const double d1 = defect(0.02), d2 = defect(0.01), d3 = defect(0.005);
    EXPECT_GT(d1, 1e-6);
    EXPECT_NEAR(d1 / d2, 4.0, 0.3);
    EXPECT_NEAR(d2 / d3, 4.0, 0.3);
  }
}

TEST(GroundVehicleReference, SpeedAlongTheSurfaceIsTheCommandedSpeed) {
  for (const Case& c : cases()) {
    SCOPED_TRACE(c.surface + " / " + c.path);
    const Ref& r = make(c);
    for (double t : times(r, 60, 0.01)) {
      const double h = 1e-4;
      const Eigen::Vector3d v = (r.position3d(t + h) - r.position3d(t - h)) / (2 * h);
      EXPECT_NEAR(v.norm(), r.speedAt(t), 1e-7 * kSpeed) << "t = " << t;
      if (t > c.ramp) {
        EXPECT_NEAR(r.speedAt(t), kSpeed, 1e-15);
      }
      // and it points along the body x axis
      Ref::Point x;
      Ref::Input u;
      r.sample(t, x, u);
      const Eigen::Vector3d xb = r.model().bodyAxes(x).col(0);
      if (v.norm() > 1e-3) {
        EXPECT_LT((v.normalized() - xb).norm(), 1e-6) << "t = " << t;
      }
    }
  }
}

TEST(GroundVehicleReference, DurationMatchesClosedForms) {
  // Plane: α = 1, so T = L / v; with a ramp T = L / v + T_ramp / 2 (∫ w = 1/2).
  const Path2dPtr s = makePath("s-curve");
  const GroundVehicle plane = vehicle("plane");
  EXPECT_NEAR(Ref(s, plane, kSpeed).duration(), s->length() / kSpeed, 1e-9);
  Ref::Options o;
  o.rampUpTime = 3.0;
  EXPECT_NEAR(Ref(s, plane, kSpeed, o).duration(), s->length() / kSpeed + 1.5, 1e-9);
  // A straight line up a constant slope of grade g: α = 1/√(1 + g²).
  surfaces::SlopeParams sp = surfaces::SlopeParams::fromPercent(30.0, 0.4);
  const GroundVehicle slope(Surface(std::make_shared<surfaces::SlopeSurface>(sp)));
  const Eigen::Vector2d dir(std::cos(0.4), std::sin(0.4));
  const Path2dPtr line = std::make_shared<const Path2d>(
      std::vector<Eigen::Vector2d>{-20 * dir, 20 * dir}, false, "up");
  const Ref up(line, slope, kSpeed);
  EXPECT_NEAR(up.duration(), 40.0 * std::sqrt(1.0 + 0.09) / kSpeed, 1e-9);
  // The 3-D distance travelled is v T.
  EXPECT_NEAR((up.position3d(up.duration()) - up.position3d(0.0)).norm(), kSpeed * up.duration(),
              1e-9);
}

TEST(GroundVehicleReference, LoopsStartAndEnd) {
  const Path2dPtr loop = makePath("road-loop");
  const GroundVehicle road = vehicle("road");
  Ref::Options o;
  o.loops = 2;
  o.startArcLength = 0.25 * loop->length() + 3.0 * loop->length();  // wrapped
  o.tableDt = 0.04;  // a coarser table than the default
  const Ref r(loop, road, kSpeed, o);
  EXPECT_NEAR(r.startArcLength(), 0.25 * loop->length(), 1e-9);
  EXPECT_NEAR(r.endArcLength() - r.startArcLength(), 2 * loop->length(), 1e-9);
  // back where it started, two turns later
  EXPECT_LT((r.position3d(r.duration()) - r.position3d(0.0)).norm(), 1e-9);
  EXPECT_NEAR(r.heading(r.duration()) - r.heading(0.0), 4 * kPi, 1e-9);
  EXPECT_NEAR(r.arcLength(r.duration()), r.endArcLength(), 1e-12);
  EXPECT_LT((r.position3d(0.0).head<2>() - loop->position(0.25 * loop->length())).norm(), 1e-12);

  // At and after the end: hold the end state, zero input. Before 0: the start state.
  Ref::Point xe, xl, x0, xm;
  Ref::Input ue, ul, u0, um;
  r.sample(r.duration(), xe, ue);
  r.sample(r.duration() + 10.0, xl, ul);
  r.sample(0.0, x0, u0);
  r.sample(-1.0, xm, um);
  EXPECT_EQ(ue, Ref::Input::Zero());
  EXPECT_EQ(ul, Ref::Input::Zero());
  EXPECT_EQ(xe.get<"p">().position(), xl.get<"p">().position());
  EXPECT_EQ(x0.get<"p">().position(), xm.get<"p">().position());
  EXPECT_EQ(u0, um);
  EXPECT_NEAR(u0[0], kSpeed, 1e-15);
  // just before the end it is still moving, and arrives continuously
  Ref::Point xb;
  Ref::Input ub;
  r.sample(r.duration() - 1e-6, xb, ub);
  EXPECT_NEAR(ub[0], kSpeed, 1e-15);
  EXPECT_LT((xb.get<"p">().position() - xe.get<"p">().position()).norm(), 1e-5);

  // An open path runs from the start arc length to its end.
  const Path2dPtr s = makePath("s-curve");
  Ref::Options os;
  os.startArcLength = 10.0;
  os.rampUpTime = 2.0;
  const Ref ro(s, vehicle("hills"), kSpeed, os);
  EXPECT_LT((ro.position3d(ro.duration()).head<2>() - s->waypoints().back()).norm(), 1e-9);
  EXPECT_LT((ro.position3d(0.0).head<2>() - s->position(10.0)).norm(), 1e-12);
  Ref::Point xs;
  Ref::Input us;
  ro.sample(0.0, xs, us);
  EXPECT_EQ(us[0], 0.0);  // the ramp starts from rest
  EXPECT_EQ(us[1], 0.0);
}

TEST(GroundVehicleReference, RampIsSmoothAndMonotone) {
  Ref::Options o;
  o.rampUpTime = 2.0;
  const Ref r(makePath("figure-eight"), vehicle("hills"), kSpeed, o);
  double previous = -1.0;
  for (int i = 0; i <= 200; ++i) {
    const double t = 2.2 * i / 200.0;
    const double v = r.speedAt(t);
    EXPECT_GE(v, previous);
    EXPECT_LE(v, kSpeed);
    previous = v;
    if (i > 0 && t < 2.0) {  // dv/dt from the smooth step, continuous and bounded
      const double h = 1e-5;
      const double a = (r.speedAt(t + h) - r.speedAt(t - h)) / (2 * h);
      EXPECT_LE(a, 1.875 * kSpeed / 2.0 + 1e-6);  // max of w' is 15/8
    }
  }
  EXPECT_EQ(r.speedAt(0.0), 0.0);
  EXPECT_EQ(r.speedAt(2.0), kSpeed);
}

TEST(GroundVehicleReference, HeadingNeverJumps) {
  for (const Case& c : cases()) {
    SCOPED_TRACE(c.surface + " / " + c.path);
    const Ref& r = make(c);
    const double dt = 0.02;
    const int n = static_cast<int>(r.duration() / dt);
    std::vector<double> psi(n + 1);
    double maxRate = 0.0;
    for (int i = 0; i <= n; ++i) {
      const Ref::Full f = r.sampleFull(i * dt);
      maxRate = std::max(maxRate, std::abs(f.beta * f.u[1]));  // |ψ̇|
      psi[i] = f.heading;
      EXPECT_NEAR(wrapAngle(f.heading - f.x.get<"R">().radians()), 0.0, 1e-12);
    }
    for (int i = 1; i <= n; ++i) {
      EXPECT_LE(std::abs(psi[i] - psi[i - 1]), 1.2 * maxRate * dt + 1e-9) << "t = " << i * dt;
    }
    EXPECT_LT(maxRate, 1.0);  // drivable: |ψ̇| < 1 rad/s at 2.4 m/s
  }
}

TEST(GroundVehicleReference, SampleDoesNotAllocate) {
  const Ref& r = make(cases()[0]);
  Ref::Point x;
  Ref::Input u;
  double sum = 0.0;
  const long before = g_allocations.load();
  for (int i = 0; i < 2000; ++i) {
    r.sample(-1.0 + (r.duration() + 2.0) * i / 2000.0, x, u);
    r(0.5 * i, x, u);  // the controller's callable
    sum += u[0] + x.get<"p">().z();
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_TRUE(std::isfinite(sum));
}

TEST(GroundVehicleReference, PathOutsideTheDomainIsADomainError) {
  // The default saddle is 20 m × 20 m; the figure eight spans ±13 m.
  try {
    Ref r(makePath("figure-eight"), vehicle("saddle"), kSpeed);
    FAIL() << "no exception";
  } catch (const DomainError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("figure-eight"), std::string::npos) << m;
    EXPECT_NE(m.find("arc length s = "), std::string::npos) << m;
    EXPECT_NE(m.find("saddle"), std::string::npos) << m;
    EXPECT_NE(m.find("outside the domain"), std::string::npos) << m;
  }
  // fits on the larger box
  EXPECT_NO_THROW(Ref(makePath("figure-eight"), vehicle("saddle-20"), kSpeed));
}

TEST(GroundVehicleReference, BadArgumentsAreConfigErrors) {
  const Path2dPtr p = makePath("s-curve");
  const GroundVehicle g = vehicle("plane");
  auto expectError = [](const std::function<void()>& f, const std::string& part) {
    try {
      f();
      ADD_FAILURE() << "no exception for " << part;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
  };
  for (double v : {0.0, -2.4, std::nan(""), std::numeric_limits<double>::infinity()}) {
    expectError([&] { Ref(p, g, v); }, "speed");
  }
  expectError([&] { Ref(nullptr, g, kSpeed); }, "null");
  Ref::Options o;
  o.loops = 2;
  expectError([&] { Ref(p, g, kSpeed, o); }, "open");
  o = {};
  o.loops = 0;
  expectError([&] { Ref(makePath("road-loop"), g, kSpeed, o); }, "loops");
  o = {};
  o.startArcLength = p->length();
  expectError([&] { Ref(p, g, kSpeed, o); }, "startArcLength");
  o = {};
  o.rampUpTime = -1.0;
  expectError([&] { Ref(p, g, kSpeed, o); }, "rampUpTime");
  o = {};
  o.tableDt = 0.0;
  expectError([&] { Ref(p, g, kSpeed, o); }, "tableDt");
  o = {};
  o.domainCheckStep = std::nan("");
  expectError([&] { Ref(p, g, kSpeed, o); }, "domainCheckStep");
}

}  // namespace
}  // namespace ommpc::reference
