// QuadrotorReference: the reference state and input from differential flatness, along every
// built-in trajectory (flips included). Checks that ω is the body rate of the produced R(t)
// (against Log(R(t)ᵀR(t+Δt))/Δt), that g + s a_T R e₃ reproduces p̈, that R never jumps, that
// p and v are the flat output's, ω̇ against differences of ω, the rotation covered by the flips
// and the peak thrust and rates, headings on upright trajectories, NED = converted ENU, the
// errors for free fall / limits / NaN, and that sample() does not allocate.
#include <gtest/gtest.h>

#include <atomic>
#include <cctype>
#include <cmath>
#include <concepts>
#include <cstdlib>
#include <memory>
#include <new>
#include <ommpc/manifold/so3.hpp>
#include <ommpc/models/quadrotor.hpp>
#include <ommpc/reference/flatness.hpp>
#include <ommpc/reference/library.hpp>
#include <random>
#include <string>

#include "support/count_allocations.hpp"

namespace ommpc::reference {
namespace {

using Point = QuadrotorReference::Point;
using Input = QuadrotorReference::Input;
constexpr double kPi = 3.14159265358979323846;
constexpr double kG = 9.81;

// The controller takes the reference as a callable ref(t, Point&, Input&).
static_assert(std::invocable<const QuadrotorReference&, double, Point&, Input&>);

double wrap(double a) {
  return std::remainder(a, 2.0 * kPi);
}

double angleBetween(const Rotation& a, const Rotation& b) {
  return so3::logQuaternion(a.quaternion().conjugate() * b.quaternion()).norm();
}

struct Case {
  std::string name;
  TrajectoryPtr traj;
};

std::vector<Case> allCases() {
  std::vector<Case> cases;
  for (const std::string& n : libraryNames()) cases.push_back({n, makeLibraryTrajectory(n)});
  VerticalCircleFlips::Params roll;
  roll.axis = VerticalCircleFlips::Axis::Roll;
  roll.heading = 0.7;
  cases.push_back({"vertical-circle-flips (roll)", std::make_shared<VerticalCircleFlips>(roll)});
  AcceleratingCircle::Params constant;
  constant.headingMode = AcceleratingCircle::HeadingMode::Constant;
  constant.heading = 0.4;
  cases.push_back(
      {"accelerating-circle (constant heading)", std::make_shared<AcceleratingCircle>(constant)});
  return cases;
}

// The parameterized tests run every case twice: index i < kCases on the drag-free model,
// i ≥ kCases on a model with the realistic plant's rotor drag D = diag(0.4, 0.4, 0.1).
constexpr std::size_t kCases = 8;
models::Quadrotor modelFor(std::size_t i) {
  models::QuadrotorParams p;
  if (i >= kCases) p.drag = Eigen::Vector3d(0.4, 0.4, 0.1);
  return models::Quadrotor(p);
}
std::string caseName(std::size_t i) {
  return allCases().at(i % kCases).name + (i >= kCases ? " (drag)" : "");
}

// The references of allCases(), built once per program (building costs ~0.1 s each).
const Case& caseAt(std::size_t i) {
  static const std::vector<Case> cases = allCases();
  return cases.at(i % kCases);
}
const QuadrotorReference& referenceAt(std::size_t i) {
  static std::vector<std::unique_ptr<QuadrotorReference>> refs(2 * kCases);
  if (!refs.at(i)) refs[i] = std::make_unique<QuadrotorReference>(caseAt(i).traj, modelFor(i));
  return *refs[i];
}
const QuadrotorReference& referenceOf(const std::string& name) {
  for (std::size_t i = 0;; ++i) {
    if (caseAt(i).name == name) return referenceAt(i);
  }
}

class EveryTrajectory : public ::testing::TestWithParam<int> {
 protected:
  const Case& tc() const { return caseAt(static_cast<std::size_t>(GetParam())); }
  const QuadrotorReference& ref() const {
    return referenceAt(static_cast<std::size_t>(GetParam()));
  }
  // Sample times: uniform random plus points just around table nodes.
  std::vector<double> times(int n, double margin) const {
    std::mt19937 rng(1234 + GetParam());
    const double T = ref().duration();
    std::uniform_real_distribution<double> u(0.0, T - margin);
    std::vector<double> ts;
    for (int i = 0; i < n; ++i) ts.push_back(u(rng));
    const double dt = T / std::ceil(T / ref().options().tableDt - 1e-9);
    for (int k = 1; k < 20; ++k) {
      const double tk = k * 0.37 * T / 20.0;
      const double node = std::round(tk / dt) * dt;
      for (double d : {-2e-6, -1e-9, 0.0, 1e-9}) {
        if (node + d > 0.0 && node + d < T - margin) ts.push_back(node + d);
      }
    }
    return ts;
  }
};

// (1) ω^d is the body rate of R^d(t): Log(R(t)ᵀ R(t+Δt))/Δt = ω(t + Δt/2) + O(Δt²).
TEST_P(EveryTrajectory, RateIsTheBodyRateOfTheAttitude) {
  const double h = 1e-5;
  Point x0, x1, xm;
  Input u0, u1, um;
  double worst = 0.0;
  for (double t : times(300, 2.0 * h)) {
    ref().sample(t, x0, u0);
    ref().sample(t + h, x1, u1);
    ref().sample(t + 0.5 * h, xm, um);
    const Eigen::Vector3d fd =
        so3::logQuaternion(x0.get<"R">().quaternion().conjugate() * x1.get<"R">().quaternion()) / h;
    const double err = (fd - um.tail<3>()).norm();
    worst = std::max(worst, err);
    ASSERT_LT(err, 1e-3) << tc().name << " at t = " << t << ": ω = " << um.tail<3>().transpose()
                         << ", Log(RᵀR')/Δt = " << fd.transpose();
  }
  RecordProperty("worst_rate_error", std::to_string(worst));
}

// (2) The model's flow reproduces the flat acceleration; (4) p, v are the flat output's.
TEST_P(EveryTrajectory, ModelReproducesTheFlatOutput) {
  const models::Quadrotor& quad = ref().model();  // with drag on the second half of the cases
  for (double t : times(300, 0.0)) {
    Point x;
    Input u;
    ref().sample(t, x, u);
    const FlatOutput f = tc().traj->evaluate(t);
    EXPECT_EQ(x.get<"p">(), f.p) << t;
    EXPECT_EQ(x.get<"v">(), f.v) << t;
    const Eigen::Matrix3d R = x.get<"R">().matrix();
    const Eigen::Vector3d vdot = quad.gravityVector() + quad.thrustSign() * u[0] * R.col(2) -
                                 R * quad.drag().asDiagonal() * R.transpose() * f.v;
    EXPECT_LE((vdot - f.a).norm(), 1e-9 * (f.a.norm() + kG)) << tc().name << " t = " << t;
    EXPECT_TRUE(u.allFinite());
    const Eigen::Matrix<double, 9, 1> fl = quad.flow(x, u);
    EXPECT_LE((fl.segment<3>(3) - f.a).norm(), 1e-9 * (f.a.norm() + kG));
    EXPECT_EQ(fl.segment<3>(6), u.tail<3>());
  }
}

// (3) R^d never jumps: the angle between samples Δt apart is at most max|ω| Δt (+ slack),
// on a dense sweep through all table nodes (the sweep step is not a multiple of tableDt).
TEST_P(EveryTrajectory, AttitudeIsContinuous) {
  const double dt = 1.13e-3;
  const double T = ref().duration();
  Point xa, xb;
  Input ua, ub;
  ref().sample(0.0, xa, ua);
  double minC = 1.0;
  for (double t = dt; t <= T + 0.05; t += dt) {
    ref().sample(t, xb, ub);
    const double bound = std::max(ua.tail<3>().norm(), ub.tail<3>().norm()) * dt;
    const double ang = angleBetween(xa.get<"R">(), xb.get<"R">());
    ASSERT_LE(ang, 1.05 * bound + 1e-9) << tc().name << " between t = " << t - dt << " and " << t;
    // the rate itself is continuous too (no jump larger than its derivative allows)
    ASSERT_LE((ua.tail<3>() - ub.tail<3>()).norm(), 400.0 * dt) << tc().name << " t = " << t;
    ASSERT_LE(std::abs(ua[0] - ub[0]), 400.0 * dt) << tc().name << " t = " << t;
    minC = std::min(minC, xb.get<"R">().matrix()(2, 2));
    xa = xb;
    ua = ub;
  }
  RecordProperty("min_thrust_axis_up", std::to_string(minC));
}

// ω̇ (sampleFull) against central differences of ω.
TEST_P(EveryTrajectory, AngularAccelerationMatchesDifferences) {
  const double h = 1e-5;
  for (double t : times(150, 2.0 * h)) {
    if (t < 2.0 * h) continue;
    const QuadrotorReference::Full full = ref().sampleFull(t);
    Point x;
    Input up, um;
    ref().sample(t + h, x, up);
    ref().sample(t - h, x, um);
    const Eigen::Vector3d fd = (up.tail<3>() - um.tail<3>()) / (2.0 * h);
    EXPECT_LE((fd - full.omegaDot).norm(), 2e-3 + 1e-4 * fd.norm())
        << tc().name << " t = " << t << ": ω̇ = " << full.omegaDot.transpose() << ", difference "
        << fd.transpose();
    // sampleFull agrees with sample
    Input u0;
    ref().sample(t, x, u0);
    EXPECT_LE((full.u - u0).norm(), 1e-12);
    EXPECT_EQ(full.flat.p, tc().traj->evaluate(t).p);
  }
}

// The reference is a solution of the model: the central difference of the sampled state on the
// manifold, ((p, v)(t + h) − (p, v)(t − h))/2h and Log(R(t − h)ᵀ R(t + h))/2h, is the model's
// flow f(x^d(t), u^d(t)) (with the model's drag on the drag cases), and Full::thrustRate is
// the difference of a_T^d.
TEST_P(EveryTrajectory, StateDifferenceIsTheModelsFlow) {
  const models::Quadrotor& quad = ref().model();
  const double h = 1e-5;
  double worst = 0.0;
  for (double t : times(200, 2.0 * h)) {
    if (t < 2.0 * h) continue;
    Point x0, xa, xb;
    Input u0, ua, ub;
    ref().sample(t, x0, u0);
    ref().sample(t - h, xa, ua);
    ref().sample(t + h, xb, ub);
    Eigen::Matrix<double, 9, 1> fd;
    fd.head<3>() = (xb.get<"p">() - xa.get<"p">()) / (2.0 * h);
    fd.segment<3>(3) = (xb.get<"v">() - xa.get<"v">()) / (2.0 * h);
    fd.tail<3>() =
        so3::logQuaternion(xa.get<"R">().quaternion().conjugate() * xb.get<"R">().quaternion()) /
        (2.0 * h);
    const Eigen::Matrix<double, 9, 1> f = quad.flow(x0, u0);
    const double err = (fd - f).norm();
    worst = std::max(worst, err);
    EXPECT_LE(err, 2e-3 + 1e-5 * f.norm())
        << caseName(static_cast<std::size_t>(GetParam())) << " t = " << t << ": flow "
        << f.transpose() << ", difference " << fd.transpose();
    const double aDot = (ub[0] - ua[0]) / (2.0 * h);
    EXPECT_LE(std::abs(ref().sampleFull(t).thrustRate - aDot), 2e-3 + 1e-5 * std::abs(aDot))
        << caseName(static_cast<std::size_t>(GetParam())) << " t = " << t;
  }
  RecordProperty("worst_flow_error", std::to_string(worst));
}

// Outside [0, T] the reference holds its end points.
TEST_P(EveryTrajectory, TimeIsClamped) {
  const double T = ref().duration();
  Point a, b;
  Input ua, ub;
  ref().sample(T, a, ua);
  ref().sample(T + 3.0, b, ub);
  EXPECT_EQ(a.get<"p">(), b.get<"p">());
  EXPECT_LE(angleBetween(a.get<"R">(), b.get<"R">()), 1e-15);
  EXPECT_EQ(ua, ub);
  ref().sample(0.0, a, ua);
  ref().sample(-2.0, b, ub);
  EXPECT_LE(angleBetween(a.get<"R">(), b.get<"R">()), 1e-15);
  EXPECT_EQ(ua, ub);
  ref().sample(std::nan(""), b, ub);  // NaN time: treated as 0, never NaN out
  EXPECT_TRUE(ub.allFinite());
}

INSTANTIATE_TEST_SUITE_P(Library, EveryTrajectory,
                         ::testing::Range(0, 2 * static_cast<int>(kCases)),
                         [](const ::testing::TestParamInfo<int>& info) {
                           std::string n = caseName(static_cast<std::size_t>(info.param));
                           std::string out;
                           for (char ch : n)
                             out += std::isalnum(static_cast<unsigned char>(ch)) ? ch : '_';
                           return out;
                         });

// Peak thrust, rates, minimum thrust and the rotation covered (∫ω dt) along a trajectory.
struct Stats {
  double thrustMax = 0.0, thrustMin = 1e9, rateMax[3] = {0, 0, 0}, integral[3] = {0, 0, 0};
  double upMin = 1.0, upMaxAbsBelowHalf = 0.0;
};
Stats stats(const QuadrotorReference& ref) {
  Stats s;
  const double dt = 1e-3;
  Point x;
  Input u;
  for (double t = 0.0; t <= ref.duration(); t += dt) {
    ref.sample(t, x, u);
    s.thrustMax = std::max(s.thrustMax, u[0]);
    s.thrustMin = std::min(s.thrustMin, u[0]);
    for (int i = 0; i < 3; ++i) {
      s.rateMax[i] = std::max(s.rateMax[i], std::abs(u[i + 1]));
      s.integral[i] += u[i + 1] * dt;
    }
    s.upMin = std::min(s.upMin, x.get<"R">().matrix()(2, 2));
  }
  return s;
}

// downMax: how close to straight down (−1) the thrust axis must come.
void expectAggressive(const Stats& s, const models::QuadrotorParams& p, const char* name,
                      double downMax) {
  EXPECT_GE(s.thrustMax, 3.5 * kG) << name;
  EXPECT_LE(s.thrustMax, p.thrustMax - 2.0) << name;
  EXPECT_GE(s.thrustMin, 2.0) << name;
  const double peak = std::max({s.rateMax[0], s.rateMax[1], s.rateMax[2]});
  EXPECT_GE(peak, 600.0 * kPi / 180.0) << name;
  EXPECT_LE(peak, 800.0 * kPi / 180.0) << name;
  EXPECT_LE(peak, p.rateMax - 1.0) << name;
  EXPECT_LE(s.upMin, downMax) << name << ": the thrust axis should point (straight) down";
}

// (6) The flips rotate through full turns in roll and pitch with the paper's efforts.
TEST(Flips, HelixCoversRollAndPitch) {
  const models::Quadrotor quad;
  const Stats s = stats(referenceOf("helix-flips"));
  expectAggressive(s, quad.params(), "helix-flips", -0.99);
  EXPECT_GE(std::abs(s.integral[0]), 2.0 * kPi) << "roll covered";
  EXPECT_GE(std::abs(s.integral[1]), 2.0 * kPi) << "pitch covered";
}

TEST(Flips, VerticalCircleFlipsInPitchOrRoll) {
  const models::Quadrotor quad;
  const VerticalCircleFlips::Params pitch;
  const Stats sa = stats(referenceOf("vertical-circle-flips"));
  expectAggressive(sa, quad.params(), "vertical-circle-flips", -0.9999);
  // one full turn in pitch per loop, nothing in roll
  EXPECT_NEAR(std::abs(sa.integral[1]), 2.0 * kPi * pitch.loops, 0.05);
  EXPECT_LE(std::abs(sa.integral[0]), 1e-6);

  const QuadrotorReference& b = referenceOf("vertical-circle-flips (roll)");
  const auto& roll = dynamic_cast<const VerticalCircleFlips&>(b.trajectory()).params();
  EXPECT_EQ(roll.axis, VerticalCircleFlips::Axis::Roll);
  const Stats sb = stats(b);
  expectAggressive(sb, quad.params(), "vertical-circle-flips (roll)", -0.9999);
  EXPECT_NEAR(std::abs(sb.integral[0]), 2.0 * kPi * roll.loops, 0.05);
  EXPECT_LE(std::abs(sb.integral[1]), 1e-6);
}

// After the flips the frame is back upright with the commanded heading.
TEST(Flips, HeadingRecoveredAfterFlips) {
  for (const char* name : {"helix-flips", "vertical-circle-flips"}) {
    const QuadrotorReference& ref = referenceOf(name);
    Point x;
    Input u;
    ref.sample(ref.duration(), x, u);
    const Eigen::Matrix3d R = x.get<"R">().matrix();
    EXPECT_GE(R(2, 2), 1.0 - 1e-9) << name;
    EXPECT_LE(std::abs(wrap(QuadrotorReference::heading(R) -
                            ref.trajectory().evaluate(ref.duration()).heading)),
              0.05)
        << name;
  }
}

// (9) Headings are tracked on the upright trajectories.
TEST(Heading, TrackedOnUprightTrajectories) {
  struct Item {
    const char* name;
    double tol;
    double tEnd;  // < 0: the whole trajectory
  };
  // The circle while it accelerates (the paper's trajectory c), then also through its braking
  // phase, where the bank swings through the blend band of the heading law.
  const double brake = AcceleratingCircle().brakeStart();
  for (const Item& it :
       {Item{"hover", 1e-12, -1}, Item{"step", 1e-12, -1}, Item{"polynomial", 1e-9, -1},
        Item{"accelerating-circle", 0.03, brake}, Item{"accelerating-circle", 0.1, -1}}) {
    const QuadrotorReference& ref = referenceOf(it.name);
    double worst = 0.0;
    Point x;
    Input u;
    const double tEnd = it.tEnd < 0 ? ref.duration() : it.tEnd;
    for (double t = 0.0; t <= tEnd; t += 0.01) {
      ref.sample(t, x, u);
      const double psi = QuadrotorReference::heading(x.get<"R">().matrix());
      worst = std::max(worst, std::abs(wrap(psi - ref.trajectory().evaluate(t).heading)));
    }
    EXPECT_LE(worst, it.tol) << it.name;
  }
  // At the circle's 63° bank the twist heading is the one held: exact once the law is settled.
  const QuadrotorReference& ref = referenceOf("accelerating-circle (constant heading)");
  Point x;
  Input u;
  ref.sample(brake, x, u);
  EXPECT_LE(x.get<"R">().matrix()(2, 2), 0.5);  // banked well beyond the Euler-yaw band
  EXPECT_LE(std::abs(wrap(QuadrotorReference::twistHeading(x.get<"R">().quaternion()) - 0.4)),
            0.05);
}

// A trajectory converted to NED/FRD world coordinates.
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

// (9) The NED/FRD convention gives the converted ENU/FLU reference.
TEST(Frames, NedReferenceIsTheConvertedEnuReference) {
  models::QuadrotorParams ned;
  ned.frame = models::FrameConvention::NedFrd;
  const models::Quadrotor quadNed(ned);
  // the helix visits all three regimes of the heading law (Euler yaw, twist yaw, transport)
  for (const char* name : {"helix-flips", "polynomial"}) {
    const QuadrotorReference& a = referenceOf(name);
    const QuadrotorReference b(std::make_shared<ToNed>(a.trajectoryPtr()), quadNed);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> ut(0.0, a.duration());
    for (int i = 0; i < 100; ++i) {
      const double t = ut(rng);
      Point xe, xn;
      Input ue, un;
      a.sample(t, xe, ue);
      b.sample(t, xn, un);
      const Point xc = models::convertFrames(xe);
      const Input uc = models::convertFrames(ue);
      EXPECT_LE((xc.get<"p">() - xn.get<"p">()).norm(), 1e-12) << name << " t = " << t;
      EXPECT_LE(angleBetween(xc.get<"R">(), xn.get<"R">()), 1e-8) << name << " t = " << t;
      EXPECT_LE((uc - un).norm(), 1e-7 * (1.0 + uc.norm())) << name << " t = " << t;
    }
  }
}

// A formula trajectory: vertical acceleration a_z = −g t/2, so the thrust g(1 − t/2) reaches
// zero at t = 2 s (free fall) and is below thrustMin = 0.5 from t = 1.898 s.
TrajectoryPtr fallingTrajectory() {
  return makeFormulaTrajectory(
      "falling", 3.0, [](const TimeJet& t, TimeJet& x, TimeJet& y, TimeJet& z, TimeJet& psi) {
        x = TimeJet(0.0);
        y = TimeJet(0.0);
        z = -kG / 12.0 * t * t * t;
        psi = TimeJet(0.0);
      });
}

double timeInMessage(const std::string& msg) {
  const auto at = msg.find("t = ");
  if (at == std::string::npos) return std::nan("");
  return std::stod(msg.substr(at + 4));
}

// (7) Free fall, too much thrust, too fast rotation, NaN: clear errors at construction.
TEST(Errors, FreeFallIsADomainErrorNamingTimeAndThrust) {
  try {
    QuadrotorReference ref(fallingTrajectory(), models::Quadrotor());
    FAIL() << "expected DomainError";
  } catch (const DomainError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("falling"), std::string::npos) << msg;
    EXPECT_NE(msg.find("thrustMin"), std::string::npos) << msg;
    EXPECT_NE(msg.find("a_T = "), std::string::npos) << msg;
    EXPECT_NEAR(timeInMessage(msg), 2.0 - 0.5 / (kG / 2.0), 2e-3) << msg;
  }
  // Without the limit check the build still refuses a (nearly) zero thrust, at t ≈ 2 s.
  QuadrotorReference::Options o;
  o.checkLimits = false;
  try {
    QuadrotorReference ref(fallingTrajectory(), models::Quadrotor(), o);
    FAIL() << "expected DomainError";
  } catch (const DomainError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("free fall"), std::string::npos) << msg;
    EXPECT_NEAR(timeInMessage(msg), 2.0, 2e-3) << msg;
  }
}

