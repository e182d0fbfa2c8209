// QuadrotorPlant: the ideal plant is the MPC's model (analytic solution, convergence of the
// model's discrete step), the realistic one obeys rigid-body mechanics (energy and angular
// momentum), holds hover, has the configured motor lags, rate-loop response, drag, latency and
// thrust limits, stays on SO(3), is deterministic per seed, reads its parameters from YAML
// with located errors, rejects bad input, and allocates nothing while it runs.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <new>
#include <numbers>
#include <ommpc/config/reader.hpp>
#include <ommpc/errors.hpp>
#include <ommpc/models/quadrotor.hpp>
#include <ommpc/sim/quadrotor_plant.hpp>
#include <ommpc/system/system.hpp>
#include <random>
#include <string>
#include <vector>

#include "support/count_allocations.hpp"

namespace ommpc::sim {
namespace {

using models::Quadrotor;
using Input = Quadrotor::Input;
using Point = Quadrotor::Point;
constexpr double kG = 9.81;

QuadrotorPlantParams quietParams(double latency = 0.0) {
  QuadrotorPlantParams p;
  p.latency = latency;
  p.noise = NoiseParams{0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  return p;
}

Point makePoint(const Eigen::Vector3d& p, const Eigen::Vector3d& v, const Rotation& R) {
  return Point(p, v, R);
}

double orthonormalityError(const Rotation& R) {
  const Eigen::Matrix3d M = R.matrix();
  return (M.transpose() * M - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
}

// Rotation about a fixed axis by Eigen's AngleAxis (independent of the library's so3).
Eigen::Matrix3d expAxis(const Eigen::Vector3d& w) {
  const double a = w.norm();
  if (a == 0.0) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(a, w / a).toRotationMatrix();
}

// ---------------------------------------------------------------------------------------------
// Ideal mode

TEST(IdealPlant, MatchesTheAnalyticSolutionForConstantThrustAndRate) {
  const QuadrotorPlantParams params;
  QuadrotorPlant plant(params, PlantMode::Ideal, 1);
  const Eigen::Vector3d p0(1.0, -2.0, 3.0), v0(0.5, 0.2, -1.0);
  const Eigen::Matrix3d R0 = expAxis(Eigen::Vector3d(0.3, -0.5, 0.9));
  plant.reset(makePoint(p0, v0, Rotation::fromMatrix(R0)));
  const double a = 14.0;
  const Eigen::Vector3d w(2.0, -1.5, 3.0);
  plant.command(Input(a, w[0], w[1], w[2]));
  const double T = 1.3;
  for (int k = 0; k < 130; ++k) plant.advance(0.01);
  ASSERT_NEAR(plant.time(), T, 1e-12);

  // R(t) = R0 Exp(ω t); v = v0 + g t + a R0 ∫ Exp(ω s) e3 ds; p = p0 + v0 t + ½ g t² +
  // a R0 ∫ (t − s) Exp(ω s) e3 ds — the integrals by composite Simpson (error ~1e-14).
  const int n = 4000;
  Eigen::Vector3d I1 = Eigen::Vector3d::Zero(), I2 = Eigen::Vector3d::Zero();
  for (int i = 0; i <= n; ++i) {
    const double s = T * i / n;
    const double c = (i == 0 || i == n) ? 1.0 : (i % 2 ? 4.0 : 2.0);
    const Eigen::Vector3d e = expAxis(w * s).col(2);
    I1 += c * e;
    I2 += c * (T - s) * e;
  }
  I1 *= T / (3.0 * n);
  I2 *= T / (3.0 * n);
  const Eigen::Vector3d g(0.0, 0.0, -params.gravity);
  const Eigen::Vector3d vT = v0 + g * T + a * R0 * I1;
  const Eigen::Vector3d pT = p0 + v0 * T + 0.5 * g * T * T + a * R0 * I2;
  const Eigen::Matrix3d RT = R0 * expAxis(w * T);
  const PlantState& s = plant.trueState();
  EXPECT_LT((s.p - pT).norm(), 1e-9);
  EXPECT_LT((s.v - vT).norm(), 1e-9);
  EXPECT_LT((s.R.matrix() - RT).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(s.omega, w);
  // No noise, the command is the input.
  const Point e = plant.estimate();
  EXPECT_EQ(e.get<"p">(), s.p);
  EXPECT_EQ(plant.actualInput(), Input(a, w[0], w[1], w[2]));
}

TEST(IdealPlant, TheModelsDiscreteStepConvergesToIt) {
  const Quadrotor model;
  QuadrotorPlant plant(QuadrotorPlantParams(), PlantMode::Ideal, 1);
  const Point x0 = makePoint(Eigen::Vector3d(0.0, 0.0, 1.0), Eigen::Vector3d(1.0, 0.0, 0.0),
                             Rotation::exp(Eigen::Vector3d(0.1, 0.2, 0.0)));
  plant.reset(x0);
  // A time-varying command (zero-order hold at 100 Hz) with several full rotations.
  auto u = [](int k) {
    const double t = 0.01 * k;
    return Input(12.0 + 5.0 * std::sin(2.0 * t), 6.0 * std::sin(3.0 * t), 4.0 * std::cos(t), 2.0);
  };
  const int steps = 100;
  double err[2] = {0.0, 0.0};
  const int substeps[2] = {100, 1000};  // Δt = 1e-4 and 1e-5
  Point xm[2] = {x0, x0};
  for (int k = 0; k < steps; ++k) {
    plant.command(u(k));
    plant.advance(0.01);
    for (int j = 0; j < 2; ++j) {
      for (int i = 0; i < substeps[j]; ++i) {
        xm[j] = discreteStep(model, xm[j], u(k), 0.01 / substeps[j]);
      }
    }
  }
  const Point xp = plant.trueModelState();
  for (int j = 0; j < 2; ++j) {
    err[j] = model.manifold().boxminus(xm[j], xp).norm();
  }
  EXPECT_LT(err[1], 2e-4);
  // First order (the discrete model is Euler on the manifold): ten times smaller Δt, ten
  // times smaller error — so both converge to the same solution.
  EXPECT_GT(err[0] / err[1], 7.0);
  EXPECT_LT(err[0] / err[1], 13.0);
}

// ---------------------------------------------------------------------------------------------
// Rigid body

struct TorqueFreeRun {
  double energyError;
  double momentumError;
};

TorqueFreeRun torqueFree(double integratorRate) {
  QuadrotorPlantParams p = quietParams();
  p.integratorRate = integratorRate;
  p.inertia = Eigen::Vector3d(0.011, 0.014, 0.021);
  p.inertiaProducts = Eigen::Vector3d(0.0012, -0.0008, 0.0005);
  QuadrotorPlant plant(p, PlantMode::Realistic, 1);
  PlantState s;
  s.R = Rotation::exp(Eigen::Vector3d(0.2, -0.4, 1.0));
  s.omega = Eigen::Vector3d(4.0, -3.0, 6.0);
  s.motorThrust.setConstant(3.0);
  plant.reset(s, Input(4.0 * 3.0 / p.mass, 0.0, 0.0, 0.0));
  plant.overrideMotors(Eigen::Vector4d::Constant(3.0));  // equal thrusts: no torque
  const Eigen::Matrix3d J = p.inertiaMatrix();
  auto energy = [&](const PlantState& x) { return 0.5 * x.omega.dot(J * x.omega); };
  auto momentum = [&](const PlantState& x) -> Eigen::Vector3d {
    return x.R.matrix() * (J * x.omega);
  };
  const double E0 = energy(plant.trueState());
  const Eigen::Vector3d L0 = momentum(plant.trueState());
  TorqueFreeRun r{0.0, 0.0};
  for (int k = 0; k < 100; ++k) {
    plant.advance(0.02);
    r.energyError = std::max(r.energyError, std::abs(energy(plant.trueState()) - E0) / E0);
    r.momentumError =
        std::max(r.momentumError, (momentum(plant.trueState()) - L0).norm() / L0.norm());
  }
  EXPECT_EQ(plant.trueState().motorThrust, Eigen::Vector4d::Constant(3.0));
  return r;
}

TEST(RealisticPlant, TorqueFreeMotionConservesEnergyAndAngularMomentum) {
  const TorqueFreeRun fine = torqueFree(2000.0);
  const TorqueFreeRun coarse = torqueFree(1000.0);
  // RK4's local error is about (h|ω|)⁵/5! per step: over T/h steps at |ω| = 7.8 rad/s,
  // h = 0.5 ms, about 3e-11 (a second-order scheme would give ~1e-9).
  const double h = 1.0 / 2000.0, w = Eigen::Vector3d(4.0, -3.0, 6.0).norm();
  const double bound = (2.0 / h) * std::pow(h * w, 5) / 120.0;
  EXPECT_LT(fine.energyError, bound);
  EXPECT_LT(fine.momentumError, bound);
  // Fourth order: halving the step divides the drift by about 16.
  EXPECT_GT(coarse.momentumError / fine.momentumError, 10.0);
  EXPECT_LT(coarse.momentumError / fine.momentumError, 24.0);
}

TEST(RealisticPlant, HoverEquilibriumHolds) {
  const QuadrotorPlantParams p = quietParams(0.01);
  QuadrotorPlant plant(p, PlantMode::Realistic, 1);
  const Point x0 = makePoint(Eigen::Vector3d(1.0, 2.0, 3.0), Eigen::Vector3d::Zero(),
                             Rotation::exp(Eigen::Vector3d(0.0, 0.0, 0.7)));  // yawed, level
  plant.reset(x0);
  for (int k = 0; k < 500; ++k) {
    plant.command(Input(p.gravity, 0.0, 0.0, 0.0));
    plant.advance(0.01);
  }
  const PlantState& s = plant.trueState();
  EXPECT_LT((s.p - x0.get<"p">()).norm(), 1e-9);
  EXPECT_LT(s.v.norm(), 1e-9);
  EXPECT_LT(SO3().boxminus(s.R, x0.get<"R">()).norm(), 1e-12);
  EXPECT_LT(s.omega.norm(), 1e-12);
  EXPECT_NEAR(plant.actualInput()[0], p.gravity, 1e-12);
  EXPECT_LT((s.motorThrust - Eigen::Vector4d::Constant(0.25 * p.mass * p.gravity)).norm(), 1e-12);
}

// ---------------------------------------------------------------------------------------------
// Motors, rate loop, drag, latency, saturation

TEST(RealisticPlant, MotorStepResponseHasTheConfiguredTimeConstants) {
  const QuadrotorPlantParams p = quietParams();
  QuadrotorPlant plant(p, PlantMode::Realistic, 1);
  plant.reset(Quadrotor().manifold().identity());
  const double T0 = plant.trueState().motorThrust[0];
  const double T1 = 0.25 * p.mass * 2.0 * kG;
  plant.command(Input(2.0 * kG, 0.0, 0.0, 0.0));
  plant.advance(p.motor.tauUp);
  const double up = (plant.trueState().motorThrust[0] - T0) / (T1 - T0);
  EXPECT_NEAR(up, 1.0 - std::exp(-1.0), 2e-3);
  for (int i = 1; i < 4; ++i) {
    EXPECT_EQ(plant.trueState().motorThrust[i], plant.trueState().motorThrust[0]);
  }
  plant.advance(0.5);  // settle at T1
  EXPECT_NEAR(plant.trueState().motorThrust[0], T1, 1e-6 * T1);
  const double T2 = 0.25 * p.mass * 0.5 * kG;
  plant.command(Input(0.5 * kG, 0.0, 0.0, 0.0));
  // t = 0.515 s lies on the rate-loop grid: the command takes effect at once.
  const double start = plant.trueState().motorThrust[0];
  plant.advance(p.motor.tauDown);
  const double down = (start - plant.trueState().motorThrust[0]) / (start - T2);
  EXPECT_NEAR(down, 1.0 - std::exp(-1.0), 2e-3);
  EXPECT_LT(p.motor.tauUp, p.motor.tauDown);
}

TEST(RealisticPlant, RateLoopTracksARateStep) {
  const QuadrotorPlantParams p = quietParams();
  const RateControllerParams& rc = p.rateController;
  // Second-order model of the loop: motor lag τ_m (mean of up and down, as two motors rise and
  // two fall), ω̈ τ_m + (1 + K_d) ω̇ + K_p ω = K_p ω_c. The integral adds about
  // (K_i/K_p) ∫(1 − ω/ω_c) dt = (K_i/K_p)(2ζ/ω_n) of overshoot.
  const double tauM = 0.5 * (p.motor.tauUp + p.motor.tauDown);
  const double wn = std::sqrt(rc.kp[0] / tauM);
  const double zeta = (1.0 + rc.kd[0]) / (2.0 * std::sqrt(rc.kp[0] * tauM));
  ASSERT_LT(zeta, 1.0);
  const double riseModel = (1.0 - 0.4167 * zeta + 2.917 * zeta * zeta) / wn;  // 10–90 %
  const double overshootModel = std::exp(-std::numbers::pi * zeta / std::sqrt(1.0 - zeta * zeta)) +
                                (rc.ki[0] / rc.kp[0]) * (2.0 * zeta / wn);
  for (int axis = 0; axis < 2; ++axis) {
    QuadrotorPlant plant(p, PlantMode::Realistic, 1);
    plant.reset(Quadrotor().manifold().identity());
    const double step = 2.0;
    Input u(kG, 0.0, 0.0, 0.0);
    u[1 + axis] = step;
    plant.command(u);
    double t10 = -1.0, t90 = -1.0, peak = 0.0, crossTalk = 0.0;
    const double h = 1.0 / p.integratorRate;
    while (plant.time() < 0.5) {
      plant.advance(h);
      const Eigen::Vector3d w = plant.trueState().omega;
      if (t10 < 0.0 && w[axis] >= 0.1 * step) t10 = plant.time();
      if (t90 < 0.0 && w[axis] >= 0.9 * step) t90 = plant.time();
      peak = std::max(peak, w[axis]);
      crossTalk = std::max(crossTalk, std::abs(w[1 - axis]) + std::abs(w[2]));
    }
    const double rise = t90 - t10;
    const double overshoot = peak / step - 1.0;
    EXPECT_GT(rise, 0.5 * riseModel) << axis;
    EXPECT_LT(rise, 1.5 * riseModel) << axis;
    EXPECT_GT(overshoot, 0.0) << axis;  // the integral always overshoots a little
    EXPECT_LT(overshoot, 1.5 * overshootModel) << axis;
    EXPECT_LT(crossTalk, 1e-9) << axis;
    // The integral's tail decays with K_i / K_p.
    plant.advance(3.0 - plant.time());
    const double tail = 1.5 * overshootModel * std::exp(-(rc.ki[0] / rc.kp[0]) * 2.5);
    EXPECT_LT(std::abs(plant.trueState().omega[axis] / step - 1.0), tail) << axis;
  }
}

TEST(RealisticPlant, ConstantRateCommandIsTrackedInSteadyState) {
  QuadrotorPlantParams p = quietParams(0.01);
  p.inertiaProducts = Eigen::Vector3d(0.0005, -0.0004, 0.0003);  // gyroscopic coupling
  p.rateController.gyroscopicFeedForward = false;                // the integral has to do it
  QuadrotorPlant plant(p, PlantMode::Realistic, 1);
  plant.reset(Quadrotor().manifold().identity());
  const Eigen::Vector3d wc(0.4, -0.3, 1.0);
  plant.command(Input(kG, wc[0], wc[1], wc[2]));
  plant.advance(4.0);
  // Without the integral, P alone would leave the error J⁻¹(ω × Jω)/K_p (the gyroscopic torque
  // it has to supply), ~7e-3 |ω_c| here; the integral removes it (time constant K_p/K_i).
  const Eigen::Matrix3d J = p.inertiaMatrix();
  const Eigen::Vector3d pOnly = (J.inverse() * wc.cross(J * wc)).cwiseQuotient(p.rateController.kp);
  ASSERT_GT(pOnly.norm(), 5e-3 * wc.norm());
  EXPECT_LT((plant.trueState().omega - wc).norm(), 0.3 * pOnly.norm());
  EXPECT_LT((plant.actualInput().tail<3>() - wc).norm(), 0.3 * pOnly.norm());
}

TEST(RealisticPlant, RotorDragDecaysBodyVelocity) {
  for (const double induced : {0.0, 0.05}) {
    QuadrotorPlantParams p = quietParams();
    p.drag.induced = induced;
    QuadrotorPlant plant(p, PlantMode::Realistic, 1);
    const Eigen::Vector3d v0(3.0, -2.0, 0.0);
    plant.reset(makePoint(Eigen::Vector3d::Zero(), v0, Rotation()));
    plant.advance(1.0);
    // Level hover: a_xy = −(d + k_ind a_T) v_xy per axis, with a_T = g.
    const Eigen::Vector3d v = plant.trueState().v;
    for (int i = 0; i < 2; ++i) {
      const double rate = p.drag.linear[i] + induced * p.gravity;
      EXPECT_NEAR(v[i], v0[i] * std::exp(-rate), 1e-9) << i << " " << induced;
    }
    EXPECT_LT(std::abs(v[2]), 1e-9);
  }
}

// ω_x and the motor thrusts sampled every integration step from a rate step at t = 0.1 s.
std::vector<Eigen::Matrix<double, 5, 1>> stepTrace(double latency, int samples) {
  QuadrotorPlantParams p = quietParams(latency);
  QuadrotorPlant plant(p, PlantMode::Realistic, 1);
  plant.reset(Quadrotor().manifold().identity());
  plant.advance(0.1);
  plant.command(Input(1.2 * kG, 1.5, -0.5, 0.3));
  std::vector<Eigen::Matrix<double, 5, 1>> out;
  for (int k = 0; k < samples; ++k) {
    Eigen::Matrix<double, 5, 1> r;
    r << plant.trueState().omega[0], plant.trueState().motorThrust;
    out.push_back(r);
    plant.advance(1.0 / p.integratorRate);
  }
  return out;
}

TEST(RealisticPlant, LatencyDelaysTheResponseByTheConfiguredTime) {
  const QuadrotorPlantParams p;
  const double tick = 1.0 / p.rateController.rate;
  const double h = 1.0 / p.integratorRate;
  const std::vector<Eigen::Matrix<double, 5, 1>> base = stepTrace(0.0, 800);
  EXPECT_GT(std::abs(base[40][0]), 0.1);  // it responds
  // A latency on the rate-loop grid shifts the response exactly; another one is rounded up to
  // the next rate-loop tick.
  for (const double latency : {0.02, 0.011}) {
    const double delay = std::ceil(latency / tick - 1e-9) * tick;
    const int shift = static_cast<int>(std::lround(delay / h));
    const std::vector<Eigen::Matrix<double, 5, 1>> late = stepTrace(latency, 800);
    for (int k = 0; k < shift; ++k) {
      EXPECT_EQ(late[k], base[0]) << latency << " " << k;  // nothing happens before
    }
    double worst = 0.0;
    for (int k = shift; k < 800; ++k) worst = std::max(worst, (late[k] - base[k - shift]).norm());
    EXPECT_LT(worst, 1e-9) << latency;
  }
}

TEST(RealisticPlant, ThrustSaturationIsHonoured) {
  const QuadrotorPlantParams p = quietParams();
  QuadrotorPlant plant(p, PlantMode::Realistic, 1);
  plant.reset(Quadrotor().manifold().identity());
  const double aMax = p.maxThrustAcceleration();
  ASSERT_NEAR(aMax / kG, 4.5, 0.1);                // the default airframe: about 4.5 g
  plant.command(Input(6.0 * kG, 0.5, -0.5, 0.2));  // with a rate command on top
  for (int k = 0; k < 300; ++k) {
    plant.advance(0.001);
    EXPECT_LE(plant.actualInput()[0], aMax * (1.0 + 1e-12));
    EXPECT_LE(plant.trueState().motorThrust.maxCoeff(), p.motor.thrustMax * (1.0 + 1e-12));
  }
  plant.command(Input(6.0 * kG, 0.0, 0.0, 0.0));
  plant.advance(0.5);
  EXPECT_GT(plant.actualInput()[0], 0.999 * aMax);
  // And the floor: a zero command gives the idle thrust.
  plant.command(Input(0.0, 0.0, 0.0, 0.0));
  plant.advance(0.5);
  EXPECT_NEAR(plant.actualInput()[0], 4.0 * p.motor.thrustMin / p.mass, 1e-3);
}

TEST(Mixer, ReproducesFeasibleWrenchesAndKeepsRollPitchFirst) {
  const QuadrotorPlantParams p;
  const QuadrotorPlant plant(p, PlantMode::Realistic, 1);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  const double hover = p.mass * p.gravity;
  int feasible = 0;
  for (int i = 0; i < 200; ++i) {
    const double F = hover * (1.0 + 0.5 * U(rng));
    const Eigen::Vector3d tau(0.3 * U(rng), 0.3 * U(rng), 0.02 * U(rng));
    Eigen::Vector3d sat;
    const Eigen::Vector4d T = plant.mix(F, tau, &sat);
    EXPECT_GE(T.minCoeff(), p.motor.thrustMin);
    EXPECT_LE(T.maxCoeff(), p.motor.thrustMax);
    if (sat.isZero() && T.minCoeff() > p.motor.thrustMin && T.maxCoeff() < p.motor.thrustMax) {
      ++feasible;
      const Eigen::Vector4d W = plant.wrench(T);
      EXPECT_NEAR(W[0], F, 1e-12 * F);
      EXPECT_LT((W.tail<3>() - tau).norm(), 1e-12);
    }
  }
  EXPECT_GT(feasible, 100);
  // Roll plus more yaw than the headroom allows, at hover: roll exact, the collective kept,
  // yaw cut (and flagged) to what the headroom gives.
  Eigen::Vector3d sat;
  const Eigen::Vector3d tau(0.5, 0.0, 0.5);
  const Eigen::Vector4d T = plant.mix(hover, tau, &sat);
  const Eigen::Vector4d W = plant.wrench(T);
  EXPECT_NEAR(W[0], hover, 1e-12);
  EXPECT_NEAR(W[1], tau[0], 1e-12);
  EXPECT_NEAR(W[2], 0.0, 1e-12);
  EXPECT_GT(W[3], 0.05 * tau[2]);
  EXPECT_LT(W[3], tau[2]);
  EXPECT_EQ(sat, Eigen::Vector3d(0.0, 0.0, 1.0));
  EXPECT_NEAR(T.minCoeff(), p.motor.thrustMin, 1e-12);  // the limiting motor
  // Large roll torque at low thrust: roll kept, the collective rises to make room (airmode).
  const Eigen::Vector4d T1 = plant.mix(0.3 * hover, Eigen::Vector3d(1.5, 0.0, 0.0), &sat);
  const Eigen::Vector4d W1 = plant.wrench(T1);
  EXPECT_NEAR(W1[1], 1.5, 1e-12);
  EXPECT_GT(W1[0], 0.3 * hover);
  EXPECT_TRUE(sat.isZero());
  // More roll than the motors can give: scaled, flagged, direction kept.
  const Eigen::Vector4d T2 = plant.mix(hover, Eigen::Vector3d(-10.0, 5.0, 0.0), &sat);
  const Eigen::Vector4d W2 = plant.wrench(T2);
  EXPECT_EQ(sat, Eigen::Vector3d(-1.0, 1.0, 0.0));
  EXPECT_NEAR(W2[1] / W2[2], -2.0, 1e-9);
  EXPECT_NEAR(T2.maxCoeff() - T2.minCoeff(), p.motor.thrustMax - p.motor.thrustMin, 1e-9);
}

// ---------------------------------------------------------------------------------------------
// Long runs, noise, determinism

// An aggressive command: flips about all axes, thrust around hover.
Input wildCommand(double t) {
  return Input(kG * (1.0 + 0.6 * std::sin(1.7 * t)), 8.0 * std::sin(2.3 * t),
               6.0 * std::cos(1.1 * t), 3.0 * std::sin(0.7 * t));
}

TEST(RealisticPlant, RotationStaysOrthonormalOverALongRun) {
  QuadrotorPlant plant(QuadrotorPlantParams(), PlantMode::Realistic, 11);
  double worst = 0.0, worstNorm = 0.0, turned = 0.0;
  for (int k = 0; k < 1000; ++k) {
    plant.command(wildCommand(0.01 * k));
    plant.advance(0.01);
    worst = std::max(worst, orthonormalityError(plant.trueState().R));
    worstNorm = std::max(worstNorm, std::abs(plant.trueState().R.quaternion().norm() - 1.0));
    turned += 0.01 * plant.trueState().omega.norm();
  }
  EXPECT_GT(turned, 40.0);  // several full turns
  EXPECT_LT(worst, 1e-13);
  EXPECT_LT(worstNorm, 1e-14);
}

struct FlightRecord {
  std::vector<PlantState> states;
  std::vector<Point> estimates;
};

FlightRecord fly(std::uint64_t seed, int steps = 200) {
  QuadrotorPlant plant(QuadrotorPlantParams(), PlantMode::Realistic, seed);
  FlightRecord r;
  for (int k = 0; k < steps; ++k) {
    plant.command(wildCommand(0.01 * k));
    plant.advance(0.01);
    r.states.push_back(plant.trueState());
    r.estimates.push_back(plant.estimate());
  }
  return r;
}

bool sameBits(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::memcmp(a.data(), b.data(), sizeof(double) * 3) == 0;
}
bool sameBits(const PlantState& a, const PlantState& b) {
  return sameBits(a.p, b.p) && sameBits(a.v, b.v) && sameBits(a.omega, b.omega) &&
         std::memcmp(a.R.quaternion().coeffs().data(), b.R.quaternion().coeffs().data(),
                     4 * sizeof(double)) == 0 &&
         std::memcmp(a.motorThrust.data(), b.motorThrust.data(), 4 * sizeof(double)) == 0;
}
bool sameBits(const Point& a, const Point& b) {
  return sameBits(a.get<"p">(), b.get<"p">()) && sameBits(a.get<"v">(), b.get<"v">()) &&
         std::memcmp(a.get<"R">().quaternion().coeffs().data(),
                     b.get<"R">().quaternion().coeffs().data(), 4 * sizeof(double)) == 0;
}

TEST(RealisticPlant, RunsAreBitIdenticalPerSeedAndDifferAcrossSeeds) {
  const FlightRecord a = fly(42), b = fly(42), c = fly(43);
  bool identical = true, estimatesDiffer = true;
  for (std::size_t k = 0; k < a.states.size(); ++k) {
    identical =
        identical && sameBits(a.states[k], b.states[k]) && sameBits(a.estimates[k], b.estimates[k]);
    estimatesDiffer = estimatesDiffer && !sameBits(a.estimates[k], c.estimates[k]);
  }
  EXPECT_TRUE(identical);
  EXPECT_TRUE(estimatesDiffer);
  EXPECT_FALSE(sameBits(a.states.back(), c.states.back()));  // gyro noise changes the flight
  // reset() repeats the run.
  QuadrotorPlant plant(QuadrotorPlantParams(), PlantMode::Realistic, 42);
  for (int pass = 0; pass < 2; ++pass) {
    plant.reset(Quadrotor().manifold().identity());
    for (int k = 0; k < 50; ++k) {
      plant.command(wildCommand(0.01 * k));
      plant.advance(0.01);
      ASSERT_TRUE(sameBits(plant.trueState(), a.states[static_cast<std::size_t>(k)])) << pass;
      ASSERT_TRUE(sameBits(plant.estimate(), a.estimates[static_cast<std::size_t>(k)])) << pass;
    }
  }
}

TEST(RealisticPlant, EstimateErrorsHaveTheConfiguredBiasAndSpread) {
  const QuadrotorPlantParams p;
  QuadrotorPlant plant(p, PlantMode::Realistic, 9);
  const Eigen::Matrix<double, 9, 1> bias = plant.estimateBias();
  const Eigen::Matrix<double, 9, 1> sigma =
      (Eigen::Matrix<double, 9, 1>() << Eigen::Vector3d::Constant(p.noise.position),
       Eigen::Vector3d::Constant(p.noise.velocity), Eigen::Vector3d::Constant(p.noise.attitude))
          .finished();
  EXPECT_FALSE(bias.isZero());
  const int n = 4000;
  Eigen::Matrix<double, 9, 1> sum = Eigen::Matrix<double, 9, 1>::Zero();
  Eigen::Matrix<double, 9, 1> sumSq = Eigen::Matrix<double, 9, 1>::Zero();
  const Quadrotor::State M;
  const Point truth = plant.trueModelState();
  for (int k = 0; k < n; ++k) {
    const Eigen::Matrix<double, 9, 1> e = M.boxminus(plant.estimate(), truth);
    sum += e;
    sumSq += e.cwiseProduct(e);
  }
  const Eigen::Matrix<double, 9, 1> mean = sum / n;
  const Eigen::Matrix<double, 9, 1> var = sumSq / n - mean.cwiseProduct(mean);
  for (int i = 0; i < 9; ++i) {
    // Mean within 5 standard errors of the bias; spread within 10 % (the rotation error is
    // Log(Exp(b + n)), equal to b + n to first order).
    EXPECT_NEAR(mean[i], bias[i], 5.0 * sigma[i] / std::sqrt(double(n)) + 1e-6) << i;
    EXPECT_NEAR(std::sqrt(var[i]), sigma[i], 0.1 * sigma[i]) << i;
  }
}

// ---------------------------------------------------------------------------------------------
// Parameters from YAML

std::string defaultConfigPath() {
  return (std::filesystem::path(__FILE__).parent_path().parent_path().parent_path() / "config" /
          "quadrotor.yaml")
      .string();
}

void expectEqual(const QuadrotorPlantParams& a, const QuadrotorPlantParams& b) {
  config::Writer wa, wb;
  a.write(wa);
  b.write(wb);
  EXPECT_EQ(wa.str(), wb.str());  // every parameter, exactly (shortest round-trip doubles)
}

TEST(PlantParams, TheDefaultConfigFileHoldsTheCompiledDefaults) {
  const config::Reader root = config::Reader::loadFile(defaultConfigPath());
  QuadrotorPlantParams fromFile;
  fromFile.mass = 99.0;  // overwritten by the file
  fromFile.read(root.child("plant"));
  EXPECT_NO_THROW(root.child("plant").finish());  // (mpc: and sim: are read by QuadrotorSimConfig)
  expectEqual(fromFile, QuadrotorPlantParams());
}

TEST(PlantParams, WriteThenReadGivesTheSameParameters) {
  QuadrotorPlantParams p;
  p.mass = 0.734;
  p.inertiaProducts = Eigen::Vector3d(1e-4, -2e-4, 3e-5);
  p.motor.tauUp = 0.0123;
  p.rateController.kp = Eigen::Vector3d(33.3, 44.4, 5.5);
  p.rateController.inertiaFeedForward = true;
  p.drag.induced = 0.02;
  p.noise.gyro = 0.0;
  p.envelope.maxSpeed = 123.0;
  config::Writer w;
  p.write(w.child("plant"));
  const config::Reader r = config::Reader::loadString(w.str(), "written.yaml");
  QuadrotorPlantParams q;
  q.read(r.child("plant"));
  expectEqual(p, q);
  EXPECT_EQ(q.mass, 0.734);
  EXPECT_TRUE(q.rateController.inertiaFeedForward);
}

std::string readError(const std::string& text) {
  try {
    QuadrotorPlantParams p;
    p.read(config::Reader::loadString(text, "quad.yaml").child("plant"));
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(PlantParams, YamlErrorsNameKeyFileAndLine) {
  EXPECT_EQ(readError("plant:\n  mass: 1.0\n  motor:\n    tau_up: fast\n"),
            "quad.yaml:4: plant.motor.tau_up: expected a number, got \"fast\"");
  EXPECT_EQ(readError("plant:\n  mass: -1\n"),
            "quad.yaml:2: plant.mass = -1 is out of range [0.05, 100]");
  const std::string unknown = readError("plant:\n  mass: 1.0\n  motr:\n    tau_up: 0.01\n");
  EXPECT_EQ(
      unknown.rfind("quad.yaml:3: unknown key 'plant.motr' (known: mass, gravity, inertia,", 0), 0u)
      << unknown;
  EXPECT_NE(unknown.find("did you mean 'motor'?"), std::string::npos) << unknown;
  const std::string nested = readError("plant:\n  rate_controller:\n    p: [1, 2, 3]\n    q: 1\n");
  EXPECT_EQ(nested.rfind("quad.yaml:4: unknown key 'plant.rate_controller.q'", 0), 0u) << nested;
  const std::string syntax = readError("plant:\n  inertia: [0.01, 0.01\n  mass: 1\n");
  EXPECT_EQ(syntax.rfind("quad.yaml:", 0), 0u) << syntax;
  EXPECT_NE(syntax.find("YAML syntax error"), std::string::npos) << syntax;
  // Cross-field validation: located at the section.
  const std::string hover = readError("plant:\n  mass: 5.0\n");
  EXPECT_EQ(hover.rfind("quad.yaml:2: plant: QuadrotorPlantParams: 4 motor.thrust_max", 0), 0u)
      << hover;
  EXPECT_EQ(readError("plant:\n  rate_controller:\n    inertia_feedforward: sometimes\n"),
            "quad.yaml:3: plant.rate_controller.inertia_feedforward: expected true or false, got "
            "\"sometimes\"");
}

TEST(PlantParams, ModesParseAndValidationRejectsNonsense) {
  EXPECT_EQ(parsePlantMode("ideal"), PlantMode::Ideal);
  EXPECT_EQ(parsePlantMode(toString(PlantMode::Realistic)), PlantMode::Realistic);
  EXPECT_THROW(parsePlantMode("perfect"), ConfigError);
  QuadrotorPlantParams p;
  p.inertiaProducts = Eigen::Vector3d(0.02, 0.0, 0.0);  // not positive definite
  EXPECT_THROW(p.validate(), ConfigError);
  p = QuadrotorPlantParams();
  p.inertia = Eigen::Vector3d(0.01, 0.01, 0.05);  // violates J_xx + J_yy >= J_zz
  EXPECT_THROW(p.validate(), ConfigError);
  p = QuadrotorPlantParams();
  p.motor.tauUp = 1e-4;  // too fast for the integrator
  EXPECT_THROW(QuadrotorPlant(p, PlantMode::Realistic, 1), ConfigError);
  p = QuadrotorPlantParams();
  p.rateController.rate = 4000.0;  // faster than the integrator
  EXPECT_THROW(p.validate(), ConfigError);
}

// ---------------------------------------------------------------------------------------------
// Bad input, divergence, allocation

TEST(Plant, NonFiniteInputIsAnError) {
  for (const PlantMode mode : {PlantMode::Ideal, PlantMode::Realistic}) {
    QuadrotorPlant plant(QuadrotorPlantParams(), mode, 1);
    const double nan = std::nan("");
    EXPECT_THROW(plant.command(Input(nan, 0.0, 0.0, 0.0)), NonFiniteError);
    EXPECT_THROW(plant.command(Input(kG, 0.0, INFINITY, 0.0)), NonFiniteError);
    EXPECT_THROW(plant.advance(nan), NonFiniteError);
    EXPECT_THROW(plant.advance(-0.1), Error);
    EXPECT_THROW(
        plant.reset(makePoint(Eigen::Vector3d(nan, 0.0, 0.0), Eigen::Vector3d::Zero(), Rotation())),
        NonFiniteError);
    plant.advance(0.05);  // still usable
    EXPECT_TRUE(plant.trueState().p.allFinite());
  }
}

TEST(Plant, LeavingTheEnvelopeIsAClearError) {
  QuadrotorPlantParams p = quietParams();
  p.envelope.maxSpeed = 5.0;
  for (const PlantMode mode : {PlantMode::Ideal, PlantMode::Realistic}) {
    QuadrotorPlant plant(p, mode, 1);
    plant.command(Input(3.0 * kG, 0.0, 0.0, 0.0));
    try {
      plant.advance(2.0);
      ADD_FAILURE() << "no error";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("envelope.max_speed"), std::string::npos) << e.what();
    }
    EXPECT_LE(plant.trueState().v.norm(), 5.0);  // the last good state is kept
    EXPECT_TRUE(plant.trueState().v.allFinite());
  }
  QuadrotorPlant plant(p, PlantMode::Realistic, 1);
  EXPECT_THROW(
      plant.reset(makePoint(Eigen::Vector3d(2e4, 0.0, 0.0), Eigen::Vector3d::Zero(), Rotation())),
      Error);
}

TEST(Plant, TooManyWaitingCommandsAreAnError) {
  QuadrotorPlant plant(QuadrotorPlantParams(), PlantMode::Realistic, 1);
  for (int i = 0; i < QuadrotorPlant::kCommandBufferCapacity; ++i) {
    plant.command(Input(kG, 0.0, 0.0, 0.0));
  }
  EXPECT_THROW(plant.command(Input(kG, 0.0, 0.0, 0.0)), Error);
  plant.advance(0.02);  // past the latency: the buffer drains
  EXPECT_NO_THROW(plant.command(Input(kG, 0.0, 0.0, 0.0)));
}

TEST(Plant, CommandAdvanceAndEstimateDoNotAllocate) {
  for (const PlantMode mode : {PlantMode::Ideal, PlantMode::Realistic}) {
    QuadrotorPlant plant(QuadrotorPlantParams(), mode, 3);
    plant.command(wildCommand(0.0));
    plant.advance(0.01);
    const long before = g_allocations.load();
    double sink = 0.0;
    for (int k = 0; k < 200; ++k) {
      plant.command(wildCommand(0.01 * k));
      plant.advance(0.01);
      const Point e = plant.estimate();
      sink += e.get<"p">()[2] + plant.actualInput()[0];
    }
    EXPECT_EQ(g_allocations.load() - before, 0) << toString(mode);
    EXPECT_TRUE(std::isfinite(sink));
  }
}

}  // namespace
}  // namespace ommpc::sim
