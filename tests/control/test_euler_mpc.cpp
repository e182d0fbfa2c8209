// The Euler-angle MPC baseline (issue 6): the Euler model's analytic Jacobians against automatic
// differentiation and finite differences, its kinematics against Ṙ = R⌊ω⌋, Euler conversions
// (round trips, nearest branch, continuous unwrapping through ±π and past gimbal lock), and the
// controller: as accurate as the on-manifold MPC on a gentle trajectory, a reported failure (not
// a NaN) at the pitch singularity of a vertical loop, no allocation in a step, bad input.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <new>
#include <ommpc/control/euler_mpc.hpp>
#include <ommpc/models/instances.hpp>
#include <ommpc/reference/registry.hpp>
#include <ommpc/sim/quadrotor_plant.hpp>
#include <ommpc/system/jacobians.hpp>
#include <random>
#include <string>

#include "support/count_allocations.hpp"

namespace ommpc::control {
namespace {

using Vec3 = Eigen::Vector3d;
using Input = models::Quadrotor::Input;
constexpr double kPi = 3.14159265358979323846;

static_assert(System<EulerQuadrotor>);
static_assert(HasAnalyticJacobians<EulerQuadrotor>);
static_assert(HasLocalFlow<EulerQuadrotor>);

// Euler angles anywhere in [−4, 4]³ with |cos θ| ≥ cmin.
Vec3 randomEuler(std::mt19937_64& rng, double cmin) {
  std::uniform_real_distribution<double> a(-4.0, 4.0);
  for (;;) {
    const Vec3 e(a(rng), a(rng), a(rng));
    if (std::abs(std::cos(e[1])) >= cmin) return e;
  }
}

double rotationDistance(const Eigen::Matrix3d& A, const Eigen::Matrix3d& B) {
  return so3::logMatrix(A.transpose() * B).norm();
}

// ---- the model ----------------------------------------------------------------------------

TEST(EulerQuadrotor, AnalyticJacobiansMatchAutoDiffAndFiniteDifferences) {
  const EulerQuadrotor sys;
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> thrust(0.5, 39.0), rate(-12.0, 12.0);
  for (int i = 0; i < 300; ++i) {
    const EulerQuadrotor::Point x(Vec3(n(rng), n(rng), n(rng)), Vec3(n(rng), n(rng), n(rng)),
                                  randomEuler(rng, 0.2));
    const Input u(thrust(rng), rate(rng), rate(rng), rate(rng));
    FlowJacobianX<EulerQuadrotor> Ja, Jd, Jn;
    FlowJacobianU<EulerQuadrotor> Ua, Ud, Un;
    flowJacobians(sys, x, u, Ja, Ua, JacobianMethod::Analytic);
    flowJacobians(sys, x, u, Jd, Ud, JacobianMethod::AutoDiff);
    flowJacobians(sys, x, u, Jn, Un, JacobianMethod::Numeric);
    const double scale = 1.0 + Ja.cwiseAbs().maxCoeff();
    EXPECT_LT((Ja - Jd).cwiseAbs().maxCoeff(), 1e-12 * scale) << "sample " << i;
    EXPECT_LT((Ua - Ud).cwiseAbs().maxCoeff(), 1e-12 * (1.0 + Ua.cwiseAbs().maxCoeff()));
    EXPECT_LT((Ja - Jn).cwiseAbs().maxCoeff(), 1e-6 * scale) << "sample " << i;
    EXPECT_LT((Ua - Un).cwiseAbs().maxCoeff(), 1e-6 * (1.0 + Ua.cwiseAbs().maxCoeff()));
    // flowLocal at δx = 0 and flowAndJacobians give the flow itself
    EXPECT_LT((sys.flowLocal<double>(x, EulerQuadrotor::Flow::Zero(), u) - sys.flow(x, u)).norm(),
              1e-12 * (1.0 + sys.flow(x, u).norm()));
    EulerQuadrotor::Flow f;
    sys.flowAndJacobians(x, u, f, Jn, Un);
    EXPECT_LT((f - sys.flow(x, u)).norm(), 1e-12 * (1.0 + f.norm()));
  }
}

TEST(EulerQuadrotor, FlowIsTheQuadrotorFlowInEulerCoordinates) {
  const EulerQuadrotor sys;
  const models::Quadrotor quad;
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> rate(-12.0, 12.0);
  for (int i = 0; i < 100; ++i) {
    const Vec3 eta = randomEuler(rng, 0.2);
    const EulerQuadrotor::Point x(Vec3(1, 2, 3), Vec3(-1, 0.5, 2), eta);
    const Input u(12.0, rate(rng), rate(rng), rate(rng));
    const EulerQuadrotor::Flow f = sys.flow(x, u);
    const models::Quadrotor::Point xq = EulerQuadrotor::toQuadrotor(x);
    // ṗ and v̇ agree with the SO(3) model
    EXPECT_LT((f.head<6>() - quad.flow(xq, u).head<6>()).norm(), 1e-12);
    // η̇ = W⁻¹ω makes R(η) move as R⌊ω⌋: R(η + hη̇) vs R Exp(hω) differ by O(h²)
    const Eigen::Matrix3d R = eulerToRotation(eta);
    double prev = 0.0;
    for (double h : {1e-3, 5e-4}) {
      const double d = rotationDistance(eulerToRotation(eta + h * f.tail<3>()),
                                        R * so3::expMatrix(h * u.tail<3>()));
      if (prev > 0.0) {
        EXPECT_LT(d, 0.3 * prev + 1e-13);  // ≈ prev/4 for a second-order residual
      }
      prev = d;
    }
  }
}

// ---- Euler conversions --------------------------------------------------------------------

TEST(EulerAngles, RoundTripsAndPrincipalRange) {
  std::mt19937_64 rng(5);
  for (int i = 0; i < 500; ++i) {
    const Eigen::Matrix3d R = Rotation::random(rng).matrix();
    const Vec3 e = eulerFromRotation(R);
    EXPECT_LT(rotationDistance(eulerToRotation(e), R), 1e-9) << "sample " << i;
    EXPECT_LE(std::abs(e[0]), kPi);
    EXPECT_LE(std::abs(e[1]), 0.5 * kPi);
    EXPECT_LE(std::abs(e[2]), kPi);
    EXPECT_NEAR(eulerCosPitch(R), std::cos(e[1]), 1e-12);
    // any representation (both families, any 2π shift) is recovered from its rotation
    const Vec3 eta = randomEuler(rng, 0.05);
    const Vec3 back = eulerNearest(eulerFromRotation(eulerToRotation(eta)), eta);
    EXPECT_LT((back - eta).norm(), 1e-9) << "eta = " << eta.transpose();
    // ... and the nearest representation is a representation of the same rotation
    const Vec3 near = eta + Vec3(0.4, -0.3, 0.5);
    const Vec3 other = eulerNearest(eta, near);
    EXPECT_LT(rotationDistance(eulerToRotation(other), eulerToRotation(eta)), 1e-9);
    EXPECT_LE((other - near).norm(), (eta - near).norm() + 1e-12);
  }
}

TEST(EulerAngles, SecondFamilyAndGimbalLock) {
  const Vec3 e(0.3, 0.4, -1.2);
  const Vec3 f(e[0] + kPi, kPi - e[1], e[2] + kPi);
  EXPECT_LT(rotationDistance(eulerToRotation(e), eulerToRotation(f)), 1e-12);
  EXPECT_LT((eulerNearest(e, f + Vec3(0.01, 0.01, -0.01)) - f).norm(), 1e-12);
  // at exact gimbal lock the angles are finite and reproduce the rotation
  for (double theta : {0.5 * kPi, -0.5 * kPi}) {
    const Eigen::Matrix3d R = eulerToRotation(Vec3(0.7, theta, -0.4));
    const Vec3 g = eulerFromRotation(R);
    ASSERT_TRUE(g.allFinite());
    EXPECT_LT(rotationDistance(eulerToRotation(g), R), 1e-9);
    EXPECT_LT(eulerCosPitch(R), 1e-12);
  }
}

// Generated angle signals with yaw through ±π and pitch up to 88° are recovered exactly
// (continuously, not wrapped) from their rotations and body rates; when a sample step exceeds π
// only the Euler-rate prediction keeps the branch, nearest-neighbour unwrapping does not.
TEST(EulerAngles, UnwrapperRecoversAContinuousSignalNearGimbalLock) {
  for (double yawRate : {4.0, 350.0}) {
    const auto eta = [yawRate](double t) {
      return Vec3(0.3 + std::sin(1.3 * t), (88.0 * kPi / 180.0) * std::sin(0.9 * t), yawRate * t);
    };
    const auto etaDot = [yawRate](double t) {
      return Vec3(1.3 * std::cos(1.3 * t), (88.0 * kPi / 180.0) * 0.9 * std::cos(0.9 * t), yawRate);
    };
    EulerUnwrapper w(0.01);
    EulerUnwrapper plain(0.01);  // without body rates: nearest to the previous angles
    const double h = 0.01;
    double maxErr = 0.0, maxPlainErr = 0.0, maxJump = 0.0;
    for (int k = 0; k <= 400; ++k) {
      const double t = k * h;
      const Vec3 e = eta(t);
      const Vec3 omega = eulerRateMatrix(e).inverse() * etaDot(t);
      const Eigen::Matrix3d R = eulerToRotation(e);
      const Vec3 got = w.next(R, omega, h);
      const Vec3 gotPlain = plain.next(R, Vec3::Zero(), h);
      maxErr = std::max(maxErr, (got - e).cwiseAbs().maxCoeff());
      maxPlainErr = std::max(maxPlainErr, (gotPlain - e).cwiseAbs().maxCoeff());
      maxJump = std::max(maxJump, w.lastJump());
      EXPECT_LT(rotationDistance(eulerToRotation(got), R), 1e-9);
      EXPECT_LT(rotationDistance(eulerToRotation(gotPlain), R), 1e-9);
    }
    EXPECT_LT(maxErr, 1e-8) << "yaw rate " << yawRate;
    EXPECT_LT(maxJump, 0.05) << "yaw rate " << yawRate;  // only the O(h²) prediction error
    if (yawRate * h < kPi) {
      EXPECT_LT(maxPlainErr, 1e-8);
    } else {
      EXPECT_GT(maxPlainErr, 1.0);
    }
  }
}

// The flatness reference of the vertical loop, unwrapped: continuous (small steps), a valid
// representation of R^d everywhere, and θ keeps increasing through the loops instead of
// bouncing at 90° with φ and ψ jumping by π.
TEST(EulerAngles, VerticalLoopReferenceUnwrapsContinuously) {
  const models::Quadrotor quad;
  const reference::QuadrotorReference ref(reference::makeTrajectory("vertical-circle-flips"), quad);
  EulerUnwrapper w(0.05);
  models::Quadrotor::Point x;
  Input u;
  const double h = 0.01;
  Vec3 prev = Vec3::Zero();
  double maxStep = 0.0, maxDist = 0.0;
  for (double t = 0.0; t <= ref.duration(); t += h) {
    ref.sample(t, x, u);
    const Eigen::Matrix3d R = x.get<"R">().matrix();
    const Vec3 e = w.next(R, u.tail<3>(), h);
    if (t > 0.0) maxStep = std::max(maxStep, (e - prev).cwiseAbs().maxCoeff());
    maxDist = std::max(maxDist, rotationDistance(eulerToRotation(e), R));
    prev = e;
  }
  EXPECT_LT(maxDist, 1e-9);
  EXPECT_LT(maxStep, 0.5);                  // 7.3 rad/s × 0.01 s ≈ 0.07 rad away from the lock
  EXPECT_GT(std::abs(prev[1]), 8.0 * kPi);  // ten loops: |θ| grows by ≈ 2π per loop
}

// ---- the controller -----------------------------------------------------------------------

struct FlightResult {
  double meanError = 0.0;
  int steps = 0;
  int failures = 0;
  double firstFailure = -1.0;
  std::string firstMessage;
  bool allFinite = true;
};

// The minimal closed loop of the comparison study on the ideal plant.
FlightResult fly(QuadrotorController& ctrl, const reference::QuadrotorReference& ref,
                 double duration) {
  sim::QuadrotorPlant plant(sim::QuadrotorPlantParams{}, sim::PlantMode::Ideal, 1);
  models::Quadrotor::Point xd;
  Input ud;
  ref.sample(0.0, xd, ud);
  plant.reset(xd, ud);
  FlightResult r;
  const double dt = ctrl.period();
  double sum = 0.0;
  for (int k = 0; k * dt < duration; ++k) {
    const double t = k * dt;
    const ControlOutput out = ctrl.step(t, plant.estimate(), ref);
    if (!out.u.allFinite()) {
      r.allFinite = false;
      break;
    }
    if (!out.ok) {
      if (r.failures == 0) {
        r.firstFailure = t;
        r.firstMessage = out.failure;
      }
      ++r.failures;
    }
    plant.command(out.u);
    plant.advance(dt);
    ref.sample(t + dt, xd, ud);
    sum += (plant.trueState().p - xd.get<"p">()).norm();
    ++r.steps;
  }
  r.meanError = r.steps > 0 ? sum / r.steps : 0.0;
  return r;
}

// The on-manifold MPC with the same settings, as a QuadrotorController (for the comparison).
class Ommpc final : public QuadrotorController {
 public:
  using Mpc = OnManifoldMpc<models::Quadrotor>;
  explicit Ommpc(const models::Quadrotor& q) : mpc_(q, settings(q)) {}
  std::string name() const override { return "ommpc"; }
  double period() const override { return 0.01; }
  ControlOutput step(double t, const models::Quadrotor::Point& x,
                     const reference::QuadrotorReference& ref) override {
    const Mpc::Result& r = mpc_.step(x, t, ref);
    ControlOutput out;
    out.u = r.u;
    out.ok = !r.fallback;
    out.iterations = r.iterations;
    return out;
  }

