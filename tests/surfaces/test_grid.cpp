// Elevation grids: the tensor-product cubic spline interpolates the nodes, reproduces bicubic
// polynomials (not-a-knot), converges as h⁴ on a smooth surface, is C² across cell boundaries,
// reports derivatives consistent with its height, allocates nothing when evaluated, refuses
// points outside the grid; the CSV and PGM loaders read what the test writes and report every
// malformed file with its name (and line).
#include <gtest/gtest.h>

#include <unistd.h>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <new>
#include <random>
#include <string>

#include "ommpc/manifold/surface.hpp"
#include "ommpc/surfaces/grid.hpp"

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif

#include "support/count_allocations.hpp"

namespace ommpc::surfaces {
namespace {

namespace fs = std::filesystem;

/// A fresh directory under the system temp directory, removed at the end of the test.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("ommpc_grid_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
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

ElevationGrid randomGrid(int nx, int ny, std::mt19937_64& rng, double dx = 0.7, double dy = 0.4) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  ElevationGrid g;
  g.origin = Eigen::Vector2d(-3.1, 2.2);
  g.dx = dx;
  g.dy = dy;
  g.heights.resize(ny, nx);
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) g.heights(j, i) = u(rng);
  }
  return g;
}

Eigen::Vector2d randomIn(const Eigen::AlignedBox2d& b, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  return b.min() + Eigen::Vector2d(u(rng), u(rng)).cwiseProduct(b.sizes());
}

TEST(GridSurface, InterpolatesTheNodes) {
  std::mt19937_64 rng(1);
  for (SplineEnd end : {SplineEnd::NotAKnot, SplineEnd::Natural}) {
    const ElevationGrid g = randomGrid(9, 6, rng);
    const GridSurface s(g, end);
    for (int j = 0; j < g.ny(); ++j) {
      for (int i = 0; i < g.nx(); ++i) {
        EXPECT_NEAR(s.height(g.node(i, j)), g.heights(j, i), 1e-12);
        EXPECT_NEAR(s.evaluate(g.node(i, j)).height, g.heights(j, i), 1e-12);
      }
    }
  }
}

// Σ c_ab x^a y^b, a, b ≤ 3, and its derivatives.
struct Bicubic {
  Eigen::Matrix4d c;
  SurfaceLocal at(const Eigen::Vector2d& p) const {
    const double x = p.x(), y = p.y();
    const Eigen::Vector4d px(1, x, x * x, x * x * x), py(1, y, y * y, y * y * y);
    const Eigen::Vector4d dx(0, 1, 2 * x, 3 * x * x), dy(0, 1, 2 * y, 3 * y * y);
    const Eigen::Vector4d ddx(0, 0, 2, 6 * x), ddy(0, 0, 2, 6 * y);
    SurfaceLocal L;
    L.height = px.dot(c * py);
    L.gradient = Eigen::Vector2d(dx.dot(c * py), px.dot(c * dy));
    L.hessian << ddx.dot(c * py), dx.dot(c * dy), dx.dot(c * dy), px.dot(c * ddy);
    return L;
  }
};

TEST(GridSurface, NotAKnotReproducesBicubicPolynomials) {
  std::mt19937_64 rng(2);
  for (int nx : {4, 5, 11}) {
    Bicubic f;
    f.c = Eigen::Matrix4d::Random();
    ElevationGrid g;
    g.origin = Eigen::Vector2d(-1.3, 0.4);
    g.dx = 0.3;
    g.dy = 0.45;
    g.heights.resize(7, nx);
    for (int j = 0; j < g.ny(); ++j) {
      for (int i = 0; i < g.nx(); ++i) g.heights(j, i) = f.at(g.node(i, j)).height;
    }
    const GridSurface s(g, SplineEnd::NotAKnot);
    for (int n = 0; n < 300; ++n) {
      const Eigen::Vector2d p = randomIn(s.domainBox(), rng);
      const SurfaceLocal a = s.evaluate(p), b = f.at(p);
      EXPECT_NEAR(a.height, b.height, 1e-10);
      EXPECT_LT((a.gradient - b.gradient).norm(), 1e-9);
      EXPECT_LT((a.hessian - b.hessian).norm(), 1e-8);
    }
  }
}

