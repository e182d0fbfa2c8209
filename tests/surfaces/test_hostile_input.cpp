// Hostile input to the surface files (grid CSV, PGM, PLY, XYZ): byte order marks and every line
// end, huge and binary fields quoted short, FIFOs refused without blocking, sizes checked
// against the limits before anything is allocated, trailing data after the declared contents.
#include <gtest/gtest.h>

#include <chrono>
#include <ommpc/errors.hpp>
#include <ommpc/surfaces/grid.hpp>
#include <ommpc/surfaces/point_cloud.hpp>
#include <string>

#include "support/hostile.hpp"

namespace ommpc::surfaces {
namespace {

using test::contains;
using test::errorOf;

const char* const kGridRows[] = {"0, 1, 2, 3", "1, 2, 3, 4", "2, 3, 4, 5", "3, 4, 5, 6"};

std::string gridCsv(const std::string& eol) {
  std::string s = "# origin: 0, 0" + eol + "# spacing: 1" + eol;
  for (const char* r : kGridRows) s += std::string(r) + eol;
  return s;
}

std::string plyHeader(int n, const std::string& eol = "\n") {
  return "ply" + eol + "format ascii 1.0" + eol + "element vertex " + std::to_string(n) + eol +
         "property float x" + eol + "property float y" + eol + "property float z" + eol +
         "end_header" + eol;
}

TEST(HostileGrid, ByteOrderMarkAndEveryLineEndAreAccepted) {
  const test::HostileDir dir("grid");
  for (const std::string eol : {"\n", "\r\n", "\r"}) {
    const std::string p = dir.write("g.csv", "\xEF\xBB\xBF" + gridCsv(eol));
    std::string msg;
    ElevationGrid g;
    msg = errorOf([&] { g = loadElevationCsv(p); });
    EXPECT_EQ(msg, "");
    EXPECT_EQ(g.nx(), 4);
    EXPECT_EQ(g.ny(), 4);
  }
}

TEST(HostileGrid, HugeAndBinaryFieldsAreQuotedShort) {
  const test::HostileDir dir("gridhuge");
  const std::string p = dir.write(
      "g.csv", "# origin: 0, 0\n# spacing: 1\n0, " + std::string(1 << 20, '9') + "x, 1, 2\n");
  std::string msg = errorOf([&] { loadElevationCsv(p); });
  EXPECT_LT(msg.size(), 300u) << msg.substr(0, 300);
  EXPECT_TRUE(contains(msg, "… (1048577 bytes) is not a number")) << msg.substr(0, 300);
  const std::string q = dir.write("h.csv", std::string("# origin: 0, 0\n# spacing: 1\n\x7f\x80\n"));
  msg = errorOf([&] { loadElevationCsv(q); });
  EXPECT_TRUE(contains(msg, "'\\x7F\\x80' is not a number")) << msg;
}

TEST(HostileGrid, FifosAreRefusedWithoutBlocking) {
  const test::HostileDir dir("gridfifo");
  const std::string f = dir.fifo("pipe.pgm");
  std::string msg = test::errorOfFifoRead(f, [&] { loadElevationPgm(f, PgmOptions{}); });
  EXPECT_TRUE(contains(msg, "cannot read: is a FIFO")) << msg;
  msg = test::errorOfFifoRead(f, [&] { loadElevationCsv(f); });
  EXPECT_TRUE(contains(msg, "cannot read: is a FIFO")) << msg;
  msg = test::errorOfFifoRead(f, [&] { loadPointCloud(f); });
  EXPECT_TRUE(contains(msg, "cannot read: is a FIFO")) << msg;
  msg = errorOf([&] { loadPly(dir.path("")); });
  EXPECT_TRUE(contains(msg, "is a directory")) << msg;
}

TEST(HostileGrid, NodeLimitsAreCheckedBeforeAllocating) {
  const test::HostileDir dir("gridlimit");
  // A P5 header for 2048 x 2049 samples (beyond the default 2048 x 2048) with the pixels present.
  const std::string p =
      dir.write("big.pgm", "P5\n2048 2049\n255\n" + std::string(2048 * 2049, '\x10'));
  const auto t0 = std::chrono::steady_clock::now();
  std::string msg = errorOf([&] { loadElevationPgm(p, PgmOptions{}); });
  EXPECT_TRUE(contains(msg, "PgmOptions::limits.maxNodes")) << msg;
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 2.0);
  GridLimits l;
  l.maxNodes = 15;
  const std::string q = dir.write("g.csv", gridCsv("\n"));
  msg = errorOf([&] { loadElevationCsv(q, l); });
  EXPECT_TRUE(contains(msg, "line 6: more than 15 heights, the limit GridLimits::maxNodes")) << msg;
  l = GridLimits{};
  l.maxBytes = 16;
  EXPECT_TRUE(contains(errorOf([&] { loadElevationCsv(q, l); }), "GridLimits::maxBytes"));
}

TEST(HostileGrid, BytesAfterTheRasterAreAnError) {
  const test::HostileDir dir("pgmtail");
  const std::string p = dir.write("t.pgm", "P5\n4 4\n255\n" + std::string(16, '\x01') + "P5\n");
  const std::string msg = errorOf([&] { loadElevationPgm(p, PgmOptions{}); });
  EXPECT_TRUE(contains(msg, "3 bytes after the 4 x 4 raster")) << msg;
}

TEST(HostileCloud, DataAfterTheDeclaredVerticesIsAnError) {
  const test::HostileDir dir("plytail");
  const std::string p = dir.write("c.ply", plyHeader(2) + "0 0 0\n1 1 1\n2 2 2\n\n");
  const std::string msg = errorOf([&] { loadPly(p); });
  EXPECT_TRUE(contains(msg, "line 10: data after the 2 vertices")) << msg;
  const std::string q = dir.write("d.ply", plyHeader(2) + "0 0 0\n1 1 1\n\n  \n");
  EXPECT_EQ(errorOf([&] { loadPly(q); }), "");
}

TEST(HostileCloud, CarriageReturnsAndByteOrderMarkAreAccepted) {
  const test::HostileDir dir("plycr");
  const std::string p = dir.write("c.ply", "\xEF\xBB\xBF" + plyHeader(2, "\r") + "0 0 0\r1 1 1\r");
  PointCloud c;
  EXPECT_EQ(errorOf([&] { c = loadPly(p); }), "");
  EXPECT_EQ(c.cols(), 2);
  const std::string q = dir.write("c.xyz", "0 0 0\r1 1 1\r2 2 oops\r");
  EXPECT_TRUE(contains(errorOf([&] { loadXyz(q); }), "line 3: z value 'oops' is not a number"));
}

TEST(HostileCloud, PointLimitsAreCheckedBeforeAllocating) {
  const test::HostileDir dir("plylimit");
  // A declared count of 10^12 vertices: refused from the header, nothing reserved.
  const std::string p = dir.write("c.ply", plyHeader(0).replace(36, 1, "1000000000000"));
  std::string msg = errorOf([&] { loadPly(p); });
  EXPECT_TRUE(contains(msg, "PointCloudLimits::maxPoints")) << msg;
  PointCloudLimits l;
  l.maxPoints = 2;
  const std::string q = dir.write("c.xyz", "0 0 0\n1 1 1\n2 2 2\n");
  msg = errorOf([&] { loadXyz(q, l); });
  EXPECT_TRUE(contains(msg, "line 3: more than 2 points")) << msg;
}

TEST(HostileCloud, ASparseCloudOverAHugeAreaFailsFastNamingTheLimit) {
  // 64 points, one 2 km away: the bounding box would need 1.6·10^7 nodes at 0.5 m (before the
  // limit: tens of seconds and gigabytes).
  PointCloud c(3, 64);
  for (int k = 0; k < 64; ++k) c.col(k) << (k % 8) * 0.5, (k / 8) * 0.5, 0.0;
  c.col(63) << 2000.0, 2000.0, 0.0;
  const auto t0 = std::chrono::steady_clock::now();
  const std::string msg = errorOf([&] { fitGround(c); });
  EXPECT_TRUE(contains(msg, "more than max_cells = 4000000")) << msg;
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 1.0);
}

}  // namespace
}  // namespace ommpc::surfaces
