// Acceptance of the quadrotor end to end (issue 4, §5): the on-manifold MPC flies the three
// aerobatic library trajectories on the ideal plant (the MPC's own model) and on the realistic
// default plant, and the summary meets the paper's real-flight figures.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "ommpc/config/reader.hpp"
#include "ommpc/errors.hpp"

#include "ommpc/reference/library.hpp"
#include "ommpc/reference/registry.hpp"
#include "ommpc/sim/quadrotor_scenario.hpp"
#include "ommpc/sim/study.hpp"

namespace {

using ommpc::sim::PlantMode;
using ommpc::sim::QuadrotorSimConfig;
using ommpc::sim::QuadrotorSummary;

QuadrotorSummary fly(const std::string& name, PlantMode mode,
                     std::vector<ommpc::sim::QuadrotorLogRow>* log = nullptr) {
  QuadrotorSimConfig cfg;
  cfg.plant = mode;
  cfg.seed = 1;
  return ommpc::sim::runQuadrotorSimulation(cfg, ommpc::reference::makeTrajectory(name), log);
}

struct Expect {
  const char* name;
  bool roll360, pitch360;
};

class Aerobatics : public ::testing::TestWithParam<Expect> {};

TEST_P(Aerobatics, IdealPlantTracksWithinOneCentimetre) {
  const QuadrotorSummary s = fly(GetParam().name, PlantMode::Ideal);
  EXPECT_FALSE(s.diverged) << s.divergeReason;
  EXPECT_EQ(s.solverFailures, 0);
  EXPECT_LE(s.posErrMean, 0.01) << GetParam().name;
  EXPECT_GT(s.simTime, 5.0);
}

TEST_P(Aerobatics, RealisticPlantMeetsThePapersFlightFigures) {
  const QuadrotorSummary s = fly(GetParam().name, PlantMode::Realistic);
  EXPECT_FALSE(s.diverged) << s.divergeReason;
  EXPECT_EQ(s.solverFailures, 0);
  EXPECT_LE(s.posErrMean, 0.08) << GetParam().name;
  EXPECT_LE(s.attErrMeanDeg, 8.0) << GetParam().name;
  if (GetParam().roll360) {
    EXPECT_GE(s.rollTurnDeg, 360.0);
  }
  if (GetParam().pitch360) {
    EXPECT_GE(s.pitchTurnDeg, 360.0);
  }
  EXPECT_TRUE(std::isfinite(s.stepUsMedian) && s.stepUsMedian > 0.0);
}

INSTANTIATE_TEST_SUITE_P(Library, Aerobatics,
                         ::testing::Values(Expect{"helix-flips", true, true},
                                           Expect{"vertical-circle-flips", false, true},
                                           Expect{"accelerating-circle", false, false}),
                         [](const auto& info) {
                           std::string n = info.param.name;
                           for (char& c : n)
                             if (c == '-') c = '_';
                           return n;
                         });

TEST(QuadrotorSim, LogIsCompleteAndFinite) {
  std::vector<ommpc::sim::QuadrotorLogRow> log;
  const QuadrotorSummary s = fly("vertical-circle-flips", PlantMode::Realistic, &log);
  ASSERT_FALSE(log.empty());
  EXPECT_NEAR(static_cast<double>(log.size()), s.simTime / 0.01, 1.0);
  std::ostringstream os;
  ommpc::sim::writeCsvLog(os, log);
  const std::string csv = os.str();
  const std::string header = csv.substr(0, csv.find('\n'));
  for (const char* col : {"t,", "p.x", "p_ref.x", "R.qw", "u.a_T", "solve_us", "status"})
    EXPECT_NE(header.find(col), std::string::npos) << col;
  std::size_t lines = 0;
  for (char c : csv) lines += c == '\n';
  EXPECT_EQ(lines, log.size() + 1);
  EXPECT_EQ(csv.find("nan"), std::string::npos);
  // the summary's mean is the log's mean
  double m = 0;
  for (const auto& r : log) m += r.posErr;
  EXPECT_NEAR(m / static_cast<double>(log.size()), s.posErrMean, 1e-12);
}

TEST(QuadrotorSim, DeterministicForASeed) {
  const QuadrotorSummary a = fly("helix-flips", PlantMode::Realistic);
  const QuadrotorSummary b = fly("helix-flips", PlantMode::Realistic);
  EXPECT_EQ(a.posErrMean, b.posErrMean);
  EXPECT_EQ(a.attErrMaxDeg, b.attErrMaxDeg);
}

TEST(QuadrotorSim, SummaryJsonHasTheDocumentedKeys) {
  const QuadrotorSummary s = fly("hover", PlantMode::Ideal);
  const auto j = nlohmann::json::parse(ommpc::sim::quadrotorSummaryJson(s));
  for (const char* k :
       {"pos_err_mean_m", "pos_err_rms_m", "pos_err_max_m", "att_err_mean_deg", "att_err_max_deg",
        "roll_turn_deg", "pitch_turn_deg", "max_thrust_g", "max_rate_dps", "step_us_median",
        "step_us_p99", "step_us_max", "solver_failures", "sim_time_s", "wall_time_s"})
    EXPECT_TRUE(j.contains(k) && j[k].is_number()) << k;
  EXPECT_EQ(j["trajectory"], "hover");
  EXPECT_DOUBLE_EQ(j["pos_err_max_m"].get<double>(), s.posErrMax);
  EXPECT_LE(s.posErrMax, 1e-6);  // hovering at the reference on the ideal plant
}

TEST(QuadrotorSim, SummaryJsonEscapesNamesAndNullsNonFiniteNumbers) {
  QuadrotorSummary s;
  s.trajectory = "we\"ird\\x\n\x01.csv";
  s.controller = "c\"";
  s.posErrMean = std::numeric_limits<double>::quiet_NaN();
  s.posErrMax = std::numeric_limits<double>::infinity();
  const auto j = nlohmann::json::parse(ommpc::sim::quadrotorSummaryJson(s));  // throws if invalid
  EXPECT_EQ(j["trajectory"], s.trajectory);
  EXPECT_EQ(j["controller"], s.controller);
  EXPECT_TRUE(j["pos_err_mean_m"].is_null());
  EXPECT_TRUE(j["pos_err_max_m"].is_null());
}

TEST(QuadrotorSimConfig, TheDefaultFileHoldsTheCompiledDefaults) {
  const auto path = std::filesystem::path(__FILE__).parent_path().parent_path().parent_path() /
                    "config" / "quadrotor.yaml";
  const QuadrotorSimConfig fromFile = QuadrotorSimConfig::load(path.string());
  std::ostringstream a, b;
  fromFile.write(a);
  QuadrotorSimConfig().write(b);
  EXPECT_EQ(a.str(), b.str());
}

TEST(QuadrotorSimConfig, ThePaperPresetIsTheAblationsPaperColumn) {
  const auto dir =
      std::filesystem::path(__FILE__).parent_path().parent_path().parent_path() / "config";
  const QuadrotorSimConfig paper = QuadrotorSimConfig::load((dir / "paper.yaml").string());
  EXPECT_EQ(paper.mpc.linearizeAbout(), ommpc::LinearizeAbout::Reference);
  const auto variants = ommpc::sim::ablationVariants(QuadrotorSimConfig().mpc);
  ASSERT_FALSE(variants.empty());
  EXPECT_EQ(variants.front().name, "paper");
  ommpc::config::Writer a, b;
  paper.mpc.write(a);
  variants.front().mpc.write(b);
  EXPECT_EQ(a.str(), b.str());
  // and the ablation's last column is the default configuration
  ommpc::config::Writer c, d;
  variants.back().mpc.write(c);
  QuadrotorSimConfig().mpc.write(d);
  EXPECT_EQ(c.str(), d.str());
  // from a configuration that iterates (mpc.iterations: 3), the reference-linearized columns
  // are still valid configurations (one QP per step), the last keeps the iterations
  QuadrotorSimConfig sqp;
  sqp.mpc.iterations = 3;
  const auto iterated = ommpc::sim::ablationVariants(sqp.mpc);
  for (std::size_t i = 0; i + 1 < iterated.size(); ++i) {
    EXPECT_NO_THROW(iterated[i].mpc.validate()) << iterated[i].name;
    EXPECT_EQ(iterated[i].mpc.iterations, 1) << iterated[i].name;
  }
  EXPECT_EQ(iterated.back().mpc.iterations, 3);
}

TEST(QuadrotorSimConfig, ResolvedConfigurationReadsBack) {
  QuadrotorSimConfig c;
  c.seed = 42;
  c.plant = PlantMode::Ideal;
  c.mpc.horizon = 12;
  c.mpc.weights = "custom";
  c.mpc.q[0] = 1234.5;
  c.plantParams.mass = 0.9;
  std::ostringstream a;
  c.write(a);
  const auto tmp = std::filesystem::temp_directory_path() / "ommpc_resolved_config_test.yaml";
  {
    std::ofstream os(tmp);
    os << a.str();
  }
  const QuadrotorSimConfig r = QuadrotorSimConfig::load(tmp.string());
  std::filesystem::remove(tmp);
  std::ostringstream b;
  r.write(b);
  EXPECT_EQ(a.str(), b.str());
  EXPECT_EQ(r.seed, 42u);
  EXPECT_EQ(r.mpc.horizon, 12);
  EXPECT_EQ(r.mpc.q[0], 1234.5);
}

TEST(QuadrotorSimConfig, BadValuesNameTheKey) {
  const auto tmp = std::filesystem::temp_directory_path() / "ommpc_bad_config_test.yaml";
  const auto expectError = [&](const std::string& text, const std::string& needle) {
    {
      std::ofstream os(tmp);
      os << text;
    }
    try {
      QuadrotorSimConfig::load(tmp.string());
      ADD_FAILURE() << "no error for " << text;
    } catch (const ommpc::ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expectError("mpc:\n  horizon: 0\n", "mpc.horizon");
  expectError("mpc:\n  q: [1, 2, 3]\n", "mpc.q");
  expectError("sim:\n  plant: perfect\n", "sim.plant");
  expectError("simulation:\n  seed: 1\n", "simulation");
  expectError("mpc:\n  thrust_min: 30\n  thrust_max: 20\n", "thrust_min");
  expectError("mpc:\n  drag: [0.4, 0.3, 0.1]\n", "mpc.drag");
  expectError("mpc:\n  drag: [-0.4, -0.4, 0.1]\n", "drag");
  std::filesystem::remove(tmp);
}

TEST(QuadrotorSimConfig, DragSetsTheSharedReferenceModel) {
  const auto tmp = std::filesystem::temp_directory_path() / "ommpc_drag_config_test.yaml";
  const auto load = [&](const std::string& text) {
    {
      std::ofstream os(tmp);
      os << text;
    }
    QuadrotorSimConfig c = QuadrotorSimConfig::load(tmp.string());
    std::filesystem::remove(tmp);
    return c;
  };
  const QuadrotorSimConfig cfg = load("mpc:\n  drag: [0.3, 0.3, 0.1]\n");
  EXPECT_FALSE(cfg.mpc.dragAuto);
  EXPECT_EQ(cfg.mpc.drag, Eigen::Vector3d(0.3, 0.3, 0.1));
  EXPECT_EQ(ommpc::sim::vehicleModel(cfg).drag(), Eigen::Vector3d(0.3, 0.3, 0.1));
  // an explicit drag holds on the ideal plant too
  QuadrotorSimConfig ideal = cfg;
  ideal.plant = PlantMode::Ideal;
  EXPECT_EQ(ommpc::sim::vehicleModel(ideal).drag(), Eigen::Vector3d(0.3, 0.3, 0.1));
  EXPECT_FALSE(ommpc::sim::vehicleModel(load("mpc:\n  drag: [0, 0, 0]\n")).hasDrag());
  // auto (the default): the realistic plant's drag, none on the ideal plant
  const QuadrotorSimConfig dflt;
  EXPECT_TRUE(dflt.mpc.dragAuto);
  EXPECT_EQ(ommpc::sim::vehicleModel(dflt).drag(), dflt.plantParams.drag.linear);
  EXPECT_EQ(ommpc::sim::vehicleModel(dflt).drag(), Eigen::Vector3d(0.4, 0.4, 0.1));
  QuadrotorSimConfig idealAuto;
  idealAuto.plant = PlantMode::Ideal;
  EXPECT_FALSE(ommpc::sim::vehicleModel(idealAuto).hasDrag());
  // a plant with d_x != d_y: auto averages them (the drag-aware reference needs d_x == d_y)
  const QuadrotorSimConfig uneven =
      load("mpc:\n  drag: auto\nplant:\n  drag:\n    linear: [0.5, 0.3, 0.2]\n");
  EXPECT_TRUE(uneven.mpc.dragAuto);
  EXPECT_TRUE(ommpc::sim::vehicleModel(uneven).drag().isApprox(Eigen::Vector3d(0.4, 0.4, 0.2)));
  // the resolved configuration writes auto back
  std::ostringstream os;
  uneven.write(os);
  EXPECT_NE(os.str().find("drag: auto"), std::string::npos) << os.str();
  try {
    load("mpc:\n  drag: 0.4\n");
    ADD_FAILURE() << "drag: 0.4 accepted";
  } catch (const ommpc::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("mpc.drag"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("auto"), std::string::npos) << e.what();
  }
}

}  // namespace

TEST(QuadrotorSim, ARunWithoutAControlStepIsAnError) {
  QuadrotorSimConfig cfg;
  cfg.settle = 0.0;
  const auto still = ommpc::reference::makeFormulaTrajectory(
      "instant", 0.0, [](const auto& t, auto& x, auto& y, auto& z, auto& psi) {
        x = y = psi = 0.0 * t;
        z = 0.0 * t + 1.0;
      });
  try {
    ommpc::sim::runQuadrotorSimulation(cfg, still);
    FAIL() << "a zero-length run passed";
  } catch (const ommpc::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("no control step"), std::string::npos) << e.what();
  }
}

TEST(QuadrotorSim, ARunBeyondTheStepLimitIsRefusedBeforeItStarts) {
  QuadrotorSimConfig cfg;
  const auto endless = ommpc::reference::makeFormulaTrajectory(
      "endless", 1e9, [](const auto& t, auto& x, auto& y, auto& z, auto& psi) {
        x = y = psi = 0.0 * t;
        z = 0.0 * t + 1.0;
      });
  try {
    ommpc::sim::runQuadrotorSimulation(cfg, endless);
    FAIL() << "a 1e9 s run was accepted";
  } catch (const ommpc::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("kMaxRunSteps"), std::string::npos) << e.what();
  }
}
