// Point clouds: the PLY and XYZ readers read what the test writes and report malformed files
// with file and line; the ground fit recovers an analytic surface from a noisy cloud with gross
// outliers above and below, a car, a bush and a hole; a noise-free plane is recovered exactly
// (every stage — plane fits, hole filling, smoothing, spline — is exact for planes); an area the
// cloud does not cover, too few points and bad parameters are clear errors.
#include <gtest/gtest.h>

#include <unistd.h>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "ommpc/surfaces/analytic.hpp"
#include "ommpc/surfaces/point_cloud.hpp"

namespace ommpc::surfaces {
namespace {

namespace fs = std::filesystem;

class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("ommpc_cloud_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  std::string write(const std::string& name, const std::string& content) const {
    const std::string p = (dir_ / name).string();
    std::ofstream(p, std::ios::binary) << content;
    return p;
  }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }

 private:
  fs::path dir_;
};

template <class Fn>
void expectError(Fn&& fn, std::initializer_list<std::string> needles) {
  try {
    fn();
    ADD_FAILURE() << "no exception";
  } catch (const Error& e) {
    for (const std::string& n : needles) {
      EXPECT_NE(std::string(e.what()).find(n), std::string::npos)
          << "'" << n << "' not in: " << e.what();
    }
  }
}

struct Scene {
  double sigma = 0.01;     // ground noise (m)
  double outliers = 0.05;  // fraction of gross outliers, half above, half below
  bool objects = true;     // a car, a bush and a hole
  double density = 60.0;   // points per m²
};

bool inHole(const Eigen::Vector2d& p) {
  return (p - Eigen::Vector2d(-4.0, 3.0)).norm() < 1.0;
}
bool inCar(const Eigen::Vector2d& p) {
  return p.x() > 3.0 && p.x() < 4.6 && p.y() > -5.0 && p.y() < -1.0;
}
bool inBush(const Eigen::Vector2d& p) {
  return (p - Eigen::Vector2d(6.0, 6.0)).norm() < 0.6;
}

/// Points over `region` sampled from f (see Scene).
PointCloud sampleCloud(const SurfaceFunction& f, const Eigen::AlignedBox2d& region, const Scene& sc,
                       std::mt19937_64& rng) {
  std::uniform_real_distribution<double> ux(region.min().x(), region.max().x());
  std::uniform_real_distribution<double> uy(region.min().y(), region.max().y());
  std::uniform_real_distribution<double> u01(0.0, 1.0), gross(0.4, 3.0), veg(0.2, 1.5);
  std::normal_distribution<double> noise(0.0, sc.sigma);
  const long n = std::lround(sc.density * region.volume());
  std::vector<Eigen::Vector3d> pts;
  for (long k = 0; k < n; ++k) {
    const Eigen::Vector2d p(ux(rng), uy(rng));
    if (sc.objects && inHole(p)) continue;
    const double ground = f.height(p);
    double z = ground + noise(rng);
    if (sc.objects && inCar(p)) z += 1.4;                          // roof; the ground is hidden
    if (sc.objects && inBush(p) && u01(rng) < 0.6) z += veg(rng);  // leaves over visible ground
    const double o = u01(rng);
    if (o < 0.5 * sc.outliers) {  // gross errors, 0.4 … 3 m from the ground
      z = ground + gross(rng);
    } else if (o < sc.outliers) {
      z = ground - gross(rng);
    }
    pts.emplace_back(p.x(), p.y(), z);
  }
  PointCloud c(3, static_cast<Eigen::Index>(pts.size()));
  for (std::size_t k = 0; k < pts.size(); ++k) c.col(static_cast<Eigen::Index>(k)) = pts[k];
  return c;
}

Eigen::AlignedBox2d box(double x0, double y0, double x1, double y1) {
  return Eigen::AlignedBox2d(Eigen::Vector2d(x0, y0), Eigen::Vector2d(x1, y1));
}

