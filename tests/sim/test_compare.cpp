// The comparison study's qualitative outcomes (issue 6), asserted with margins on the realistic
// plant: OMMPC tracks every trajectory; the Euler-angle MPC fails on the flips and matches OMMPC
// away from singularities; on the Fig. 6-like polynomial OMMPC beats the attitude-command MPC.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <map>
#include <string>

#include "ommpc/reference/flatness.hpp"
#include "ommpc/reference/registry.hpp"
#include "ommpc/sim/compare.hpp"

namespace {

using ommpc::sim::ComparisonRow;

ComparisonRow fly(const std::string& controller, const std::string& trajectory) {
  ommpc::sim::QuadrotorSimConfig cfg;  // realistic plant, seed 1
  const ommpc::models::Quadrotor model = ommpc::sim::vehicleModel(cfg);
  const ommpc::reference::QuadrotorReference ref(ommpc::reference::makeTrajectory(trajectory),
                                                 model);
  auto ctrl = ommpc::sim::makeComparisonController(controller, cfg, model, trajectory);
  ComparisonRow row;
  row.summary = ommpc::sim::runQuadrotorClosedLoop(cfg, ref, *ctrl);
  return row;
}

TEST(Comparison, OmmpcTracksEveryLibraryTrajectory) {
  for (const std::string t : {"helix-flips", "vertical-circle-flips", "accelerating-circle",
                              "min-snap", "polynomial", "hover"}) {
    const ComparisonRow r = fly("ommpc", t);
    EXPECT_FALSE(r.failed()) << t << ": " << r.summary.divergeReason << r.summary.firstFailure;
    EXPECT_LE(r.summary.posErrMean, 0.12) << t;
  }
}

// The vertical loop pitches through ±90°, where ZYX Euler angles are singular. (The helix's
// flips are rolls for ZYX angles, the innermost axis: its pitch stays below ~86°, so the
// Euler-angle MPC does not meet its singularity there — the report says so.)
TEST(Comparison, EulerMpcFailsOnTheVerticalLoop) {
  const ComparisonRow r = fly("euler-mpc", "vertical-circle-flips");
  EXPECT_TRUE(r.failed());
  EXPECT_NE(r.summary.firstFailure.find("singular"), std::string::npos) << r.summary.firstFailure;
  const ComparisonRow o = fly("ommpc", "vertical-circle-flips");
  EXPECT_FALSE(o.failed());
}

TEST(Comparison, EulerMpcMatchesOmmpcAwayFromSingularities) {
  const ComparisonRow e = fly("euler-mpc", "polynomial");
  const ComparisonRow o = fly("ommpc", "polynomial");
  ASSERT_FALSE(e.failed()) << e.summary.firstFailure << e.summary.divergeReason;
  EXPECT_NEAR(e.summary.posErrMean, o.summary.posErrMean,
              std::max(0.005, 0.25 * o.summary.posErrMean));
}

TEST(Comparison, OmmpcBeatsTheAttitudeCommandMpcOnThePolynomial) {
  const ComparisonRow a = fly("attitude-mpc", "polynomial");
  const ComparisonRow o = fly("ommpc", "polynomial");
  ASSERT_FALSE(o.failed());
  EXPECT_LT(o.summary.posErrMean, 0.85 * a.summary.posErrMean)
      << "ommpc " << o.summary.posErrMean << " m, attitude-mpc " << a.summary.posErrMean << " m";
}

TEST(Comparison, JsonRowHasTheDocumentedKeys) {
  const ComparisonRow r = fly("geometric", "hover");
  const auto j = nlohmann::json::parse(ommpc::sim::comparisonJson(r));
  EXPECT_EQ(j["controller"], "geometric");
  EXPECT_EQ(j["trajectory"], "hover");
  EXPECT_EQ(j["failed"], false);
  for (const char* k : {"pos_err_mean_m", "att_err_mean_deg", "step_us_median"})
    EXPECT_TRUE(j.contains(k) && j[k].is_number()) << k;
}

}  // namespace
