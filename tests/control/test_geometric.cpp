// The geometric SE(3) controller (Lee, Leok, McClamroch 2010) with flatness feed-forward:
// parameter validation, feed-forward consistency at zero error, the attitude error function and
// its restoring sign, NED = converted ENU, closed loops on the ideal plant (hover recovery,
// polynomial, vertical-circle flips in both heading modes, integral action), no heap allocation
// in a step, and non-finite input.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <iostream>
#include <new>
#include <ommpc/control/geometric.hpp>
#include <ommpc/errors.hpp>
#include <ommpc/reference/flatness.hpp>
#include <ommpc/reference/library.hpp>
#include <ommpc/reference/registry.hpp>
#include <ommpc/sim/quadrotor_plant.hpp>
#include <random>
#include <string>

#include "support/count_allocations.hpp"

namespace ommpc {
namespace {

using control::GeometricController;
using models::Quadrotor;
using reference::FlatOutput;
using reference::QuadrotorReference;
using reference::Trajectory;
using reference::TrajectoryPtr;
using Point = Quadrotor::Point;
using Input = Quadrotor::Input;
using Params = GeometricController::Params;
using HeadingMode = GeometricController::HeadingMode;

constexpr double kPi = 3.14159265358979323846;

double angleBetween(const Eigen::Matrix3d& A, const Eigen::Matrix3d& B) {
  return so3::logMatrix(A.transpose() * B).norm();
}

const QuadrotorReference& libraryReference(const std::string& name) {
  static const Quadrotor quad;
  static const QuadrotorReference flips(reference::makeTrajectory("vertical-circle-flips"), quad);
  static const QuadrotorReference helix(reference::makeTrajectory("helix-flips"), quad);
  static const QuadrotorReference poly(reference::makeTrajectory("polynomial"), quad);
  static const QuadrotorReference circle(reference::makeTrajectory("accelerating-circle"), quad);
  static const QuadrotorReference hover(reference::makeTrajectory("hover"), quad);
  if (name == "vertical-circle-flips") return flips;
  if (name == "helix-flips") return helix;
  if (name == "polynomial") return poly;
  if (name == "accelerating-circle") return circle;
  return hover;
}

// ---------------------------------------------------------------------------------------------
// A minimal closed loop: the controller at its period on a plant, errors on the true state.
struct Flight {
  double meanPosErr = 0.0, maxPosErr = 0.0, finalPosErr = 0.0;
  double meanAttErr = 0.0, maxAttErr = 0.0, finalAttErr = 0.0;  // rad, against R^d
  double pitchTurn = 0.0;                                       // |∫ω_y dt|, rad
  double maxHeadingJump = 0.0;                                  // largest angle(R_c, R^d) seen, rad
  long singularSteps = 0, notOk = 0;
  bool finite = true;
};

Flight fly(GeometricController& ctrl, const QuadrotorReference& ref, sim::PlantMode mode,
           double tEnd, const std::function<Point(const Point&)>& perturb = {},
           const sim::QuadrotorPlantParams& plantParams = {}) {
  sim::QuadrotorPlant plant(plantParams, mode, 7);
  Point xd;
  Input ud;
  ref.sample(0.0, xd, ud);
  plant.reset(perturb ? perturb(xd) : xd, ud);
  ctrl.reset();
  Flight f;
  const double T = ctrl.period();
  const int steps = static_cast<int>(std::lround(tEnd / T));
  for (int k = 0; k < steps; ++k) {
    const double t = k * T;
    const control::ControlOutput out = ctrl.step(t, plant.estimate(), ref);
    if (!out.u.allFinite()) {
      f.finite = false;
      break;
    }
    if (!out.ok) ++f.notOk;
    Point xr;
    Input ur;
    ref.sample(t, xr, ur);
    f.maxHeadingJump =
        std::max(f.maxHeadingJump, angleBetween(ctrl.commandedAttitude(), xr.get<"R">().matrix()));
    plant.command(out.u);
    plant.advance(T);
    ref.sample(t + T, xr, ur);
    const sim::PlantState& s = plant.trueState();
    const double pe = (s.p - xr.get<"p">()).norm();
    const double ae = angleBetween(xr.get<"R">().matrix(), s.R.matrix());
    if (!std::isfinite(pe) || !std::isfinite(ae)) {
      f.finite = false;
      break;
    }
    f.meanPosErr += pe / steps;
    f.meanAttErr += ae / steps;
    f.maxPosErr = std::max(f.maxPosErr, pe);
    f.maxAttErr = std::max(f.maxAttErr, ae);
    f.finalPosErr = pe;
    f.finalAttErr = ae;
    f.pitchTurn += T * s.omega.y();
  }
  f.pitchTurn = std::abs(f.pitchTurn);
  f.singularSteps = ctrl.singularSteps();
  return f;
}

// ---------------------------------------------------------------------------------------------

TEST(GeometricParams, DefaultsAreValidAndBadValuesNameTheField) {
  EXPECT_NO_THROW(Params{}.validate());
  const std::pair<const char*, std::function<void(Params&)>> cases[] = {
      {"positionGain", [](Params& p) { p.positionGain = 0.0; }},
      {"velocityGain", [](Params& p) { p.velocityGain = -1.0; }},
      {"integralGain", [](Params& p) { p.integralGain = -0.1; }},
      {"integralLimit", [](Params& p) { p.integralLimit = std::nan(""); }},
      {"attitudeGain", [](Params& p) { p.attitudeGain = 0.0; }},
      {"thrustMin", [](Params& p) { p.thrustMin = 40.0; }},
      {"thrustMax", [](Params& p) { p.thrustMax = INFINITY; }},
      {"rateMax", [](Params& p) { p.rateMax = 0.0; }},
      {"period", [](Params& p) { p.period = -0.01; }},
      {"feedbackCutoff", [](Params& p) { p.feedbackCutoff = -1.0; }},
      {"leadFraction", [](Params& p) { p.leadFraction = 3.0; }},
      {"singularityTolerance", [](Params& p) { p.singularityTolerance = 0.0; }},
  };
  for (const auto& [field, mutate] : cases) {
    Params p;
    mutate(p);
    try {
      GeometricController c(p);
      ADD_FAILURE() << field << ": no exception";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  }
  const control::QuadrotorControllerPtr c = control::makeGeometricController();
  EXPECT_EQ(c->name(), "geometric");
  EXPECT_DOUBLE_EQ(c->period(), 0.0025);
}

// At zero tracking error the command is the flatness reference's input: exactly with no lead,
// advanced by τ (first order, with j^d and ω̇^d) with the default lead.
TEST(GeometricFeedForward, ZeroErrorGivesTheReferenceInput) {
  for (const char* name :
       {"vertical-circle-flips", "helix-flips", "polynomial", "accelerating-circle"}) {
    for (const auto omega : {GeometricController::AngularVelocity::Reference,
                             GeometricController::AngularVelocity::Differentiated}) {
      const QuadrotorReference& ref = libraryReference(name);
      Params p0;
      p0.leadFraction = 0.0;
      p0.angularVelocity = omega;
      GeometricController exact(p0);
      Params p1;
      p1.angularVelocity = omega;
      GeometricController lead(p1);  // τ = period / 2
      const double tau = lead.params().leadFraction * lead.period();
      for (int i = 0; i <= 40; ++i) {
        const double t = ref.duration() * i / 40.0;
        Point xd;
        Input ud;
        ref.sample(t, xd, ud);
        const Input u0 = exact.step(t, xd, ref).u;
        EXPECT_NEAR(u0[0], ud[0], 1e-9 * ud[0]) << name << " t = " << t;
        EXPECT_LE((u0.tail<3>() - ud.tail<3>()).norm(), 1e-9) << name << " t = " << t;
        EXPECT_LE(angleBetween(exact.commandedAttitude(), xd.get<"R">().matrix()), 1e-9) << name;
        EXPECT_LE(exact.attitudeError().norm(), 1e-9) << name;
        EXPECT_FALSE(exact.lastStepSingular());

        // u(t) + τ u̇(t), u̇ by a central difference of the reference
        const double h = 1e-4;
        Point xa, xb;
        Input ua, ub;
        ref.sample(t + h, xa, ua);
        ref.sample(t - h, xb, ub);
        if (t + h > ref.duration() || t - h < 0.0) continue;
        const Input expected = ud + tau * (ua - ub) / (2.0 * h);
        const Input u1 = lead.step(t, xd, ref).u;
        EXPECT_LE((u1 - expected).norm(), 1e-5 * (1.0 + ud.norm())) << name << " t = " << t;
      }
    }
  }
}

// With Lee's heading (b₁d from ψ^d) the thrust and the thrust axis are still the reference's;
// only the heading about b₃c may differ.
TEST(GeometricFeedForward, PaperHeadingKeepsThrustAndThrustAxis) {
  const QuadrotorReference& ref = libraryReference("helix-flips");
  Params p;
  p.heading = HeadingMode::Paper;
  p.leadFraction = 0.0;
  GeometricController c(p);
  for (int i = 0; i <= 60; ++i) {
    const double t = ref.duration() * i / 60.0;
    Point xd;
    Input ud;
    ref.sample(t, xd, ud);
    const Input u = c.step(t, xd, ref).u;
    EXPECT_NEAR(u[0], ud[0], 1e-9 * ud[0]);
    EXPECT_LE((c.commandedAttitude().col(2) - xd.get<"R">().matrix().col(2)).norm(), 1e-9);
    const Eigen::Matrix3d& Rc = c.commandedAttitude();
    EXPECT_LE((Rc.transpose() * Rc - Eigen::Matrix3d::Identity()).norm(), 1e-12);
    EXPECT_NEAR(Rc.determinant(), 1.0, 1e-12);
  }
}

// e_R = ½ vee(R_cᵀR − RᵀR_c) is sin θ n for R = R_c Exp(θ n): zero iff R = R_c (θ < π).
TEST(GeometricAttitudeError, IsSinThetaAlongTheAxisAndZeroOnlyAtRc) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> angle(1e-3, kPi - 1e-3);
  std::normal_distribution<double> n01(0.0, 1.0);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Matrix3d Rc = Rotation::random(rng).matrix();
    EXPECT_LE(control::geometricAttitudeError(Rc, Rc).norm(), 1e-15);
    const Eigen::Vector3d n = Eigen::Vector3d(n01(rng), n01(rng), n01(rng)).normalized();
    const double th = angle(rng);
    const Eigen::Matrix3d R = Rc * so3::expMatrix(th * n);
    const Eigen::Vector3d e = control::geometricAttitudeError(Rc, R);
    EXPECT_LE((e - std::sin(th) * n).norm(), 1e-12);
    EXPECT_GT(e.norm(), 0.0);
    // antisymmetric in its arguments
    EXPECT_LE((control::geometricAttitudeError(R, Rc) + e).norm(), 1e-12);
  }
}

// The rate command turns the vehicle towards R_c: with no position error (R_c = R^d) the
// angle between R^d(t) and the vehicle decreases over a short step, on a hover and during a flip
// (which checks the frame of the feed-forward term Rᵀ R^d ω^d).
TEST(GeometricAttitudeError, RateCommandReducesTheAttitudeError) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::uniform_real_distribution<double> angle(0.02, 3.0);
  Params p;
  p.leadFraction = 0.0;
  p.rateMax = 100.0;  // the control law itself, without the output bound
  GeometricController c(p);
  for (const char* name : {"hover", "vertical-circle-flips", "helix-flips"}) {
    const QuadrotorReference& ref = libraryReference(name);
    for (int i = 0; i < 60; ++i) {
      const double t = ref.duration() * (0.1 + 0.8 * i / 60.0);
      Point xd;
      Input ud;
      ref.sample(t, xd, ud);
      const Eigen::Vector3d n = Eigen::Vector3d(n01(rng), n01(rng), n01(rng)).normalized();
      const Eigen::Matrix3d Rd = xd.get<"R">().matrix();
      const Eigen::Matrix3d R = Rd * so3::expMatrix(angle(rng) * n);
      const Point x(xd.get<"p">(), xd.get<"v">(), Rotation::fromMatrix(R));
      const Input u = c.step(t, x, ref).u;
      const double h = 1e-5;
      Point xd1;
      Input ud1;
      ref.sample(t + h, xd1, ud1);
      const Eigen::Matrix3d R1 = R * so3::expMatrix(h * u.tail<3>());
      const double before = angleBetween(Rd, R), after = angleBetween(xd1.get<"R">().matrix(), R1);
      EXPECT_LT(after, before) << name << " t = " << t << " angle " << before;
      // θ̇ = −k_R sin θ: the decrease is the feedback's alone (the feed-forward moves the
      // vehicle with R^d)
      EXPECT_NEAR(before - after, p.attitudeGain * std::sin(before) * h,
                  0.02 * p.attitudeGain * std::sin(before) * h + 1e-9)
          << name << " t = " << t;
    }
  }
}