TEST(GroundFit, RecoversARoadFromANoisyClutteredCloud) {
  std::mt19937_64 rng(1);
  const RoadSurface road;
  const PointCloud cloud = sampleCloud(road, box(-10.5, -10.5, 10.5, 10.5), Scene{}, rng);
  GroundFitParams P;
  P.area = box(-10, -10, 10, 10);
  GroundFitReport rep;
  const auto fit = fitGroundSurface(cloud, P, &rep);
  EXPECT_TRUE(fit->domainBox().contains(*P.area));
  // Stated bounds (σ = 1 cm noise, 60 points/m², spacing 0.5 m): RMS height error < 5 mm over
  // the area, < 3 cm at worst, also inside the hole, under the car and the bush; RMS errors of
  // the gradient < 0.01 and of the Hessian < 0.04 /m.
  std::uniform_real_distribution<double> u(-10.0, 10.0);
  double se = 0.0, sg = 0.0, sh = 0.0, worst = 0.0, worstObjects = 0.0;
  const int n = 4000;
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector2d p(u(rng), u(rng));
    const SurfaceLocal a = fit->evaluate(p), b = road.evaluate(p);
    const double e = std::abs(a.height - b.height);
    se += e * e;
    sg += (a.gradient - b.gradient).squaredNorm();
    sh += (a.hessian - b.hessian).squaredNorm();
    worst = std::max(worst, e);
    if (inHole(p) || inCar(p) || inBush(p)) worstObjects = std::max(worstObjects, e);
  }
  const double rms = std::sqrt(se / n), rmsGrad = std::sqrt(sg / n), rmsHess = std::sqrt(sh / n);
  EXPECT_LT(rms, 0.005);
  EXPECT_LT(worst, 0.03);
  EXPECT_LT(worstObjects, 0.03);
  EXPECT_LT(rmsGrad, 0.01);
  EXPECT_LT(rmsHess, 0.04);
  RecordProperty("rms_height_error_m", std::to_string(rms));
  RecordProperty("rms_gradient_error", std::to_string(rmsGrad));
  RecordProperty("rms_hessian_error", std::to_string(rmsHess));
  // The report accounts for what was rejected and filled.
  const double N = static_cast<double>(cloud.cols());
  EXPECT_GT(rep.rejected_above, 0.02 * N);  // outliers above, the car roof, leaves
  EXPECT_GT(rep.rejected_below, 0.015 * N);
  EXPECT_LT(rep.rejected_below, 0.04 * N);
  EXPECT_GT(rep.filled_cells, 20);  // hole (≈ 12 cells) and car (≈ 24 cells)
  EXPECT_GT(rep.coverage, 0.9);
  EXPECT_LT(rep.coverage, 1.0);
  EXPECT_EQ(rep.cells, 41 * 41);
  EXPECT_EQ(rep.measured_cells + rep.filled_cells, rep.cells);
  EXPECT_GT(rep.largest_hole_size, 1.0);
  EXPECT_LT(rep.largest_hole_size, P.max_hole_size);
  EXPECT_TRUE(inHole(rep.largest_hole_center) || inCar(rep.largest_hole_center))
      << rep.largest_hole_center.transpose();
}

TEST(GroundFit, DefaultAreaIsTheBoundingBox) {
  std::mt19937_64 rng(2);
  const HillsSurface hills;
  Scene sc;
  sc.objects = false;
  const PointCloud cloud = sampleCloud(hills, box(-6.0, -4.0, 6.0, 4.0), sc, rng);
  const GroundFit fit = fitGround(cloud);
  const Eigen::AlignedBox2d b = fit.grid.box();
  EXPECT_NEAR(b.min().x(), cloud.row(0).minCoeff(), 1e-12);
  EXPECT_NEAR(b.min().y(), cloud.row(1).minCoeff(), 1e-12);
  EXPECT_GE(b.max().x(), cloud.row(0).maxCoeff());
  EXPECT_GE(b.max().y(), cloud.row(1).maxCoeff());
  EXPECT_EQ(fit.measured.sum(), fit.report.measured_cells);
  const GridSurface s(fit.grid);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double se = 0.0;
  for (int k = 0; k < 1000; ++k) {
    const Eigen::Vector2d p(5.8 * u(rng), 3.8 * u(rng));
    se += std::pow(s.height(p) - hills.height(p), 2);
  }
  EXPECT_LT(std::sqrt(se / 1000), 0.02);
}