TEST(Errors, AnisotropicHorizontalDragIsAConfigErrorNamingTheValues) {
  models::QuadrotorParams p;
  p.drag = Eigen::Vector3d(0.4, 0.3, 0.1);
  try {
    QuadrotorReference ref(makeLibraryTrajectory("polynomial"), models::Quadrotor(p));
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("0.4"), std::string::npos) << what;
    EXPECT_NE(what.find("0.3"), std::string::npos) << what;
  }
}

// With drag the hover thrust is unchanged and the reference tilts into the wind of its motion:
// at constant velocity v the thrust vector is d v − g (a = 0).
TEST(Drag, ConstantVelocityTiltsByAtanDvOverG) {
  models::QuadrotorParams p;
  p.drag = Eigen::Vector3d(0.4, 0.4, 0.1);
  const QuadrotorReference ref(makeLibraryTrajectory("accelerating-circle"), models::Quadrotor(p));
  const QuadrotorReference ref0(makeLibraryTrajectory("accelerating-circle"), models::Quadrotor());
  Point x, x0;
  Input u, u0;
  for (double t : {1.0, 3.0, 5.0}) {
    ref.sample(t, x, u);
    ref0.sample(t, x0, u0);
    const FlatOutput f = ref.trajectory().evaluate(t);
    const Eigen::Vector3d thrust = f.a + 0.4 * f.v + Eigen::Vector3d(0, 0, kG);
    EXPECT_LE((x.get<"R">().matrix().col(2) - thrust.normalized()).norm(), 1e-9) << t;
    EXPECT_NEAR(u[0], thrust.norm() + (0.1 - 0.4) * thrust.normalized().dot(f.v), 1e-9) << t;
    // the drag-free reference differs by the tilt the drag needs
    if (f.v.norm() > 1.0) {
      EXPECT_GT(angleBetween(x.get<"R">(), x0.get<"R">()), 0.01) << t;
    }
  }
}

