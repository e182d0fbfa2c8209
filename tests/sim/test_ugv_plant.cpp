// UgvPlant: the ideal plant is the MPC's ground-vehicle model (analytic line and circle, the
// model's discrete step converges to it); the realistic one has the configured speed and
// yaw-rate lags, acceleration limits, saturation, latency, slip and localization statistics,
// moves tangent to the surface, follows the exact rolling kinematics when asked (circles of
// radius v/ω on an inclined plane, geodesic curvature ω/v on hills), stops cleanly at the
// domain's boundary, is deterministic per seed, reads its parameters from YAML with located
// errors, rejects bad input, and allocates nothing while it runs.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <new>
#include <numbers>
#include <ommpc/config/reader.hpp>
#include <ommpc/errors.hpp>
#include <ommpc/models/ground_vehicle.hpp>
#include <ommpc/sim/ugv_plant.hpp>
#include <ommpc/surfaces/analytic.hpp>
#include <ommpc/system/system.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "support/count_allocations.hpp"

namespace ommpc::sim {
namespace {

using models::GroundVehicle;
using Input = UgvPlant::Input;
using Point = UgvPlant::Point;
constexpr double kPi = std::numbers::pi;

Eigen::AlignedBox2d box(double r) {
  return Eigen::AlignedBox2d(Eigen::Vector2d(-r, -r), Eigen::Vector2d(r, r));
}

GroundVehicle flat(double r = 50.0) {
  return GroundVehicle(Surface(makePlaneSurface(0.0, 0.0, 0.0, box(r))));
}
GroundVehicle slope() {
  return GroundVehicle(Surface(makePlaneSurface(0.5, 0.4, -0.3, box(50.0))));
}
GroundVehicle hills() {
  return GroundVehicle(Surface(makeHillsSurface(1.5, 12.0, 9.0, box(40.0))));
}
GroundVehicle road() {
  return GroundVehicle(Surface(surfaces::makeAnalyticSurface("road")));
}

// No slip, no localization noise.
UgvPlantParams quietParams(double latency = 0.0) {
  UgvPlantParams p;
  p.latency = latency;
  p.slip.sigma = 0.0;
  p.slip.lateralAccelerationGain = 0.0;
  p.localization = UgvLocalizationParams{0.0, 0.0, 0.0, 0.0};
  return p;
}

Eigen::Vector2d xyOf(const Point& x) {
  return x.get<"p">().xy();
}
double psiOf(const Point& x) {
  return x.get<"R">().radians();
}

// ---------------------------------------------------------------------------------------------
// Ideal mode

TEST(IdealUgv, DrivesTheAnalyticLineAndCircleOnAPlane) {
  const GroundVehicle model = flat();
  UgvPlant plant(UgvPlantParams(), PlantMode::Ideal, 1, model);
  // Straight line.
  const Eigen::Vector2d p0(1.0, 2.0);
  const double psi0 = 0.7, v = 1.5;
  plant.reset(model.makeState(p0, psi0));
  plant.command(Input(v, 0.0));
  for (int k = 0; k < 100; ++k) plant.advance(0.02);
  ASSERT_NEAR(plant.time(), 2.0, 1e-12);
  const Eigen::Vector2d line = p0 + 2.0 * v * Eigen::Vector2d(std::cos(psi0), std::sin(psi0));
  EXPECT_LT((xyOf(plant.trueState()) - line).norm(), 1e-12);
  EXPECT_NEAR(psiOf(plant.trueState()), psi0, 1e-15);
  // Circle: ψ = ψ0 + ωt, p = p0 + (v/ω)(sin ψ − sin ψ0, cos ψ0 − cos ψ).
  const double w = 0.8, T = 3.0;
  plant.reset(model.makeState(p0, psi0), Input(v, w));
  for (int k = 0; k < 150; ++k) plant.advance(0.02);
  const double psi = psi0 + w * T;
  const Eigen::Vector2d circle = p0 + (v / w) * Eigen::Vector2d(std::sin(psi) - std::sin(psi0),
                                                                std::cos(psi0) - std::cos(psi));
  EXPECT_LT((xyOf(plant.trueState()) - circle).norm(), 1e-9);
  EXPECT_NEAR(psiOf(plant.trueState()), wrapAngle(psi), 1e-12);
  // No noise, no slip; the command is the input.
  const Point e = plant.estimate();
  EXPECT_EQ(xyOf(e), xyOf(plant.trueState()));
  EXPECT_EQ(psiOf(e), psiOf(plant.trueState()));
  EXPECT_EQ(plant.actualInput(), Input(v, w));
  EXPECT_EQ(plant.slipVelocity(), 0.0);
}

TEST(IdealUgv, OnAnInclinedPlaneTheHeadingTurnsAtBetaOmega) {
  // ψ̇ = β ω with β = 1/√(1 + |∇F|²) constant: the model's eq. 18c.
  const GroundVehicle model = slope();
  UgvPlant plant(UgvPlantParams(), PlantMode::Ideal, 1, model);
  plant.reset(model.makeState(Eigen::Vector2d::Zero(), 0.3), Input(1.0, 0.5));
  plant.advance(2.0);
  const double beta = 1.0 / std::sqrt(1.0 + 0.4 * 0.4 + 0.3 * 0.3);
  EXPECT_NEAR(psiOf(plant.trueState()), 0.3 + beta * 0.5 * 2.0, 1e-12);
  EXPECT_NEAR(plant.position3d().z(),
              0.5 + 0.4 * plant.position3d().x() - 0.3 * plant.position3d().y(), 1e-12);
}

TEST(IdealUgv, TheModelsDiscreteStepConvergesToIt) {
  const GroundVehicle model = hills();
  UgvPlant plant(UgvPlantParams(), PlantMode::Ideal, 1, model);
  const Point x0 = model.makeState(Eigen::Vector2d(-3.0, 2.0), 0.4);
  plant.reset(x0);
  auto u = [](int k) {
    const double t = 0.02 * k;
    return Input(1.5 + 0.5 * std::sin(2.0 * t), 0.8 * std::sin(1.3 * t));
  };
  const int steps = 100;  // 2 s at 50 Hz (zero-order hold)
  const int substeps[2] = {200, 2000};
  Point xm[2] = {x0, x0};
  for (int k = 0; k < steps; ++k) {
    plant.command(u(k));
    plant.advance(0.02);
    for (int j = 0; j < 2; ++j) {
      for (int i = 0; i < substeps[j]; ++i) {
        xm[j] = discreteStep(model, xm[j], u(k), 0.02 / substeps[j]);
      }
    }
  }
  const Point xp = plant.trueState();
  double err[2];
  for (int j = 0; j < 2; ++j) err[j] = model.manifold().boxminus(xm[j], xp).norm();
  EXPECT_LT(err[1], 1e-4);
  // First order (Euler on the manifold): ten times smaller Δt, ten times smaller error.
  EXPECT_GT(err[0] / err[1], 7.0);
  EXPECT_LT(err[0] / err[1], 13.0);
}

// ---------------------------------------------------------------------------------------------
// Lags, limits, latency

TEST(RealisticUgv, SpeedAndYawRateLagsReach63PercentAtTheirTimeConstants) {
  const UgvPlantParams p = quietParams();
  const GroundVehicle model = flat();
  UgvPlant plant(p, PlantMode::Realistic, 1, model);
  plant.reset(model.makeState(Eigen::Vector2d::Zero(), 0.0));
  // 0.3 m/s: the initial rate 1 m/s² is below the acceleration limit, so the lag is linear.
  ASSERT_LT(0.3 / p.speed.timeConstant, p.speed.maxAcceleration);
  plant.command(Input(0.3, 0.0));
  plant.advance(p.speed.timeConstant);
  EXPECT_NEAR(plant.speed() / 0.3, 1.0 - std::exp(-1.0), 1e-7);
  plant.advance(p.speed.timeConstant);
  EXPECT_NEAR(plant.speed() / 0.3, 1.0 - std::exp(-2.0), 1e-7);
  plant.reset(model.makeState(Eigen::Vector2d::Zero(), 0.0));
  plant.command(Input(0.0, -1.2));
  plant.advance(p.yawRate.timeConstant);
  EXPECT_NEAR(plant.actualInput()[1] / -1.2, 1.0 - std::exp(-1.0), 1e-7);
  EXPECT_EQ(plant.speed(), 0.0);
  EXPECT_EQ(xyOf(plant.trueState()), Eigen::Vector2d::Zero());  // turning on the spot
}

TEST(RealisticUgv, AccelerationAndDecelerationAreRateLimited) {
  const UgvPlantParams p = quietParams();
  const UgvSpeedParams& s = p.speed;
  const GroundVehicle model = flat();
  UgvPlant plant(p, PlantMode::Realistic, 1, model);
  // From rest to v_max: v = a t until (v_max − v)/τ = a, then exponential.
  plant.reset(model.makeState(Eigen::Vector2d::Zero(), 0.0));
  plant.command(Input(s.max, 0.0));
  const double v1 = s.max - s.maxAcceleration * s.timeConstant, t1 = v1 / s.maxAcceleration;
  auto up = [&](double t) {
    return t <= t1 ? s.maxAcceleration * t
                   : s.max - (s.max - v1) * std::exp(-(t - t1) / s.timeConstant);
  };
  double worst = 0.0;
  for (int k = 0; k < 150; ++k) {
    plant.advance(0.02);
    worst = std::max(worst, std::abs(plant.speed() - up(plant.time())));
  }
  EXPECT_LT(worst, 1e-4);
  // Braking from v_max to 0: v = v_max − b t until v/τ = b.
  plant.reset(model.makeState(Eigen::Vector2d::Zero(), 0.0), Input(s.max, 0.0));
  plant.command(Input(0.0, 0.0));
  const double v2 = s.maxDeceleration * s.timeConstant;
  const double t2 = (s.max - v2) / s.maxDeceleration;
  auto down = [&](double t) {
    return t <= t2 ? s.max - s.maxDeceleration * t : v2 * std::exp(-(t - t2) / s.timeConstant);
  };
  worst = 0.0;
  for (int k = 0; k < 150; ++k) {
    plant.advance(0.02);
    worst = std::max(worst, std::abs(plant.speed() - down(plant.time())));
  }
  EXPECT_LT(worst, 1e-4);
}

TEST(RealisticUgv, SpeedAndYawRateSaturationIsHonoured) {
  const UgvPlantParams p = quietParams();
  const GroundVehicle model = flat();
  UgvPlant plant(p, PlantMode::Realistic, 1, model);
  plant.reset(model.makeState(Eigen::Vector2d::Zero(), 0.0));
  plant.command(Input(10.0, -10.0));
  const double h = 1.0 / p.integratorRate;
  double vPrev = plant.speed(), maxAcc = 0.0, maxDec = 0.0;
  for (int k = 0; k < 7000; ++k) {                     // 7 s forwards, 7 s backwards
    if (k == 3500) plant.command(Input(-10.0, 10.0));  // full reverse
    plant.advance(h);
    const Input a = plant.actualInput();
    EXPECT_LE(std::abs(a[0]), p.speed.max * (1.0 + 1e-12));
    EXPECT_LE(std::abs(a[1]), p.yawRate.max * (1.0 + 1e-12));
    const double dv = std::abs(a[0] - vPrev) / h;
    if (a[0] * vPrev > 0.0) {  // (a step through v = 0 mixes both limits)
      if (std::abs(a[0]) > std::abs(vPrev)) {
        maxAcc = std::max(maxAcc, dv);
      } else {
        maxDec = std::max(maxDec, dv);
      }
    }
    vPrev = a[0];
    if (k == 3499) {
      EXPECT_NEAR(a[0], p.speed.max, 1e-6);
      EXPECT_NEAR(a[1], -p.yawRate.max, 1e-6);
    }
  }
  EXPECT_NEAR(plant.speed(), -p.speed.max, 1e-6);
  EXPECT_NEAR(plant.actualInput()[1], p.yawRate.max, 1e-6);
  EXPECT_LE(maxAcc, p.speed.maxAcceleration * (1.0 + 1e-9));
  EXPECT_LE(maxDec, p.speed.maxDeceleration * (1.0 + 1e-9));
  EXPECT_GT(maxAcc, 0.99 * p.speed.maxAcceleration);  // the limits are reached
  EXPECT_GT(maxDec, 0.99 * p.speed.maxDeceleration);
  EXPECT_EQ(plant.appliedCommand(), Input(-10.0, 10.0));  // the command itself is kept
}

// (x, y, ψ, v, ω) every millisecond; a 50 Hz command sequence from t = 0.1 s.
std::vector<Eigen::Matrix<double, 5, 1>> trace(double latency) {
  const GroundVehicle model = hills();
  UgvPlant plant(quietParams(latency), PlantMode::Realistic, 1, model);
  plant.reset(model.makeState(Eigen::Vector2d(1.0, -2.0), 0.5));
  std::vector<Eigen::Matrix<double, 5, 1>> out;
  for (int k = 0; k < 800; ++k) {
    if (k >= 100 && k % 20 == 0) {
      const double t = 0.001 * k;
      plant.command(Input(1.0 + std::sin(3.0 * t), 1.5 * std::cos(2.0 * t)));
    }
    Eigen::Matrix<double, 5, 1> r;
    r << xyOf(plant.trueState()), psiOf(plant.trueState()), plant.actualInput();
    out.push_back(r);
    plant.advance(0.001);
  }
  return out;
}

TEST(RealisticUgv, LatencyDelaysTheResponseByTheConfiguredTime) {
  const std::vector<Eigen::Matrix<double, 5, 1>> base = trace(0.0);
  EXPECT_GT(std::abs(base[150][3]), 0.1);  // it responds
  // Latencies of whole samples (1 ms): the response is the same, shifted.
  for (const int shift : {30, 47}) {
    const std::vector<Eigen::Matrix<double, 5, 1>> late = trace(0.001 * shift);
    for (int k = 0; k <= 100 + shift; ++k) {
      EXPECT_EQ(late[k], base[0]) << shift << " " << k;  // nothing happens before
    }
    EXPECT_NE(late[100 + shift + 1], base[0]) << shift;  // and then at once
    double worst = 0.0;
    for (int k = 100 + shift; k < 800; ++k) {
      worst = std::max(worst, (late[k] - base[k - shift]).norm());
    }
    EXPECT_LT(worst, 1e-9) << shift;
  }
  // 30.5 ms: the command takes effect in the middle of a sample (the integration step is cut
  // there); half a millisecond later the lags have moved by exactly that much.
  const UgvPlantParams p = quietParams();
  const std::vector<Eigen::Matrix<double, 5, 1>> half = trace(0.0305);
  EXPECT_EQ(half[130], base[0]);
  const Input u(1.0 + std::sin(0.3), 1.5 * std::cos(0.2));          // the command given at 0.1 s
  ASSERT_GT(u[0] / p.speed.timeConstant, p.speed.maxAcceleration);  // rate limited at first
  EXPECT_NEAR(half[131][3], p.speed.maxAcceleration * 0.0005, 1e-12);
  EXPECT_NEAR(half[131][4], u[1] * (1.0 - std::exp(-0.0005 / p.yawRate.timeConstant)), 1e-12);
}

TEST(RealisticUgv, TooManyWaitingCommandsAreAnError) {
  UgvPlant plant(UgvPlantParams(), PlantMode::Realistic, 1, flat());
  for (int i = 0; i < UgvPlant::kCommandBufferCapacity; ++i) plant.command(Input(0.5, 0.0));
  EXPECT_THROW(plant.command(Input(0.5, 0.0)), Error);
  plant.advance(0.05);  // past the latency: the buffer drains
  EXPECT_NO_THROW(plant.command(Input(0.5, 0.0)));
}

// ---------------------------------------------------------------------------------------------
// Slip, kinematics on the surface

TEST(RealisticUgv, SlipHasTheConfiguredStatistics) {
  UgvPlantParams p = quietParams();
  p.slip.sigma = 0.05;
  p.slip.correlationTime = 0.4;
  p.integratorRate = 200.0;  // 5 ms steps (the run is long)
  const double v = 2.0;      // twice the reference speed: twice the spread
  const double sigma = p.slip.sigma * v / p.slip.referenceSpeed;
  const GroundVehicle model = flat(1e4);
  // Sampled every 20 ms made of full integration steps, and every 19.8 ms made of 6 cut steps
  // of 3.3 ms (the process is discretized exactly for any step).
  for (const double sub : {0.005, 0.0033}) {
    SCOPED_TRACE(sub);
    const int reps = sub == 0.005 ? 4 : 6;
    const double dt = sub * reps;
    UgvPlant plant(p, PlantMode::Realistic, 7, model);
    plant.reset(model.makeState(Eigen::Vector2d::Zero(), 0.0), Input(v, 0.0));
    plant.command(Input(v, 0.0));
    const int n = 20000;  // ~390 s, ~1000 correlation times
    const int lag = static_cast<int>(std::lround(p.slip.correlationTime / dt));
    std::vector<double> s(n);
    double worstFrame = 0.0;
    for (int k = 0; k < n; ++k) {
      for (int r = 0; r < reps; ++r) plant.advance(sub);
      s[static_cast<std::size_t>(k)] = plant.slipVelocity();
      // The slip is the velocity along y_b, the speed along x_b.
      const Eigen::Matrix3d B = plant.bodyAxes();
      const Eigen::Vector3d vel = plant.velocity3d();
      worstFrame = std::max({worstFrame, std::abs(vel.dot(B.col(1)) - plant.slipVelocity()),
                             std::abs(vel.dot(B.col(0)) - v), std::abs(vel.dot(B.col(2)))});
    }
    EXPECT_LT(worstFrame, 1e-12);
    double mean = 0.0, var = 0.0, cov = 0.0;
    for (double x : s) mean += x;
    mean /= n;
    for (int k = 0; k < n; ++k) {
      const double d = s[static_cast<std::size_t>(k)] - mean;
      var += d * d;
      if (k + lag < n) cov += d * (s[static_cast<std::size_t>(k + lag)] - mean);
    }
    var /= n;
    cov /= (n - lag);
    // Standard error of the mean of an OU process: σ √(2τ/T).
    EXPECT_NEAR(mean, 0.0, 4.0 * sigma * std::sqrt(2.0 * p.slip.correlationTime / (n * dt)));
    EXPECT_NEAR(std::sqrt(var), sigma, 0.1 * sigma);
    // Correlation e^{-Δt/τ} after Δt ≈ one correlation time.
    EXPECT_NEAR(cov / var, std::exp(-lag * dt / p.slip.correlationTime), 0.1);
    // Heading 0 on a plane: the lateral displacement is the integral of the slip.
    EXPECT_GT(std::abs(plant.position3d().y()), 0.0);
    EXPECT_EQ(psiOf(plant.trueState()), 0.0);  // slip moves, it does not turn
  }

  // No slip with σ = 0, and none at rest.
  UgvPlantParams q = p;
  q.slip.sigma = 0.0;
  UgvPlant quiet(q, PlantMode::Realistic, 7, model);
  quiet.reset(model.makeState(Eigen::Vector2d::Zero(), 0.0), Input(v, 0.0));
  quiet.command(Input(v, 0.0));
  quiet.advance(10.0);
  EXPECT_EQ(quiet.position3d().y(), 0.0);
  EXPECT_NEAR(quiet.position3d().x(), 10.0 * v, 1e-9);
  UgvPlant parked(p, PlantMode::Realistic, 7, model);
  parked.reset(model.makeState(Eigen::Vector2d(1.0, 1.0), 0.3));
  parked.advance(5.0);
  EXPECT_EQ(xyOf(parked.trueState()), Eigen::Vector2d(1.0, 1.0));
}

TEST(RealisticUgv, LateralAccelerationSlipWidensTurns) {
  UgvPlantParams p = quietParams();
  p.slip.lateralAccelerationGain = 0.05;
  const GroundVehicle model = flat();
  const double v = 1.5, w = 1.0;
  UgvPlant plant(p, PlantMode::Realistic, 1, model);
  const Eigen::Vector2d p0(2.0, -1.0);
  plant.reset(model.makeState(p0, 0.0), Input(v, w));
  plant.command(Input(v, w));
  EXPECT_NEAR(plant.slipVelocity(), -p.slip.lateralAccelerationGain * v * w, 1e-15);  // outward
  // A constant slip angle: still a circle, of radius |velocity| / ω.
  const double radius = std::hypot(v, p.slip.lateralAccelerationGain * v * w) / w;
  plant.advance(kPi / w);
  EXPECT_NEAR((xyOf(plant.trueState()) - p0).norm(), 2.0 * radius, 1e-9);
  plant.advance(kPi / w);
  EXPECT_LT((xyOf(plant.trueState()) - p0).norm(), 1e-9);
  EXPECT_GT(radius, v / w);
}

// The circle of radius v/ω on an inclined plane: (v, ω) constant, no slip.
double circleDeviation(UgvKinematics kinematics) {
  UgvPlantParams p = quietParams();
  p.kinematics = kinematics;
  const GroundVehicle model = slope();
  const double v = 1.2, w = 0.6, r = v / w;
  UgvPlant plant(p, PlantMode::Realistic, 1, model);
  plant.reset(model.makeState(Eigen::Vector2d(1.0, 2.0), 0.9), Input(v, w));
  plant.command(Input(v, w));
  const Eigen::Vector3d centre = plant.position3d() + r * plant.bodyAxes().col(1);
  const Eigen::Vector3d start = plant.position3d();
  double worst = 0.0;
  for (int k = 0; k < 100; ++k) {
    plant.advance(0.01 * 2.0 * kPi / w);
    worst = std::max(worst, std::abs((plant.position3d() - centre).norm() - r));
  }
  if (kinematics == UgvKinematics::Exact) {
    EXPECT_LT((plant.position3d() - start).norm(), 1e-8);  // closed after 2π/ω
  }
  return worst / r;
}

TEST(RealisticUgv, ExactKinematicsDriveCirclesOfRadiusVOverOmegaOnAnInclinedPlane) {
  EXPECT_LT(circleDeviation(UgvKinematics::Exact), 1e-9);
  // The model's ψ̇ = βω is exact only across the slope: its "circle" is distorted.
  EXPECT_GT(circleDeviation(UgvKinematics::Model), 1e-2);
}

// max |p̈·y_b − v ω| / (v²/ℓ) along a path at constant (v, ω) on hills, p̈ by central differences.
double curvatureError(UgvKinematics kinematics, double w) {
  UgvPlantParams p = quietParams();
  p.kinematics = kinematics;
  const GroundVehicle model = hills();
  const double v = 1.0, d = 0.002;
  UgvPlant plant(p, PlantMode::Realistic, 1, model);
  plant.reset(model.makeState(Eigen::Vector2d(-4.0, 3.0), 0.6), Input(v, w));
  plant.command(Input(v, w));
  Eigen::Vector3d prev = plant.position3d();
  plant.advance(d);
  double worst = 0.0;
  for (int k = 0; k < 20; ++k) {
    const Eigen::Vector3d mid = plant.position3d();
    const Eigen::Matrix3d B = plant.bodyAxes();
    plant.advance(d);
    const Eigen::Vector3d next = plant.position3d();
    const Eigen::Vector3d acc = (next - 2.0 * mid + prev) / (d * d);
    worst = std::max(worst, std::abs(acc.dot(B.col(1)) - v * w));
    // Jump ahead 0.25 s (to another part of the hills), then take two more samples.
    plant.advance(0.25);
    prev = plant.position3d();
    plant.advance(d);
  }
  return worst / (v * v * (2.0 * kPi / 9.0));  // relative to v² × the hills' curvature scale
}

TEST(RealisticUgv, ExactKinematicsHaveGeodesicCurvatureOmegaOverV) {
  // p̈ · y_b = v² κ_g = v ω: with ω = 0 the path is a geodesic (no sideways acceleration).
  EXPECT_LT(curvatureError(UgvKinematics::Exact, 0.0), 1e-5);
  EXPECT_LT(curvatureError(UgvKinematics::Exact, 0.4), 1e-5);
  // The model's kinematics turn the vehicle on a curved surface even with ω = 0.
  EXPECT_GT(curvatureError(UgvKinematics::Model, 0.0), 1e-2);
}

TEST(RealisticUgv, VelocityStaysTangentToTheSurfaceOnTheRoad) {
  for (const bool slipNoise : {true, false}) {
    UgvPlantParams p;
    if (!slipNoise) p.slip.sigma = 0.0;  // (the lateral-acceleration term stays)
    const GroundVehicle model = road();
    UgvPlant plant(p, PlantMode::Realistic, 3, model);
    plant.reset(model.makeState(Eigen::Vector2d(-20.0, -5.0), 0.3), Input(1.5, 0.0));
    const double h = 1.0 / p.integratorRate;
    double worstNormal = 0.0, worstSpeed = 0.0, worstFd = 0.0;
    for (int k = 0; k < 40; ++k) {
      const double t = 0.25 * k;
      plant.command(Input(1.5 + 0.8 * std::sin(0.7 * t), 0.6 * std::sin(0.4 * t)));
      plant.advance(0.25 - 2.0 * h);
      const Eigen::Vector3d before = plant.position3d();
      plant.advance(h);
      const Eigen::Vector3d vel = plant.velocity3d();
      const Eigen::Matrix3d B = plant.bodyAxes();
      worstNormal = std::max(worstNormal, std::abs(vel.dot(B.col(2))) / vel.norm());
      const double v = plant.speed(), s = plant.slipVelocity();
      worstSpeed = std::max(worstSpeed, std::abs(vel.norm() - std::hypot(v, s)));
      plant.advance(h);
      const Eigen::Vector3d fd = (plant.position3d() - before) / (2.0 * h);
      worstFd = std::max(worstFd, (fd - vel).norm());
    }
    EXPECT_LT(worstNormal, 1e-12) << slipNoise;
    EXPECT_LT(worstSpeed, 1e-12) << slipNoise;
    // Central differences match the velocity (the slip noise changes step to step).
    EXPECT_LT(worstFd, slipNoise ? 5e-3 : 1e-5) << slipNoise;
  }
}

TEST(RealisticUgv, TheThreeDimensionalPathLengthIsTheIntegralOfTheSpeed) {
  // Without slip the vehicle moves at v along x_b: the arc length in 3-D (not the X–Y length)
  // is ∫ v dt, on hills and in both kinematics.
  for (const UgvKinematics kin : {UgvKinematics::Model, UgvKinematics::Exact}) {
    UgvPlantParams p = quietParams();
    p.kinematics = kin;
    const GroundVehicle model = hills();
    UgvPlant plant(p, PlantMode::Realistic, 1, model);
    plant.reset(model.makeState(Eigen::Vector2d(0.0, 1.0), -0.4));
    const double dt = 0.001;
    double length = 0.0, xyLength = 0.0, integral = 0.0;
    for (int k = 0; k < 4000; ++k) {
      if (k % 20 == 0) plant.command(Input(1.0 + 0.5 * std::sin(0.002 * k), 0.3));
      const double v0 = plant.speed();
      const Eigen::Vector3d p0 = plant.position3d();
      plant.advance(dt);
      length += (plant.position3d() - p0).norm();
      xyLength += (plant.position3d() - p0).head<2>().norm();
      integral += 0.5 * (v0 + plant.speed()) * dt;
    }
    EXPECT_NEAR(length / integral, 1.0, 1e-5) << toString(kin);
    EXPECT_LT(xyLength / integral, 0.99) << toString(kin);  // the hills matter
  }
}

// ---------------------------------------------------------------------------------------------
// Localization

TEST(RealisticUgv, LocalizationErrorsHaveTheConfiguredBiasAndSpread) {
  const UgvPlantParams p;
  const UgvLocalizationParams& L = p.localization;
  const GroundVehicle model = hills();
  UgvPlant plant(p, PlantMode::Realistic, 9, model);
  plant.reset(model.makeState(Eigen::Vector2d(2.0, -3.0), 3.1));  // near the ±π wrap
  const Eigen::Vector3d bias = plant.localizationBias();
  EXPECT_FALSE(bias.isZero());
  const Eigen::Vector3d sigma(L.position, L.position, L.heading);
  const Point truth = plant.trueState();
  const int n = 4000;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sumSq = Eigen::Vector3d::Zero();
  Eigen::Matrix3d sumOuter = Eigen::Matrix3d::Zero();
  double worstZ = 0.0;
  for (int k = 0; k < n; ++k) {
    const Point e = plant.estimate();
    const Eigen::Vector3d err = model.manifold().boxminus(e, truth);  // (Δx, Δy, wrapped Δψ)
    sum += err;
    sumSq += err.cwiseProduct(err);
    sumOuter += err * err.transpose();
    worstZ = std::max(
        worstZ, std::abs(e.get<"p">().z() - model.surface().function().height(e.get<"p">().xy())));
  }
  EXPECT_EQ(worstZ, 0.0);  // the estimate is a point of the surface
  const Eigen::Vector3d mean = sum / n;
  const Eigen::Vector3d var = sumSq / n - mean.cwiseProduct(mean);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(mean[i], bias[i], 5.0 * sigma[i] / std::sqrt(double(n))) << i;
    EXPECT_NEAR(std::sqrt(var[i]), sigma[i], 0.1 * sigma[i]) << i;
  }
  // Independent axes: correlation coefficients near 0 (standard error 1/√n ≈ 0.016).
  const Eigen::Matrix3d cov = sumOuter / n - mean * mean.transpose();
  for (int i = 0; i < 3; ++i) {
    for (int j = i + 1; j < 3; ++j) {
      EXPECT_LT(std::abs(cov(i, j)) / std::sqrt(cov(i, i) * cov(j, j)), 0.08) << i << j;
    }
  }
  // The truth is untouched by estimating.
  EXPECT_EQ(xyOf(plant.trueState()), xyOf(truth));
}

TEST(RealisticUgv, EstimatesNearTheBoundaryStayInsideTheDomain) {
  UgvPlantParams p;
  p.localization.position = 0.05;
  const GroundVehicle model = flat(1.0);
  UgvPlant plant(p, PlantMode::Realistic, 2, model);
  plant.reset(model.makeState(Eigen::Vector2d(0.995, -0.999), 0.0));
  int pulled = 0;
  for (int k = 0; k < 200; ++k) {
    const Point e = plant.estimate();
    EXPECT_NO_THROW(model.manifold().validate(e));
    if (xyOf(e).x() > 0.999999 || xyOf(e).y() < -0.999999) ++pulled;
  }
  EXPECT_GT(pulled, 20);
}

// ---------------------------------------------------------------------------------------------
// Determinism

Input wavyCommand(double t) {
  return Input(1.2 + 0.8 * std::sin(0.9 * t), 1.0 * std::sin(1.7 * t));
}

struct Drive {
  std::vector<Eigen::Vector3d> states;  // x, y, ψ
  std::vector<Eigen::Vector3d> estimates;
};

Eigen::Vector3d pose(const Point& x) {
  return Eigen::Vector3d(xyOf(x).x(), xyOf(x).y(), psiOf(x));
}

Drive drive(UgvPlant& plant, int steps) {
  Drive r;
  for (int k = 0; k < steps; ++k) {
    plant.command(wavyCommand(0.02 * k));
    plant.advance(0.02);
    r.states.push_back(pose(plant.trueState()));
    r.estimates.push_back(pose(plant.estimate()));
  }
  return r;
}

bool sameBits(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::memcmp(a.data(), b.data(), 3 * sizeof(double)) == 0;
}

TEST(RealisticUgv, RunsAreBitIdenticalPerSeedAndDifferAcrossSeeds) {
  const GroundVehicle model = road();
  const Point x0 = model.makeState(Eigen::Vector2d(-10.0, 0.0), 0.2);
  UgvPlant a(UgvPlantParams(), PlantMode::Realistic, 42, model);
  UgvPlant b(UgvPlantParams(), PlantMode::Realistic, 42, model);
  UgvPlant c(UgvPlantParams(), PlantMode::Realistic, 43, model);
  for (UgvPlant* pl : {&a, &b, &c}) pl->reset(x0);
  const Drive da = drive(a, 250), db = drive(b, 250), dc = drive(c, 250);
  bool identical = true, estimatesDiffer = true;
  for (std::size_t k = 0; k < da.states.size(); ++k) {
    identical = identical && sameBits(da.states[k], db.states[k]) &&
                sameBits(da.estimates[k], db.estimates[k]);
    estimatesDiffer = estimatesDiffer && !sameBits(da.estimates[k], dc.estimates[k]);
  }
  EXPECT_TRUE(identical);
  EXPECT_TRUE(estimatesDiffer);
  EXPECT_FALSE(sameBits(da.states.back(), dc.states.back()));  // the slip changes the path
  // reset() repeats the run; how often estimate() is called does not change the motion.
  a.reset(x0);
  for (int k = 0; k < 250; ++k) {
    a.command(wavyCommand(0.02 * k));
    a.advance(0.02);
    ASSERT_TRUE(sameBits(pose(a.trueState()), da.states[static_cast<std::size_t>(k)])) << k;
  }
}

// ---------------------------------------------------------------------------------------------
// Domain, bad input, allocation

TEST(Ugv, LeavingTheDomainStopsTheSimulationCleanly) {
  const GroundVehicle model = flat(2.0);
  for (const PlantMode mode : {PlantMode::Ideal, PlantMode::Realistic}) {
    UgvPlant plant(UgvPlantParams(), mode, 1, model);
    plant.reset(model.makeState(Eigen::Vector2d(1.5, 0.0), 0.0), Input(1.0, 0.0));
    plant.command(Input(1.0, 0.0));
    bool thrown = false;
    try {
      for (int k = 0; k < 100; ++k) plant.advance(0.02);
    } catch (const LeftDomainError& e) {
      thrown = true;
      const std::string what = e.what();
      EXPECT_NE(what.find("leaves the domain of surface 'plane' [-2, 2] x [-2, 2]"),
                std::string::npos)
          << what;
      EXPECT_EQ(e.time(), plant.time());
      EXPECT_EQ(e.lastInside(), xyOf(plant.trueState()));
    }
    ASSERT_TRUE(thrown) << toString(mode);
    const Eigen::Vector2d last = xyOf(plant.trueState());
    EXPECT_TRUE(last.allFinite());
    EXPECT_LE(last.x(), 2.0);
    EXPECT_GT(last.x(), 2.0 - 0.01);  // it stopped at the boundary
    EXPECT_LT(plant.time(), 0.51);
    EXPECT_NO_THROW(model.manifold().validate(plant.trueState()));
    // Trying again fails the same way (a DomainError) and changes nothing.
    EXPECT_THROW(plant.advance(0.1), DomainError);
    EXPECT_EQ(xyOf(plant.trueState()), last);
    // Turning back is fine.
    plant.reset(plant.trueState(), Input(-1.0, 0.0));
    EXPECT_NO_THROW(plant.advance(0.5));
  }
  // F is never evaluated outside its domain: a surface that refuses to be still gives a
  // LeftDomainError.
  const Eigen::AlignedBox2d dom = box(2.0);
  auto guard = [dom](const Eigen::Vector2d& q) {
    if (!dom.contains(q)) throw std::logic_error("evaluated outside the domain");
  };
  auto strict = std::make_shared<FunctionSurface>(
      [guard](const Eigen::Vector2d& q) {
        guard(q);
        return 0.1 * q.x();
      },
      [guard](const Eigen::Vector2d& q) {
        guard(q);
        return Eigen::Vector2d(0.1, 0.0);
      },
      [guard](const Eigen::Vector2d& q) {
        guard(q);
        return Eigen::Matrix2d::Zero().eval();
      },
      dom, "strict");
  for (const PlantMode mode : {PlantMode::Ideal, PlantMode::Realistic}) {
    const GroundVehicle sm{Surface(strict)};
    UgvPlant plant(UgvPlantParams(), mode, 1, strict);
    plant.reset(sm.makeState(Eigen::Vector2d(1.9, 0.0), 0.0), Input(3.0, 0.0));
    EXPECT_THROW(plant.advance(1.0), LeftDomainError) << toString(mode);
  }
  UgvPlant plant(UgvPlantParams(), PlantMode::Realistic, 1, model);
  EXPECT_THROW(plant.reset(Point(
                   SurfacePoint::fromPositionUnchecked(Eigen::Vector3d(3.0, 0.0, 0.0)), Angle())),
               DomainError);
  EXPECT_THROW(plant.reset(Point(
                   SurfacePoint::fromPositionUnchecked(Eigen::Vector3d(1.0, 0.0, 0.5)), Angle())),
               NotOnManifoldError);
}

TEST(Ugv, NonFiniteInputIsAnError) {
  for (const PlantMode mode : {PlantMode::Ideal, PlantMode::Realistic}) {
    UgvPlant plant(UgvPlantParams(), mode, 1, flat());
    const double nan = std::nan("");
    EXPECT_THROW(plant.command(Input(nan, 0.0)), NonFiniteError);
    EXPECT_THROW(plant.command(Input(1.0, INFINITY)), NonFiniteError);
    EXPECT_THROW(plant.advance(nan), NonFiniteError);
    EXPECT_THROW(plant.advance(-0.1), Error);
    EXPECT_THROW(plant.reset(plant.trueState(), Input(nan, 0.0)), NonFiniteError);
    plant.command(Input(1.0, 0.5));
    plant.advance(0.2);  // still usable
    EXPECT_TRUE(plant.position3d().allFinite());
    EXPECT_GT(plant.position3d().x(), 0.0);
  }
}

TEST(Ugv, CommandAdvanceAndEstimateDoNotAllocate) {
  const GroundVehicle model = road();
  for (const PlantMode mode : {PlantMode::Ideal, PlantMode::Realistic}) {
    for (const UgvKinematics kin : {UgvKinematics::Model, UgvKinematics::Exact}) {
      UgvPlantParams p;
      p.kinematics = kin;
      UgvPlant plant(p, mode, 3, model);
      plant.reset(model.makeState(Eigen::Vector2d(-10.0, 0.0), 0.0));
      plant.command(wavyCommand(0.0));
      plant.advance(0.02);
      const long before = g_allocations.load();
      double sink = 0.0;
      for (int k = 0; k < 200; ++k) {
        plant.command(wavyCommand(0.02 * k));
        plant.advance(0.0137);  // not a multiple of the step
        const Point e = plant.estimate();
        sink += e.get<"p">().z() + plant.speed() + plant.velocity3d().z() + plant.slipVelocity();
      }
      EXPECT_EQ(g_allocations.load() - before, 0) << toString(mode) << " " << toString(kin);
      EXPECT_TRUE(std::isfinite(sink));
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Parameters from YAML

std::string defaultConfigPath() {
  return (std::filesystem::path(__FILE__).parent_path().parent_path().parent_path() / "config" /
          "ugv.yaml")
      .string();
}

void expectEqual(const UgvPlantParams& a, const UgvPlantParams& b) {
  config::Writer wa, wb;
  a.write(wa);
  b.write(wb);
  EXPECT_EQ(wa.str(), wb.str());  // every parameter, exactly (shortest round-trip doubles)
}

TEST(UgvParams, TheDefaultConfigFileHoldsTheCompiledDefaults) {
  const config::Reader root = config::Reader::loadFile(defaultConfigPath());
  UgvPlantParams fromFile;
  fromFile.latency = 0.5;  // overwritten by the file
  fromFile.kinematics = UgvKinematics::Exact;
  fromFile.read(root.child("plant"));
  EXPECT_NO_THROW(root.child("plant").finish());
  expectEqual(fromFile, UgvPlantParams());
  // Every key of the file is known, and every parameter is in the file.
  config::Writer w;
  UgvPlantParams().write(w);
  const config::Reader written = config::Reader::loadString(w.str(), "written.yaml");
  EXPECT_EQ(written.keys(), root.child("plant").keys());
}

TEST(UgvParams, WriteThenReadGivesTheSameParameters) {
  UgvPlantParams p;
  p.integratorRate = 1000.0;
  p.latency = 0.0123;
  p.kinematics = UgvKinematics::Exact;
  p.speed.maxDeceleration = 4.5;
  p.yawRate.timeConstant = 0.07;
  p.slip.correlationTime = 0.25;
  p.localization.headingBias = 0.0;
  config::Writer w;
  p.write(w.child("plant"));
  const config::Reader r = config::Reader::loadString(w.str(), "written.yaml");
  UgvPlantParams q;
  q.read(r.child("plant"));
  expectEqual(p, q);
  EXPECT_EQ(q.kinematics, UgvKinematics::Exact);
  EXPECT_EQ(q.latency, 0.0123);
}

std::string readError(const std::string& text) {
  try {
    UgvPlantParams p;
    p.read(config::Reader::loadString(text, "ugv.yaml").child("plant"));
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(UgvParams, YamlErrorsNameKeyFileAndLine) {
  EXPECT_EQ(readError("plant:\n  latency: 0.01\n  speed:\n    time_constant: slow\n"),
            "ugv.yaml:4: plant.speed.time_constant: expected a number, got \"slow\"");
  EXPECT_EQ(readError("plant:\n  latency: -1\n"),
            "ugv.yaml:2: plant.latency = -1 is out of range [0, 1]");
  EXPECT_EQ(readError("plant:\n  kinematics: magic\n"),
            "ugv.yaml:2: plant.kinematics: 'magic' is not one of: model, exact");
  const std::string unknown = readError("plant:\n  latency: 0.01\n  slipp:\n    sigma: 0.01\n");
  EXPECT_EQ(
      unknown.rfind("ugv.yaml:3: unknown key 'plant.slipp' (known: integrator_rate, latency,", 0),
      0u)
      << unknown;
  EXPECT_NE(unknown.find("did you mean 'slip'?"), std::string::npos) << unknown;
  const std::string nested = readError("plant:\n  yaw_rate:\n    max: 2\n    maxi: 1\n");
  EXPECT_EQ(nested.rfind("ugv.yaml:4: unknown key 'plant.yaw_rate.maxi'", 0), 0u) << nested;
  // Cross-field validation: located at the section.
  const std::string lag =
      readError("plant:\n  integrator_rate: 200\n  yaw_rate:\n    time_constant: 0.005\n");
  EXPECT_EQ(lag.rfind("ugv.yaml:2: plant: UgvPlantParams: yaw_rate.time_constant must lie in", 0),
            0u)
      << lag;
  EXPECT_EQ(readError("plant:\n  slip:\n    sigma: [1, 2]\n"),
            "ugv.yaml:3: plant.slip.sigma: expected a number, got a sequence of 2");
}

TEST(UgvParams, KinematicsParseAndValidationRejectsNonsense) {
  EXPECT_EQ(parseUgvKinematics("model"), UgvKinematics::Model);
  EXPECT_EQ(parseUgvKinematics(toString(UgvKinematics::Exact)), UgvKinematics::Exact);
  EXPECT_THROW(parseUgvKinematics("geodesic"), ConfigError);
  EXPECT_NO_THROW(UgvPlantParams().validate());
  UgvPlantParams p;
  p.integratorRate = 100.0;  // below 200 Hz
  EXPECT_THROW(p.validate(), ConfigError);
  p = UgvPlantParams();
  p.speed.timeConstant = 0.001;  // not resolved by a 2 ms step
  EXPECT_THROW(UgvPlant(p, PlantMode::Realistic, 1, flat()), ConfigError);
  p = UgvPlantParams();
  p.slip.sigma = -0.1;
  EXPECT_THROW(p.validate(), ConfigError);
  p = UgvPlantParams();
  p.speed.max = std::nan("");
  EXPECT_THROW(p.validate(), ConfigError);
}

}  // namespace
}  // namespace ommpc::sim
