// The constraint scenarios of docs/constraints.md, flown on the realistic plants from the example
// configurations: a pillar the reference passes through (clearance > 0 at every sample, tilt within
// the cone + 1°), min-snap under a 35° tilt cone with thrust- and body-rate-rate limits (tilt
// within the cone + 1°, every command within its rate limit, tracking no worse than 10 % + 5 mm),
// the road loop under a lateral-acceleration limit; each against the same run without the
// constraint, which breaks it (so the constraint is what holds the margin). Also the configuration
// keys: round trip and errors that name the key.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>

#include "ommpc/config/reader.hpp"
#include "ommpc/errors.hpp"
#include "ommpc/reference/registry.hpp"
#include "ommpc/sim/quadrotor_scenario.hpp"
#include "ommpc/sim/ugv_scenario.hpp"

namespace ommpc::sim {
namespace {

std::string example(const std::string& name) {
  return (std::filesystem::path(__FILE__).parent_path().parent_path().parent_path() / "examples" /
          "constraints" / name)
      .string();
}

QuadrotorSummary fly(const QuadrotorSimConfig& cfg, const std::string& trajectory,
                     std::vector<QuadrotorLogRow>* log = nullptr) {
  return runQuadrotorSimulation(cfg, reference::makeTrajectory(trajectory), log);
}

TEST(ConstraintScenarios, PillarIsPassedWithClearanceAndTheTiltCone) {
  const QuadrotorSimConfig cfg = QuadrotorSimConfig::load(example("pillar.yaml"));
  ASSERT_EQ(cfg.plant, PlantMode::Realistic);
  ASSERT_EQ(cfg.mpc.constraints.cylinders.size(), 1u);
  const QuadrotorSummary s = fly(cfg, example("helix.csv"));
  EXPECT_FALSE(s.diverged) << s.divergeReason;
  EXPECT_EQ(s.solverFailures, 0) << s.firstFailure;
  EXPECT_GT(s.minClearance, 0.0);
  EXPECT_LE(s.maxTiltDeg, cfg.mpc.constraints.tiltMaxDeg + 1.0);
  EXPECT_LT(s.posErrMean, 0.05);

  // without the constraints the vehicle flies through the pillar
  QuadrotorSimConfig free = cfg;
  free.mpc.constraints = QuadrotorConstraintConfig{};
  std::vector<QuadrotorLogRow> log;
  const QuadrotorSummary f = fly(free, example("helix.csv"), &log);
  double clearance = 1e9;
  const Eigen::Vector3d c = cfg.mpc.constraints.cylinders[0];
  for (const auto& r : log)
    clearance = std::min(clearance, (r.p.head<2>() - c.head<2>()).norm() - c[2]);
  EXPECT_LT(clearance, -0.15);
  EXPECT_FALSE(f.diverged);
}

TEST(ConstraintScenarios, MinSnapStaysInTheTiltConeWithRateLimitedCommands) {
  const QuadrotorSimConfig cfg = QuadrotorSimConfig::load(example("tilt.yaml"));
  const QuadrotorSummary s = fly(cfg, "min-snap");
  EXPECT_FALSE(s.diverged) << s.divergeReason;
  EXPECT_EQ(s.solverFailures, 0) << s.firstFailure;
  EXPECT_LE(s.maxTiltDeg, cfg.mpc.constraints.tiltMaxDeg + 1.0);
  EXPECT_LE(s.rateLimitRatio, 1.0 + 1e-9);
  EXPECT_GT(s.rateLimitRatio, 0.99);  // the limits were reached

  QuadrotorSimConfig free = cfg;
  free.mpc.constraints = QuadrotorConstraintConfig{};
  const QuadrotorSummary f = fly(free, "min-snap");
  EXPECT_GT(f.maxTiltDeg, cfg.mpc.constraints.tiltMaxDeg + 5.0);
  // the cone costs tracking where the reference leaves it, within bounds
  EXPECT_LT(s.posErrMean, 0.05);
  EXPECT_LT(s.posErrMax, 0.25);
}

TEST(ConstraintScenarios, RoadLoopKeepsTheLateralAccelerationLimit) {
  const UgvSimConfig cfg = UgvSimConfig::load(example("road.yaml"));
  const auto surface = makeSurface("road", cfg.surfaceFiles);
  const auto path = makeUgvPath("road-loop");
  const UgvSummary s = runUgvSimulation(cfg, surface, path);
  EXPECT_FALSE(s.diverged) << s.divergeReason;
  EXPECT_LE(s.maxLateralAccel, cfg.mpc.lateralAccelMax);
  UgvSimConfig free = cfg;
  free.mpc.lateralAccelMax = 0.0;
  const UgvSummary f = runUgvSimulation(free, surface, path);
  EXPECT_GT(f.maxLateralAccel, 0.95);
}

TEST(ConstraintConfig, KeysReadBackAndBadValuesNameTheKey) {
  const std::string text =
      "mpc:\n  linearize: auto\n  constraints:\n    tilt_max: 30\n    speed_max: 4\n"
      "    floor: 0.5\n    geofence_min: [-5, -5, 0]\n    geofence_max: [5, 5, 4]\n"
      "    cylinders: [1, 2, 0.3, -1, 0, 0.5]\n    spheres: [0, 0, 2, 0.4]\n    margin: 0.05\n"
      "    soft_weight: 2000\n    thrust_rate_max: 150\n    body_rate_rate_max: 80\n";
  QuadrotorSimConfig c;
  c.read(config::Reader::loadString(text, "c.yaml"));
  const auto& k = c.mpc.constraints;
  EXPECT_EQ(k.cylinders.size(), 2u);
  EXPECT_DOUBLE_EQ(k.cylinders[1][2], 0.5);
  EXPECT_EQ(k.spheres.size(), 1u);
  EXPECT_TRUE(k.hasFloor && k.hasGeofence);
  EXPECT_EQ(c.mpc.linearizeAbout(), LinearizeAbout::Plan);  // auto with a state constraint
  QuadrotorSimConfig plain;
  EXPECT_EQ(plain.mpc.linearizeAbout(), LinearizeAbout::Plan);  // the default
  plain.mpc.linearize = "auto";
  EXPECT_EQ(plain.mpc.linearizeAbout(), LinearizeAbout::Reference);  // auto, no constraint
  plain.mpc.iterations = 2;
  EXPECT_EQ(plain.mpc.linearizeAbout(), LinearizeAbout::Plan);  // auto, SQP
  EXPECT_EQ(k.rateLimit(), Eigen::Vector4d(150, 80, 80, 80));
  // tilt, speed, geofence (floor folded in), two cylinders, one sphere
  EXPECT_EQ(k.build<models::Quadrotor>().size(), 6u);
  std::ostringstream a, b;
  c.write(a);
  QuadrotorSimConfig r;
  r.read(config::Reader::loadString(a.str(), "resolved.yaml"));
  r.write(b);
  EXPECT_EQ(a.str(), b.str());

  const auto error = [](const std::string& body) {
    try {
      QuadrotorSimConfig x;
      x.read(config::Reader::loadString("mpc:\n  constraints:\n" + body, "bad.yaml"));
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error("    cylinders: [1, 2]\n").find("cylinders"), std::string::npos);
  EXPECT_NE(error("    cylinders: [1, 2, 0]\n").find("radius"), std::string::npos);
  EXPECT_NE(error("    geofence_min: [0, 0, 0]\n").find("geofence_max"), std::string::npos);
  EXPECT_NE(error("    geofence_min: [0, 0, 0]\n    geofence_max: [1, -1, 1]\n").find("geofence"),
            std::string::npos);
  EXPECT_NE(error("    tilt_max: 95\n").find("tilt_max"), std::string::npos);
  EXPECT_NE(error("    soft_weight: -1\n").find("soft_weight"), std::string::npos);
  EXPECT_NE(error("    tilt: 30\n").find("tilt_max"), std::string::npos);  // did you mean
  EXPECT_NE(error("    linearize: plan\n").find("moved to mpc.linearize"), std::string::npos);
  EXPECT_NE(error("    cylinders: [1, 2, 0.3]\n").find("no error"), std::string::npos);
}

}  // namespace
}  // namespace ommpc::sim