TEST(GridSurface, NaturalReproducesBilinearAndHasZeroCurvatureAcrossTheEdges) {
  std::mt19937_64 rng(3);
  ElevationGrid g = randomGrid(7, 8, rng);
  const GridSurface rough(g, SplineEnd::Natural);
  for (int n = 0; n < 50; ++n) {
    // s_xx = 0 on the edges x = x0, x = x_max; s_yy = 0 on y = y0, y = y_max.
    const Eigen::Vector2d p = randomIn(rough.domainBox(), rng);
    const Eigen::AlignedBox2d b = rough.domainBox();
    EXPECT_NEAR(rough.evaluate(Eigen::Vector2d(b.min().x(), p.y())).hessian(0, 0), 0.0, 1e-9);
    EXPECT_NEAR(rough.evaluate(Eigen::Vector2d(b.max().x(), p.y())).hessian(0, 0), 0.0, 1e-9);
    EXPECT_NEAR(rough.evaluate(Eigen::Vector2d(p.x(), b.min().y())).hessian(1, 1), 0.0, 1e-9);
    EXPECT_NEAR(rough.evaluate(Eigen::Vector2d(p.x(), b.max().y())).hessian(1, 1), 0.0, 1e-9);
  }
  auto bilinear = [](const Eigen::Vector2d& p) {
    return 0.3 - 1.2 * p.x() + 0.7 * p.y() + 0.25 * p.x() * p.y();
  };
  for (int j = 0; j < g.ny(); ++j) {
    for (int i = 0; i < g.nx(); ++i) g.heights(j, i) = bilinear(g.node(i, j));
  }
  const GridSurface s(g, SplineEnd::Natural);
  for (int n = 0; n < 100; ++n) {
    const Eigen::Vector2d p = randomIn(s.domainBox(), rng);
    const SurfaceLocal L = s.evaluate(p);
    EXPECT_NEAR(L.height, bilinear(p), 1e-11);
    EXPECT_NEAR(L.gradient.x(), -1.2 + 0.25 * p.y(), 1e-10);
    EXPECT_NEAR(L.hessian(0, 1), 0.25, 1e-9);
    EXPECT_NEAR(L.hessian(0, 0), 0.0, 1e-9);
  }
}

TEST(GridSurface, ConvergesAsHToTheFourth) {
  auto F = [](const Eigen::Vector2d& p) { return std::sin(p.x()) * std::cos(0.7 * p.y()); };
  auto maxError = [&](int n) {
    ElevationGrid g;
    g.origin = Eigen::Vector2d(0.0, -1.0);
    g.dx = 4.0 / (n - 1);
    g.dy = 3.0 / (n - 1);
    g.heights.resize(n, n);
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < n; ++i) g.heights(j, i) = F(g.node(i, j));
    }
    const GridSurface s(g);
    double e = 0.0;
    for (int a = 0; a <= 97; ++a) {
      for (int b = 0; b <= 97; ++b) {
        const Eigen::Vector2d p = g.origin + Eigen::Vector2d(4.0 * a / 97, 3.0 * b / 97);
        e = std::max(e, std::abs(s.height(p) - F(p)));
      }
    }
    return e;
  };
  const double e1 = maxError(9), e2 = maxError(17), e3 = maxError(33);
  EXPECT_LT(e1, 1e-3);
  EXPECT_GT(e1 / e2, 11.0) << e1 << " " << e2;  // 16 in the limit
  EXPECT_GT(e2 / e3, 13.0) << e2 << " " << e3;
}

