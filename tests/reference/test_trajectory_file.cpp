// Trajectory files: round trips against an analytic trajectory (with the convergence order of
// the spline), given derivatives honoured, polynomial reproduction, interpolation by time,
// time shift and clamping, heading unwrapping, every error case naming file and line, the
// thrust check in both frames, and no allocation in evaluate().
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <new>
#include <ommpc/errors.hpp>
#include <ommpc/reference/min_snap.hpp>
#include <ommpc/reference/trajectory_file.hpp>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif

#include "support/count_allocations.hpp"

namespace ommpc::reference {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// p = (1.5 sin ωx t, cos ωy t, 1 + 0.4 sin ωz t), ψ = 1.2 t wrapped to (−π, π].
class Analytic : public Trajectory {
 public:
  explicit Analytic(double T = 5.0) : T_(T) {}
  std::string name() const override { return "analytic"; }
  double duration() const override { return T_; }
  FlatOutput evaluate(double t) const override {
    t = std::clamp(t, 0.0, T_);
    FlatOutput o;
    Eigen::Vector3d* d[5] = {&o.p, &o.v, &o.a, &o.j, &o.s};
    const double amp[3] = {1.5, 1.0, 0.4}, w[3] = {1.3, 0.9, 0.7}, ph[3] = {0.0, kPi / 2, 0.0};
    for (int r = 0; r < 5; ++r) {
      for (int ax = 0; ax < 3; ++ax) {
        (*d[r])(ax) = amp[ax] * std::pow(w[ax], r) * std::sin(w[ax] * t + ph[ax] + r * kPi / 2);
      }
    }
    o.p.z() += 1.0;
    o.heading = std::remainder(1.2 * t, 2 * kPi);
    o.headingRate = 1.2;
    return o;
  }

 private:
  double T_;
};

class TrajectoryFile : public ::testing::Test {
 protected:
  std::string path() {
    const std::string p =
        (std::filesystem::temp_directory_path() /
         ("ommpc_traj_" + std::to_string(::getpid()) + "_" + std::to_string(counter_++) + ".csv"))
            .string();
    files_.push_back(p);
    return p;
  }
  std::string write(const std::string& text) {
    const std::string p = path();
    std::ofstream(p) << text;
    return p;
  }
  void TearDown() override {
    for (const std::string& f : files_) std::filesystem::remove(f);
  }
  /// The file is rejected with a ConfigError whose message contains path + fragment.
  void expectError(const std::string& text, const std::string& fragment,
                   const TrajectoryFileOptions& o = {}) {
    const std::string p = write(text);
    try {
      readTrajectoryFile(p, o);
      ADD_FAILURE() << "no error for: " << fragment;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(p + fragment), std::string::npos)
          << "message: " << e.what() << "\nexpected: " << fragment;
    }
  }
  std::vector<std::string> files_;
  int counter_ = 0;
};

struct Errors {
  double p = 0, v = 0, a = 0, j = 0, s = 0, heading = 0, rate = 0;
};

Errors compare(const Trajectory& a, const Trajectory& b, int samples = 997) {
  Errors e;
  for (int k = 0; k <= samples; ++k) {
    const double t = a.duration() * k / samples;
    const FlatOutput x = a.evaluate(t), y = b.evaluate(t);
    e.p = std::max(e.p, (x.p - y.p).norm());
    e.v = std::max(e.v, (x.v - y.v).norm());
    e.a = std::max(e.a, (x.a - y.a).norm());
    e.j = std::max(e.j, (x.j - y.j).norm());
    e.s = std::max(e.s, (x.s - y.s).norm());
    e.heading = std::max(e.heading, std::abs(std::remainder(x.heading - y.heading, 2 * kPi)));
    e.rate = std::max(e.rate, std::abs(x.headingRate - y.headingRate));
  }
  return e;
}