TEST(GroundFit, NoiseFreePlaneIsRecoveredExactly) {
  std::mt19937_64 rng(3);
  SlopeParams sp = SlopeParams::fromPercent(20.0, 0.6);
  sp.height = 1.5;
  const SlopeSurface plane(sp);
  Scene sc;
  sc.sigma = 0.0;  // outliers, the car, the bush and the hole stay
  PointCloud cloud = sampleCloud(plane, box(-10.0, -10.0, 10.0, 10.0), sc, rng);
  // A second hole at the edge of the area.
  std::vector<Eigen::Index> keep;
  for (Eigen::Index k = 0; k < cloud.cols(); ++k) {
    if (!(cloud(0, k) > 8.8 && std::abs(cloud(1, k)) < 1.0)) keep.push_back(k);
  }
  cloud = PointCloud(cloud(Eigen::all, keep));
  GroundFitParams P;
  P.area = box(-10, -10, 10, 10);
  P.smoothing_passes = 2;
  const auto fit = fitGroundSurface(cloud, P);
  std::uniform_real_distribution<double> u(-10.0, 10.0);
  for (int k = 0; k < 2000; ++k) {
    const Eigen::Vector2d p(u(rng), u(rng));
    const SurfaceLocal a = fit->evaluate(p), b = plane.evaluate(p);
    ASSERT_NEAR(a.height, b.height, 1e-6) << p.transpose();
    ASSERT_LT((a.gradient - b.gradient).norm(), 1e-6) << p.transpose();
    ASSERT_LT(a.hessian.norm(), 1e-5) << p.transpose();
  }
}

// The local fits are quadratic and the smoothing reproduces cubics along each axis, so a
// noise-free quadratic terrain comes out exact at the nodes away from the edges: no curvature
// bias (a plain binomial filter would be off by h²/4 · (F_xx + F_yy) = 1.25 mm here).
TEST(GroundFit, NoCurvatureBiasOnAQuadraticTerrain) {
  std::mt19937_64 rng(7);
  auto F = [](const Eigen::Vector2d& p) {
    return 0.05 * p.x() * p.x() + 0.03 * p.x() * p.y() - 0.03 * p.y() * p.y() + 0.1 * p.x();
  };
  const FunctionSurface quad(
      F,
      [](const Eigen::Vector2d& p) {
        return Eigen::Vector2d(0.1 * p.x() + 0.03 * p.y() + 0.1, 0.03 * p.x() - 0.06 * p.y());
      },
      [](const Eigen::Vector2d&) { return Eigen::Matrix2d::Zero().eval(); });
  Scene sc;
  sc.sigma = 0.0;
  sc.objects = false;
  const PointCloud cloud = sampleCloud(quad, box(-5.5, -5.5, 5.5, 5.5), sc, rng);
  GroundFitParams P;
  P.area = box(-5, -5, 5, 5);
  const GroundFit fit = fitGround(cloud, P);
  EXPECT_EQ(fit.report.measured_cells, fit.report.cells);
  const ElevationGrid& g = fit.grid;
  for (int j = 2; j + 2 < g.ny(); ++j) {
    for (int i = 2; i + 2 < g.nx(); ++i) {
      EXPECT_NEAR(g.heights(j, i), F(g.node(i, j)), 1e-9) << i << " " << j;
    }
  }
}

TEST(GroundFit, UncoveredAreaIsADomainErrorSayingHowMuchAndWhere) {
  std::mt19937_64 rng(4);
  Scene sc;
  sc.objects = false;
  const PointCloud cloud = sampleCloud(PlaneSurface(), box(-5, -5, 5, 5), sc, rng);
  GroundFitParams P;
  P.area = box(-5, -5, 12, 5);  // 7 m beyond the cloud in x
  try {
    (void)fitGround(cloud, P);
    FAIL() << "no exception";
  } catch (const DomainError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("does not cover"), std::string::npos) << msg;
    EXPECT_NE(msg.find("%"), std::string::npos) << msg;
    EXPECT_NE(msg.find("largest hole"), std::string::npos) << msg;
    EXPECT_NE(msg.find("max_hole_size"), std::string::npos) << msg;
  }
  // A hole inside the cloud larger than max_hole_size.
  std::vector<Eigen::Index> keep;
  for (Eigen::Index k = 0; k < cloud.cols(); ++k) {
    if (cloud.col(k).head<2>().norm() > 2.5) keep.push_back(k);
  }
  P.area = box(-5, -5, 5, 5);
  const PointCloud holed = cloud(Eigen::all, keep);
  GroundFitReport rep;
  expectError([&] { (void)fitGroundSurface(holed, P, &rep); }, {"around (", "does not cover"});
  P.max_hole_size = 6.0;
  EXPECT_NO_THROW((void)fitGroundSurface(holed, P, &rep));
  EXPECT_GT(rep.largest_hole_size, 4.0);
  EXPECT_LT(rep.largest_hole_center.norm(), 0.5);
  // No cell of the area has points.
  P.area = box(50, 50, 60, 60);
  expectError([&] { (void)fitGround(cloud, P); }, {"no cell", "[50, 60] x [50, 60]"});
}

