// Motor-thrust rows of the rate-loop model (models/quadrotor_motor_constraint.hpp): Jacobians
// against central differences in the model's local coordinates, with and without the gyroscopic
// term; the rows are the plant mixer's unsaturated motor thrusts; the configuration section builds
// them (rate-loop model only) and validates its keys.
#include <gtest/gtest.h>

#include <ommpc/config/reader.hpp>
#include <ommpc/errors.hpp>
#include <ommpc/models/quadrotor_motor_constraint.hpp>
#include <ommpc/models/quadrotor_rate_loop.hpp>
#include <ommpc/sim/quadrotor_constraints_config.hpp>
#include <ommpc/sim/quadrotor_plant.hpp>
#include <ommpc/sim/quadrotor_scenario.hpp>
#include <random>
#include <sstream>

#include "support/config_error.hpp"

namespace ommpc {
namespace {

using Model = models::QuadrotorRateLoop;
using C = StageConstraint<Model>;
using Rows = models::MotorThrustConstraint<Model>;

Model lagged() {
  return Model(models::Quadrotor{}, models::RateLoopParams{0.045, 0.02, 3.0});
}

void expectJacobians(const Model& sys, const C& c, const Model::Point& x, const Model::Input& u) {
  const auto& M = sys.manifold();
  const C::Stage st{0, 0.0, &x, &u};
  for (int j = 0; j < c.rows(); ++j) {
    C::RowX Hx, hx;
    C::RowU Hu, hu;
    c.evaluate(j, sys, x, u, st, Hx, Hu);
    const double e = 1e-6;
    for (int i = 0; i < C::n; ++i) {
      Eigen::Matrix<double, C::n, 1> d = Eigen::Matrix<double, C::n, 1>::Zero();
      d[i] = e;
      const double hp = c.evaluate(j, sys, M.boxplus(x, d), u, st, hx, hu);
      const double hm = c.evaluate(j, sys, M.boxplus(x, -d), u, st, hx, hu);
      EXPECT_NEAR(Hx[i], (hp - hm) / (2 * e), 1e-6 * (1.0 + std::abs(Hx[i])))
          << "row " << j << " dx " << i;
    }
    for (int i = 0; i < C::m; ++i) {
      Model::Input du = Model::Input::Zero();
      du[i] = e;
      const double hp = c.evaluate(j, sys, x, u + du, st, hx, hu);
      const double hm = c.evaluate(j, sys, x, u - du, st, hx, hu);
      EXPECT_NEAR(Hu[i], (hp - hm) / (2 * e), 1e-6 * (1.0 + std::abs(Hu[i])))
          << "row " << j << " du " << i;
    }
  }
}

TEST(MotorThrustRows, JacobiansMatchCentralDifferences) {
  const Model sys = lagged();
  std::mt19937 rng(3);
  std::normal_distribution<double> g;
  for (bool gyro : {false, true}) {
    models::MotorThrustParams p;
    p.gyroscopic = gyro;
    p.torqueGain = 1.7;
    p.inertia = Eigen::Vector3d(0.011, 0.009, 0.018);
    const Rows rows(p);
    EXPECT_EQ(rows.rows(), 8);
    EXPECT_TRUE(rows.usesInput());
    for (int trial = 0; trial < 10; ++trial) {
      auto x = sys.manifold().random(rng);
      x.get<"w">() = 5.0 * Eigen::Vector3d(g(rng), g(rng), g(rng));
      x.get<"a">()[0] = 10.0 + g(rng);
      Model::Input u;
      u << 10.0 + 5.0 * g(rng), 5.0 * g(rng), 5.0 * g(rng), 5.0 * g(rng);
      expectJacobians(sys, rows, x, u);
    }
  }
}

TEST(MotorThrustRows, RowsAreTheMixersUnsaturatedMotorThrusts) {
  const sim::QuadrotorPlantParams pp;
  const sim::QuadrotorPlant plant(pp, sim::PlantMode::Realistic, 1);
  const Model sys = lagged();
  models::MotorThrustParams p;
  p.thrustMin = pp.motor.thrustMin;
  p.thrustMax = pp.motor.thrustMax;
  p.armLength = pp.mixer.armLength;
  p.mass = pp.mass;
  p.inertia = pp.inertia;
  p.torqueGain = 2.0;
  p.gyroscopic = true;
  const Rows rows(p);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  int checked = 0;
  for (int trial = 0; trial < 200; ++trial) {
    auto x = sys.manifold().random(rng);
    x.get<"w">() = 3.0 * Eigen::Vector3d(uni(rng), uni(rng), uni(rng));
    Model::Input u;
    u << 9.81 + 8.0 * uni(rng), 3.0 * uni(rng), 3.0 * uni(rng), 3.0 * uni(rng);
    const Eigen::Vector2d tau = rows.torque(sys, x.get<"w">(), u.tail<3>());
    const Eigen::Vector4d T = plant.mix(pp.mass * u[0], Eigen::Vector3d(tau.x(), tau.y(), 0.0));
    // nothing saturated: the mixer's output is its linear formula
    if (!((T.array() > p.thrustMin + 1e-9).all() && (T.array() < p.thrustMax - 1e-9).all()))
      continue;
    ++checked;
    // the wrench of those thrusts is the commanded collective and torque
    const Eigen::Vector4d W = plant.wrench(T);
    EXPECT_NEAR(W[0], pp.mass * u[0], 1e-9);
    EXPECT_NEAR(W[1], tau.x(), 1e-9);
    EXPECT_NEAR(W[2], tau.y(), 1e-9);
    const C::Stage st{0, 0.0, &x, &u};
    C::RowX Hx;
    C::RowU Hu;
    for (int i = 0; i < 4; ++i) {
      EXPECT_NEAR(rows.evaluate(i, sys, x, u, st, Hx, Hu), T[i] - p.thrustMax, 1e-9) << i;
      EXPECT_NEAR(rows.evaluate(4 + i, sys, x, u, st, Hx, Hu), p.thrustMin - T[i], 1e-9) << i;
    }
  }
  EXPECT_GT(checked, 50);
}

TEST(MotorThrustRows, TorqueIsTheLagsTorquePlusTheGyroscopicTerm) {
  const Model sys = lagged();
  const Eigen::Vector3d tc = sys.lag().rateTimeConstants();
  models::MotorThrustParams p;
  p.inertia = Eigen::Vector3d(0.011, 0.009, 0.018);
  p.torqueGain = 1.5;
  const Eigen::Vector3d w(1.0, -2.0, 3.0), wc(0.5, 4.0, -1.0);
  const Eigen::Matrix3d J = p.inertia.asDiagonal();
  // without the gyroscopic term: k J T_w^-1 (wc - w) exactly
  p.gyroscopic = false;
  const Eigen::Vector3d lag = p.torqueGain * J * (wc - w).cwiseQuotient(tc);
  EXPECT_LT((Rows(p).torque(sys, w, wc) - lag.head<2>()).norm(), 1e-12);
  // with it: at wc = w only w x J w is left (Euler: J dw/dt = tau - w x J w)
  p.gyroscopic = true;
  EXPECT_LT((Rows(p).torque(sys, w, w) - w.cross(J * w).head<2>()).norm(), 1e-12);
  EXPECT_LT((Rows(p).torque(sys, w, wc) - (lag + w.cross(J * w)).head<2>()).norm(), 1e-12);
}

TEST(MotorThrustRows, MarginNarrowsTheRangeOnBothSides) {
  const Model sys = lagged();
  models::MotorThrustParams p;
  const Rows plain(p);
  p.margin = 0.7;
  const Rows narrowed(p);
  auto x = sys.manifold().identity();
  x.get<"w">() = Eigen::Vector3d(0.5, -0.3, 0.2);
  Model::Input u;
  u << 12.0, 1.0, -2.0, 0.5;
  const C::Stage st{0, 0.0, &x, &u};
  C::RowX Hx;
  C::RowU Hu;
  for (int j = 0; j < 8; ++j)  // h <= 0 is tighter by the margin: h grows by it
    EXPECT_NEAR(narrowed.evaluate(j, sys, x, u, st, Hx, Hu),
                plain.evaluate(j, sys, x, u, st, Hx, Hu) + 0.7, 1e-12)
        << j;
}

TEST(MotorThrustRows, DefaultsAreTheRealisticPlants) {
  const sim::QuadrotorPlantParams pp;
  const models::MotorThrustParams p;
  EXPECT_DOUBLE_EQ(p.thrustMin, pp.motor.thrustMin);
  EXPECT_DOUBLE_EQ(p.thrustMax, pp.motor.thrustMax);
  EXPECT_DOUBLE_EQ(p.armLength, pp.mixer.armLength);
  EXPECT_DOUBLE_EQ(p.mass, pp.mass);
  EXPECT_EQ(p.inertia, pp.inertia);
  EXPECT_EQ(p.margin, 0.0);
}

TEST(MotorThrustRows, ConfigurationBuildsAndValidatesThem) {
  const std::string text =
      "mpc:\n  model: rate-loop\n  constraints:\n    floor: 0.0\n    motor_thrust: true\n"
      "    soft_weight: 5000\n    motor:\n      thrust_min: 0.3\n      thrust_max: 12.1\n"
      "      arm_length: 0.17\n      mass: 1.1\n      inertia: [0.01, 0.01, 0.018]\n"
      "      torque_gain: 2.25\n      gyroscopic: false\n      margin: 0.5\n";
  sim::QuadrotorSimConfig c;
  c.read(config::Reader::loadString(text, "c.yaml"));
  const auto& k = c.mpc.constraints;
  ASSERT_TRUE(k.motorThrust);
  EXPECT_DOUBLE_EQ(k.motor.torqueGain, 2.25);
  EXPECT_FALSE(k.motor.gyroscopic);
  EXPECT_DOUBLE_EQ(k.motor.margin, 0.5);
  const auto built = k.build<Model>();
  ASSERT_EQ(built.size(), 2u);  // floor, motor thrust
  EXPECT_EQ(built[1]->rows(), 8);
  EXPECT_EQ(built[1]->name(), "motor thrust");
  EXPECT_DOUBLE_EQ(built[1]->l1, 5000.0);
  EXPECT_THROW(k.build<models::Quadrotor>(), ConfigError);  // needs the rate-loop model
  std::ostringstream a, b;
  c.write(a);
  sim::QuadrotorSimConfig r;
  r.read(config::Reader::loadString(a.str(), "resolved.yaml"));
  r.write(b);
  EXPECT_EQ(a.str(), b.str());
  EXPECT_TRUE(r.mpc.constraints.motorThrust);
  EXPECT_DOUBLE_EQ(r.mpc.constraints.motor.torqueGain, 2.25);
  sim::QuadrotorSimConfig none;
  EXPECT_FALSE(none.mpc.constraints.motorThrust);  // off by default
  EXPECT_TRUE(none.mpc.constraints.build<Model>().empty());

  const auto read = [](const std::string& body) {
    sim::QuadrotorSimConfig x;
    x.read(config::Reader::loadString(
        "mpc:\n  constraints:\n    motor_thrust: true\n    motor:\n" + body, "bad.yaml"));
  };
  const auto error = [&](const std::string& body) {
    return testing_support::configError([&] { read(body); });
  };
  EXPECT_NE(error("      thrust_min: 5\n      thrust_max: 4\n").find("thrust_max"),
            std::string::npos);
  EXPECT_NE(error("      margin: 6\n").find("margin"), std::string::npos);
  EXPECT_NE(error("      mass: -1\n").find("mass"), std::string::npos);
  EXPECT_NE(error("      torque_gian: 2\n").find("torque_gian"), std::string::npos);
  EXPECT_NO_THROW(read("      torque_gain: 2\n"));
}

}  // namespace
}  // namespace ommpc
