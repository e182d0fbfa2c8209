// The 3-D pendulum through the generic closed loop (sim/pendulum.hpp, sim/closed_loop.hpp):
// the acceptance bounds of the generic-robot issue (≤ 1° within 1.5 s from 90° off, ≤ 1e-3°
// mean after, through both poles, no solver failure), the start 179° off, gravity, the
// realistic plant, the reference's own consistency, and the configuration schema.
#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>

#include "ommpc/config/reader.hpp"
#include "ommpc/models/instances.hpp"
#include "ommpc/sim/pendulum.hpp"

namespace {

using namespace ommpc;
using sim::PendulumConfig;

TEST(Pendulum, From90DegreesWithin1DegreeIn1p5SecondsThroughBothPoles) {
  for (double gamma : {0.0, 9.81}) {
    PendulumConfig cfg;
    cfg.startAngleDeg = 90.0;
    cfg.gravityOverLength = gamma;
    const sim::PendulumRun r = sim::runPendulumSimulation(cfg);
    EXPECT_FALSE(r.loop.diverged) << r.loop.divergeReason;
    EXPECT_EQ(r.loop.solverFailures, 0) << "gamma " << gamma;
    ASSERT_GE(r.timeTo1Deg, 0.0) << "gamma " << gamma;
    EXPECT_LE(r.timeTo1Deg, 1.5) << "gamma " << gamma;
    EXPECT_LE(r.errAfterSettleMeanDeg, 1e-3) << "gamma " << gamma;
    EXPECT_GE(r.polePasses, 3);  // the north pole at the start, then the south and north again
    // The reference did cross the equator (the tangent-basis switch) and reach the south pole.
    const auto z = r.loop.series("ref_q2");
    EXPECT_LT(*std::min_element(z.begin(), z.end()), -0.9999);
  }
}

TEST(Pendulum, From179DegreesAndWithGravity) {
  for (double gamma : {0.0, 9.81}) {
    PendulumConfig cfg;
    cfg.startAngleDeg = 179.0;
    cfg.gravityOverLength = gamma;
    const sim::PendulumRun r = sim::runPendulumSimulation(cfg);
    EXPECT_FALSE(r.loop.diverged) << r.loop.divergeReason;
    EXPECT_EQ(r.loop.solverFailures, 0) << "gamma " << gamma;
    ASSERT_GE(r.timeTo1Deg, 0.0) << "gamma " << gamma;
    EXPECT_LE(r.timeTo1Deg, 1.5) << "gamma " << gamma;
    EXPECT_LE(r.errAfterSettleMeanDeg, 1e-3) << "gamma " << gamma;
  }
}

TEST(Pendulum, MidpointModelTracksCloserThanEuler) {
  PendulumConfig cfg;
  cfg.startAngleDeg = 10.0;
  const sim::PendulumRun mid = sim::runPendulumSimulation(cfg);
  cfg.discretization = "euler";
  const sim::PendulumRun eul = sim::runPendulumSimulation(cfg);
  ASSERT_GE(mid.timeTo1Deg, 0.0);
  ASSERT_GE(eul.timeTo1Deg, 0.0);
  EXPECT_LT(mid.errAfterSettleMeanDeg, 0.5 * eul.errAfterSettleMeanDeg)
      << "midpoint " << mid.errAfterSettleMeanDeg << " deg, euler " << eul.errAfterSettleMeanDeg
      << " deg";
}

TEST(Pendulum, RealisticPlantStaysClose) {
  PendulumConfig cfg;
  cfg.plant = "realistic";
  const sim::PendulumRun r = sim::runPendulumSimulation(cfg);
  EXPECT_FALSE(r.loop.diverged) << r.loop.divergeReason;
  EXPECT_EQ(r.loop.solverFailures, 0);
  ASSERT_GE(r.timeTo1Deg, 0.0);
  EXPECT_LE(r.timeTo1Deg, 2.0);
  EXPECT_LE(r.errAfterSettleMeanDeg, 0.5);
}

TEST(Pendulum, ReferenceIsConsistent) {
  // q̇^d = ω^d × q^d and ω̇^d = u^d − γ q^d × e₃, by central differences in time.
  PendulumConfig cfg;
  cfg.gravityOverLength = 3.0;
  const models::Pendulum model(cfg.gravityOverLength);
  const sim::PendulumReference ref(model, cfg);
  for (double t = 0.05; t < 9.9; t += 0.37) {
    models::Pendulum::Point x, xp, xm;
    models::Pendulum::Input u, up, um;
    const double h = 1e-5;
    ref.sample(t, x, u);
    ref.sample(t + h, xp, up);
    ref.sample(t - h, xm, um);
    const Eigen::Vector3d q = x.get<"q">().vector();
    const Eigen::Vector3d qdot = (xp.get<"q">().vector() - xm.get<"q">().vector()) / (2 * h);
    const Eigen::Vector3d wdot = (xp.get<"w">() - xm.get<"w">()) / (2 * h);
    EXPECT_LT((qdot - x.get<"w">().cross(q)).norm(), 1e-7) << "t = " << t;
    EXPECT_LT((wdot - (u - 3.0 * q.cross(Eigen::Vector3d::UnitZ()))).norm(), 1e-6) << "t = " << t;
  }
}

TEST(PendulumConfig, SchemaReadsValidatesAndWritesBack) {
  PendulumConfig a;
  a.horizon = 17;
  a.plant = "realistic";
  a.accelMax = 12.5;
  a.seed = 123456789012345ULL;
  std::ostringstream os;
  a.write(os);
  PendulumConfig b;
  b.read(config::Reader::loadString(os.str(), "written.yaml"));
  EXPECT_EQ(b.horizon, 17);
  EXPECT_EQ(b.plant, "realistic");
  EXPECT_EQ(b.accelMax, 12.5);
  EXPECT_EQ(b.seed, 123456789012345ULL);
  std::ostringstream os2;
  b.write(os2);
  EXPECT_EQ(os.str(), os2.str());
}

TEST(PendulumConfig, ErrorsNameTheFileLineAndKey) {
  const auto message = [](const std::string& text) {
    try {
      PendulumConfig c;
      c.read(config::Reader::loadString(text, "p.yaml"));
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("mpc:\n  horizon: 0\n").find("p.yaml:2: mpc.horizon"), std::string::npos)
      << message("mpc:\n  horizon: 0\n");
  EXPECT_NE(message("mpc:\n  horizn: 5\n").find("did you mean 'horizon'"), std::string::npos)
      << message("mpc:\n  horizn: 5\n");
  EXPECT_NE(message("sim:\n  plant: fast\n").find("sim.plant"), std::string::npos);
  EXPECT_NE(message("mpc:\n  dt: .nan\n").find("mpc.dt"), std::string::npos);
  // The same ranges for a struct built in code.
  PendulumConfig c;
  c.dt = -1.0;
  try {
    c.validate();
    FAIL() << "dt = -1 accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("mpc.dt = -1.0 is out of range"), std::string::npos)
        << e.what();
  }
  c = PendulumConfig{};
  c.discretization = "rk4";
  EXPECT_THROW(c.validate(), ConfigError);
  c = PendulumConfig{};
  c.wobble = 2.0;  // a ν = 3 > Ω = 2: the sweep would reverse
  EXPECT_THROW(c.validate(), ConfigError);
}

TEST(ClosedLoop, OptionsAreChecked) {
  PendulumConfig cfg;
  const models::Pendulum model;
  const sim::PendulumReference ref(model, cfg);
  sim::PendulumPlant plant(model, cfg);
  plant.reset(model.manifold().identity(), models::Pendulum::Input::Zero());
  OnManifoldMpc<models::Pendulum>::Settings s;
  sim::MpcController<models::Pendulum> ctrl(model, s);
  sim::LoopOptions lo;
  lo.period = 0.0;
  EXPECT_THROW(sim::runClosedLoop(model, plant, ctrl, ref, sim::PendulumMetrics{}, lo),
               ConfigError);
  lo.period = 1e-9;
  lo.duration = 10.0;  // 1e10 steps
  EXPECT_THROW(sim::runClosedLoop(model, plant, ctrl, ref, sim::PendulumMetrics{}, lo),
               ConfigError);
}

}  // namespace

namespace {
TEST(PendulumConfig, TheDefaultFileHoldsTheCompiledDefaults) {
  const auto path = std::filesystem::path(__FILE__).parent_path().parent_path().parent_path() /
                    "config" / "pendulum.yaml";
  std::ostringstream a, b;
  PendulumConfig::load(path.string()).write(a);
  PendulumConfig().write(b);
  EXPECT_EQ(a.str(), b.str());
  EXPECT_NE(sim::pendulumSchema().describe(PendulumConfig()).find("mpc.accel_max"),
            std::string::npos);
}
}  // namespace
