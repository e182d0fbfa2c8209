// The schema-based configurations of `ommpc sim quadrotor` and `ommpc sim ugv`: write → read →
// equal with a non-default value in every section and sub-section, validate() of structs built
// in code naming the key, and the key lists of --keys.
#include <gtest/gtest.h>

#include <ommpc/config/reader.hpp>
#include <ommpc/config/schema.hpp>
#include <ommpc/errors.hpp>
#include <ommpc/sim/quadrotor_scenario.hpp>
#include <ommpc/sim/ugv_scenario.hpp>
#include <sstream>
#include <string>

#include "support/config_error.hpp"

namespace ommpc::sim {
namespace {

template <class Config>
Config readBack(const std::string& text) {
  Config c;
  c.read(config::Reader::loadString(text, "written.yaml"));
  return c;
}

template <class Config>
std::string written(const Config& c) {
  std::ostringstream os;
  c.write(os);
  return os.str();
}

using ommpc::testing_support::configError;

TEST(QuadrotorSimConfigSchema, WriteReadRoundTripInEverySection) {
  QuadrotorSimConfig a;
  a.plant = PlantMode::Ideal;
  a.seed = 18446744073709551615ull;
  a.settle = 0.75;
  a.divergeDistance = 2.5;
  QuadrotorMpcConfig& m = a.mpc;
  m.horizon = 13;
  m.dt = 0.0125;
  m.rate = 200.0;
  m.discretization = "euler";
  m.model = "rate-loop";
  m.tauYaw = 0.07;
  m.drag = Eigen::Vector3d(0.25, 0.25, 0.05);
  m.dragAuto = false;
  m.weights = "custom";
  m.q[3] = 1.0 / 3.0;
  m.r[1] = 2.75;
  m.p[8] = 1e5;
  m.qInner[2] = 0.125;
  m.defect = false;
  m.thrustMax = 30.5;
  m.iterations = 3;
  m.lineSearch = false;
  m.constraints.tiltMaxDeg = 35.0;
  m.constraints.hasFloor = true;
  m.constraints.floor = -0.5;
  m.constraints.hasGeofence = true;
  m.constraints.geofenceMin = Eigen::Vector3d(-5.0, -6.0, -1.0);
  m.constraints.geofenceMax = Eigen::Vector3d(5.0, 6.0, 7.0);
  m.constraints.cylinders = {Eigen::Vector3d(1.0, 2.0, 0.5)};
  m.constraints.spheres = {Eigen::Vector4d(1.0, 2.0, 3.0, 0.25), Eigen::Vector4d(0, 0, 4, 1)};
  m.constraints.bodyRateRateMax = 80.0;
  QuadrotorPlantParams& p = a.plantParams;
  p.mass = 0.95;
  p.inertiaProducts = Eigen::Vector3d(1e-4, -2e-4, 3e-5);
  p.motor.tauDown = 0.031;
  p.mixer.armLength = 0.21;
  p.rateController.ki = Eigen::Vector3d(60.0, 61.0, 9.0);
  p.rateController.inertiaFeedForward = true;
  p.drag.linear = Eigen::Vector3d(0.3, 0.35, 0.12);
  p.noise.attitudeBias = 0.0075;
  p.envelope.maxRate = 150.0;

  const std::string text = written(a);
  const QuadrotorSimConfig b = readBack<QuadrotorSimConfig>(text);
  EXPECT_EQ(written(b), text);  // every key, exactly
  EXPECT_EQ(b.plant, PlantMode::Ideal);
  EXPECT_EQ(b.seed, a.seed);
  EXPECT_EQ(b.divergeDistance, 2.5);
  EXPECT_EQ(b.mpc.discretization, "euler");
  EXPECT_FALSE(b.mpc.dragAuto);
  EXPECT_EQ(b.mpc.drag, m.drag);
  EXPECT_EQ(b.mpc.q, m.q);
  EXPECT_EQ(b.mpc.r, m.r);
  EXPECT_EQ(b.mpc.p, m.p);
  EXPECT_EQ(b.mpc.qInner, m.qInner);
  EXPECT_FALSE(b.mpc.lineSearch);
  EXPECT_EQ(b.mpc.iterations, 3);
  EXPECT_EQ(b.mpc.constraints.tiltMaxDeg, 35.0);
  EXPECT_TRUE(b.mpc.constraints.hasFloor);
  EXPECT_EQ(b.mpc.constraints.floor, -0.5);
  EXPECT_TRUE(b.mpc.constraints.hasGeofence);
  EXPECT_EQ(b.mpc.constraints.geofenceMax, m.constraints.geofenceMax);
  ASSERT_EQ(b.mpc.constraints.spheres.size(), 2u);
  EXPECT_EQ(b.mpc.constraints.spheres[1], Eigen::Vector4d(0, 0, 4, 1));
  ASSERT_EQ(b.mpc.constraints.cylinders.size(), 1u);
  EXPECT_EQ(b.mpc.constraints.bodyRateRateMax, 80.0);
  EXPECT_EQ(b.plantParams.mass, 0.95);
  EXPECT_EQ(b.plantParams.inertiaProducts, p.inertiaProducts);
  EXPECT_EQ(b.plantParams.motor.tauDown, 0.031);
  EXPECT_EQ(b.plantParams.mixer.armLength, 0.21);
  EXPECT_EQ(b.plantParams.rateController.ki, p.rateController.ki);
  EXPECT_TRUE(b.plantParams.rateController.inertiaFeedForward);
  EXPECT_EQ(b.plantParams.drag.linear, p.drag.linear);
  EXPECT_EQ(b.plantParams.noise.attitudeBias, 0.0075);
  EXPECT_EQ(b.plantParams.envelope.maxRate, 150.0);
  // the sections in the order of the file: sim, mpc (constraints last), plant
  EXPECT_LT(text.find("\nsim:"), text.find("\nmpc:"));
  EXPECT_LT(text.find("  line_search:"), text.find("  constraints:"));
  EXPECT_LT(text.find("\nmpc:"), text.find("\nplant:"));
}

TEST(UgvSimConfigSchema, WriteReadRoundTripInEverySection) {
  UgvSimConfig a;
  a.plant = PlantMode::Ideal;
  a.seed = 77;
  a.speed = 1.25;
  a.loops = 3;
  a.settle = 0.5;
  a.divergeDistance = 3.5;
  a.mpc.horizon = 31;
  a.mpc.q = Eigen::Vector3d(1.0, 2.0, 3.0);
  a.mpc.r = Eigen::Vector2d(0.75, 0.625);
  a.mpc.p = Eigen::Vector3d(4.0, 5.0, 6.0);
  a.mpc.latencyCompensation = false;
  a.mpc.speedMin = -0.5;
  a.mpc.laneHalfWidth = 0.4;
  a.mpc.linearize = "plan";
  a.surfaceFiles.pgmScale = 0.002;
  a.surfaceFiles.pgmOrigin = Eigen::Vector2d(-12.5, 3.0);
  a.surfaceFiles.fitSpacing = 0.25;
  a.plantParams.latency = 0.02;
  a.plantParams.kinematics = UgvKinematics::Exact;
  a.plantParams.speed.maxDeceleration = 4.5;
  a.plantParams.yawRate.max = 2.25;
  a.plantParams.slip.correlationTime = 0.75;
  a.plantParams.localization.headingBias = 0.0;

  const std::string text = written(a);
  const UgvSimConfig b = readBack<UgvSimConfig>(text);
  EXPECT_EQ(written(b), text);
  EXPECT_EQ(b.plant, PlantMode::Ideal);
  EXPECT_EQ(b.seed, 77u);
  EXPECT_EQ(b.speed, 1.25);
  EXPECT_EQ(b.loops, 3);
  EXPECT_EQ(b.mpc.horizon, 31);
  EXPECT_EQ(b.mpc.q, a.mpc.q);
  EXPECT_EQ(b.mpc.r, a.mpc.r);
  EXPECT_EQ(b.mpc.p, a.mpc.p);
  EXPECT_FALSE(b.mpc.latencyCompensation);
  EXPECT_EQ(b.mpc.linearize, "plan");
  EXPECT_EQ(b.surfaceFiles.pgmScale, 0.002);
  EXPECT_EQ(b.surfaceFiles.pgmOrigin, a.surfaceFiles.pgmOrigin);
  EXPECT_EQ(b.surfaceFiles.fitSpacing, 0.25);
  EXPECT_EQ(b.plantParams.kinematics, UgvKinematics::Exact);
  EXPECT_EQ(b.plantParams.speed.maxDeceleration, 4.5);
  EXPECT_EQ(b.plantParams.yawRate.max, 2.25);
  EXPECT_EQ(b.plantParams.slip.correlationTime, 0.75);
  EXPECT_EQ(b.plantParams.localization.headingBias, 0.0);
  EXPECT_LT(text.find("\nsim:"), text.find("\nmpc:"));
  EXPECT_LT(text.find("\nmpc:"), text.find("\nsurface:"));
  EXPECT_LT(text.find("\nsurface:"), text.find("\nplant:"));
}

TEST(SimConfigSchema, ValidateOfAStructBuiltInCodeNamesTheKey) {
  QuadrotorPlantParams qp;
  qp.noise.gyro = -0.1;
  EXPECT_EQ(configError([&] { qp.validate(); }),
            "QuadrotorPlantParams: noise.gyro = -0.1 is out of range [0.0, 10.0]");
  qp = QuadrotorPlantParams();
  qp.rateController.kd[1] = -1.0;
  EXPECT_EQ(configError([&] { qp.validate(); }),
            "QuadrotorPlantParams: rate_controller.d[1] = -1.0 is out of range [0.0, 100.0]");
  QuadrotorMpcConfig m;
  m.horizon = 0;
  EXPECT_EQ(configError([&] { m.validate(); }),
            "QuadrotorMpcConfig: mpc.horizon = 0 is out of range [1, 400]");
  m = QuadrotorMpcConfig();
  m.model = "dynamic";
  EXPECT_NE(configError([&] { m.validate(); }).find("mpc.model = 'dynamic'"), std::string::npos);
  m = QuadrotorMpcConfig();
  m.constraints.tiltMaxDeg = 95.0;
  EXPECT_NE(configError([&] { m.validate(); }).find("mpc.constraints.tilt_max = 95.0"),
            std::string::npos);
  EXPECT_NE(configError([&] { m.constraints.validate(); }).find("mpc.constraints.tilt_max"),
            std::string::npos);
  UgvPlantParams up;
  up.slip.sigma = -0.1;
  EXPECT_EQ(configError([&] { up.validate(); }),
            "UgvPlantParams: slip.sigma = -0.1 is out of range [0.0, 10.0]");
  UgvMpcConfig um;
  um.r[0] = 0.0;
  EXPECT_EQ(configError([&] { um.validate(); }),
            "UgvMpcConfig: mpc.r[0] = 0.0 is out of range [1.0e-09, 1.0e+12]");
  // cross-field checks stay
  um = UgvMpcConfig();
  um.speedMin = 6.0;
  EXPECT_NE(configError([&] { um.validate(); }).find("mpc.speed_min"), std::string::npos);
  m = QuadrotorMpcConfig();
  m.dragAuto = false;
  m.drag = Eigen::Vector3d(0.4, 0.3, 0.1);
  EXPECT_NE(configError([&] { m.validate(); }).find("d_x == d_y"), std::string::npos);
}

TEST(SimConfigSchema, KeyListsHoldEverySection) {
  const std::string q = quadrotorSimSchema().describe(QuadrotorSimConfig());
  for (const char* key :
       {"sim.plant ", "sim.seed ", "mpc.horizon ", "mpc.drag ", "mpc.q_inner ",
        "mpc.constraints.tilt_max ", "mpc.constraints.spheres ", "plant.motor.tau_up ",
        "plant.rate_controller.p ", "plant.envelope.max_rate "})
    EXPECT_NE(q.find(key), std::string::npos) << key << "\n" << q;
  const std::string u = ugvSimSchema().describe(UgvSimConfig());
  for (const char* key :
       {"sim.speed ", "sim.loops ", "mpc.r ", "mpc.constraint_soft_weight ", "surface.pgm_origin ",
        "plant.kinematics ", "plant.localization.heading_bias "})
    EXPECT_NE(u.find(key), std::string::npos) << key << "\n" << u;
}

}  // namespace
}  // namespace ommpc::sim