TEST(Errors, ThrustAndRateLimits) {
  VerticalCircleFlips::Params hard;
  hard.loopRate = 8.5;  // centripetal 36 m/s² + g at the bottom > thrustMax = 39
  hard.loops = 2;
  try {
    QuadrotorReference ref(std::make_shared<VerticalCircleFlips>(hard), models::Quadrotor());
    FAIL() << "expected DomainError";
  } catch (const DomainError& e) {
    EXPECT_NE(std::string(e.what()).find("exceeds thrustMax"), std::string::npos) << e.what();
  }
  VerticalCircleFlips::Params quick;
  quick.radius = 0.15;
  quick.loopRate = 12.0;  // ≈ 37 rad/s over the top
  quick.loops = 2;
  try {
    QuadrotorReference ref(std::make_shared<VerticalCircleFlips>(quick), models::Quadrotor());
    FAIL() << "expected DomainError";
  } catch (const DomainError& e) {
    EXPECT_NE(std::string(e.what()).find("rateMax"), std::string::npos) << e.what();
  }
  // Skipping the check builds both; the produced references stay finite and consistent.
  QuadrotorReference::Options o;
  o.checkLimits = false;
  const QuadrotorReference a(std::make_shared<VerticalCircleFlips>(hard), models::Quadrotor(), o);
  const QuadrotorReference b(std::make_shared<VerticalCircleFlips>(quick), models::Quadrotor(), o);
  EXPECT_GT(stats(a).thrustMax, 39.0);
  EXPECT_GT(stats(b).rateMax[1], 14.0);
}

