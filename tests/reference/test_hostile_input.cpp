// Hostile input to the reference layer's files (trajectory, waypoint and path CSV): byte order
// marks and every line end, quoted headers, huge and binary fields quoted short, FIFOs and
// directories refused without blocking, size limits before allocating, spline failures
// explained in terms of the file, and reversals of a ground-vehicle path rejected.
#include <gtest/gtest.h>

#include <chrono>
#include <ommpc/errors.hpp>
#include <ommpc/reference/min_snap.hpp>
#include <ommpc/reference/path2d.hpp>
#include <ommpc/reference/registry.hpp>
#include <ommpc/reference/trajectory_file.hpp>
#include <string>

#include "support/hostile.hpp"

namespace ommpc::reference {
namespace {

using test::contains;
using test::errorOf;

TrajectoryFileOptions noThrust() {
  TrajectoryFileOptions o;
  o.checkThrust = false;
  return o;
}

void expectNoInternalNames(const std::string& msg) {
  for (const char* internal : {"solveMinSnapSpline", "PiecewisePolynomial", "hermiteSegment",
                               "MinSnapParams", "ZERO COLUMN", "knot "}) {
    EXPECT_FALSE(contains(msg, internal)) << msg;
  }
}

TEST(HostileCsv, ByteOrderMarkCrlfAndQuotedHeaderAreAccepted) {
  const test::HostileDir dir("bom");
  const std::string rows = "0,0,0,1\r\n1,1,0,1\r\n2,2,0,1\r\n";
  const std::string p = dir.write("a.csv", "\xEF\xBB\xBF\"t\",\"x\",\"y\",\"z\"\r\n" + rows);
  EXPECT_EQ(errorOf([&] { readTrajectoryFile(p, noThrust()); }), "");
  const std::string q = dir.write("b.csv", "\xEF\xBB\xBFt,x,y,z\r\n" + rows);
  EXPECT_EQ(errorOf([&] { readTrajectoryFile(q, noThrust()); }), "");
}

TEST(HostileCsv, CarriageReturnOnlyLineEndsGiveTheRightLines) {
  const test::HostileDir dir("cr");
  const std::string p = dir.write("a.csv", "# c\rt,x,y,z\r0,0,0,1\r1,1,0,1\r2,2,0,1\r");
  EXPECT_EQ(errorOf([&] { readTrajectoryFile(p, noThrust()); }), "");
  const std::string q = dir.write("b.csv", "t,x,y,z\r0,0,0,1\r1,zero,0,1\r");
  EXPECT_TRUE(contains(errorOf([&] { readTrajectoryFile(q, noThrust()); }),
                       q + ":3: column 'x': 'zero' is not a number"));
}

TEST(HostileCsv, AStrayQuoteIsAClearError) {
  const test::HostileDir dir("quote");
  const std::string p = dir.write("a.csv", "t,\"x,y,z\n0,0,0,1\n");
  const std::string msg = errorOf([&] { readTrajectoryFile(p, noThrust()); });
  EXPECT_TRUE(contains(msg, p + ":1: field '\"x' has a stray double quote")) << msg;
}

TEST(HostileCsv, HugeAndBinaryFieldsAreQuotedShortAndEscaped) {
  const test::HostileDir dir("huge");
  const std::string huge(1 << 20, 'A');
  const std::string p = dir.write("a.csv", "t,x,y,z\n0,0,0,1\n1," + huge + ",0,1\n");
  std::string msg = errorOf([&] { readTrajectoryFile(p, noThrust()); });
  EXPECT_LT(msg.size(), 300u) << msg.substr(0, 300);
  EXPECT_TRUE(contains(msg, "'" + std::string(40, 'A') + "'… (1048576 bytes) is not a number"))
      << msg.substr(0, 300);
  const std::string q =
      dir.write("b.csv", std::string("t,x,y,z\n0,0,0,1\n1,\x01\xff\x1b[2J,0,1\n"));
  msg = errorOf([&] { readTrajectoryFile(q, noThrust()); });
  EXPECT_TRUE(contains(msg, "'\\x01\\xFF\\x1B[2J' is not a number")) << msg;
  const std::string r = dir.write("c.csv", "t,x,y," + huge + "\n");
  msg = errorOf([&] { readTrajectoryFile(r, noThrust()); });
  EXPECT_LT(msg.size(), 600u) << msg.substr(0, 600);
}

TEST(HostileCsv, FifosAndDirectoriesAreRefusedWithoutBlocking) {
  const test::HostileDir dir("fifo");
  const std::string f = dir.fifo("pipe.csv");
  std::string msg = test::errorOfFifoRead(f, [&] { readTrajectoryFile(f, noThrust()); });
  EXPECT_TRUE(contains(msg, f + ": cannot read: is a FIFO")) << msg;
  msg = test::errorOfFifoRead(f, [&] { readPathFile(f); });
  EXPECT_TRUE(contains(msg, "is a FIFO")) << msg;
  msg = test::errorOfFifoRead(f, [&] { readWaypointFile(f); });
  EXPECT_TRUE(contains(msg, "is a FIFO")) << msg;
  msg = errorOf([&] { readTrajectoryFile(dir.path(""), noThrust()); });
  EXPECT_TRUE(contains(msg, "is a directory")) << msg;
}

TEST(HostileCsv, SizeLimitsAreCheckedAndNamed) {
  const test::HostileDir dir("limits");
  const std::string p = dir.write("a.csv", "t,x,y,z\n0,0,0,1\n1,1,0,1\n2,2,0,1\n3,3,0,1\n");
  TrajectoryFileOptions o = noThrust();
  o.limits.maxRows = 3;
  EXPECT_TRUE(contains(errorOf([&] { readTrajectoryFile(p, o); }),
                       p + ":5: more than 3 data rows (the limit CsvLimits::maxRows)"));
  o = noThrust();
  o.limits.maxBytes = 10;
  EXPECT_TRUE(contains(errorOf([&] { readTrajectoryFile(p, o); }), "CsvLimits::maxBytes"));
  o = noThrust();
  o.limits.maxColumns = 3;
  EXPECT_TRUE(contains(errorOf([&] { readTrajectoryFile(p, o); }), "CsvLimits::maxColumns"));
  CsvLimits l;
  l.maxRows = 2;
  EXPECT_TRUE(contains(errorOf([&] { readPathFile(p, {}, l); }), "CsvLimits::maxRows"));
}

TEST(HostileCsv, SplineOverflowIsExplainedInTermsOfTheFile) {
  const test::HostileDir dir("overflow");
  const std::string p = dir.write("a.csv", "t,x,y,z\n0,0,0,1\n1e-300,1e300,0,1\n1,2,0,1\n");
  const std::string msg = errorOf([&] { readTrajectoryFile(p, noThrust()); });
  EXPECT_TRUE(contains(msg, p + ": the rows cannot be joined by a finite spline")) << msg;
  EXPECT_TRUE(contains(msg, "lines 2-3")) << msg;
  expectNoInternalNames(msg);
  const std::string q = dir.write("b.csv", "t,x,y,z\n-1e308,0,0,1\n1e308,1,0,1\n");
  const std::string span = errorOf([&] { readTrajectoryFile(q, noThrust()); });
  EXPECT_TRUE(contains(span, q + ":3: the times span")) << span;
  expectNoInternalNames(span);
}

TEST(HostileWaypoints, MinSnapFailuresNameTheFileNotInternals) {
  const test::HostileDir dir("wp");
  const std::string p = dir.write("w.csv", "x,y,z,t\n0,0,0,0\n1e300,0,0,1e-300\n");
  TrajectoryOptions o;
  o.waypointFile = p;
  std::string msg = errorOf([&] { makeTrajectory("min-snap", o); });
  EXPECT_TRUE(contains(msg, p + ": no finite minimum-snap trajectory")) << msg;
  expectNoInternalNames(msg);
  const std::string q = dir.write("v.csv", "x,y,z\n0,0,0\n1e300,0,0\n-1e300,1,0\n");
  o.waypointFile = q;
  msg = errorOf([&] { makeTrajectory("min-snap", o); });
  EXPECT_TRUE(contains(msg, q + ":")) << msg;
  expectNoInternalNames(msg);
  const std::string r = dir.write("u.csv", "x,y,z,t\n0,0,0,0\n1,0,0,1\n2,0,0,1\n");
  msg = errorOf([&] { readWaypointFile(r); });
  EXPECT_TRUE(contains(msg, r + ":4: time 1 is not after the previous row's 1 (two waypoints at "
                                "the same time)"))
      << msg;
}

TEST(HostilePath, AReversalIsRejectedWithItsLine) {
  const test::HostileDir dir("cusp");
  const std::string p = dir.write("p.csv", "x,y\n0,0\n1,0\n2,0\n0.5,0.05\n-1,0.1\n");
  const std::string msg = errorOf([&] { readPathFile(p); });
  EXPECT_TRUE(contains(msg, p + ":4: the path reverses at this waypoint")) << msg;
  // A tight but drivable corner (90 degrees) is fine.
  const std::string q = dir.write("q.csv", "x,y\n0,0\n1,0\n2,0\n2,1\n2,2\n");
  EXPECT_EQ(errorOf([&] { readPathFile(q); }), "");
  // Closed: the corner at the first waypoint is checked too.
  const std::string r = dir.write("r.csv", "# closed: true\nx,y\n0,0\n3,0.1\n6,0\n3,0.05\n");
  EXPECT_TRUE(contains(errorOf([&] { readPathFile(r); }), "reverses"))
      << errorOf([&] { readPathFile(r); });
}

TEST(HostilePath, ASplineThatTurnsTooSharplyNamesTheLines) {
  const test::HostileDir dir("sharp");
  // a zigzag of 0.1 mm between 10 m chords: the chords turn by less than the reversal limit, the
  // spline through them loops
  const std::string p = dir.write("p.csv", "x,y\n0,0\n10,0\n10.0001,0.00002\n10.0002,0\n20,0\n");
  const std::string msg = errorOf([&] { readPathFile(p); });
  EXPECT_TRUE(contains(msg, p + ": ")) << msg;
  EXPECT_TRUE(contains(msg, "turns too sharply between line ")) << msg;
  EXPECT_FALSE(contains(msg, "waypoint ")) << msg;
}

TEST(HostilePath, HugeCoordinatesAreAClearError) {
  const test::HostileDir dir("far");
  const std::string p = dir.write("p.csv", "x,y\n0,0\n1e300,0\n2e300,1e300\n");
  const std::string msg = errorOf([&] { readPathFile(p); });
  EXPECT_TRUE(contains(msg, p + ":")) << msg;
  EXPECT_FALSE(contains(msg, "ZERO COLUMN")) << msg;
  EXPECT_FALSE(contains(msg, "singular")) << msg;
}

TEST(HostileNames, ANameTheSystemRefusesIsAConfigError) {
  // std::filesystem::is_regular_file without an error_code throws filesystem_error here.
  const std::string longName(5000, 'a');
  const std::string msg = errorOf([&] { makeTrajectory(longName); });
  EXPECT_TRUE(contains(msg, "unknown trajectory")) << msg.substr(0, 200);
}

}  // namespace
}  // namespace ommpc::reference