TEST_F(TrajectoryFile, PositionsOnlyRoundTripReconstructsTheDerivatives) {
  const Analytic ref;
  TrajectoryFileColumns cols;
  cols.velocity = cols.acceleration = cols.jerk = cols.snap = cols.headingRate = false;
  Errors e[3];
  const double dts[3] = {0.1, 0.05, 0.01};
  for (int i = 0; i < 3; ++i) {
    const std::string p = path();
    writeTrajectoryFile(p, ref, dts[i], cols);
    const TrajectoryPtr tr = readTrajectoryFile(p);
    EXPECT_EQ(tr->name(), std::filesystem::path(p).filename().string());
    EXPECT_DOUBLE_EQ(tr->duration(), ref.duration());
    e[i] = compare(ref, *tr);
  }
  // Septic spline: the error of the r-th derivative is O(h^(8−r)); halving h from 0.1 s to
  // 0.05 s (where truncation, not rounding, dominates) gains at least 2^(7−r).
  EXPECT_GT(e[0].p / e[1].p, 128.0);
  EXPECT_GT(e[0].v / e[1].v, 64.0);
  EXPECT_GT(e[0].a / e[1].a, 32.0);
  EXPECT_GT(e[0].j / e[1].j, 16.0);
  EXPECT_GT(e[0].s / e[1].s, 8.0);
  // At h = 0.01 s.
  EXPECT_LT(e[2].p, 1e-12);
  EXPECT_LT(e[2].v, 1e-10);
  EXPECT_LT(e[2].a, 1e-8);
  EXPECT_LT(e[2].j, 1e-6);
  EXPECT_LT(e[2].s, 1e-3);
  EXPECT_LT(e[2].heading, 1e-12);  // unwrapped across the ±π jumps of the file
  EXPECT_LT(e[2].rate, 1e-10);
}

TEST_F(TrajectoryFile, MinSnapRoundTrip) {
  const MinSnapTrajectory ref;
  const std::string p = path();
  TrajectoryFileColumns cols;
  cols.velocity = cols.acceleration = cols.jerk = cols.snap = cols.heading = cols.headingRate =
      false;
  writeTrajectoryFile(p, ref, 0.01, cols);
  {
    std::ifstream in(p);
    std::string header;
    std::getline(in, header);
    EXPECT_EQ(header, "t,p.x,p.y,p.z");
  }
  const TrajectoryPtr tr = readTrajectoryFile(p);
  const Errors e = compare(ref, *tr);
  EXPECT_LT(e.p, 1e-9);
  EXPECT_LT(e.v, 1e-7);
  EXPECT_LT(e.a, 1e-5);
  EXPECT_LT(e.j, 1e-3);
  EXPECT_LT(e.s, 0.1);
}

TEST_F(TrajectoryFile, GivenDerivativesAreHonoured) {
  // All columns written: the rows give every derivative and the spline (degree 9, since snap is
  // given) reproduces each of them at the rows.
  const Analytic ref;
  const std::string p = path();
  writeTrajectoryFile(p, ref, 0.25);
  const TrajectoryPtr tr = readTrajectoryFile(p);
  for (int k = 0; k <= 20; ++k) {
    const double t = 0.25 * k;
    const FlatOutput x = ref.evaluate(t), y = tr->evaluate(t);
    EXPECT_LT((x.p - y.p).norm(), 1e-12);
    EXPECT_LT((x.v - y.v).norm(), 1e-11);
    EXPECT_LT((x.a - y.a).norm(), 1e-10);
    EXPECT_LT((x.j - y.j).norm(), 1e-9);
    EXPECT_LT((x.s - y.s).norm(), 1e-7);
    EXPECT_NEAR(y.headingRate, 1.2, 1e-10);
  }
  // Inconsistent on purpose: v given as something other than dp/dt is still returned at the
  // rows, and between rows v remains the derivative of p.
  std::ostringstream s;
  s.precision(17);
  s << "t,x,y,z,vx,vy,vz\n";
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Eigen::Vector3d> v(6);
  for (int k = 0; k < 6; ++k) {
    v[k] = Eigen::Vector3d(u(rng), u(rng), u(rng));
    s << 0.5 * k << "," << 0.1 * k << ",0,1," << v[k].x() << "," << v[k].y() << "," << v[k].z()
      << "\n";
  }
  const std::string q = write(s.str());
  const TrajectoryPtr tv = readTrajectoryFile(q);
  for (int k = 0; k < 6; ++k) {
    EXPECT_LT((tv->evaluate(0.5 * k).v - v[k]).norm(), 1e-12);
    EXPECT_LT((tv->evaluate(0.5 * k).p - Eigen::Vector3d(0.1 * k, 0, 1)).norm(), 1e-12);
  }
  const double h = 1e-6;
  for (double t = 0.1; t < 2.5; t += 0.13) {
    const Eigen::Vector3d fd = (tv->evaluate(t + h).p - tv->evaluate(t - h).p) / (2 * h);
    EXPECT_LT((fd - tv->evaluate(t).v).norm(), 1e-6);
  }
}

