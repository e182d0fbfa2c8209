// The recovery study (sim/recovery.hpp): the seeded starts have the documented distribution
// (every n-th exactly inverted, rates, speeds and target offsets within their balls, attitudes
// spread over SO(3)) and repeat bit for bit; the summary's statistics are those of the trials;
// options and the plant are validated; the SQP controller recovers an exactly inverted start on
// the realistic plant above the floor; the study gives the same trials on one thread and on two.
#include <gtest/gtest.h>

#include <cmath>
#include <ommpc/errors.hpp>
#include <ommpc/sim/recovery.hpp>

namespace ommpc::sim {
namespace {

TEST(Recovery, StartsHaveTheDocumentedDistribution) {
  RecoveryOptions o;
  int inverted = 0;
  double minUp = 1.0, maxUp = -1.0, maxRate = 0.0, maxSpeed = 0.0;
  for (int t = 0; t < 400; ++t) {
    const RecoveryStart s = recoveryStart(o, t);
    const Eigen::Matrix3d R = s.state.R.matrix();
    EXPECT_LE((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 1e-12);
    const double up = R(2, 2);  // body z · world z
    EXPECT_EQ(s.inverted, t % o.invertedEvery == 0);
    if (s.inverted) {
      ++inverted;
      EXPECT_NEAR(up, -1.0, 1e-12) << "trial " << t;
    } else {
      minUp = std::min(minUp, up);
      maxUp = std::max(maxUp, up);
    }
    EXPECT_LE(s.state.omega.norm(), o.rate);
    EXPECT_LE(s.state.v.norm(), o.speed);
    EXPECT_LE((s.target - s.state.p).norm(), o.offset);
    EXPECT_DOUBLE_EQ(s.state.p.z(), o.altitude);
    maxRate = std::max(maxRate, s.state.omega.norm());
    maxSpeed = std::max(maxSpeed, s.state.v.norm());
  }
  EXPECT_EQ(inverted, 40);
  // uniform on SO(3): cos of the tilt is uniform on [-1, 1]; 360 samples reach both ends
  EXPECT_LT(minUp, -0.95);
  EXPECT_GT(maxUp, 0.95);
  EXPECT_GT(maxRate, 0.9 * o.rate);
  EXPECT_GT(maxSpeed, 0.9 * o.speed);
  // deterministic per (seed, trial), different across seeds
  const RecoveryStart a = recoveryStart(o, 7), b = recoveryStart(o, 7);
  EXPECT_EQ(a.state.v, b.state.v);
  EXPECT_EQ(a.target, b.target);
  o.seed = 2;
  EXPECT_NE(recoveryStart(o, 7).state.v, a.state.v);
}

TEST(Recovery, SummaryStatisticsAreThoseOfTheTrials) {
  std::vector<RecoveryTrial> t(5);
  for (int i = 0; i < 5; ++i) {
    t[i].trial = i;
    t[i].inverted = i % 2 == 0;
    t[i].success = i != 3;
    t[i].recoveryTime = t[i].success ? 1.0 + i : -1.0;  // 1, 2, 3, 5
    t[i].altitudeLost = 0.1 * i;
  }
  t[3].floorViolated = true;
  const RecoverySummary s = summarizeRecovery("x", t);
  EXPECT_EQ(s.trials, 5);
  EXPECT_EQ(s.successes, 4);
  EXPECT_EQ(s.inverted, 3);
  EXPECT_EQ(s.invertedSuccesses, 3);
  EXPECT_EQ(s.floorViolations, 1);
  EXPECT_DOUBLE_EQ(s.timeMedian, 2.0);  // of {1, 2, 3, 5}: the 2nd
  EXPECT_DOUBLE_EQ(s.timeP95, 5.0);
  EXPECT_DOUBLE_EQ(s.altitudeLostMax, 0.4);
  EXPECT_DOUBLE_EQ(s.successRate(), 0.8);
}

TEST(Recovery, OptionsAndPlantAreValidated) {
  const QuadrotorSimConfig cfg;
  const auto bad = [&](auto edit) {
    RecoveryOptions o;
    o.trials = 1;
    edit(o);
    EXPECT_THROW(runRecoveryTrial(cfg, "geometric", o, 0), ConfigError);
  };
  bad([](RecoveryOptions& o) { o.trials = 0; });
  bad([](RecoveryOptions& o) { o.offset = 3.0; });  // the target on the floor
  bad([](RecoveryOptions& o) { o.duration = std::nan(""); });
  bad([](RecoveryOptions& o) { o.rate = -1.0; });
  bad([](RecoveryOptions& o) { o.invertedEvery = 0; });
  QuadrotorSimConfig ideal;
  ideal.plant = PlantMode::Ideal;
  EXPECT_THROW(runRecoveryTrial(ideal, "geometric", RecoveryOptions{}, 0), ConfigError);
  RecoveryOptions o;
  o.trials = 1;
  EXPECT_THROW(runRecoveryStudy(cfg, {"pid"}, o), ConfigError);
}

// The horizon and weights of config/recovery.yaml: a 1 s horizon and weights that right the
// vehicle before they move it (motorRowsConfig adds the rest of the file).
QuadrotorSimConfig recoveryConfig() {
  QuadrotorSimConfig cfg;  // realistic plant
  cfg.mpc.horizon = 40;
  cfg.mpc.dt = 0.025;
  cfg.mpc.weights = "custom";
  cfg.mpc.q << 100, 100, 100, 40, 40, 40, 40, 40, 2;
  cfg.mpc.p = cfg.mpc.q;
  cfg.mpc.r << 0.5, 0.6, 0.6, 0.6;
  return cfg;
}

TEST(Recovery, SqpRecoversAnExactlyInvertedStartAboveTheFloor) {
  const QuadrotorSimConfig cfg = recoveryConfig();
  RecoveryOptions o;
  std::vector<QuadrotorLogRow> log;
  const int trial = 10;  // the second inverted start
  const RecoveryTrial r = runRecoveryTrial(cfg, "ommpc-sqp", o, trial, &log);
  ASSERT_TRUE(r.inverted);
  EXPECT_TRUE(r.success) << r.reason;
  EXPECT_FALSE(r.floorViolated);
  EXPECT_GT(r.recoveryTime, 0.2);
  EXPECT_LT(r.recoveryTime, 4.0);
  ASSERT_FALSE(log.empty());
  // it was upside down and ends upright at the target
  const RecoveryStart s = recoveryStart(o, trial);
  EXPECT_LT((log.back().p - s.target).norm(), o.positionTolerance);
  EXPECT_GT(log.back().q.toRotationMatrix()(2, 2), 0.99);
  double zMin = 1e9;
  for (const auto& row : log) zMin = std::min(zMin, row.p.z());
  EXPECT_NEAR(r.altitudeLost, std::max(0.0, o.altitude - zMin), 1e-12);
}

// config/recovery.yaml whole: the rate-loop time constants, the motor-thrust rows and the
// collective and rate bounds they allow.
QuadrotorSimConfig motorRowsConfig() {
  QuadrotorSimConfig cfg = recoveryConfig();
  cfg.mpc.tauRate = 0.045;
  cfg.mpc.tauYaw = 3.0;
  cfg.mpc.thrustMax = 43.0;
  cfg.mpc.rateMax = 20.0;
  cfg.mpc.constraints.motorThrust = true;
  return cfg;
}

// With the motor rows the MPC plans the flip within what the motors can give. Without them, at the
// same bounds, this start goes below the floor in the Release build (5.5 m lost) but not in the
// sanitizer build (1.4 m): near the floor the outcome is chaotic in the floating-point rounding,
// so only the run with the rows is asserted (it recovers in both builds).
TEST(Recovery, MotorRowsRecoverAHardInvertedStart) {
  const RecoveryOptions o;
  const int trial = 110;  // exactly inverted, falling at 4.2 m/s
  const RecoveryTrial with = runRecoveryTrial(motorRowsConfig(), "ommpc", o, trial);
  ASSERT_TRUE(with.inverted);
  EXPECT_TRUE(with.success) << with.reason;
  EXPECT_FALSE(with.floorViolated);
  EXPECT_LT(with.altitudeLost, o.altitude);
  EXPECT_LE(with.solverFailures, 20);  // of its 2000 steps (each flies the safe command)
}

TEST(Recovery, StudyIsTheSameOnOneThreadAndOnTwo) {
  const QuadrotorSimConfig cfg;
  RecoveryOptions o;
  o.trials = 3;
  o.duration = 2.0;
  std::vector<std::vector<RecoveryTrial>> a, b;
  const auto ra = runRecoveryStudy(cfg, {"geometric"}, o, &a, {}, 1);
  const auto rb = runRecoveryStudy(cfg, {"geometric"}, o, &b, {}, 2);
  ASSERT_EQ(a.size(), 1u);
  ASSERT_EQ(b.size(), 1u);
  for (int t = 0; t < 3; ++t) {
    EXPECT_EQ(a[0][t].trial, t);
    EXPECT_EQ(a[0][t].success, b[0][t].success);
    EXPECT_DOUBLE_EQ(a[0][t].altitudeLost, b[0][t].altitudeLost);
    EXPECT_DOUBLE_EQ(a[0][t].recoveryTime, b[0][t].recoveryTime);
  }
  EXPECT_EQ(ra[0].successes, rb[0].successes);
}

}  // namespace
}  // namespace ommpc::sim
