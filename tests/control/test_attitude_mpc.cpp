// The attitude-command MPC baseline (Kamel et al. 2017 / mav_control_rw style): parameter
// validation, the model's Jacobians against automatic differentiation and central differences,
// its discretization against a fine integration and the closed-form attitude response, the inner
// attitude loop realizing the modelled first-order response on the ideal and realistic plants,
// hover recovery, tracking of the polynomial trajectory on the realistic plant, the ±45° limit on
// a flip trajectory (reported, saturated, never NaN), no heap allocation in step(), and errors
// for non-finite estimates.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <new>
#include <ommpc/control/attitude_mpc.hpp>
#include <ommpc/reference/library.hpp>
#include <ommpc/reference/registry.hpp>
#include <ommpc/sim/quadrotor_plant.hpp>
#include <ommpc/system/jacobians.hpp>
#include <random>
#include <string>

#include "support/count_allocations.hpp"

namespace ommpc::control {
namespace {

using Model = AttitudeCommandModel;
using QPoint = models::Quadrotor::Point;
using QInput = models::Quadrotor::Input;
constexpr double kDeg = 3.14159265358979323846 / 180.0;

// ---- parameters ---------------------------------------------------------------------------------

template <class Mutate>
void expectConfigError(Mutate mutate, const std::string& field) {
  AttitudeMpcParams p;
  mutate(p);
  try {
    p.validate();
    ADD_FAILURE() << "no ConfigError for " << field;
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
  }
}

TEST(AttitudeMpcParams, DefaultsAreValidAndBadFieldsAreNamed) {
  EXPECT_NO_THROW(AttitudeMpcParams{}.validate());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  expectConfigError([](AttitudeMpcParams& p) { p.tauRoll = 0.0; }, "tauRoll");
  expectConfigError([&](AttitudeMpcParams& p) { p.tauPitch = nan; }, "tauPitch");
  expectConfigError([](AttitudeMpcParams& p) { p.gainRoll = -1.0; }, "gainRoll");
  expectConfigError([](AttitudeMpcParams& p) { p.horizon = 0; }, "horizon");
  expectConfigError([](AttitudeMpcParams& p) { p.dt = 0.0; }, "dt");
  expectConfigError([](AttitudeMpcParams& p) { p.mpcEvery = 0; }, "mpcEvery");
  expectConfigError([](AttitudeMpcParams& p) { p.stateWeight[3] = 0.0; }, "stateWeight");
  expectConfigError([](AttitudeMpcParams& p) { p.inputWeight[0] = -1.0; }, "inputWeight");
  expectConfigError(
      [](AttitudeMpcParams& p) {
        p.terminalFromRiccati = false;
        p.terminalWeight[7] = 0.0;
      },
      "terminalWeight");
  expectConfigError([](AttitudeMpcParams& p) { p.maxTilt = 2.0; }, "maxTilt");
  expectConfigError([](AttitudeMpcParams& p) { p.thrustMax = 5.0; }, "thrustMax");
  expectConfigError([](AttitudeMpcParams& p) { p.innerPeriod = 0.0; }, "innerPeriod");
  expectConfigError([](AttitudeMpcParams& p) { p.rateMax = 0.0; }, "rateMax");
  expectConfigError([](AttitudeMpcParams& p) { p.yawGain = -1.0; }, "yawGain");
  AttitudeMpcParams bad;
  bad.horizon = -3;
  EXPECT_THROW(makeAttitudeMpc(bad), ConfigError);
  AttitudeCommandModelParams mp;
  mp.tauPitch = -0.1;
  EXPECT_THROW(Model{mp}, ConfigError);
  mp = {};
  mp.substeps = 0;
  EXPECT_THROW(Model{mp}, ConfigError);
}

// ---- the model
// -----------------------------------------------------------------------------------

Model::Point randomState(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  Model::Point x;
  for (int i = 0; i < 6; ++i) x[i] = 3.0 * U(rng);
  x[Model::kRoll] = 1.0 * U(rng);
  x[Model::kPitch] = 1.0 * U(rng);
  return x;
}
Model::Input randomInput(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  return Model::Input(0.8 * U(rng), 0.8 * U(rng), 12.0 + 9.0 * U(rng));
}

TEST(AttitudeCommandModel, AnalyticJacobiansMatchAutoDiffAndCentralDifferences) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> yaw(-3.1, 3.1);
  for (const double h : {0.0, 0.05}) {
    for (const int substeps : {1, 3}) {
      if (h == 0.0 && substeps > 1) continue;
      for (int trial = 0; trial < 20; ++trial) {
        AttitudeCommandModelParams mp;
        mp.yaw = yaw(rng);
        mp.tauRoll = 0.08 + 0.1 * (trial % 3);
        mp.tauPitch = 0.12;
        mp.gainRoll = 0.9;
        mp.discretizationDt = h;
        mp.substeps = substeps;
        const Model model(mp);
        const Model::Point x = randomState(rng);
        const Model::Input u = randomInput(rng);
        Model::JacobianX Ja, Jad, Jn;
        Model::JacobianU Ua, Uad, Un;
        ommpc::flowJacobians(model, x, u, Ja, Ua, JacobianMethod::Analytic);
        ommpc::flowJacobians(model, x, u, Jad, Uad, JacobianMethod::AutoDiff);
        ommpc::flowJacobians(model, x, u, Jn, Un, JacobianMethod::Numeric);
        const double sx = 1.0 + Ja.norm(), su = 1.0 + Ua.norm();
        EXPECT_LE((Ja - Jad).norm(), 1e-11 * sx) << "h = " << h;
        EXPECT_LE((Ua - Uad).norm(), 1e-11 * su) << "h = " << h;
        EXPECT_LE((Ja - Jn).norm(), 1e-6 * sx) << "h = " << h;
        EXPECT_LE((Ua - Un).norm(), 1e-6 * su) << "h = " << h;
        Model::Flow f;
        model.flowAndJacobians(x, u, f, Jad, Uad);
        EXPECT_LE((f - model.flow(x, u)).norm(), 1e-12 * (1.0 + f.norm()));
        // The flow's acceleration is a_T R(φ, θ, ψ) e₃ + g with R built as R_z R_y R_x.
        if (h == 0.0) {
          const Eigen::Matrix3d R = (Eigen::AngleAxisd(mp.yaw, Eigen::Vector3d::UnitZ()) *
                                     Eigen::AngleAxisd(x[Model::kPitch], Eigen::Vector3d::UnitY()) *
                                     Eigen::AngleAxisd(x[Model::kRoll], Eigen::Vector3d::UnitX()))
                                        .toRotationMatrix();
          const Eigen::Vector3d a = u[2] * R.col(2) - Eigen::Vector3d(0, 0, mp.gravity);
          EXPECT_LE((f.segment<3>(3) - a).norm(), 1e-12 * (1.0 + a.norm()));
          EXPECT_LE((model.thrustAxis(x[6], x[7]) - R.col(2)).norm(), 1e-14);
        }
      }
    }
  }
}

TEST(AttitudeCommandModel, DiscretizationIsFourthOrderAndHoverIsAnEquilibrium) {
  std::mt19937_64 rng(11);
  AttitudeCommandModelParams cp;
  cp.yaw = 0.7;
  cp.tauRoll = 0.1;
  cp.tauPitch = 0.15;
  cp.gainPitch = 0.9;
  const double H = 0.05;
  const Model cont(cp);
  AttitudeCommandModelParams dp = cp;
  dp.discretizationDt = H;
  const Model disc1(dp);
  dp.substeps = 2;
  const Model disc2(dp);
  for (int trial = 0; trial < 10; ++trial) {
    const Model::Point x = randomState(rng);
    const Model::Input u = randomInput(rng);
    // a fine RK4 integration of the continuous field over the same step
    Model::Point y = x;
    const int n = 400;
    const double h = H / n;
    for (int i = 0; i < n; ++i) {
      const Model::Flow k1 = cont.flow(y, u);
      const Model::Flow k2 = cont.flow((y + 0.5 * h * k1).eval(), u);
      const Model::Flow k3 = cont.flow((y + 0.5 * h * k2).eval(), u);
      const Model::Flow k4 = cont.flow((y + h * k3).eval(), u);
      y += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
    const Model::Point step1 = x + H * disc1.flow(x, u);
    const Model::Point step2 = x + H * disc2.flow(x, u);
    const double e1 = (step1 - y).norm(), e2 = (step2 - y).norm();
    EXPECT_LE(e1, 2e-3 * (1.0 + y.norm()));
    EXPECT_LE(e2, e1 / 10.0);  // fourth order: halving the step divides the error by ~16
    // the attitude channels are linear: their exact solution in closed form; one RK4 step at
    // h/τ = 0.5 has a relative error of 4e-4 in the decay factor
    const double er = std::exp(-H / cp.tauRoll), ep = std::exp(-H / cp.tauPitch);
    const double r0 = x[6] - cp.gainRoll * u[0], p0 = x[7] - cp.gainPitch * u[1];
    EXPECT_NEAR(step1[6], cp.gainRoll * u[0] + r0 * er, 4e-4 * std::abs(r0) + 1e-12);
    EXPECT_NEAR(step1[7], cp.gainPitch * u[1] + p0 * ep, 4e-4 * std::abs(p0) + 1e-12);
  }
  Model::Point hover = Model::Point::Zero();
  hover[2] = 3.0;
  EXPECT_LE(disc1.flow(hover, Model::Input(0, 0, dp.gravity)).norm(), 1e-12);
  EXPECT_LE(cont.flow(hover, Model::Input(0, 0, dp.gravity)).norm(), 1e-12);
}

// ---- the inner attitude loop --------------------------------------------------------------------

struct StepResponse {
  double tau = 0.0;    // time to 1 − e⁻¹ of the final value
  double final = 0.0;  // mean over the last 0.2 s
  double cross = 0.0;  // largest magnitude of the other angle
};

// Holds the command (roll or pitch = `angle`, thrust for level flight) from hover and records
// the true roll / pitch (ZYX).
StepResponse stepResponse(const AttitudeMpcParams& p, sim::PlantMode mode, bool roll,
                          double angle) {
  sim::QuadrotorPlant plant(sim::QuadrotorPlantParams{}, mode, 3);
  const models::Quadrotor quad;
  plant.reset(quad.makeState(Eigen::Vector3d(0, 0, 10), Eigen::Vector3d::Zero(), Rotation()));
  const Eigen::Vector3d cmd(roll ? angle : 0.0, roll ? 0.0 : angle, p.gravity / std::cos(angle));
  const double T = 1.0 + 6.0 * std::max(p.tauRoll, p.tauPitch);
  const int steps = static_cast<int>(std::lround(T / p.innerPeriod));
  std::vector<double> t(static_cast<std::size_t>(steps) + 1), a(t.size());
  StepResponse r;
  for (int i = 0; i <= steps; ++i) {
    const Eigen::Vector3d e = AttitudeMpc::eulerZyx(plant.trueState().R.matrix());
    t[static_cast<std::size_t>(i)] = i * p.innerPeriod;
    a[static_cast<std::size_t>(i)] = roll ? e.x() : e.y();
    r.cross = std::max(r.cross, std::abs(roll ? e.y() : e.x()));
    if (i == steps) break;
    const QPoint x = plant.estimate();
    plant.command(AttitudeMpc::innerLoop(p, x.get<"R">().matrix(), cmd, 0.0, 0.0));
    plant.advance(p.innerPeriod);
  }
  int n = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] >= T - 0.2) {
      r.final += a[i];
      ++n;
    }
  }
  r.final /= n;
  const double level = (1.0 - std::exp(-1.0)) * r.final;
  for (std::size_t i = 1; i < t.size(); ++i) {
    if (a[i] >= level) {
      r.tau = t[i - 1] + (level - a[i - 1]) / (a[i] - a[i - 1]) * (t[i] - t[i - 1]);
      break;
    }
  }
  return r;
}