TEST_F(TrajectoryFile, ReproducesCubicsAtIrregularTimesAndInterpolatesByTime) {
  // p(t) = c0 + c1 t + c2 t² + c3 t³ sampled at irregular times: the spline is that cubic.
  const Eigen::Vector3d c0(1, -2, 3), c1(0.5, 0.2, -1), c2(-0.3, 0.1, 0.4), c3(0.05, -0.02, 0.1);
  auto at = [&](double t) { return Eigen::Vector3d(c0 + c1 * t + c2 * t * t + c3 * t * t * t); };
  const double times[] = {0.0, 0.1, 0.35, 0.4, 1.0, 1.7, 1.75, 2.5, 3.0, 3.9, 4.0, 5.2, 6.0};
  std::ostringstream s;
  s.precision(17);
  s << "# irregular samples of a cubic\r\n\r\nTIME , PX,PY,PZ\r\n";
  for (double t : times)
    s << t << ", " << at(t).x() << "," << at(t).y() << "," << at(t).z() << "\r\n";
  const TrajectoryPtr tr = readTrajectoryFile(write(s.str()));
  EXPECT_DOUBLE_EQ(tr->duration(), 6.0);
  for (double t = 0.0; t <= 6.0; t += 0.0371) {
    const FlatOutput o = tr->evaluate(t);
    EXPECT_LT((o.p - at(t)).norm(), 1e-9) << t;
    EXPECT_LT((o.v - (c1 + 2 * c2 * t + 3 * c3 * t * t)).norm(), 1e-8) << t;
    EXPECT_LT((o.a - (2 * c2 + 6 * c3 * t)).norm(), 1e-7) << t;
    EXPECT_LT((o.j - 6 * c3).norm(), 1e-6) << t;
    EXPECT_LT(o.s.norm(), 1e-5) << t;
    EXPECT_EQ(o.heading, 0.0);
  }
}

TEST_F(TrajectoryFile, TimesAreShiftedToStartAtZeroAndClamped) {
  const std::string p =
      write("t,x,y,z,heading\n5,0,0,1,0\n5.5,1,0,1,0.1\n6,2,0,1,0.2\n7,3,1,1,0.3\n");
  const TrajectoryPtr tr = readTrajectoryFile(p);
  EXPECT_DOUBLE_EQ(tr->duration(), 2.0);
  EXPECT_LT((tr->evaluate(0.0).p - Eigen::Vector3d(0, 0, 1)).norm(), 1e-12);
  EXPECT_LT((tr->evaluate(1.0).p - Eigen::Vector3d(2, 0, 1)).norm(), 1e-12);
  EXPECT_NEAR(tr->evaluate(0.5).heading, 0.1, 1e-12);
  for (double d : {1e-9, 1.0, 100.0}) {
    const FlatOutput a = tr->evaluate(-d), b = tr->evaluate(0.0);
    EXPECT_EQ(a.p, b.p);
    EXPECT_EQ(a.v, b.v);
    EXPECT_EQ(a.heading, b.heading);
    const FlatOutput c = tr->evaluate(2.0 + d), e = tr->evaluate(2.0);
    EXPECT_EQ(c.p, e.p);
    EXPECT_EQ(c.s, e.s);
  }
  // Between rows: consistent derivatives (finite differences), any time resolves.
  const double h = 1e-6;
  for (double t = 0.01; t < 2.0; t += 0.049) {
    const FlatOutput m = tr->evaluate(t - h), o = tr->evaluate(t), q = tr->evaluate(t + h);
    EXPECT_LT(((q.p - m.p) / (2 * h) - o.v).norm(), 1e-5 * (1 + o.v.norm()));
    EXPECT_LT(((q.a - m.a) / (2 * h) - o.j).norm(), 1e-4 * (1 + o.j.norm()));
    EXPECT_NEAR((q.heading - m.heading) / (2 * h), o.headingRate, 1e-5);
  }
}