 private:
  static Mpc::Settings settings(const models::Quadrotor& q) {
    Mpc::Settings s;
    s.horizon = 8;
    s.dt = 0.01;
    s.Q = models::paperStateWeight();
    s.P = s.Q;
    s.R = models::paperInputWeight();
    s.uMin = q.inputLowerBound();
    s.uMax = q.inputUpperBound();
    return s;
  }
  Mpc mpc_;
};

models::Quadrotor vehicle() {
  models::QuadrotorParams p;
  p.rateMax = 12.0;
  return models::Quadrotor(p);
}

TEST(EulerMpc, MatchesTheOnManifoldMpcAwayFromTheSingularity) {
  const models::Quadrotor quad = vehicle();
  const reference::QuadrotorReference ref(reference::makeTrajectory("polynomial"), quad);
  EulerMpc euler;
  Ommpc ommpc(quad);
  const FlightResult e = fly(euler, ref, ref.duration());
  const FlightResult o = fly(ommpc, ref, ref.duration());
  ASSERT_TRUE(e.allFinite && o.allFinite);
  EXPECT_EQ(e.failures, 0) << e.firstMessage;
  EXPECT_EQ(o.failures, 0);
  EXPECT_GT(e.steps, 790);
  EXPECT_LT(o.meanError, 0.02);  // the baseline comparison is meaningful
  EXPECT_LE(std::abs(e.meanError - o.meanError), std::max(0.2 * o.meanError, 0.002))
      << "euler " << e.meanError << " m, ommpc " << o.meanError << " m";
}

TEST(EulerMpc, ReportsTheSingularityOfAVerticalLoopWithoutNaN) {
  const models::Quadrotor quad = vehicle();
  const reference::QuadrotorReference ref(reference::makeTrajectory("vertical-circle-flips"), quad);
  EulerMpc::Params p;
  EulerMpc ctrl(p);
  // The first step whose horizon [t, t + NΔt] holds a reference sample with |cos θ| < 0.05.
  models::Quadrotor::Point xd;
  Input ud;
  double tSingular = -1.0;
  for (int k = 0; k * p.dt < ref.duration() && tSingular < 0.0; ++k) {
    for (int j = 0; j <= p.horizon; ++j) {
      ref.sample((k + j) * p.dt, xd, ud);
      if (eulerCosPitch(xd.get<"R">().matrix()) < p.singularityCos) {
        tSingular = k * p.dt;
        break;
      }
    }
  }
  ASSERT_GT(tSingular, 1.0);  // after the initial hover
  const FlightResult r = fly(ctrl, ref, tSingular + 1.0);
  EXPECT_TRUE(r.allFinite);
  ASSERT_GT(r.failures, 0);
  EXPECT_NEAR(r.firstFailure, tSingular, 0.015) << r.firstMessage;
  EXPECT_NE(r.firstMessage.find("Euler-angle singularity"), std::string::npos) << r.firstMessage;
  EXPECT_NE(r.firstMessage.find("pitch"), std::string::npos) << r.firstMessage;
  // the message names a pitch close to ±90°
  const std::size_t at = r.firstMessage.find("pitch ");
  ASSERT_NE(at, std::string::npos);
  const double pitch = std::stod(r.firstMessage.substr(at + 6));
  EXPECT_GT(std::abs(pitch), 85.0) << r.firstMessage;
  EXPECT_LE(std::abs(pitch), 90.0) << r.firstMessage;
}

TEST(EulerMpc, SingularMeasuredAttitudeIsAFailureWithTheReferenceInput) {
  const models::Quadrotor quad = vehicle();
  const reference::QuadrotorReference ref(reference::makeTrajectory("hover"), quad);
  EulerMpc ctrl;
  models::Quadrotor::Point xd;
  Input ud;
  ref.sample(0.0, xd, ud);
  const models::Quadrotor::Point x(
      xd.get<"p">(), xd.get<"v">(),
      Rotation::fromMatrix(eulerToRotation(Vec3(0.1, 89.5 * kPi / 180.0, 0.2))));
  const ControlOutput out = ctrl.step(0.0, x, ref);
  EXPECT_FALSE(out.ok);
  EXPECT_NE(out.failure.find("Euler-angle singularity"), std::string::npos) << out.failure;
  EXPECT_NE(out.failure.find("measured attitude"), std::string::npos) << out.failure;
  EXPECT_TRUE(out.u.allFinite());
  EXPECT_LT((out.u - ud).norm(), 1e-12);  // hover input is within the bounds
  // a regular attitude afterwards is flown again
  const ControlOutput ok = ctrl.step(0.01, xd, ref);
  EXPECT_TRUE(ok.ok) << ok.failure;
}

TEST(EulerMpc, StepDoesNotAllocate) {
  const models::Quadrotor quad = vehicle();
  const reference::QuadrotorReference ref(reference::makeTrajectory("polynomial"), quad);
  EulerMpc ctrl;
  sim::QuadrotorPlant plant(sim::QuadrotorPlantParams{}, sim::PlantMode::Ideal, 2);
  models::Quadrotor::Point xd;
  Input ud;
  ref.sample(0.0, xd, ud);
  plant.reset(xd, ud);
  long allocations = 0;
  int failures = 0;
  for (int k = 0; k < 300; ++k) {
    const models::Quadrotor::Point x = plant.estimate();
    const long before = g_allocations.load();
    const ControlOutput out = ctrl.step(k * 0.01, x, ref);
    if (k >= 5) allocations += g_allocations.load() - before;
    if (!out.ok) ++failures;
    plant.command(out.u);
    plant.advance(0.01);
  }
  EXPECT_EQ(failures, 0);
  EXPECT_EQ(allocations, 0);
}

TEST(EulerMpc, NonFiniteEstimateThrows) {
  const models::Quadrotor quad = vehicle();
  const reference::QuadrotorReference ref(reference::makeTrajectory("hover"), quad);
  EulerMpc ctrl;
  models::Quadrotor::Point x;
  Input u;
  ref.sample(0.0, x, u);
  models::Quadrotor::Point bad = x;
  bad.get<"p">()[1] = std::nan("");
  EXPECT_THROW(ctrl.step(0.0, bad, ref), NonFiniteError);
  bad = x;
  bad.get<"v">()[2] = std::numeric_limits<double>::infinity();
  EXPECT_THROW(ctrl.step(0.0, bad, ref), NonFiniteError);
  bad = x;
  bad.get<"R">() =
      Rotation::fromUnitQuaternionUnchecked(Eigen::Quaterniond(std::nan(""), 0.0, 0.0, 0.0));
  EXPECT_THROW(ctrl.step(0.0, bad, ref), NonFiniteError);
  EXPECT_THROW(ctrl.step(std::nan(""), x, ref), NonFiniteError);
  EXPECT_TRUE(ctrl.step(0.0, x, ref).ok);
}

TEST(EulerMpc, InterfaceAndParameterValidation) {
  const QuadrotorControllerPtr c = makeEulerMpc();
  EXPECT_EQ(c->name(), "euler-mpc");
  EXPECT_DOUBLE_EQ(c->period(), 0.01);
  EulerMpcParams p;
  p.dt = 0.02;
  EXPECT_DOUBLE_EQ(makeEulerMpc(p)->period(), 0.02);

  const auto expectConfigError = [](const EulerMpcParams& bad, const std::string& word) {
    try {
      EulerMpc ctrl(bad);
      ADD_FAILURE() << "no ConfigError for " << word;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(word), std::string::npos) << e.what();
    }
  };
  p = {};
  p.horizon = 0;
  expectConfigError(p, "horizon");
  p = {};
  p.dt = -0.01;
  expectConfigError(p, "dt");
  p = {};
  p.q[6] = 0.0;
  expectConfigError(p, "q");
  p = {};
  p.r[0] = std::nan("");
  expectConfigError(p, "r");
  p = {};
  p.thrustMax = 5.0;
  expectConfigError(p, "thrustMax");
  p = {};
  p.rateMax = 0.0;
  expectConfigError(p, "rateMax");
  p = {};
  p.singularityCos = 1.5;
  expectConfigError(p, "singularityCos");
  p = {};
  p.branchJumpTolerance = 0.0;
  expectConfigError(p, "branchJumpTolerance");
  EXPECT_THROW(EulerQuadrotor(-1.0), ConfigError);
}

}  // namespace
}  // namespace ommpc::control