TEST(GroundFit, TooFewPointsBadPointsAndBadParameters) {
  std::mt19937_64 rng(5);
  Scene sc;
  sc.objects = false;
  sc.density = 0.5;  // 50 points
  const PointCloud sparse = sampleCloud(PlaneSurface(), box(-5, -5, 5, 5), sc, rng);
  expectError([&] { (void)fitGround(sparse); }, {"points", "at least"});
  sc.density = 20.0;
  PointCloud cloud = sampleCloud(PlaneSurface(), box(-5, -5, 5, 5), sc, rng);
  EXPECT_NO_THROW((void)fitGround(cloud));
  PointCloud bad = cloud;
  bad(2, 17) = std::nan("");
  EXPECT_THROW((void)fitGround(bad), NonFiniteError);
  auto withParams = [&](auto&& set, const std::string& needle) {
    GroundFitParams P;
    set(P);
    try {
      (void)fitGround(cloud, P);
      ADD_FAILURE() << "no ConfigError for " << needle;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  withParams([](GroundFitParams& P) { P.spacing = 0.0; }, "spacing");
  withParams([](GroundFitParams& P) { P.min_points = 2; }, "min_points");
  withParams([](GroundFitParams& P) { P.ground_band = -0.1; }, "ground_band");
  withParams([](GroundFitParams& P) { P.max_hole_size = std::nan(""); }, "max_hole_size");
  withParams([](GroundFitParams& P) { P.smoothing_passes = -1; }, "smoothing_passes");
  withParams([](GroundFitParams& P) { P.area = box(0, 0, -1, 1); }, "area");
  withParams([](GroundFitParams& P) { P.area = box(0, 0, 0.9, 5); }, "spacings");
}

// ---- readers -------------------------------------------------------------------------------

const char* kPly =
    "ply\n"
    "format ascii 1.0\n"
    "comment made by the test\n"
    "element camera 1\n"
    "property float fov\n"
    "element vertex 3\n"
    "property float intensity\n"
    "property double x\n"
    "property double y\n"
    "property list uchar int tags\n"
    "property double z\n"
    "property uchar red\n"
    "element face 1\n"
    "property list uchar int vertex_indices\n"
    "end_header\n"
    "60\n"
    "0.5 1.25 -2 2 7 8 3.5 255\n"
    "0.1 -1e-3 4 0 0 0\n"
    "9 7 8 1 5 -9.75 12\n"
    "3 0 1 2\n";

TEST(PointCloudFiles, PlyReadsVertexCoordinatesAndSkipsTheRest) {
  TempDir tmp;
  const PointCloud c = loadPly(tmp.write("a.ply", kPly));
  ASSERT_EQ(c.cols(), 3);
  EXPECT_EQ(c.col(0), Eigen::Vector3d(1.25, -2.0, 3.5));
  EXPECT_EQ(c.col(1), Eigen::Vector3d(-1e-3, 4.0, 0.0));
  EXPECT_EQ(c.col(2), Eigen::Vector3d(7.0, 8.0, -9.75));
  std::string crlf;
  for (const char* p = kPly; *p; ++p) {
    if (*p == '\n') crlf += '\r';
    crlf += *p;
  }
  EXPECT_EQ(loadPointCloud(tmp.write("b.PLY", crlf)), c);
}

TEST(PointCloudFiles, MalformedPlyIsAConfigErrorWithLine) {
  TempDir tmp;
  const std::string head =
      "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\n"
      "property float y\nproperty float z\nend_header\n";
  EXPECT_NO_THROW(loadPly(tmp.write("ok.ply", head + "1 2 3\n4 5 6\n")));
  const std::string missing = tmp.path("none.ply");
  expectError([&] { loadPly(missing); }, {missing, "cannot be opened"});
  const std::string magic = tmp.write("magic.ply", "plx\n" + head.substr(4) + "1 2 3\n4 5 6\n");
  expectError([&] { loadPly(magic); }, {magic, "line 1", "not a PLY"});
  std::string bin = head;
  bin.replace(bin.find("ascii"), 5, "binary_little_endian");
  const std::string binary = tmp.write("bin.ply", bin + "xxxxxxxxxxxxxxxxxxxxxxxx");
  expectError([&] { loadPly(binary); }, {binary, "line 2", "binary_little_endian"});
  const std::string noEnd = tmp.write("noend.ply", head.substr(0, head.find("end_header")));
  expectError([&] { loadPly(noEnd); }, {noEnd, "end_header"});
  std::string noz = head;
  noz.replace(noz.find("property float z"), 16, "property float w");
  const std::string noZ = tmp.write("noz.ply", noz + "1 2 3\n4 5 6\n");
  expectError([&] { loadPly(noZ); }, {noZ, "x, y and z"});
  const std::string word = tmp.write("word.ply", head + "1 2 3\n4 abc 6\n");
  expectError([&] { loadPly(word); }, {word, "line 9", "'abc'"});
  const std::string shortRow = tmp.write("short.ply", head + "1 2\n4 5 6\n");
  expectError([&] { loadPly(shortRow); }, {shortRow, "line 8", "values"});
  const std::string longRow = tmp.write("long.ply", head + "1 2 3\n4 5 6 7\n");
  expectError([&] { loadPly(longRow); }, {longRow, "line 9", "values"});
  const std::string trunc = tmp.write("trunc.ply", head + "1 2 3\n");
  expectError([&] { loadPly(trunc); }, {trunc, "after 1 of 2 vertices"});
  const std::string nan = tmp.write("nan.ply", head + "1 2 3\n4 5 nan\n");
  expectError([&] { loadPly(nan); }, {nan, "line 9", "not finite"});
  std::string kw = head;
  kw.replace(kw.find("element"), 7, "elemnt");
  const std::string keyword = tmp.write("kw.ply", kw + "1 2 3\n4 5 6\n");
  expectError([&] { loadPly(keyword); }, {keyword, "line 3", "elemnt"});
  const std::string badProp = tmp.write(
      "prop.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float128 x\nend_header\n1\n");
  expectError([&] { loadPly(badProp); }, {badProp, "line 4", "property"});
}

TEST(PointCloudFiles, XyzReadsAndReportsLines) {
  TempDir tmp;
  const PointCloud c = loadXyz(tmp.write(
      "a.xyz", "# x y z intensity\n1 2 3 100\n\n  4.5,\t-6, 7e-1  # comment\n-1 -2 -3\r\n"));
  ASSERT_EQ(c.cols(), 3);
  EXPECT_EQ(c.col(0), Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(c.col(1), Eigen::Vector3d(4.5, -6, 0.7));
  EXPECT_EQ(c.col(2), Eigen::Vector3d(-1, -2, -3));
  const std::string two = tmp.write("two.xyz", "1 2 3\n# c\n1 2\n");
  expectError([&] { loadXyz(two); }, {two, "line 3", "x y z"});
  const std::string word = tmp.write("word.xyz", "1 2 3\n1 2 zz\n");
  expectError([&] { loadXyz(word); }, {word, "line 2", "'zz'"});
  const std::string nan = tmp.write("nan.xyz", "1 nan 3\n");
  expectError([&] { loadXyz(nan); }, {nan, "line 1", "not finite"});
  const std::string missing = tmp.path("none.xyz");
  expectError([&] { loadPointCloud(missing); }, {missing, "cannot be opened"});
  // Round trip of a synthetic cloud through a file, then a fit.
  std::mt19937_64 rng(6);
  Scene sc;
  sc.objects = false;
  sc.density = 20.0;
  const PointCloud cloud = sampleCloud(PlaneSurface(PlaneParams{0.7}), box(0, 0, 6, 6), sc, rng);
  std::ofstream out(tmp.path("cloud.xyz"));
  out.precision(17);
  for (Eigen::Index k = 0; k < cloud.cols(); ++k) {
    out << cloud(0, k) << " " << cloud(1, k) << " " << cloud(2, k) << "\n";
  }
  out.close();
  const PointCloud back = loadPointCloud(tmp.path("cloud.xyz"));
  EXPECT_EQ(back, cloud);
  const auto s = fitGroundSurface(back);
  EXPECT_NEAR(s->height(Eigen::Vector2d(3.0, 3.0)), 0.7, 0.02);
}

}  // namespace
}  // namespace ommpc::surfaces
