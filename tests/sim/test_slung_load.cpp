// The quadrotor with a cable-suspended load (models/slung_load.hpp, sim/slung_load.hpp): the
// model against Newton's laws for the two point masses, the plant against the model, the
// flatness reference against the model's own flow, and the acceptance of the generic-robot
// issue: the load-aware OMMPC beats the plain quadrotor OMMPC by a clear margin on the load
// error and the residual swing, on both trajectories.
#include <gtest/gtest.h>

#include <filesystem>
#include <random>
#include <sstream>

#include "ommpc/models/instances.hpp"
#include "ommpc/sim/slung_load.hpp"

namespace {

using namespace ommpc;
using models::SlungLoad;
using sim::SlungLoadConfig;

SlungLoad::Point randomState(const SlungLoad& m, std::mt19937_64& rng) {
  SlungLoad::Point x = m.manifold().random(rng);
  // A cable below the quadrotor (within 60° of straight down) and a moderate swing rate.
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::Vector3d q(0.4 * g(rng), 0.4 * g(rng), -1.0);
  x.get<"q">() = UnitVector3::fromDirection(q);
  const Eigen::Vector3d w(g(rng), g(rng), g(rng)), qn = x.get<"q">().vector();
  x.get<"w">() = w - w.dot(qn) * qn;  // no spin about the cable (the plant keeps none)
  return x;
}

TEST(SlungLoadModel, ObeysNewtonForBothMasses) {
  models::SlungLoadParams p;
  p.quadMass = 1.3;
  p.loadMass = 0.45;
  p.cableLength = 0.8;
  const SlungLoad m(p);
  std::mt19937_64 rng(3);
  for (int k = 0; k < 50; ++k) {
    const SlungLoad::Point x = randomState(m, rng);
    const SlungLoad::Input u(12.0 + k * 0.1, 0.3, -0.2, 0.5);
    const SlungLoad::Flow f = m.flow(x, u);
    const Eigen::Vector3d q = x.get<"q">().vector(), w = x.get<"w">();
    const Eigen::Vector3d aL = f.segment<3>(3), wdot = f.segment<3>(12);
    // The quadrotor at p − L q: its acceleration is a_L − L q̈, q̈ = ω̇ × q + ω × (ω × q).
    const Eigen::Vector3d qdd = wdot.cross(q) + w.cross(w.cross(q));
    const Eigen::Vector3d aQ = aL - p.cableLength * qdd;
    const double T = m.tension(x, u);
    const Eigen::Vector3d g = m.gravityVector();
    const Eigen::Vector3d F = p.quadMass * u[0] * x.get<"R">().matrix().col(2);
    // Load: m_L a_L = −T q + m_L g. Quadrotor: m_Q a_Q = F + T q + m_Q g.
    EXPECT_LT((p.loadMass * aL - (-T * q + p.loadMass * g)).norm(), 1e-9) << k;
    EXPECT_LT((p.quadMass * aQ - (F + T * q + p.quadMass * g)).norm(), 1e-9) << k;
  }
}

TEST(SlungLoadModel, HoverIsAnEquilibrium) {
  const SlungLoad m;
  const SlungLoad::Point x =
      m.makeState(Eigen::Vector3d(1, 2, 3), Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity(),
                  -Eigen::Vector3d::UnitZ(), Eigen::Vector3d::Zero());
  EXPECT_LT(m.flow(x, m.hoverInput()).norm(), 1e-12);
  EXPECT_NEAR(m.tension(x, m.hoverInput()), m.params().loadMass * 9.81, 1e-12);
}

TEST(SlungLoadModel, RejectsBadParameters) {
  models::SlungLoadParams p;
  p.cableLength = 0.0;
  EXPECT_THROW(SlungLoad{p}, ConfigError);
  p = {};
  p.loadMass = 20.0;  // cannot hover with thrustMax = 39 m/s² per kg of quadrotor
  EXPECT_THROW(SlungLoad{p}, ConfigError);
}

TEST(SlungLoadPlant, IdealPlantIntegratesTheModel) {
  const SlungLoad m;
  SlungLoadConfig cfg;
  cfg.substeps = 20;
  std::mt19937_64 rng(5);
  for (int k = 0; k < 10; ++k) {
    const SlungLoad::Point x0 = randomState(m, rng);
    const SlungLoad::Input u(14.0, 0.4, -0.3, 0.2);
    sim::SlungLoadPlant plant(m, cfg);
    plant.reset(x0, u);
    plant.advance(0.01);
    // The model's own flow, many small steps x ⊕ h f (first order, error O(h)).
    SlungLoad::Point x = x0;
    for (int i = 0; i < 4000; ++i) x = m.manifold().oplus(x, 2.5e-6 * m.flow(x, u));
    EXPECT_LT(m.manifold().boxminus(plant.trueState(), x).norm(), 1e-6) << k;
  }
}

class SlungLoadReferenceTest : public ::testing::TestWithParam<const char*> {};

TEST_P(SlungLoadReferenceTest, FollowsTheModelsFlow) {
  SlungLoadConfig cfg;
  cfg.trajectory = GetParam();
  const SlungLoad m(cfg.modelParams());
  const auto path = std::make_shared<const sim::LoadPath>(cfg);
  const sim::SlungLoadReference ref(m, path);
  SlungLoad::Point x = m.manifold().identity(), y = x;
  SlungLoad::Input u, v;
  double worst = 0.0, minTension = 1e300;
  for (double t = 0.05; t < path->duration(); t += 0.37) {
    ref.sample(t, x, u);
    // x^d(t + h) = x^d(t) ⊕ h f(x^d, u^d) + O(h²): checked at two steps, the defect scaling h².
    const double h = 2e-3;
    ref.sample(t + h, y, v);
    const double e1 = m.manifold().boxminus(y, m.manifold().oplus(x, h * m.flow(x, u))).norm();
    ref.sample(t + 0.5 * h, y, v);
    const double e2 =
        m.manifold().boxminus(y, m.manifold().oplus(x, 0.5 * h * m.flow(x, u))).norm();
    EXPECT_LT(e1, 2e-3) << "t " << t;  // 500 h²: O(h²), not O(h)
    if (e1 > 1e-7) {
      EXPECT_GT(e1 / e2, 3.0) << "t " << t;
    }
    worst = std::max(worst, e1);
    minTension = std::min(minTension, m.tension(x, u));
  }
  EXPECT_GT(worst, 0.0);
  EXPECT_GT(minTension, 0.5 * cfg.loadMass * 9.81);  // taut all along
}

INSTANTIATE_TEST_SUITE_P(Trajectories, SlungLoadReferenceTest,
                         ::testing::Values("figure-eight", "transfer"));

class SlungLoadAcceptance : public ::testing::TestWithParam<const char*> {};

TEST_P(SlungLoadAcceptance, LoadAwareBeatsLoadUnawareByAClearMargin) {
  SlungLoadConfig cfg;
  cfg.trajectory = GetParam();
  const sim::SlungLoadRun aware = sim::runSlungLoadSimulation(cfg, "ommpc");
  const sim::SlungLoadRun plain = sim::runSlungLoadSimulation(cfg, "ommpc-unaware");
  for (const auto* r : {&aware, &plain}) {
    EXPECT_FALSE(r->loop.diverged) << r->loop.divergeReason;
    EXPECT_EQ(r->loop.solverFailures, 0) << r->loop.controller;
  }
  // The load-aware flight keeps the cable taut (the rigid-cable plant stays valid all along).
  EXPECT_GT(aware.minTension, 0.5 * cfg.loadMass * 9.81);
  const double ea = aware.loop.stats("load_err").mean, ep = plain.loop.stats("load_err").mean;
  EXPECT_LT(ea, 0.5 * ep) << "load error: aware " << ea << " m, unaware " << ep << " m";
  EXPECT_LT(ea, 0.03);
  EXPECT_LT(aware.residualSwingDeg, 0.5 * plain.residualSwingDeg)
      << "residual swing: aware " << aware.residualSwingDeg << " deg, unaware "
      << plain.residualSwingDeg << " deg";
  EXPECT_LT(aware.residualSwingDeg, 1.0);
}

INSTANTIATE_TEST_SUITE_P(Trajectories, SlungLoadAcceptance,
                         ::testing::Values("figure-eight", "transfer"));

TEST(SlungLoadSim, RealisticPlantStillFavoursTheLoadModel) {
  SlungLoadConfig cfg;
  cfg.trajectory = "transfer";
  cfg.plant = "realistic";
  const sim::SlungLoadRun aware = sim::runSlungLoadSimulation(cfg, "ommpc");
  const sim::SlungLoadRun plain = sim::runSlungLoadSimulation(cfg, "ommpc-unaware");
  EXPECT_FALSE(aware.loop.diverged) << aware.loop.divergeReason;
  EXPECT_EQ(aware.loop.solverFailures, 0);
  EXPECT_LT(aware.loop.stats("load_err").mean, plain.loop.stats("load_err").mean);
  EXPECT_LT(aware.residualSwingDeg, plain.residualSwingDeg);
}

TEST(SlungLoadConfig, ARunLongerThanTheLimitIsRejectedBeforeAnythingIsBuilt) {
  SlungLoadConfig cfg;
  cfg.speed = 1e-6;  // two loops of the figure eight at 1 um/s: years
  try {
    cfg.validate();
    FAIL() << "accepted a run of " << cfg.duration() << " s";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("more than 600 s"), std::string::npos) << e.what();
  }
  EXPECT_THROW(sim::runSlungLoadSimulation(cfg, "ommpc"), ConfigError);
}

TEST(SlungLoadConfig, RampsLongerThanTheLoopsAreRejected) {
  SlungLoadConfig cfg;
  cfg.speed = 50.0;  // two loops in 0.71 s
  cfg.rampTime = 5.0;
  EXPECT_THROW(cfg.validate(), ConfigError);
  cfg.rampTime = 0.5;
  EXPECT_NO_THROW(cfg.validate());
}

TEST(SlungLoadSim, UnknownControllerIsAConfigError) {
  EXPECT_THROW(sim::runSlungLoadSimulation(SlungLoadConfig{}, "pid"), ConfigError);
}

}  // namespace

namespace {
TEST(SlungLoadConfig, TheDefaultFileHoldsTheCompiledDefaults) {
  const auto path = std::filesystem::path(__FILE__).parent_path().parent_path().parent_path() /
                    "config" / "slung_load.yaml";
  std::ostringstream a, b;
  SlungLoadConfig::load(path.string()).write(a);
  SlungLoadConfig().write(b);
  EXPECT_EQ(a.str(), b.str());
}
}  // namespace