TEST(AttitudeLoop, IdealPlantShowsTheModelledFirstOrderResponse) {
  for (const double tau : {0.1, 0.2}) {
    for (const double gain : {1.0, 0.9}) {
      AttitudeMpcParams p;
      p.tauRoll = p.tauPitch = tau;
      p.gainRoll = p.gainPitch = gain;
      for (const bool roll : {true, false}) {
        const double angle = 0.3;
        const StepResponse r = stepResponse(p, sim::PlantMode::Ideal, roll, angle);
        EXPECT_NEAR(r.tau, tau, 0.03 * tau) << (roll ? "roll" : "pitch") << " tau " << tau;
        EXPECT_NEAR(r.final, gain * angle, 0.01 * angle) << (roll ? "roll" : "pitch");
        EXPECT_LE(r.cross, 1e-3);
      }
    }
  }
}

TEST(AttitudeLoop, RealisticPlantStaysWithin30PercentOfTheModelledTimeConstant) {
  const AttitudeMpcParams p;
  for (const bool roll : {true, false}) {
    const double angle = 0.3;
    const StepResponse r = stepResponse(p, sim::PlantMode::Realistic, roll, angle);
    std::printf("realistic %s step: tau = %.3f s (model %.3f), final %.4f rad (model %.4f)\n",
                roll ? "roll" : "pitch", r.tau, p.tauRoll, r.final, p.gainRoll * angle);
    EXPECT_NEAR(r.tau, p.tauRoll, 0.3 * p.tauRoll) << (roll ? "roll" : "pitch");
    EXPECT_NEAR(r.final, p.gainRoll * angle, 0.1 * angle) << (roll ? "roll" : "pitch");
  }
}

