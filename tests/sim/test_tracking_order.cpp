// The comparison's ordering on the realistic plant: the default ommpc tracks the two flipping
// trajectories with a lower mean position error than the geometric controller (by at least 20 %)
// and an attitude error no higher, and two upright ones with lower errors of both kinds, the
// ablation's pieces each help on a flip, the default holds a set-point step that the reference
// linearization diverges on, and a trajectory that ends in motion is reported.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <ommpc/reference/flatness.hpp>
#include <ommpc/reference/library.hpp>
#include <ommpc/reference/registry.hpp>
#include <ommpc/sim/study.hpp>

namespace ommpc::sim {
namespace {

TEST(TrackingOrder, OmmpcBeatsGeometricOnTheFlips) {
  const QuadrotorSimConfig cfg;  // the defaults: realistic plant
  const std::vector<std::string> trajs{"helix-flips", "vertical-circle-flips"};
  const auto om = evaluateController(cfg, "ommpc", trajs, {1, 2});
  const auto ge = evaluateController(cfg, "geometric", trajs, {1, 2});
  for (std::size_t i = 0; i < trajs.size(); ++i) {
    SCOPED_TRACE(trajs[i]);
    EXPECT_EQ(om[i].failedRuns, 0);
    EXPECT_LT(om[i].posErrMean, 0.8 * ge[i].posErrMean);
    EXPECT_LE(om[i].attErrMeanDeg, ge[i].attErrMeanDeg);
    EXPECT_LT(om[i].posErrMean, 0.025);
  }
}

// On the upright trajectories, with the rotor drag known to every controller (the default,
// mpc.drag: auto), ommpc has the lower position and attitude error than the geometric controller.
TEST(TrackingOrder, OmmpcBeatsGeometricUpright) {
  const QuadrotorSimConfig cfg;
  const std::vector<std::string> trajs{"accelerating-circle", "min-snap"};
  const auto om = evaluateController(cfg, "ommpc", trajs, {1, 2});
  const auto ge = evaluateController(cfg, "geometric", trajs, {1, 2});
  for (std::size_t i = 0; i < trajs.size(); ++i) {
    SCOPED_TRACE(trajs[i]);
    EXPECT_EQ(om[i].failedRuns, 0);
    EXPECT_LT(om[i].posErrMean, ge[i].posErrMean);
    EXPECT_LT(om[i].attErrMeanDeg, ge[i].attErrMeanDeg);
    EXPECT_LT(om[i].attErrMeanDeg, 1.0);
  }
}

TEST(TrackingOrder, RateAndModelEachHelpOnAFlip) {
  QuadrotorSimConfig cfg;
  const auto variants = ablationVariants(cfg.mpc);
  ASSERT_EQ(variants.size(), 7u);
  std::vector<double> err;
  for (const auto& v : variants) {
    QuadrotorSimConfig c = cfg;
    c.mpc = v.mpc;
    err.push_back(evaluateController(c, "ommpc", {"helix-flips"}, {1})[0].posErrMean);
  }
  EXPECT_LT(err[1], err[0]);  // + rate
  EXPECT_LT(err[2], err[1]);  // + midpoint
  EXPECT_LT(err[3], err[2]);  // + rate-loop model
  EXPECT_LT(err[4], err[3]);  // + rotor drag
  EXPECT_LT(err[5], err[4]);  // + tuned weights
  // + plan linearization: it is for large errors; on a flip it must not cost accuracy
  EXPECT_LT(err[6], 1.02 * err[5]);
}

// The weight search starts from the configuration's own weights (its first cost is the study's
// cost of the configuration as given, lag-state weights included) and never ends worse.
TEST(TrackingOrder, TuneStartsFromTheConfigurationAndImproves) {
  const QuadrotorSimConfig cfg;
  TuneOptions t;
  t.sweeps = 1;
  t.seeds = {1};
  t.trajectories = {"hover"};
  const TuneResult r = tuneWeights(cfg, t, {});
  EXPECT_DOUBLE_EQ(r.initialCost, trackingCost(evaluateController(cfg, "ommpc", {"hover"}, {1})));
  EXPECT_LE(r.bestCost, r.initialCost);
  EXPECT_EQ(r.best.weights, "custom");
  QuadrotorSimConfig tuned = cfg;
  tuned.mpc = r.best;
  EXPECT_DOUBLE_EQ(r.bestCost, trackingCost(evaluateController(tuned, "ommpc", {"hover"}, {1})));
}

// The estimate's position bias is what a hover's error settles to: on seed 3 (|b_p| = 2.2 cm,
// larger than the other biases' effect) the mean hover error is within 10 % of it; none on the
// ideal plant.
TEST(TrackingOrder, HoverErrorSitsAtTheEstimateBias) {
  QuadrotorSimConfig cfg;
  const BiasFloor f = estimateBiasFloor(cfg, {3});
  EXPECT_GT(f.position, 0.01);
  const double err = evaluateController(cfg, "ommpc", {"hover"}, {3})[0].posErrMean;
  EXPECT_NEAR(err, f.position, 0.1 * f.position);
  cfg.plant = PlantMode::Ideal;
  EXPECT_EQ(estimateBiasFloor(cfg, {3}).position, 0.0);
  EXPECT_EQ(estimateBiasFloor(cfg, {3}).attitudeDeg, 0.0);
}

// A 1 m set-point step is a large error: linearized along the reference the default MPC
// diverges (the plan tilts past what the vehicle can turn back from); the default, one
// real-time iteration about the plan, holds it.
TEST(TrackingOrder, TheDefaultHoldsASetPointStep) {
  const QuadrotorSimConfig cfg;
  const auto plan = evaluateController(cfg, "ommpc", {"step"}, {1})[0];
  const auto ref = evaluateController(cfg, "ommpc-reference", {"step"}, {1})[0];
  EXPECT_EQ(plan.failedRuns, 0);
  EXPECT_LT(plan.posErrMean, 0.3);
  EXPECT_EQ(ref.failedRuns, 1);
}

TEST(TrackingOrder, IdealPlantFlipsTrackToTwoMillimetres) {
  QuadrotorSimConfig cfg;
  cfg.plant = PlantMode::Ideal;  // model auto: kinematic on the ideal plant
  const auto om = evaluateController(cfg, "ommpc", {"helix-flips", "vertical-circle-flips"}, {1});
  for (const auto& c : om) EXPECT_LT(c.posErrMean, 0.002) << c.trajectory;
}

// Accelerates from rest along x to 2 m/s and ends there, in motion.
class EndsInMotion final : public reference::Trajectory {
 public:
  std::string name() const override { return "ends-in-motion"; }
  double duration() const override { return 2.0; }
  reference::FlatOutput evaluate(double t) const override {
    t = std::clamp(t, 0.0, 2.0);
    reference::FlatOutput f;
    f.p = Eigen::Vector3d(0.5 * t * t, 0.0, 1.0);
    f.v = Eigen::Vector3d(t, 0.0, 0.0);
    f.a = Eigen::Vector3d(1.0, 0.0, 0.0);
    return f;
  }
};

TEST(TrackingOrder, EndInMotionIsReported) {
  {
    QuadrotorSimConfig cfg;
    cfg.plant = PlantMode::Ideal;
    const QuadrotorSummary s = runQuadrotorSimulation(cfg, std::make_shared<const EndsInMotion>());
    EXPECT_NEAR(s.finalReferenceSpeed, 2.0, 1e-9);
    EXPECT_GT(s.finalReferenceSpeed, kEndInMotionSpeed);
  }
  QuadrotorSimConfig cfg;
  cfg.plant = PlantMode::Ideal;
  const auto traj = reference::makeTrajectory("helix-flips");
  const QuadrotorSummary s = runQuadrotorSimulation(cfg, traj);
  EXPECT_LT(s.finalReferenceSpeed, kEndInMotionSpeed);  // the library ends at rest
  EXPECT_NEAR(s.metricsEnd, s.trajectoryDuration + cfg.settle, 0.011);
  EXPECT_NEAR(s.controlPeriod, 0.0025, 1e-12);
  const auto json = nlohmann::json::parse(quadrotorSummaryJson(s));
  EXPECT_EQ(json["metrics_span_s"][0], 0.0);
  EXPECT_DOUBLE_EQ(json["metrics_span_s"][1].get<double>(), s.metricsEnd);
  EXPECT_DOUBLE_EQ(json["final_reference_speed_mps"].get<double>(), s.finalReferenceSpeed);
}

}  // namespace
}  // namespace ommpc::sim