// A trajectory converted to NED/FRD world coordinates (x ↔ y, z ↦ −z, ψ ↦ π/2 − ψ).
class ToNed final : public Trajectory {
 public:
  explicit ToNed(TrajectoryPtr t) : t_(std::move(t)) {}
  std::string name() const override { return t_->name() + " (NED)"; }
  double duration() const override { return t_->duration(); }
  FlatOutput evaluate(double t) const override {
    const FlatOutput e = t_->evaluate(t);
    auto T = [](const Eigen::Vector3d& v) { return Eigen::Vector3d(v.y(), v.x(), -v.z()); };
    FlatOutput n;
    n.p = T(e.p);
    n.v = T(e.v);
    n.a = T(e.a);
    n.j = T(e.j);
    n.s = T(e.s);
    n.heading = 0.5 * kPi - e.heading;
    n.headingRate = -e.headingRate;
    return n;
  }

 private:
  TrajectoryPtr t_;
};

// The controller is covariant: on the NED/FRD model and the converted trajectory, the converted
// state gets the converted command (both heading modes).
TEST(GeometricFrames, NedCommandIsTheConvertedEnuCommand) {
  models::QuadrotorParams ned;
  ned.frame = models::FrameConvention::NedFrd;
  const Quadrotor quadNed(ned);
  const QuadrotorReference& enu = libraryReference("helix-flips");
  const QuadrotorReference nedRef(std::make_shared<ToNed>(enu.trajectoryPtr()), quadNed);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> n01(0.0, 1.0);
  for (HeadingMode mode : {HeadingMode::Reference, HeadingMode::Paper}) {
    Params p;
    p.heading = mode;
    GeometricController a(p), b(p);
    for (int i = 0; i < 40; ++i) {
      const double t = enu.duration() * i / 40.0;
      Point xd;
      Input ud;
      enu.sample(t, xd, ud);
      const Eigen::Vector3d dp(0.1 * n01(rng), 0.1 * n01(rng), 0.1 * n01(rng));
      const Eigen::Vector3d dv(0.3 * n01(rng), 0.3 * n01(rng), 0.3 * n01(rng));
      const Eigen::Vector3d dr(0.1 * n01(rng), 0.1 * n01(rng), 0.1 * n01(rng));
      const Point x(xd.get<"p">() + dp, xd.get<"v">() + dv,
                    Rotation::fromMatrix(xd.get<"R">().matrix() * so3::expMatrix(dr)));
      const Input ue = a.step(t, x, enu).u;
      const Input un = b.step(t, models::convertFrames(x), nedRef).u;
      EXPECT_LE((un - models::convertFrames(ue)).norm(), 1e-7) << "t = " << t;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Closed loops on the ideal plant (the MPC's own model, commands applied at once).

TEST(GeometricClosedLoop, HoverRecoversFromHalfMetreAndThirtyDegrees) {
  const QuadrotorReference& ref = libraryReference("hover");
  const Eigen::Vector3d dirs[] = {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, -1, 1).normalized(),
                                  Eigen::Vector3d(1, 1, -1).normalized()};
  const Eigen::Vector3d axes[] = {Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(1, 0, 0),
                                  Eigen::Vector3d(1, -1, 1).normalized()};
  for (int i = 0; i < 3; ++i) {
    GeometricController c;
    const Flight f = fly(c, ref, sim::PlantMode::Ideal, ref.duration(), [&](const Point& xd) {
      return Point(xd.get<"p">() + 0.5 * dirs[i], xd.get<"v">(),
                   Rotation::fromMatrix(xd.get<"R">().matrix() *
                                        so3::expMatrix((30.0 * kPi / 180.0) * axes[i])));
    });
    ASSERT_TRUE(f.finite);
    EXPECT_EQ(f.notOk, 0);
    EXPECT_LE(f.finalPosErr, 1e-3) << i;
    EXPECT_LE(f.finalAttErr, 1e-3) << i;
    // critically damped: the error hardly grows beyond the initial offset (the first ≈ 0.1 s,
    // while the attitude turns, the thrust points away from the desired force)
    EXPECT_LE(f.maxPosErr, 0.52) << i;
  }
}

TEST(GeometricClosedLoop, PolynomialIsTrackedWithinFiveCentimetres) {
  const QuadrotorReference& ref = libraryReference("polynomial");
  GeometricController c;
  const Flight f = fly(c, ref, sim::PlantMode::Ideal, ref.duration());
  ASSERT_TRUE(f.finite);
  EXPECT_EQ(f.notOk, 0);
  EXPECT_LE(f.meanPosErr, 0.05);
  EXPECT_LE(f.maxPosErr, 0.05);
  // Lee's heading (b₁d from ψ^d) flies the upright trajectory as well
  Params p;
  p.heading = HeadingMode::Paper;
  GeometricController paper(p);
  const Flight g = fly(paper, ref, sim::PlantMode::Ideal, ref.duration());
  ASSERT_TRUE(g.finite);
  EXPECT_EQ(g.singularSteps, 0);
  EXPECT_LE(g.meanPosErr, 0.05);
}

// The realistic plant (rate PID, motor lag, drag, 10 ms latency, noisy estimate) without any
// latency compensation in this loop: the polynomial is still flown within 5 cm on average.
TEST(GeometricClosedLoop, PolynomialOnTheRealisticPlant) {
  const QuadrotorReference& ref = libraryReference("polynomial");
  GeometricController c;
  const Flight f = fly(c, ref, sim::PlantMode::Realistic, ref.duration());
  ASSERT_TRUE(f.finite);
  EXPECT_LE(f.meanPosErr, 0.05);
}

// Four seconds of the vertical-circle flips (1 s hover, 0.8 s ramp, ≈ 2.5 loops at 7.3 rad/s).
// Default heading (from R^d): never singular, tracked within centimetres, the pitch turns past
// 720°. Lee's heading from ψ^d: the thrust axis passes the heading direction twice a loop, the
// construction falls back there, R_c turns by a half turn about b₃c (seen as a ≈ 180° gap between
// R_c and R^d); no NaN, and the error stays bounded.
TEST(GeometricClosedLoop, VerticalCircleFlipsBothHeadingModes) {
  const QuadrotorReference& ref = libraryReference("vertical-circle-flips");
  const double tEnd = 4.0;
  GeometricController c;
  const Flight f = fly(c, ref, sim::PlantMode::Ideal, tEnd);
  ASSERT_TRUE(f.finite);
  EXPECT_EQ(f.singularSteps, 0);
  EXPECT_EQ(f.notOk, 0);
  EXPECT_LE(f.meanPosErr, 0.01);
  EXPECT_LE(f.maxPosErr, 0.03);
  EXPECT_LE(f.maxAttErr, 5.0 * kPi / 180.0);
  EXPECT_GE(f.pitchTurn, 4.0 * kPi);
  EXPECT_LE(f.maxHeadingJump, 5.0 * kPi / 180.0);

  Params pd;
  pd.angularVelocity = GeometricController::AngularVelocity::Differentiated;
  GeometricController differentiated(pd);
  const Flight d = fly(differentiated, ref, sim::PlantMode::Ideal, tEnd);
  ASSERT_TRUE(d.finite);
  EXPECT_EQ(d.notOk, 0);
  EXPECT_LE(d.maxPosErr, 0.03);

  Params p;
  p.heading = HeadingMode::Paper;
  GeometricController paper(p);
  const Flight g = fly(paper, ref, sim::PlantMode::Ideal, tEnd);
  ASSERT_TRUE(g.finite);
  EXPECT_GT(g.singularSteps, 0);
  EXPECT_EQ(g.notOk, g.singularSteps);
  EXPECT_GE(g.maxHeadingJump, 0.9 * kPi);  // R_c half a turn from R^d
  EXPECT_LE(g.maxPosErr, 1.0);
  std::cout << "[ info ] vertical-circle-flips, 4 s, ideal plant: heading from R^d: mean "
            << f.meanPosErr << " m, max " << f.maxPosErr << " m, max att "
            << f.maxAttErr * 180 / kPi << " deg; Lee's heading from psi^d: mean " << g.meanPosErr
            << " m, max " << g.maxPosErr << " m, max att " << g.maxAttErr * 180 / kPi
            << " deg, singular steps " << g.singularSteps << "\n";
}

// On the realistic plant (noisy estimate, rate PID, motors, drag, 10 ms latency, with no
// latency compensation in this loop) the flips are still flown within centimetres.
TEST(GeometricClosedLoop, VerticalCircleFlipsOnTheRealisticPlant) {
  const QuadrotorReference& ref = libraryReference("vertical-circle-flips");
  GeometricController c;
  const Flight f = fly(c, ref, sim::PlantMode::Realistic, 4.0);
  ASSERT_TRUE(f.finite);
  EXPECT_EQ(f.notOk, 0);
  EXPECT_LE(f.meanPosErr, 0.08);
  EXPECT_GE(f.pitchTurn, 4.0 * kPi);
  std::cout << "[ info ] vertical-circle-flips, 4 s, realistic plant: mean " << f.meanPosErr
            << " m, max " << f.maxPosErr << " m, mean att " << f.meanAttErr * 180 / kPi
            << " deg, max att " << f.maxAttErr * 180 / kPi << " deg\n";
}

// The low-pass on the position feedback attenuates the estimate's noise in the rate command.
TEST(GeometricClosedLoop, FeedbackLowPassAttenuatesEstimateNoise) {
  const QuadrotorReference& ref = libraryReference("hover");
  auto rateNoise = [&](double cutoff) {
    Params p;
    p.feedbackCutoff = cutoff;
    GeometricController c(p);
    sim::QuadrotorPlant plant(sim::QuadrotorPlantParams{}, sim::PlantMode::Realistic, 3);
    Point xd;
    Input ud;
    ref.sample(0.0, xd, ud);
    plant.reset(xd, ud);
    double sum2 = 0.0;
    int n = 0;
    for (int k = 0; k < 800; ++k) {
      const control::ControlOutput out = c.step(k * c.period(), plant.estimate(), ref);
      if (k >= 200) {
        sum2 += out.u.tail<3>().squaredNorm();
        ++n;
      }
      plant.command(out.u);
      plant.advance(c.period());
    }
    return std::sqrt(sum2 / n);
  };
  const double raw = rateNoise(0.0), filtered = rateNoise(Params{}.feedbackCutoff);
  EXPECT_GT(raw, 0.0);
  EXPECT_LT(filtered, 0.6 * raw) << raw << " vs " << filtered;
}

// A plant with more gravity than the controller's model: without integral the hover settles
// Δg / k_x low (the linear position loop's steady state); with the integral it converges.
TEST(GeometricClosedLoop, IntegralRemovesAConstantDisturbance) {
  const Quadrotor quad;
  reference::Hover::Params hp;
  hp.duration = 12.0;
  const QuadrotorReference ref(std::make_shared<const reference::Hover>(hp), quad);
  sim::QuadrotorPlantParams pp;
  pp.gravity = 10.3;
  const double dg = pp.gravity - quad.params().gravity;
  GeometricController plain;
  const Flight a = fly(plain, ref, sim::PlantMode::Ideal, ref.duration(), {}, pp);
  ASSERT_TRUE(a.finite);
  EXPECT_NEAR(a.finalPosErr, dg / plain.params().positionGain, 1e-4);
  Params p;
  p.integralGain = 40.0;
  GeometricController integral(p);
  const Flight b = fly(integral, ref, sim::PlantMode::Ideal, ref.duration(), {}, pp);
  ASSERT_TRUE(b.finite);
  EXPECT_LE(b.finalPosErr, 1e-3);
  EXPECT_NEAR(integral.positionIntegral().z(), -dg / p.integralGain, 1e-3);
  integral.reset();
  EXPECT_EQ(integral.positionIntegral().norm(), 0.0);
}

// ---------------------------------------------------------------------------------------------

// The state whose desired force A = −k_x e_p + a^d − g is `A` (hover reference, v = v^d).
Point stateWithForce(const QuadrotorReference& hover, const GeometricController& c,
                     const Eigen::Vector3d& A) {
  Point xd;
  Input ud;
  hover.sample(1.0, xd, ud);
  const Eigen::Vector3d g = hover.model().gravityVector();
  const Eigen::Vector3d ep = -(A + g) / c.params().positionGain;
  return Point(xd.get<"p">() + ep, xd.get<"v">(), xd.get<"R">());
}

// Lee's construction with b₁d = e₁ (hover, ψ^d = 0) while b₃c sweeps through e₁ in the x–z
// plane: R_c is orthonormal with R_c e₃ = b₃c throughout, the steps inside the tolerance cone
// fall back (ok = false) without a jump, and across the singular direction R_c has turned by
// half a turn about b₃c — the discontinuity of b₂c = b₃c × b₁d / |b₃c × b₁d|.
TEST(GeometricHeading, LeesConstructionTurnsHalfATurnAcrossTheSingularDirection) {
  const QuadrotorReference& hover = libraryReference("hover");
  Params p;
  p.heading = HeadingMode::Paper;
  p.feedbackCutoff = 0.0;  // each step's A exactly as constructed
  GeometricController c(p);
  Eigen::Matrix3d prev = Eigen::Matrix3d::Identity();
  double maxJump = 0.0, maxJumpInCone = 0.0;
  int fallbacks = 0;
  const int n = 120;
  for (int i = 0; i <= n; ++i) {
    const double th = (60.0 + 60.0 * i / n) * kPi / 180.0;  // tilt of b₃c from e₃ towards e₁
    const Eigen::Vector3d b3(std::sin(th), 0.0, std::cos(th));
    const control::ControlOutput out = c.step(1.0, stateWithForce(hover, c, 15.0 * b3), hover);
    const Eigen::Matrix3d& Rc = c.commandedAttitude();
    ASSERT_TRUE(Rc.allFinite());
    EXPECT_LE((Rc.transpose() * Rc - Eigen::Matrix3d::Identity()).norm(), 1e-12);
    EXPECT_LE((Rc.col(2) - b3).norm(), 1e-12);
    const bool inCone = std::abs(std::cos(th)) < p.singularityTolerance;
    EXPECT_EQ(!out.ok, inCone) << th;
    EXPECT_EQ(c.lastStepSingular(), inCone);
    if (inCone) {
      EXPECT_EQ(out.failure, "b1d \u2225 b3c");
    }
    if (i > 0) {
      const double jump = angleBetween(prev, Rc);
      maxJump = std::max(maxJump, jump);
      if (inCone) maxJumpInCone = std::max(maxJumpInCone, jump);
    }
    fallbacks += inCone ? 1 : 0;
    prev = Rc;
  }
  EXPECT_GT(fallbacks, 0);
  EXPECT_EQ(c.singularSteps(), fallbacks);
  EXPECT_LE(maxJumpInCone, 2.0 * (60.0 / n) * kPi / 180.0);  // continuous inside the cone
  EXPECT_GE(maxJump, 0.95 * kPi);                            // the half turn on leaving it
}

TEST(GeometricRealTime, StepDoesNotAllocate) {
  const QuadrotorReference& flips = libraryReference("vertical-circle-flips");
  const QuadrotorReference& hover = libraryReference("hover");
  for (HeadingMode mode : {HeadingMode::Reference, HeadingMode::Paper}) {
    Params p;
    p.heading = mode;
    p.integralGain = 10.0;
    GeometricController c(p);
    std::mt19937_64 rng(2);
    std::normal_distribution<double> n01(0.0, 1.0);
    std::vector<Point> states;
    std::vector<double> times;
    for (int i = 0; i < 200; ++i) {
      const double t = flips.duration() * i / 200.0;
      Point xd;
      Input ud;
      flips.sample(t, xd, ud);
      states.emplace_back(xd.get<"p">() + Eigen::Vector3d(0.05 * n01(rng), 0, 0), xd.get<"v">(),
                          xd.get<"R">());
      times.push_back(t);
    }
    // the fallbacks: b₃c ∥ b₁d = e₁, and a desired force of zero
    const Point singular = stateWithForce(hover, c, Eigen::Vector3d(15.0, 0.0, 0.0));
    const Point freeFall = stateWithForce(hover, c, Eigen::Vector3d::Zero());
    c.step(0.0, states[0], flips);
    const long singularBefore = c.singularSteps();
    const long before = g_allocations.load();
    int notOk = 0;
    for (std::size_t i = 0; i < states.size(); ++i) {
      notOk += c.step(times[i], states[i], flips).ok ? 0 : 1;
    }
    const long singularFlips = c.singularSteps() - singularBefore;
    c.reset();  // the feedback filter starts from the special states' own feedback
    const control::ControlOutput b = c.step(1.0, freeFall, hover);
    const control::ControlOutput a = c.step(1.0, singular, hover);
    EXPECT_EQ(g_allocations.load() - before, 0);
    EXPECT_FALSE(a.ok);
    EXPECT_FALSE(b.ok);
    EXPECT_EQ(b.failure, "F_d = 0");
    EXPECT_TRUE(a.u.allFinite() && b.u.allFinite());
    EXPECT_DOUBLE_EQ(b.u[0], p.thrustMin);
    EXPECT_EQ(singularFlips, notOk);
    EXPECT_EQ(c.singularSteps(), 1);
    if (mode == HeadingMode::Reference) {
      EXPECT_EQ(notOk, 0);  // b₁d = R^d e₁ is never near b₃c on the flips
    }
  }
}

TEST(GeometricErrors, NonFiniteInputIsAnError) {
  const QuadrotorReference& ref = libraryReference("hover");
  GeometricController c;
  Point xd;
  Input ud;
  ref.sample(1.0, xd, ud);
  const double nan = std::nan("");
  EXPECT_THROW(c.step(nan, xd, ref), NonFiniteError);
  Point x = xd;
  x.get<"p">().x() = nan;
  EXPECT_THROW(c.step(1.0, x, ref), NonFiniteError);
  x = xd;
  x.get<"v">().z() = INFINITY;
  EXPECT_THROW(c.step(1.0, x, ref), NonFiniteError);
  x = xd;
  x.get<"R">() = Rotation::fromUnitQuaternionUnchecked(Eigen::Quaterniond(nan, 0, 0, 1));
  EXPECT_THROW(c.step(1.0, x, ref), NonFiniteError);
  // a state far from the reference still gives a finite command within the bounds
  x = xd;
  x.get<"R">() = Rotation::exp(Eigen::Vector3d(kPi, 0, 0));  // upside down
  x.get<"v">() = Eigen::Vector3d(30, -20, 50);
  const Input u = c.step(1.0, x, ref).u;
  EXPECT_TRUE(u.allFinite());
  EXPECT_GE(u[0], c.params().thrustMin);
  EXPECT_LE(u[0], c.params().thrustMax);
  EXPECT_LE(u.tail<3>().cwiseAbs().maxCoeff(), c.params().rateMax);
}

}  // namespace
}  // namespace ommpc