TEST(Errors, NonFiniteTrajectoryNullAndBadOptions) {
  const TrajectoryPtr nanTraj = makeFormulaTrajectory(
      "nan-at-1.5", 3.0, [](const TimeJet& t, TimeJet& x, TimeJet& y, TimeJet& z, TimeJet& psi) {
        x = TimeJet(0.0);
        y = TimeJet(0.0);
        z = t.value() > 1.5 ? TimeJet(std::nan("")) : TimeJet(1.0);
        psi = TimeJet(0.0);
      });
  try {
    QuadrotorReference ref(nanTraj, models::Quadrotor());
    FAIL() << "expected NonFiniteError";
  } catch (const NonFiniteError& e) {
    EXPECT_NE(std::string(e.what()).find("nan-at-1.5"), std::string::npos) << e.what();
    EXPECT_NEAR(timeInMessage(e.what()), 1.5, 0.01) << e.what();
  }
  EXPECT_THROW({ const QuadrotorReference r(nullptr, models::Quadrotor()); }, ConfigError);
  const TrajectoryPtr hover = makeLibraryTrajectory("hover");
  auto bad = [&](auto edit) {
    QuadrotorReference::Options o;
    edit(o);
    EXPECT_THROW({ const QuadrotorReference r(hover, models::Quadrotor(), o); }, ConfigError);
  };
  bad([](QuadrotorReference::Options& o) { o.tableDt = 0.0; });
  bad([](QuadrotorReference::Options& o) { o.tableDt = std::nan(""); });
  bad([](QuadrotorReference::Options& o) { o.substeps = 0; });
  bad([](QuadrotorReference::Options& o) { o.headingGain = -1.0; });
  bad([](QuadrotorReference::Options& o) { o.eulerBlendLow = 0.95; });
  bad([](QuadrotorReference::Options& o) { o.twistBlendLow = -1.0; });
  bad([](QuadrotorReference::Options& o) { o.twistBlendHigh = std::nan(""); });
}

// A zero-length trajectory is a single point.
TEST(Edge, ZeroDuration) {
  Hover::Params p;
  p.duration = 0.0;
  p.heading = 1.0;
  const QuadrotorReference ref(std::make_shared<Hover>(p), models::Quadrotor());
  Point x;
  Input u;
  ref.sample(0.3, x, u);
  EXPECT_EQ(x.get<"p">(), p.position);
  EXPECT_NEAR(u[0], kG, 1e-12);
  EXPECT_NEAR(QuadrotorReference::heading(x.get<"R">().matrix()), 1.0, 1e-12);
}

// (8) sample() and sampleFull() make no heap allocation.
TEST(Realtime, SampleDoesNotAllocate) {
  const QuadrotorReference& ref = referenceOf("helix-flips");
  Point x;
  Input u;
  double sum = 0.0;
  const long before = g_allocations.load();
  for (int i = 0; i < 2000; ++i) {
    const double t = i * 0.00577;
    ref.sample(t, x, u);
    ref(t + 0.01, x, u);
    const QuadrotorReference::Full f = ref.sampleFull(t);
    sum += u[0] + f.omegaDot.x();
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_TRUE(std::isfinite(sum));
}

}  // namespace
}  // namespace ommpc::reference
