// Planar paths: interpolation through the waypoints, unit tangent and arc-length
// parametrization (finite differences), curvature and its derivative against finite differences,
// C³ (indeed C⁴) continuity at the waypoints, periodic closed paths, the built-in paths' stated
// properties, and the errors of the constructor and of path files.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <ommpc/errors.hpp>
#include <ommpc/manifold/so2.hpp>
#include <ommpc/reference/path2d.hpp>
#include <random>
#include <string>
#include <vector>

namespace ommpc::reference {
namespace {

constexpr double kPi = std::numbers::pi;

// Irregularly spaced waypoints on a wavy curve (spacing 0.7 … 3 m).
std::vector<Eigen::Vector2d> wavyWaypoints() {
  std::vector<Eigen::Vector2d> w;
  double x = -10.0;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> step(0.7, 3.0);
  while (x < 12.0) {
    w.emplace_back(x, 3.0 * std::sin(0.35 * x) + 0.05 * x * x);
    x += step(rng);
  }
  return w;
}

std::vector<Path2dPtr> testPaths() {
  std::vector<Path2dPtr> p;
  for (const std::string& n : pathNames()) p.push_back(makePath(n));
  p.push_back(std::make_shared<const Path2d>(wavyWaypoints(), false, "wavy"));
  // A closed, irregular pentagon-like loop (clockwise).
  p.push_back(std::make_shared<const Path2d>(
      std::vector<Eigen::Vector2d>{{0, 0}, {-2, 6}, {5, 9}, {11, 5}, {9, -1}, {4, -3}}, true,
      "pentagon"));
  return p;
}

// Arc lengths to probe: a fine grid plus points just off the waypoints.
std::vector<double> probes(const Path2d& p, int n = 60) {
  std::vector<double> s;
  const double h = 2e-4;
  for (int i = 0; i < n; ++i) s.push_back(h + (p.length() - 2 * h) * (i + 0.37) / n);
  for (std::size_t i = 1; i + 1 < p.waypointArcLengths().size(); ++i) {
    s.push_back(p.waypointArcLengths()[i] + 3e-3);
  }
  return s;
}

TEST(Path2d, InterpolatesTheWaypoints) {
  for (const Path2dPtr& p : testPaths()) {
    SCOPED_TRACE(p->name());
    const auto& w = p->waypoints();
    const auto& ks = p->waypointArcLengths();
    ASSERT_EQ(ks.size(), w.size() + (p->closed() ? 1 : 0));
    EXPECT_EQ(ks.front(), 0.0);
    EXPECT_NEAR(ks.back(), p->length(), 1e-12 * p->length());
    for (std::size_t i = 0; i < w.size(); ++i) {
      EXPECT_LT((p->position(ks[i]) - w[i]).norm(), 1e-9) << "waypoint " << i;
      if (i > 0) {
        EXPECT_GT(ks[i], ks[i - 1]);
      }
    }
    if (p->closed()) {
      EXPECT_LT((p->position(ks.back()) - w.front()).norm(), 1e-9);
    }
  }
}

TEST(Path2d, TangentIsTheUnitArcLengthDerivative) {
  for (const Path2dPtr& p : testPaths()) {
    SCOPED_TRACE(p->name());
    for (double s : probes(*p)) {
      const PathPoint q = p->evaluate(s);
      EXPECT_NEAR(q.tangent.norm(), 1.0, 1e-14);
      EXPECT_NEAR(q.s, s, 1e-12);
      // |dp/ds| = 1: the central difference of the position, corrected for the chord's sag
      // (chord/arc = 1 − κ²h²/6 + …).
      const double h = 1e-4;
      const Eigen::Vector2d d = (p->position(s + h) - p->position(s - h)) / (2 * h);
      EXPECT_NEAR(d.norm(), 1.0 - q.curvature * q.curvature * h * h / 6.0, 1e-9) << "s = " << s;
      EXPECT_LT((d.normalized() - q.tangent).norm(), 1e-8) << "s = " << s;
      EXPECT_NEAR(wrapAngle(std::atan2(q.tangent.y(), q.tangent.x()) - q.heading), 0.0, 1e-12);
    }
  }
}

TEST(Path2d, CurvatureAndItsRateMatchFiniteDifferences) {
  for (const Path2dPtr& p : testPaths()) {
    SCOPED_TRACE(p->name());
    for (double s : probes(*p)) {
      const PathPoint q = p->evaluate(s);
      const double h = 1e-4;
      const PathPoint a = p->evaluate(s - h), b = p->evaluate(s + h);
      const Eigen::Vector2d dt = (b.tangent - a.tangent) / (2 * h);  // = κ n
      const Eigen::Vector2d n(-q.tangent.y(), q.tangent.x());
      const double scale = 1.0 + std::abs(q.curvature);
      EXPECT_NEAR(dt.dot(n), q.curvature, 1e-6 * scale) << "s = " << s;
      EXPECT_NEAR(dt.dot(q.tangent), 0.0, 1e-6 * scale) << "s = " << s;
      EXPECT_NEAR((b.heading - a.heading) / (2 * h), q.curvature, 1e-6 * scale) << "s = " << s;
      const double rateScale = 1.0 + std::abs(q.curvatureRate);
      EXPECT_NEAR((b.curvature - a.curvature) / (2 * h), q.curvatureRate, 1e-5 * rateScale)
          << "s = " << s;
    }
  }
}

TEST(Path2d, IsC3AtTheWaypoints) {
  for (const Path2dPtr& p : testPaths()) {
    SCOPED_TRACE(p->name());
    const int S = p->segmentCount();
    for (int i = 0; i < S; ++i) {
      if (i == 0 && !p->closed()) continue;
      const int l = (i + S - 1) % S;
      const Eigen::Matrix<double, 6, 2> L = p->segmentDerivatives(l, p->segmentParameterLength(l));
      const Eigen::Matrix<double, 6, 2> R = p->segmentDerivatives(i, 0.0);
      for (int r = 0; r <= 4; ++r) {  // orders 0..4 are continuous (the quintic spline is C⁴)
        const double scale = 1.0 + L.row(r).norm() + R.row(r).norm();
        EXPECT_LT((L.row(r) - R.row(r)).norm(), 1e-8 * scale) << "waypoint " << i << " order " << r;
      }
    }
    // The arc-length quantities are continuous across the waypoints: κ and dκ/ds change by
    // O(ε) over ±ε.
    for (std::size_t i = 0; i < p->waypointArcLengths().size(); ++i) {
      const double s = p->waypointArcLengths()[i];
      if (!p->closed() && (i == 0 || i + 1 == p->waypointArcLengths().size())) continue;
      const double e = 1e-7;
      const PathPoint a = p->evaluate(s - e), b = p->evaluate(s + e);
      EXPECT_LT(std::abs(b.curvature - a.curvature), 1e-5) << "waypoint " << i;
      EXPECT_LT(std::abs(b.curvatureRate - a.curvatureRate), 1e-4) << "waypoint " << i;
      EXPECT_LT(std::abs(b.heading - a.heading), 1e-6) << "waypoint " << i;
    }
  }
}

TEST(Path2d, SplineHasTheNaturalEndConditions) {
  const Path2d p(wavyWaypoints(), false, "wavy");
  const int S = p.segmentCount();
  const Eigen::Matrix<double, 6, 2> a = p.segmentDerivatives(0, 0.0);
  const Eigen::Matrix<double, 6, 2> b =
      p.segmentDerivatives(S - 1, p.segmentParameterLength(S - 1));
  for (int r = 3; r <= 4; ++r) {
    EXPECT_LT(a.row(r).norm(), 1e-9);
    EXPECT_LT(b.row(r).norm(), 1e-9);
  }
}

TEST(Path2d, ArcLengthTableIsConverged) {
  // The length and the point at a given arc length do not depend on the table resolution.
  for (const bool closed : {false, true}) {
    const std::vector<Eigen::Vector2d> w =
        closed ? std::vector<Eigen::Vector2d>{{0, 0}, {-2, 6}, {5, 9}, {11, 5}, {9, -1}, {4, -3}}
               : wavyWaypoints();
    Path2d::Options coarse, fine;
    coarse.samplesPerSegment = 4;
    fine.samplesPerSegment = 128;
    const Path2d a(w, closed, "a", coarse), b(w, closed, "b", fine);
    EXPECT_NEAR(a.length(), b.length(), 1e-9 * a.length());
    for (int i = 0; i <= 20; ++i) {
      const double s = a.length() * i / 20.0;
      EXPECT_LT((a.position(s) - b.position(s)).norm(), 1e-9);
    }
  }
}

TEST(Path2d, ClosedPathsArePeriodic) {
  for (const Path2dPtr& p : testPaths()) {
    if (!p->closed()) continue;
    SCOPED_TRACE(p->name());
    const double L = p->length();
    const double turn = p->totalTurning();
    EXPECT_NEAR(std::remainder(turn, 2 * kPi), 0.0, 1e-12);
    for (double s : {0.0, 0.3 * L, 0.77 * L, L - 1e-9}) {
      for (int lap : {-2, -1, 1, 3}) {
        const PathPoint a = p->evaluate(s), b = p->evaluate(s + lap * L);
        EXPECT_LT((a.position - b.position).norm(), 1e-9);
        EXPECT_LT((a.tangent - b.tangent).norm(), 1e-9);
        EXPECT_NEAR(a.curvature, b.curvature, 1e-7);
        EXPECT_NEAR(b.heading - a.heading, lap * turn, 1e-8);
      }
    }
    // Across the seam s = 0 ≡ L.
    const PathPoint a = p->evaluate(L - 1e-7), b = p->evaluate(L + 1e-7);
    EXPECT_LT((a.position - b.position).norm(), 3e-7);
    EXPECT_LT(std::abs(a.curvature - b.curvature), 1e-5);
    EXPECT_LT(std::abs(a.curvatureRate - b.curvatureRate), 1e-4);
    EXPECT_LT(std::abs(b.heading - a.heading), 1e-6);
  }
}

TEST(Path2d, OpenPathsAreClampedAtTheEnds) {
  const Path2d p(wavyWaypoints(), false, "wavy");
  EXPECT_LT((p.position(-5.0) - p.waypoints().front()).norm(), 1e-9);
  EXPECT_LT((p.position(p.length() + 5.0) - p.waypoints().back()).norm(), 1e-9);
  EXPECT_EQ(p.evaluate(-5.0).s, 0.0);
  EXPECT_EQ(p.evaluate(p.length() + 5.0).s, p.length());
}

TEST(Path2d, CircleThroughWaypointsHasTheCircleCurvature) {
  // The periodic quintic spline through points of a circle converges to it.
  double previous = 1.0;
  for (int n : {8, 16, 32}) {
    std::vector<Eigen::Vector2d> w;
    for (int k = 0; k < n; ++k) {
      w.emplace_back(7.0 * std::cos(2 * kPi * k / n), 7.0 * std::sin(2 * kPi * k / n));
    }
    const Path2d p(w, true, "circle");
    double err = 0.0;
    for (int i = 0; i < 50; ++i) {
      err = std::max(err, std::abs(p.curvature(p.length() * i / 50.0) - 1.0 / 7.0));
    }
    EXPECT_NEAR(p.length(), 2 * kPi * 7.0, 2 * kPi * 7.0 * 1e-2);
    EXPECT_NEAR(p.totalTurning(), 2 * kPi, 1e-12);
    EXPECT_LT(err, previous / 8.0) << n << " points";  // at least O(h³)
    previous = err;
  }
  EXPECT_LT(previous, 1e-4);
}

TEST(Path2d, TwoWaypointsGiveAStraightLine) {
  const Path2d p({{1.0, 2.0}, {4.0, 6.0}}, false, "line");
  EXPECT_NEAR(p.length(), 5.0, 1e-12);
  for (double s : {0.0, 1.3, 2.5, 4.9}) {
    EXPECT_LT((p.position(s) - Eigen::Vector2d(1.0 + 0.6 * s, 2.0 + 0.8 * s)).norm(), 1e-12);
    EXPECT_NEAR(p.curvature(s), 0.0, 1e-12);
  }
}

TEST(Path2d, BuiltInPathsHaveTheirStatedShape) {
  EXPECT_EQ(pathNames(), (std::vector<std::string>{"figure-eight", "s-curve", "road-loop"}));
  auto extremes = [](const Path2d& p, double& maxAbs, double& maxKappa) {
    maxAbs = maxKappa = 0.0;
    for (int i = 0; i <= 4000; ++i) {
      const PathPoint q = p.evaluate(p.length() * i / 4000.0);
      maxAbs = std::max(maxAbs, q.position.cwiseAbs().maxCoeff());
      maxKappa = std::max(maxKappa, std::abs(q.curvature));
    }
  };
  double maxAbs = 0, maxKappa = 0;
  const Path2dPtr eight = makePath("figure-eight");
  extremes(*eight, maxAbs, maxKappa);
  EXPECT_TRUE(eight->closed());
  EXPECT_LE(maxAbs, 15.0);
  EXPECT_NEAR(eight->totalTurning(), 0.0, 1e-12);  // a figure eight does not wind
  EXPECT_GT(1.0 / maxKappa, 5.0);                  // turns of radius 5.5 m
  EXPECT_TRUE(eight->boundingBox().contains(Eigen::Vector2d(13.0, 0.0)));

  const Path2dPtr s = makePath("s-curve");
  extremes(*s, maxAbs, maxKappa);
  EXPECT_FALSE(s->closed());
  EXPECT_LE(maxAbs, 15.0);
  EXPECT_GT(1.0 / maxKappa, 3.5);  // sharp: radius down to ~4–5 m
  EXPECT_LT(1.0 / maxKappa, 5.0);
  EXPECT_NEAR(s->totalTurning(), 0.0, 0.05);  // left 180°, right 180°
  EXPECT_LT(maxKappa * 2.4, 0.6);             // yaw rate < 0.6 rad/s at 2.4 m/s

  const Path2dPtr road = makePath("road-loop");
  extremes(*road, maxAbs, maxKappa);
  EXPECT_TRUE(road->closed());
  EXPECT_GE(road->length(), 150.0);
  EXPECT_LE(road->length(), 250.0);
  EXPECT_LE(maxAbs, 35.0);
  EXPECT_NEAR(road->totalTurning(), 2 * kPi, 1e-12);  // counter-clockwise, once
  EXPECT_LT(maxKappa, 1.0 / 8.0);
}

TEST(Path2d, UnknownNameListsTheBuiltIns) {
  try {
    makePath("figure-nine");
    FAIL() << "no exception";
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("figure-nine"), std::string::npos) << m;
    for (const std::string& n : pathNames()) EXPECT_NE(m.find(n), std::string::npos) << m;
  }
}

void expectConfigError(const std::function<void()>& f, const std::vector<std::string>& parts) {
  try {
    f();
    ADD_FAILURE() << "no exception";
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    for (const std::string& p : parts) EXPECT_NE(m.find(p), std::string::npos) << m;
  }
}

TEST(Path2d, ConstructorRejectsBadWaypoints) {
  using V = std::vector<Eigen::Vector2d>;
  expectConfigError([] { Path2d(V{{0, 0}}, false, "p"); }, {"1 waypoint", "at least 2"});
  expectConfigError([] { Path2d(V{{0, 0}, {1, 0}}, true, "p"); }, {"2 waypoint", "at least 3"});
  expectConfigError(
      [] {
        Path2d(V{{0, 0}, {1, 0}, {1, 0}, {2, 1}}, false, "p");
      },
      {"waypoint 2", "repeats waypoint 1"});
  expectConfigError(
      [] {
        Path2d(V{{0, 0}, {1, 0}, {1, 1}, {0, 0}}, true, "p");
      },
      {"waypoint 0", "repeats waypoint 3", "closes itself"});
  expectConfigError(
      [] {
        Path2d(V{{0, 0}, {1, std::nan("")}, {2, 1}}, false, "p");
      },
      {"waypoint 1", "not finite"});
  Path2d::Options o;
  o.samplesPerSegment = 1;
  expectConfigError(
      [&] {
        Path2d(V{{0, 0}, {1, 0}, {2, 1}}, false, "p", o);
      },
      {"samplesPerSegment"});
  // With the waypoints' source lines, the messages name lines instead of indices.
  Path2d::Options lines;
  lines.sourceLines = {3, 4, 9, 10};
  expectConfigError(
      [&] {
        Path2d(V{{0, 0}, {1, 0}, {1, 0}, {2, 1}}, false, "p", lines);
      },
      {"line 9", "repeats line 4"});
  lines.sourceLines = {3, 5, 6};
  expectConfigError(
      [&] {
        Path2d(V{{0, 0}, {1, std::nan("")}, {2, 1}}, false, "p", lines);
      },
      {"line 5 is not finite"});
}

class PathFile : public ::testing::Test {
 protected:
  std::string write(const std::string& text) {
    const std::string file =
        (std::filesystem::temp_directory_path() /
         ("ommpc_path_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
          std::to_string(counter_++) + ".csv"))
            .string();
    std::ofstream(file) << text;
    files_.push_back(file);
    return file;
  }
  void TearDown() override {
    for (const std::string& f : files_) std::filesystem::remove(f);
  }
  std::vector<std::string> files_;
  int counter_ = 0;
};

TEST_F(PathFile, ReadsWaypointsAndTheClosedFlag) {
  const std::string open = write("# a path\nx,y\n0,0\n4,1\n8,0\n12,2\n");
  const Path2dPtr a = readPathFile(open);
  EXPECT_FALSE(a->closed());
  ASSERT_EQ(a->waypoints().size(), 4u);
  EXPECT_LT((a->position(a->waypointArcLengths()[2]) - Eigen::Vector2d(8, 0)).norm(), 1e-9);
  EXPECT_EQ(a->name(), std::filesystem::path(open).filename().string());

  const std::string closed =
      write("# closed loop of four\n# closed: true\np.y, P.X\n0,0\n0,4\n4,4\n4,0\n");
  const Path2dPtr b = readPathFile(closed);
  EXPECT_TRUE(b->closed());
  EXPECT_EQ(b->waypoints()[1], Eigen::Vector2d(4, 0));  // columns by name
  EXPECT_NEAR(std::abs(b->totalTurning()), 2 * kPi, 1e-12);

  const std::string explicitOpen = write("# closed = no\nx,y\n0,0\n1,1\n2,0\n");
  EXPECT_FALSE(readPathFile(explicitOpen)->closed());
  EXPECT_TRUE(makePath(closed)->closed());  // makePath falls back to a file
}

TEST_F(PathFile, ExampleFileReads) {
  const std::filesystem::path dir =
      std::filesystem::path(__FILE__).parent_path().parent_path().parent_path() / "examples" /
      "paths";
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".csv") continue;
    ++count;
    const Path2dPtr p = readPathFile(entry.path().string());
    EXPECT_GT(p->length(), 10.0) << entry.path();
  }
  EXPECT_GE(count, 1);
}