TEST(GridSurface, HeightGradientAndHessianAreContinuousAcrossCellBoundaries) {
  std::mt19937_64 rng(4);
  for (SplineEnd end : {SplineEnd::NotAKnot, SplineEnd::Natural}) {
    const ElevationGrid g = randomGrid(8, 7, rng);
    const GridSurface s(g, end);
    const double eps = 1e-9;
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int i = 1; i + 1 < g.nx(); ++i) {  // vertical boundaries x = x_i
      for (int n = 0; n < 10; ++n) {
        const double y = g.origin.y() + u(rng) * (g.ny() - 1) * g.dy;
        const double x = g.origin.x() + i * g.dx;
        const SurfaceLocal l = s.evaluate(Eigen::Vector2d(x - eps, y));
        const SurfaceLocal r = s.evaluate(Eigen::Vector2d(x + eps, y));
        EXPECT_NEAR(l.height, r.height, 1e-7);
        EXPECT_LT((l.gradient - r.gradient).norm(), 1e-6);
        EXPECT_LT((l.hessian - r.hessian).norm(), 1e-5) << "x boundary " << i;
      }
    }
    for (int j = 1; j + 1 < g.ny(); ++j) {  // horizontal boundaries y = y_j
      for (int n = 0; n < 10; ++n) {
        const double x = g.origin.x() + u(rng) * (g.nx() - 1) * g.dx;
        const double y = g.origin.y() + j * g.dy;
        const SurfaceLocal l = s.evaluate(Eigen::Vector2d(x, y - eps));
        const SurfaceLocal r = s.evaluate(Eigen::Vector2d(x, y + eps));
        EXPECT_NEAR(l.height, r.height, 1e-7);
        EXPECT_LT((l.gradient - r.gradient).norm(), 1e-6);
        EXPECT_LT((l.hessian - r.hessian).norm(), 1e-5) << "y boundary " << j;
      }
    }
    // The third derivative does jump (the interpolant is a spline, not one polynomial), which
    // shows the boundaries tested above are real.
    const double x = g.origin.x() + 3 * g.dx, y = g.origin.y() + 2.5 * g.dy, d = 1e-4;
    const double t3l = (s.evaluate(Eigen::Vector2d(x - d, y)).hessian(0, 0) -
                        s.evaluate(Eigen::Vector2d(x - 2 * d, y)).hessian(0, 0)) /
                       d;
    const double t3r = (s.evaluate(Eigen::Vector2d(x + 2 * d, y)).hessian(0, 0) -
                        s.evaluate(Eigen::Vector2d(x + d, y)).hessian(0, 0)) /
                       d;
    EXPECT_GT(std::abs(t3l - t3r), 1e-3);
  }
}

TEST(GridSurface, DerivativesMatchFiniteDifferences) {
  std::mt19937_64 rng(5);
  const ElevationGrid g = randomGrid(10, 9, rng);
  const GridSurface s(g);
  const double h = 1e-5;
  Eigen::AlignedBox2d inner = s.domainBox();
  inner.min().array() += 2 * h;
  inner.max().array() -= 2 * h;
  for (int n = 0; n < 300; ++n) {
    const Eigen::Vector2d p = randomIn(inner, rng);
    const SurfaceLocal L = s.evaluate(p);
    EXPECT_DOUBLE_EQ(L.height, s.height(p));
    for (int j = 0; j < 2; ++j) {
      const Eigen::Vector2d e = h * Eigen::Vector2d::Unit(j);
      EXPECT_NEAR(L.gradient[j], (s.height(p + e) - s.height(p - e)) / (2 * h), 1e-5);
      const Eigen::Vector2d dg =
          (s.evaluate(p + e).gradient - s.evaluate(p - e).gradient) / (2 * h);
      EXPECT_LT((L.hessian.col(j) - dg).norm(), 1e-4);
    }
    EXPECT_EQ(L.hessian(0, 1), L.hessian(1, 0));
  }
}