TEST(AttitudeLoop, YawLoopTracksTheHeadingAndRatesAreBounded) {
  AttitudeMpcParams p;
  sim::QuadrotorPlant plant(sim::QuadrotorPlantParams{}, sim::PlantMode::Ideal, 1);
  const models::Quadrotor quad;
  plant.reset(quad.makeState(Eigen::Vector3d(0, 0, 10), Eigen::Vector3d::Zero(), Rotation()));
  const Eigen::Vector3d cmd(0.0, 0.0, p.gravity);
  const double yawRef = 3.0;  // the error is wrapped: the loop turns the short way
  for (int i = 0; i < 1600; ++i) {
    const QInput u =
        AttitudeMpc::innerLoop(p, plant.estimate().get<"R">().matrix(), cmd, yawRef, 0.0);
    EXPECT_LE(u.tail<3>().cwiseAbs().maxCoeff(), p.rateMax);
    plant.command(u);
    plant.advance(p.innerPeriod);
  }
  const Eigen::Vector3d e = AttitudeMpc::eulerZyx(plant.trueState().R.matrix());
  EXPECT_NEAR(std::remainder(e.z() - yawRef, 2.0 * 3.14159265358979323846), 0.0,
              0.02);  // 4 s at K_ψ = 1.8
  const QInput big = AttitudeMpc::innerLoop(p, Eigen::Matrix3d::Identity(),
                                            Eigen::Vector3d(0.7, -0.7, 100.0), 0.0, 50.0);
  EXPECT_LE(big.tail<3>().cwiseAbs().maxCoeff(), p.rateMax);
  EXPECT_DOUBLE_EQ(big[0], p.thrustMax);
}

