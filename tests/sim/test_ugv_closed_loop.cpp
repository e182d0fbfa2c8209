// Acceptance of the ground vehicle end to end (issue 5, §5): the on-manifold MPC on S × SO(2)
// (50 Hz, N = 45, the paper's weights) drives the road loop on the road-like surface at 2.4 m/s.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <sstream>
#include <string>

#include "ommpc/errors.hpp"
#include "ommpc/sim/ugv_scenario.hpp"

namespace {

using ommpc::sim::PlantMode;
using ommpc::sim::UgvSimConfig;
using ommpc::sim::UgvSummary;

UgvSummary drive(const std::string& surface, const std::string& path, PlantMode mode,
                 std::vector<ommpc::sim::UgvLogRow>* log = nullptr) {
  UgvSimConfig cfg;
  cfg.plant = mode;
  return ommpc::sim::runUgvSimulation(cfg, ommpc::sim::makeSurface(surface),
                                      ommpc::sim::makeUgvPath(path), log);
}

TEST(UgvAcceptance, IdealPlantWithinTwoCentimetres) {
  for (const char* s : {"road", "hills"}) {
    const UgvSummary r = drive(s, "road-loop", PlantMode::Ideal);
    EXPECT_FALSE(r.diverged) << r.divergeReason;
    EXPECT_EQ(r.solverFailures, 0);
    EXPECT_LE(r.posErrMean, 0.02) << s;
  }
}

TEST(UgvAcceptance, RealisticPlantOnTheRoadMeetsThePapersFigures) {
  const UgvSummary r = drive("road", "road-loop", PlantMode::Realistic);
  EXPECT_FALSE(r.diverged) << r.divergeReason;
  EXPECT_EQ(r.solverFailures, 0);
  EXPECT_LE(r.posErrMean, 0.2);
  EXPECT_LE(r.yawErrMeanDeg, 0.7);
  EXPECT_LE(r.speedErrMean, 0.03);
  EXPECT_GT(r.simTime, 30.0);
}

TEST(UgvAcceptance, SharpTurnsAndFigureEight) {
  EXPECT_LE(drive("hills", "s-curve", PlantMode::Ideal).posErrMean, 0.02);
  EXPECT_LE(drive("hills", "figure-eight", PlantMode::Realistic).posErrMean, 0.2);
}

TEST(UgvSim, LogAndJson) {
  std::vector<ommpc::sim::UgvLogRow> log;
  const UgvSummary s = drive("plane", "figure-eight", PlantMode::Ideal, &log);
  ASSERT_FALSE(log.empty());
  std::ostringstream os;
  ommpc::sim::writeUgvCsvLog(os, log);
  EXPECT_EQ(os.str().find("nan"), std::string::npos);
  const auto j = nlohmann::json::parse(ommpc::sim::ugvSummaryJson(s));
  for (const char* k : {"pos_err_mean_m", "pos_err_max_m", "yaw_err_mean_deg", "yaw_err_max_deg",
                        "speed_err_mean_mps", "step_us_median", "step_us_p99", "step_us_max",
                        "solver_failures", "wall_time_s"})
    EXPECT_TRUE(j.contains(k) && j[k].is_number()) << k;
  EXPECT_EQ(j["path"], s.path);
}

TEST(UgvSim, PathOutsideTheSurfaceIsAClearError) {
  // the saddle's domain is 20 m × 20 m; the road loop does not fit in it
  EXPECT_THROW(drive("saddle", "road-loop", PlantMode::Ideal), ommpc::DomainError);
}

TEST(UgvSim, UnknownNamesListTheKnownOnes) {
  try {
    ommpc::sim::makeSurface("moon");
    ADD_FAILURE();
  } catch (const ommpc::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("road"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ommpc::sim::makeUgvPath("spiral"), ommpc::ConfigError);
}

TEST(UgvSimConfig, TheDefaultFileHoldsTheCompiledDefaults) {
  const auto path = std::filesystem::path(__FILE__).parent_path().parent_path().parent_path() /
                    "config" / "ugv.yaml";
  std::ostringstream a, b;
  UgvSimConfig::load(path.string()).write(a);
  UgvSimConfig().write(b);
  EXPECT_EQ(a.str(), b.str());
}

}  // namespace