TEST_F(PathFile, ErrorsNameTheFileAndLine) {
  std::string f = write("x,y\n0,0\n");
  expectConfigError([&] { readPathFile(f); }, {f + ": 1 waypoint row", "at least 2"});
  f = write("# closed: true\nx,y\n0,0\n1,0\n");
  expectConfigError([&] { readPathFile(f); }, {f + ": 2 waypoint row", "at least 3"});
  f = write("x,y\n0,0\n1,1\n1,1\n2,0\n");
  expectConfigError([&] { readPathFile(f); }, {f + ":4:", "repeats the previous one (line 3)"});
  f = write("# closed: yes\nx,y\n0,0\n1,1\n2,0\n0,0\n");
  expectConfigError([&] { readPathFile(f); }, {f + ":6:", "repeats the first (line 3)"});
  f = write("x,y\n0,0\nnan,1\n2,0\n");
  expectConfigError([&] { readPathFile(f); }, {f + ":3:", "not finite"});
  f = write("x,y\n0,0\n1,abc\n2,0\n");
  expectConfigError([&] { readPathFile(f); }, {f + ":3:", "not a number"});
  f = write("x,y\n0,0\n1\n2,0\n");
  expectConfigError([&] { readPathFile(f); }, {f + ":3:", "1 field(s), expected 2"});
  f = write("x,z\n0,0\n1,1\n");
  expectConfigError([&] { readPathFile(f); }, {f + ":1:", "missing required column 'y'"});
  f = write("x,y,z\n0,0,0\n1,1,0\n");
  expectConfigError([&] { readPathFile(f); }, {f + ":1:", "unknown column 'z'"});
  f = write("# closed: maybe\nx,y\n0,0\n1,1\n2,0\n");
  expectConfigError([&] { readPathFile(f); }, {f + ":1:", "'maybe' is not true or false"});
  f = write("# just comments\n");
  expectConfigError([&] { readPathFile(f); }, {f + ": no header line"});
  expectConfigError([&] { readPathFile(f + ".missing"); }, {f + ".missing", "cannot open"});
}

}  // namespace
}  // namespace ommpc::reference