// ---- closed loop
// ----------------------------------------------------------------------------------

struct Flight {
  double meanError = 0.0, maxError = 0.0, finalError = 0.0, finalSpeed = 0.0;
  double maxCommandTilt = 0.0, maxTilt = 0.0;
  int notOk = 0, steps = 0;
  bool finite = true;
  std::string failure;
};

reference::QuadrotorReference makeReference(const std::string& name) {
  return reference::QuadrotorReference(reference::makeTrajectory(name), models::Quadrotor());
}

Flight fly(AttitudeMpc& ctrl, const reference::QuadrotorReference& ref, sim::PlantMode mode,
           double duration, const Eigen::Vector3d& offset = Eigen::Vector3d::Zero()) {
  sim::QuadrotorPlant plant(sim::QuadrotorPlantParams{}, mode, 42);
  QPoint xd;
  QInput ud;
  ref.sample(0.0, xd, ud);
  plant.reset(QPoint(xd.get<"p">() + offset, xd.get<"v">(), xd.get<"R">()), ud);
  ctrl.reset();
  const double h = ctrl.period();
  Flight f;
  f.steps = static_cast<int>(std::lround(duration / h));
  for (int i = 0; i < f.steps; ++i) {
    const double t = i * h;
    const ControlOutput out = ctrl.step(t, plant.estimate(), ref);
    f.finite = f.finite && out.u.allFinite();
    if (!out.ok) {
      ++f.notOk;
      if (f.failure.empty()) f.failure = out.failure;
    }
    const Eigen::Vector3d c = ctrl.attitudeCommand();
    f.maxCommandTilt = std::max({f.maxCommandTilt, std::abs(c[0]), std::abs(c[1])});
    plant.command(out.u);
    plant.advance(h);
    ref.sample(t + h, xd, ud);
    const double e = (plant.trueState().p - xd.get<"p">()).norm();
    const Eigen::Vector3d eul = AttitudeMpc::eulerZyx(plant.trueState().R.matrix());
    f.maxTilt = std::max({f.maxTilt, std::abs(eul.x()), std::abs(eul.y())});
    f.meanError += e;
    f.maxError = std::max(f.maxError, e);
    f.finalError = e;
    f.finalSpeed = (plant.trueState().v - xd.get<"v">()).norm();
  }
  f.meanError /= f.steps;
  return f;
}