TEST(GridSurface, EvaluateAllocatesNothing) {
  std::mt19937_64 rng(6);
  const GridSurface s(randomGrid(12, 12, rng));
  std::vector<Eigen::Vector2d> pts;
  for (int n = 0; n < 1000; ++n) pts.push_back(randomIn(s.domainBox(), rng));
  double sink = 0.0;
  const long before = g_allocations.load();
  for (const Eigen::Vector2d& p : pts) {
    const SurfaceLocal L = s.evaluate(p);
    sink += L.height + L.gradient.sum() + L.hessian.sum() + s.height(p);
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_TRUE(std::isfinite(sink));
}

TEST(GridSurface, OutsideTheGridIsADomainError) {
  std::mt19937_64 rng(7);
  const ElevationGrid g = randomGrid(5, 6, rng);
  const GridSurface s(g, SplineEnd::NotAKnot, "patch");
  const Eigen::AlignedBox2d b = s.domainBox();
  EXPECT_NEAR(b.max().x(), g.origin.x() + 4 * g.dx, 1e-12);
  EXPECT_NEAR(b.max().y(), g.origin.y() + 5 * g.dy, 1e-12);
  for (const Eigen::Vector2d& c :
       {b.corner(Eigen::AlignedBox2d::BottomLeft), b.corner(Eigen::AlignedBox2d::TopRight)}) {
    EXPECT_NO_THROW((void)s.evaluate(c));
  }
  EXPECT_THROW((void)s.evaluate(b.max() + Eigen::Vector2d(1e-9, 0.0)), DomainError);
  EXPECT_THROW((void)s.evaluate(b.min() - Eigen::Vector2d(0.0, 0.1)), DomainError);
  EXPECT_THROW((void)s.height(Eigen::Vector2d(100.0, 0.0)), DomainError);
  EXPECT_THROW((void)s.evaluate(Eigen::Vector2d(std::nan(""), b.center().y())), NonFiniteError);
  try {
    (void)s.evaluate(Eigen::Vector2d(100.0, 0.0));
    FAIL();
  } catch (const DomainError& e) {
    EXPECT_NE(std::string(e.what()).find("patch"), std::string::npos) << e.what();
  }
  const Surface S(std::make_shared<GridSurface>(g));
  EXPECT_THROW(S.point(b.max() + Eigen::Vector2d(0.5, 0.0)), DomainError);
}

template <class Fn>
void expectConfigError(Fn&& fn, std::initializer_list<std::string> needles) {
  try {
    fn();
    ADD_FAILURE() << "no ConfigError";
  } catch (const ConfigError& e) {
    for (const std::string& n : needles) {
      EXPECT_NE(std::string(e.what()).find(n), std::string::npos)
          << "'" << n << "' not in: " << e.what();
    }
  }
}

TEST(ElevationGrid, MalformedGridsAreConfigErrors) {
  std::mt19937_64 rng(8);
  expectConfigError([&] { GridSurface s(randomGrid(3, 10, rng)); }, {"at least 4"});
  expectConfigError([&] { GridSurface s(randomGrid(10, 3, rng)); }, {"at least 4"});
  ElevationGrid g = randomGrid(5, 5, rng);
  g.heights(2, 3) = std::nan("");
  expectConfigError([&] { GridSurface s(g); }, {"(3, 2)", "not finite"});
  g = randomGrid(5, 5, rng);
  g.dx = 0.0;
  expectConfigError([&] { GridSurface s(g); }, {"spacing"});
  g = randomGrid(5, 5, rng);
  g.origin.x() = std::numeric_limits<double>::infinity();
  expectConfigError([&] { GridSurface s(g); }, {"origin"});
}

// ---- CSV -----------------------------------------------------------------------------------

TEST(ElevationCsv, RoundTripAndFormat) {
  TempDir tmp;
  std::mt19937_64 rng(9);
  const ElevationGrid g = randomGrid(6, 5, rng, 0.25, 0.5);
  const std::string p = tmp.path("g.csv");
  saveElevationCsv(p, g);
  const ElevationGrid r = loadElevationCsv(p);
  EXPECT_EQ(r.nx(), 6);
  EXPECT_EQ(r.ny(), 5);
  EXPECT_EQ(r.origin, g.origin);
  EXPECT_EQ(r.dx, g.dx);
  EXPECT_EQ(r.dy, g.dy);
  EXPECT_EQ(r.heights, g.heights);
  // Hand-written: comments, blank lines, CRLF, one spacing for both axes, rows = y.
  const std::string h = tmp.write("h.csv",
                                  "# a test map\r\n# origin: 10, -2\r\n#spacing: 0.5\r\n\r\n"
                                  "0, 1, 2, 3\r\n10, 11, 12, 13\r\n20,21,22,23\r\n"
                                  "  30 , 31, 32, +33e0\r\n");
  const auto s = loadGridSurfaceCsv(h);
  EXPECT_EQ(s->name(), "h.csv");
  EXPECT_EQ(s->grid().dx, 0.5);
  EXPECT_EQ(s->grid().dy, 0.5);
  EXPECT_NEAR(s->height(Eigen::Vector2d(10.0, -2.0)), 0.0, 1e-12);
  EXPECT_NEAR(s->height(Eigen::Vector2d(11.5, -2.0)), 3.0, 1e-12);     // column = x
  EXPECT_NEAR(s->height(Eigen::Vector2d(10.0, -0.5)), 30.0, 1e-12);    // row = y
  EXPECT_NEAR(s->height(Eigen::Vector2d(10.75, -1.25)), 16.5, 1e-12);  // z = 2 x' + 20 y' exact
}

TEST(ElevationCsv, ErrorsNameTheFileAndLine) {
  TempDir tmp;
  const std::string hdr = "# origin: 0, 0\n# spacing: 1\n";
  const std::string row = "1, 2, 3, 4\n";
  const std::string good = hdr + row + row + row + row;
  EXPECT_NO_THROW(loadElevationCsv(tmp.write("good.csv", good)));
  const std::string missing = tmp.path("missing.csv");
  expectConfigError([&] { loadElevationCsv(missing); }, {missing, "cannot be opened"});
  const std::string ragged = tmp.write("ragged.csv", hdr + row + row + "1, 2, 3\n" + row);
  expectConfigError([&] { loadElevationCsv(ragged); }, {ragged, "line 5", "ragged"});
  const std::string word = tmp.write("word.csv", hdr + row + "1, 2, x3, 4\n" + row + row);
  expectConfigError([&] { loadElevationCsv(word); }, {word, "line 4", "column 3", "x3"});
  const std::string nan = tmp.write("nan.csv", hdr + row + row + row + "1, nan, 3, 4\n");
  expectConfigError([&] { loadElevationCsv(nan); }, {nan, "line 6", "not finite"});
  const std::string empty = tmp.write("empty.csv", hdr + row + "1, , 3, 4\n" + row + row);
  expectConfigError([&] { loadElevationCsv(empty); }, {empty, "line 4", "empty"});
  const std::string few = tmp.write("few.csv", hdr + row + row + row);
  expectConfigError([&] { loadElevationCsv(few); }, {few, "at least 4"});
  const std::string narrow = tmp.write("narrow.csv", hdr + "1,2,3\n1,2,3\n1,2,3\n1,2,3\n");
  expectConfigError([&] { loadElevationCsv(narrow); }, {narrow, "at least 4"});
  const std::string noOrigin = tmp.write("noorigin.csv", "# spacing: 1\n" + row + row + row + row);
  expectConfigError([&] { loadElevationCsv(noOrigin); }, {noOrigin, "origin"});
  const std::string noSpacing = tmp.write("nosp.csv", "# origin: 0 0\n" + row + row + row + row);
  expectConfigError([&] { loadElevationCsv(noSpacing); }, {noSpacing, "spacing"});
  const std::string badSpacing =
      tmp.write("badsp.csv", "# origin: 0 0\n# spacing: -1\n" + row + row + row + row);
  expectConfigError([&] { loadElevationCsv(badSpacing); }, {badSpacing, "line 2", "positive"});
  const std::string badOrigin =
      tmp.write("bador.csv", "# origin: 0\n# spacing: 1\n" + row + row + row + row);
  expectConfigError([&] { loadElevationCsv(badOrigin); }, {badOrigin, "line 1", "origin"});
}

// ---- PGM -----------------------------------------------------------------------------------

std::string pgmHeader(const char* magic, int w, int h, int maxval) {
  return std::string(magic) + "\n# written by the test\n" + std::to_string(w) + " " +
         std::to_string(h) + "\n" + std::to_string(maxval) + "\n";
}

TEST(ElevationPgm, BinaryAndAsciiRoundTrip) {
  TempDir tmp;
  const int w = 6, h = 5;
  auto count = [](int r, int c) { return 1000 * r + 37 * c + 11; };  // r = image row (top = 0)
  std::string p16 = pgmHeader("P5", w, h, 65535);
  std::string p8 = pgmHeader("P5", w, h, 255);
  std::string p2 = pgmHeader("P2", w, h, 65535);
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) {
      const int v = count(r, c);
      p16.push_back(static_cast<char>(v >> 8));
      p16.push_back(static_cast<char>(v & 0xff));
      p8.push_back(static_cast<char>((v / 20) & 0xff));
      p2 += std::to_string(v) + (c + 1 < w ? " " : "  # end of row\n");
    }
  }
  PgmOptions o;
  o.scale = 0.001;
  o.offset = -2.0;
  o.origin = Eigen::Vector2d(5.0, 7.0);
  o.dx = 0.5;
  o.dy = 0.25;
  for (const std::string& name : {std::string("a16.pgm"), std::string("a2.pgm")}) {
    const std::string path = tmp.write(name, name == "a16.pgm" ? p16 : p2);
    const ElevationGrid g = loadElevationPgm(path, o);
    ASSERT_EQ(g.nx(), w);
    ASSERT_EQ(g.ny(), h);
    EXPECT_EQ(g.origin, o.origin);
    EXPECT_EQ(g.dx, 0.5);
    EXPECT_EQ(g.dy, 0.25);
    for (int r = 0; r < h; ++r) {
      for (int c = 0; c < w; ++c) {  // the top image row is the largest y
        EXPECT_DOUBLE_EQ(g.heights(h - 1 - r, c), -2.0 + 0.001 * count(r, c)) << name;
      }
    }
  }
  o.top_row_is_max_y = false;
  const ElevationGrid g8 = loadElevationPgm(tmp.write("a8.pgm", p8), o);
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) {
      EXPECT_DOUBLE_EQ(g8.heights(r, c), -2.0 + 0.001 * ((count(r, c) / 20) & 0xff));
    }
  }
  const auto s = loadGridSurfacePgm(tmp.path("a16.pgm"), o);
  EXPECT_EQ(s->name(), "a16.pgm");
  EXPECT_NEAR(s->height(Eigen::Vector2d(5.0, 7.0)), -2.0 + 0.001 * count(0, 0), 1e-12);
}