TEST_F(TrajectoryFile, ErrorsNameTheFileTheLineAndTheProblem) {
  // Unreadable.
  for (const std::string& bad : {std::string("/nonexistent/dir/traj.csv"),
                                 std::filesystem::temp_directory_path().string()}) {
    try {
      readTrajectoryFile(bad);
      ADD_FAILURE() << bad;
    } catch (const ConfigError& e) {
      EXPECT_EQ(std::string(e.what()).rfind(bad + ": cannot", 0), 0u) << e.what();
    }
  }
  expectError("", ": no header line");
  expectError("# only a comment\n", ": no header line");
  // Columns.
  expectError("x,y,z\n0,0,0\n1,1,1\n", ":1: missing required column 't'");
  expectError("# c\nt,x,y\n0,0,0\n1,1,1\n", ":2: missing required column(s) 'p.z'");
  expectError("t,x,y,z,p.x\n0,0,0,0,0\n1,1,1,1,1\n",
              ":1: duplicate column: 'x' and 'p.x' both give p.x");
  expectError("t,x,y,z,x\n0,0,0,0,0\n1,1,1,1,1\n", ":1: header: duplicate column 'x'");
  expectError("t,x,y,z,vx,vy\n0,0,0,0,0,0\n1,1,1,1,1,1\n",
              ":1: velocity columns must come as a complete set of three; missing 'v.z'");
  expectError("t,x,y,z,vel\n0,0,0,0,0\n1,1,1,1,1\n", ":1: unknown column 'vel'");
  expectError("t,x,,z\n0,0,0,0\n1,1,1,1\n", ":1: header: column 3 has no name");
  expectError("t,x,y,z,yaw_rate\n0,0,0,0,0\n1,1,1,1,1\n", ":1: column 'yaw_rate' needs a heading");
  // Fields.
  expectError("t,x,y,z\n0,0,0,0\n1,1,1\n", ":3: 3 field(s), expected 4");
  expectError("t,x,y,z\n0,0,0,0\n1,1,1,1,1\n", ":3: 5 field(s), expected 4");
  expectError("t,x,y,z\n0,0,0,0\n\n1,1,abc,1\n", ":4: column 'y': 'abc' is not a number");
  expectError("t,x,y,z\n0,0,0,0\n1,1,1.5.2,1\n", ":3: column 'y': '1.5.2' is not a number");
  expectError("t,x,y,z\n0,0,0,0\n1,1,,1\n", ":3: column 'y' is empty");
  expectError("t,x,y,z\n0,0,0,0\n1,nan,1,1\n", ":3: column 'x': 'nan' is not finite");
  expectError("t,x,y,z\n0,0,0,0\n1,1,-inf,1\n", ":3: column 'y': '-inf' is not finite");
  expectError("t,x,y,z\n0,0,0,0\n1,1,1e999,1\n", ":3: column 'y': '1e999' is out of the range");
  // Rows.
  expectError("t,x,y,z\n0,0,0,0\n", ": 1 data row(s); at least 2 are needed");
  expectError("t,x,y,z\n", ": 0 data row(s); at least 2 are needed");
  expectError("t,x,y,z\n0,0,0,0\n0.1,0,0,0\n0.3,0,0,0\n0.3,1,1,1\n",
              ":5: time 0.3 is not after the previous row's 0.3");
  expectError("t,x,y,z\n0,0,0,0\n0.2,0,0,0\n0.1,1,1,1\n",
              ":4: time 0.1 is not after the previous row's 0.2");
  // Writer.
  const Analytic ref;
  EXPECT_THROW(writeTrajectoryFile(path(), ref, 0.0), ConfigError);
  EXPECT_THROW(writeTrajectoryFile(path(), ref, std::nan("")), ConfigError);
  EXPECT_THROW(writeTrajectoryFile(path(), Analytic(0.0), 0.1), ConfigError);
  try {
    writeTrajectoryFile("/nonexistent/dir/out.csv", ref, 0.1);
    ADD_FAILURE();
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("/nonexistent/dir/out.csv: cannot open", 0), 0u)
        << e.what();
  }
}