TEST(AttitudeMpc, InterfaceRatesAndDeterminism) {
  AttitudeMpc ctrl;
  EXPECT_EQ(ctrl.name(), "attitude-mpc");
  EXPECT_DOUBLE_EQ(ctrl.period(), ctrl.params().innerPeriod);
  const auto ref = makeReference("polynomial");
  QPoint xd;
  QInput ud;
  ref.sample(0.0, xd, ud);
  std::vector<QInput> first;
  for (int run = 0; run < 2; ++run) {
    ctrl.reset();
    EXPECT_EQ(ctrl.solves(), 0);
    for (int i = 0; i < 4 * ctrl.params().mpcEvery; ++i) {
      const ControlOutput out = ctrl.step(i * ctrl.period(), xd, ref);
      EXPECT_TRUE(out.ok) << out.failure;
      EXPECT_EQ(out.iterations > 0, i % ctrl.params().mpcEvery == 0) << i;
      if (run == 0) {
        first.push_back(out.u);
      } else {
        EXPECT_EQ(out.u, first[static_cast<std::size_t>(i)]) << "step " << i;
      }
    }
    EXPECT_EQ(ctrl.solves(), 4);
  }
  // At the reference state and time 0 the command is (close to) the reference input.
  ctrl.reset();
  const ControlOutput out = ctrl.step(0.0, xd, ref);
  EXPECT_NEAR(out.u[0], ud[0], 0.05);
  EXPECT_LE((out.u.tail<3>() - ud.tail<3>()).norm(), 0.05);
}

TEST(AttitudeMpc, RecoversHoverFromAnOffset) {
  reference::Hover::Params hp;
  hp.position = Eigen::Vector3d(0.0, 0.0, 2.0);
  hp.heading = 0.6;
  hp.duration = 5.0;
  const reference::QuadrotorReference ref(std::make_shared<const reference::Hover>(hp),
                                          models::Quadrotor());
  AttitudeMpc ctrl;
  const Eigen::Vector3d offset(1.0, -0.8, 0.5);
  const Flight ideal = fly(ctrl, ref, sim::PlantMode::Ideal, 5.0, offset);
  EXPECT_TRUE(ideal.finite);
  EXPECT_EQ(ideal.notOk, 0) << ideal.failure;
  EXPECT_LT(ideal.finalError, 0.01);
  EXPECT_LT(ideal.finalSpeed, 0.02);
  EXPECT_LE(ideal.maxError, offset.norm() * 1.05);  // no large overshoot away from the target
  const Flight real = fly(ctrl, ref, sim::PlantMode::Realistic, 5.0, offset);
  EXPECT_TRUE(real.finite);
  EXPECT_LT(real.finalError, 0.08);  // estimate bias σ = 1 cm per axis
}

