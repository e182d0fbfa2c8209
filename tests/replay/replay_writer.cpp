// The replay writer (apps/replay/): decimation, the escaping that keeps names from ending the
// data's <script> element, and the data of a quadrotor page.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ommpc/surfaces/analytic.hpp"
#include "replay/replay.hpp"

namespace {

using ommpc::app::replay::frameIndices;
using ommpc::app::replay::htmlEscape;
using ommpc::app::replay::scriptSafe;

TEST(ReplayFrames, ShortLogsKeepEveryRow) {
  EXPECT_TRUE(frameIndices(0).empty());
  const auto idx = frameIndices(7, 10);
  ASSERT_EQ(idx.size(), 7u);
  for (std::size_t i = 0; i < idx.size(); ++i) EXPECT_EQ(idx[i], i);
}

TEST(ReplayFrames, LongLogsAreDecimatedEvenlyWithTheLastRow) {
  const std::size_t rows = 12345, frames = 5000;
  const auto idx = frameIndices(rows, frames);
  ASSERT_EQ(idx.size(), frames);
  EXPECT_EQ(idx.front(), 0u);
  EXPECT_EQ(idx.back(), rows - 1);
  for (std::size_t k = 1; k < idx.size(); ++k) {
    EXPECT_GT(idx[k], idx[k - 1]);
    EXPECT_LE(idx[k] - idx[k - 1], 3u);  // (rows - 1) / (frames - 1) = 2.47: steps of 2 or 3
  }
}

TEST(ReplayEscape, NoNameEndsTheScriptElement) {
  const std::string name = "evil</script><script>alert(1)</script><!--";
  const nlohmann::json j{{"name", name}};
  const std::string safe = scriptSafe(j.dump());
  EXPECT_EQ(safe.find("</"), std::string::npos);
  EXPECT_EQ(safe.find("<!--"), std::string::npos);
  EXPECT_EQ(nlohmann::json::parse(safe).at("name").get<std::string>(), name);  // same JSON
  EXPECT_EQ(htmlEscape("a<b>&\"c"), "a&lt;b&gt;&amp;&quot;c");
}

TEST(ReplayData, QuadrotorFramesPosesAndHorizon) {
  std::vector<ommpc::sim::QuadrotorLogRow> log(3);
  for (int k = 0; k < 3; ++k) {
    auto& r = log[k];
    r.t = 0.01 * k;
    r.p = Eigen::Vector3d(k, 2.0 * k, 1.0);
    r.pRef = r.p;
    r.q = Eigen::Quaterniond(Eigen::AngleAxisd(0.3 * k, Eigen::Vector3d::UnitX()));
    r.qRef = r.q;
    r.u = Eigen::Vector4d(9.81, 0.1, 0.2, 0.3);
    r.uRef = r.u;
    r.predicted = {r.p, r.p + Eigen::Vector3d(0.5, 0, 0)};
  }
  ommpc::app::replay::QuadrotorInfo info;
  info.trajectory = "x</script>";
  info.plant = "ideal";
  const auto text = ommpc::app::replay::quadrotorData(info, {{"ommpc", &log}});
  const auto j = nlohmann::json::parse(text);
  EXPECT_EQ(j.at("title"), "x</script>");
  const auto& v = j.at("vehicles").at(0);
  EXPECT_EQ(v.at("rows"), 3);
  ASSERT_EQ(v.at("t").size(), 3u);
  EXPECT_DOUBLE_EQ(v.at("p").at(6).get<double>(), 2.0);  // row 2: x
  // three.js order x, y, z, w
  const Eigen::Quaterniond q2 = log[2].q;
  EXPECT_NEAR(v.at("q").at(8).get<double>(), q2.x(), 1e-6);
  EXPECT_NEAR(v.at("q").at(11).get<double>(), q2.w(), 1e-6);
  ASSERT_EQ(v.at("pred").at(1).size(), 6u);
  EXPECT_DOUBLE_EQ(v.at("pred").at(1).at(3).get<double>(), 1.5);
  EXPECT_EQ(j.at("plots").size(), 4u);
}

TEST(ReplayData, GroundVehicleOnTheSurface) {
  const auto surface = ommpc::surfaces::makeAnalyticSurface("hills");
  std::vector<ommpc::sim::UgvLogRow> log(4);
  for (int k = 0; k < 4; ++k) {
    auto& r = log[k];
    r.t = 0.02 * k;
    const Eigen::Vector2d xy(0.5 * k, 0.2 * k);
    r.p = Eigen::Vector3d(xy.x(), xy.y(), surface->height(xy));
    r.pRef = r.p;
    r.yaw = r.yawRef = 0.4;
    r.u = r.uRef = Eigen::Vector2d(2.4, 0.0);
  }
  ommpc::app::replay::UgvInfo info;
  info.path = "line";
  info.surface = "hills";
  info.plant = "ideal";
  const std::string html = ommpc::app::replay::ugvPage(info, log, *surface);
  const std::string open = "<script type=\"application/json\" id=\"ommpc-data\">";
  const std::size_t a = html.find(open), b = html.find("</script>", a);
  ASSERT_NE(a, std::string::npos);
  const auto j = nlohmann::json::parse(html.substr(a + open.size(), b - a - open.size()));
  EXPECT_EQ(j.at("kind"), "ugv");
  const auto& s = j.at("surface");
  EXPECT_EQ(s.at("z").size(), s.at("nx").get<std::size_t>() * s.at("ny").get<std::size_t>());
  const auto& q = j.at("vehicles").at(0).at("q");  // x, y, z, w: body z along the normal
  const Eigen::Quaterniond Q(q.at(15).get<double>(), q.at(12).get<double>(), q.at(13).get<double>(),
                             q.at(14).get<double>());
  EXPECT_NEAR(Q.norm(), 1.0, 1e-5);
  const Eigen::Vector2d g = surface->evaluate(Eigen::Vector2d(1.5, 0.6)).gradient;
  const Eigen::Vector3d n = Eigen::Vector3d(-g.x(), -g.y(), 1.0).normalized();
  EXPECT_NEAR((Q.normalized() * Eigen::Vector3d::UnitZ() - n).norm(), 0.0, 1e-5);
  EXPECT_GT((Q.normalized() * Eigen::Vector3d::UnitX())
                .dot(Eigen::Vector3d(std::cos(0.4), std::sin(0.4), 0)),
            0.9);
}

}  // namespace