TEST(ElevationPgm, MalformedFilesAreConfigErrorsWithFileAndLine) {
  TempDir tmp;
  PgmOptions o;
  auto body16 = [](int n) { return std::string(static_cast<std::size_t>(2 * n), '\x01'); };
  const std::string missing = tmp.path("none.pgm");
  expectConfigError([&] { loadElevationPgm(missing, o); }, {missing, "cannot be opened"});
  const std::string magic = tmp.write("magic.pgm", "P6\n4 4\n255\n" + std::string(48, 'a'));
  expectConfigError([&] { loadElevationPgm(magic, o); }, {magic, "magic"});
  const std::string noMax = tmp.write("nomax.pgm", "P2\n4 4\n");
  expectConfigError([&] { loadElevationPgm(noMax, o); }, {noMax, "maxval"});
  const std::string bigMax = tmp.write("bigmax.pgm", "P5\n4 4\n70000\n" + body16(16));
  expectConfigError([&] { loadElevationPgm(bigMax, o); }, {bigMax, "line 3", "maxval"});
  const std::string zeroW = tmp.write("zerow.pgm", "P5\n0 4\n255\n");
  expectConfigError([&] { loadElevationPgm(zeroW, o); }, {zeroW, "width"});
  const std::string word = tmp.write("wordh.pgm", "P5\n4 four\n255\n");
  expectConfigError([&] { loadElevationPgm(word, o); }, {word, "line 2", "height", "four"});
  const std::string trunc = tmp.write("trunc.pgm", "P5\n4 4\n65535\n" + body16(15));
  expectConfigError([&] { loadElevationPgm(trunc, o); }, {trunc, "truncated"});
  const std::string over =
      tmp.write("over.pgm", "P2\n4 4\n100\n1 2 3 4\n1 2 3 4\n1 2 300 4\n1 2 3 4\n");
  expectConfigError([&] { loadElevationPgm(over, o); }, {over, "line 6", "exceeds maxval"});
  const std::string nonnum =
      tmp.write("nonnum.pgm", "P2\n4 4\n100\n1 2 3 4\n1 2 3 4\n1 2 3 4\n1 ? 3 4\n");
  expectConfigError([&] { loadElevationPgm(nonnum, o); }, {nonnum, "line 7", "'?'"});
  const std::string few =
      tmp.write("fewsamples.pgm", "P2\n4 4\n100\n1 2 3 4\n1 2 3 4\n1 2 3 4\n1 2 3\n");
  expectConfigError([&] { loadElevationPgm(few, o); }, {few, "truncated"});
  const std::string extra =
      tmp.write("extra.pgm", "P2\n4 4\n100\n1 2 3 4\n1 2 3 4\n1 2 3 4\n1 2 3 4 5\n");
  expectConfigError([&] { loadElevationPgm(extra, o); }, {extra, "line 7", "more"});
  const std::string small = tmp.write("small.pgm", "P5\n3 8\n255\n" + std::string(24, 'a'));
  expectConfigError([&] { loadElevationPgm(small, o); }, {small, "at least 4"});
  o.scale = 0.0;
  expectConfigError([&] { loadElevationPgm(tmp.path("small.pgm"), o); }, {"scale"});
}

}  // namespace
}  // namespace ommpc::surfaces