TEST(AttitudeMpc, TracksThePolynomialTrajectoryOnTheRealisticPlant) {
  const auto ref = makeReference("polynomial");
  AttitudeMpc ctrl;
  const Flight f = fly(ctrl, ref, sim::PlantMode::Realistic, ref.duration());
  std::printf("polynomial, realistic plant: mean |p - p^d| = %.4f m, max %.4f m, tilt %.1f deg\n",
              f.meanError, f.maxError, f.maxTilt / kDeg);
  EXPECT_TRUE(f.finite);
  EXPECT_EQ(f.notOk, 0) << f.failure;
  EXPECT_LT(f.meanError, 0.15);
  const Flight g = fly(ctrl, ref, sim::PlantMode::Ideal, ref.duration());
  std::printf("polynomial, ideal plant: mean |p - p^d| = %.4f m, max %.4f m\n", g.meanError,
              g.maxError);
  EXPECT_LT(g.meanError, 0.15);
}

TEST(AttitudeMpc, HonoursTheTiltLimitAndReportsFlipsItCannotFly) {
  const auto ref = makeReference("vertical-circle-flips");
  AttitudeMpc ctrl;
  const double limit = ctrl.params().maxTilt;
  const Flight f = fly(ctrl, ref, sim::PlantMode::Ideal, 3.0);
  EXPECT_TRUE(f.finite);
  EXPECT_LE(f.maxCommandTilt, limit + 1e-12);
  EXPECT_LE(f.maxTilt, limit + 0.2 * kDeg);   // first-order response of bounded commands
  EXPECT_GT(f.maxCommandTilt, limit - 1e-9);  // it did saturate
  EXPECT_GT(f.notOk, 0);
  EXPECT_NE(f.failure.find("45.0 deg"), std::string::npos) << f.failure;
  EXPECT_NE(f.failure.find("attitude-mpc"), std::string::npos) << f.failure;
  // A tighter limit is honoured as well, on the realistic plant's commands.
  AttitudeMpcParams p;
  p.maxTilt = 30.0 * kDeg;
  AttitudeMpc tight(p);
  const Flight g = fly(tight, ref, sim::PlantMode::Realistic, 2.5);
  EXPECT_TRUE(g.finite);
  EXPECT_LE(g.maxCommandTilt, p.maxTilt + 1e-12);
  EXPECT_NE(g.failure.find("30.0 deg"), std::string::npos) << g.failure;
}

TEST(AttitudeMpc, StepDoesNotAllocate) {
  const auto ref = makeReference("polynomial");
  AttitudeMpc ctrl;
  sim::QuadrotorPlant plant(sim::QuadrotorPlantParams{}, sim::PlantMode::Ideal, 5);
  QPoint xd;
  QInput ud;
  ref.sample(0.0, xd, ud);
  plant.reset(xd, ud);
  long allocations = 0;
  for (int i = 0; i < 800; ++i) {
    const QPoint x = plant.estimate();
    const long before = g_allocations.load();
    const ControlOutput out = ctrl.step(i * ctrl.period(), x, ref);
    allocations += g_allocations.load() - before;
    ASSERT_TRUE(out.ok) << out.failure;
    plant.command(out.u);
    plant.advance(ctrl.period());
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(ctrl.solves(), 800 / ctrl.params().mpcEvery);
}

TEST(AttitudeMpc, NonFiniteEstimateIsAnError) {
  const auto ref = makeReference("hover");
  AttitudeMpc ctrl;
  QPoint xd;
  QInput ud;
  ref.sample(0.0, xd, ud);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_THROW(
      ctrl.step(0.0, QPoint(Eigen::Vector3d(nan, 0, 1), xd.get<"v">(), xd.get<"R">()), ref),
      NonFiniteError);
  EXPECT_THROW(
      ctrl.step(0.0, QPoint(xd.get<"p">(), Eigen::Vector3d(0, inf, 0), xd.get<"R">()), ref),
      NonFiniteError);
  EXPECT_THROW(
      ctrl.step(
          0.0,
          QPoint(xd.get<"p">(), xd.get<"v">(),
                 Rotation::fromUnitQuaternionUnchecked(Eigen::Quaterniond(nan, 0.0, 0.0, 0.0))),
          ref),
      NonFiniteError);
  EXPECT_THROW(ctrl.step(nan, xd, ref), NonFiniteError);
  EXPECT_NO_THROW(ctrl.step(0.0, xd, ref));
}

}  // namespace
}  // namespace ommpc::control