TEST_F(TrajectoryFile, ThrustIsCheckedAgainstTheVehicleInItsFrame) {
  // Row 4 (line 5) asks for 40 m/s² upwards: ‖a − g‖ = 49.81 > 39.
  const std::string high =
      "t,x,y,z,ax,ay,az\n0,0,0,1,0,0,0\n0.5,0,0,1,0,0,0\n1,0,0,1,0,0,0\n1.5,0,0,1,0,0,40\n"
      "2,0,0,1,0,0,0\n";
  expectError(high,
              ":5: thrust reference |a - g| = 49.81 m/s^2 is outside the vehicle's range "
              "[0.5, 39]");
  // Free fall in ENU (a = g): zero thrust, below thrustMin, on line 3.
  const std::string fall =
      "t,x,y,z,a.x,a.y,a.z\n0,0,0,1,0,0,0\n0.5,0,0,1,0,0,-9.81\n1,0,0,1,0,0,0\n";
  expectError(fall, ":3: thrust reference |a - g| = 0 m/s^2");
  // In NED, g = (0, 0, +9.81): the same row is 2 g, fine; a = (0, 0, 9.81) is free fall.
  TrajectoryFileOptions ned;
  ned.vehicle.frame = models::FrameConvention::NedFrd;
  EXPECT_NO_THROW(readTrajectoryFile(write(fall), ned));
  expectError("t,x,y,z,a.x,a.y,a.z\n0,0,0,1,0,0,0\n0.5,0,0,1,0,0,9.81\n1,0,0,1,0,0,0\n",
              ":3: thrust reference |a - g| = 0 m/s^2", ned);
  // Switched off, or with looser limits, the same files are accepted.
  TrajectoryFileOptions off;
  off.checkThrust = false;
  EXPECT_NO_THROW(readTrajectoryFile(write(high), off));
  TrajectoryFileOptions loose;
  loose.vehicle.thrustMax = 60.0;
  EXPECT_NO_THROW(readTrajectoryFile(write(high), loose));
  // A position jump between rows: the reconstructed acceleration is checked too.
  const std::string jump =
      "t,x,y,z\n0,0,0,1\n0.1,0,0,1\n0.2,0,0,1\n0.3,1,0,1\n0.4,1,0,1\n0.5,1,0,1\n";
  const std::string p = write(jump);
  try {
    readTrajectoryFile(p);
    ADD_FAILURE();
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(p + ":", 0), 0u) << e.what();
    EXPECT_NE(std::string(e.what()).find("thrust reference"), std::string::npos) << e.what();
  }
  // Bad vehicle parameters are reported as such.
  TrajectoryFileOptions bad;
  bad.vehicle.thrustMax = 1.0;
  EXPECT_THROW(readTrajectoryFile(write(jump), bad), ConfigError);
}

TEST_F(TrajectoryFile, TheExampleFileReadsAndEvaluateDoesNotAllocate) {
  const std::filesystem::path file =
      std::filesystem::path(__FILE__).parent_path().parent_path().parent_path() / "examples" /
      "trajectories" / "figure-eight.csv";
  const TrajectoryPtr tr = readTrajectoryFile(file.string());
  EXPECT_EQ(tr->name(), "figure-eight.csv");
  EXPECT_GT(tr->duration(), 1.0);
  const long before = g_allocations.load();
  double sum = 0.0;
  for (int k = 0; k < 1000; ++k) {
    const FlatOutput o = tr->evaluate(tr->duration() * k / 999.0);
    sum += o.p.x() + o.s.z() + o.headingRate;
  }
  EXPECT_EQ(g_allocations.load(), before);
  const MinSnapTrajectory ms;
  const long mid = g_allocations.load();
  EXPECT_GT(mid, before);  // the counter works (the min-snap construction allocates)
  for (int k = 0; k < 1000; ++k) sum += ms.evaluate(ms.duration() * k / 999.0).j.y();
  EXPECT_EQ(g_allocations.load(), mid);
  EXPECT_TRUE(std::isfinite(sum));
}

}  // namespace
}  // namespace ommpc::reference
