// Property: whatever the settings, state and reference, OnManifoldMpc::step either throws an
// ommpc::Error (invalid input: NaN, a point off the manifold, a reference the model cannot
// propagate) or returns a finite command within [u_min, u_max]; a NaN anywhere in the input must
// throw, and Solved must come with finite predictions and plan. Random and extreme settings
// (weights 1e-12..1e12, finite / one-sided / absent / equal bounds, N = 1..40, Δt from 1e-9 s to
// 1e6 s, every solver kind), states up to 1e300 away, random attitudes, for the quadrotor and
// the ground vehicle.
//
// OMMPC_PROPERTY_STEPS sets the number of steps (default 20000, split between the two models);
// OMMPC_PROPERTY_SEED the seed.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <ommpc/manifold/surface.hpp>
#include <ommpc/models/ground_vehicle.hpp>
#include <ommpc/models/instances.hpp>
#include <ommpc/models/quadrotor.hpp>
#include <random>
#include <string>
#include <vector>

namespace ommpc {
namespace {

using Rng = std::mt19937_64;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

long envLong(const char* name, long fallback) {
  const char* v = std::getenv(name);
  if (!v || !*v) return fallback;
  char* end = nullptr;
  const long n = std::strtol(v, &end, 10);
  return (end && *end == '\0' && n > 0) ? n : fallback;
}

double uniform(Rng& rng, double a, double b) {
  return std::uniform_real_distribution<double>(a, b)(rng);
}
bool chance(Rng& rng, double p) {
  return uniform(rng, 0.0, 1.0) < p;
}
double normal(Rng& rng) {
  return std::normal_distribution<double>(0.0, 1.0)(rng);
}
int pick(Rng& rng, int n) {
  return std::uniform_int_distribution<int>(0, n - 1)(rng);
}
/// A magnitude: mostly ordinary, sometimes anything from 1e-3 to 1e300.
double magnitude(Rng& rng) {
  if (chance(rng, 0.6)) return uniform(rng, 0.0, 3.0);
  return std::pow(10.0, uniform(rng, -3.0, 300.0));
}

template <int n>
Eigen::Matrix<double, n, n> randomWeight(Rng& rng) {
  Eigen::Matrix<double, n, n> W;
  switch (pick(rng, 4)) {
    case 0: {  // independent diagonal entries over 24 decades
      Eigen::Matrix<double, n, 1> d;
      for (int i = 0; i < n; ++i) d[i] = std::pow(10.0, uniform(rng, -12.0, 12.0));
      W = d.asDiagonal();
      break;
    }
    case 1:  // one scale
      W = std::pow(10.0, uniform(rng, -12.0, 12.0)) * Eigen::Matrix<double, n, n>::Identity();
      break;
    case 2: {  // dense, well conditioned, scaled
      Eigen::Matrix<double, n, n> L;
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) L(i, j) = normal(rng);
      W = L * L.transpose() + 0.5 * Eigen::Matrix<double, n, n>::Identity();
      W = (0.5 * (W + W.transpose())).eval() * std::pow(10.0, uniform(rng, -6.0, 6.0));
      break;
    }
    default:
      W.setIdentity();
  }
  return W;
}

/// Bounds: finite interval, equal, one-sided, none; sometimes invalid (invalid = true).
template <int m>
void randomBounds(Rng& rng, const Eigen::Matrix<double, m, 1>& lo,
                  const Eigen::Matrix<double, m, 1>& hi, Eigen::Matrix<double, m, 1>& uMin,
                  Eigen::Matrix<double, m, 1>& uMax, bool& invalid) {
  for (int i = 0; i < m; ++i) {
    switch (pick(rng, 7)) {
      case 0:
      case 1:
        uMin[i] = lo[i];
        uMax[i] = hi[i];
        break;
      case 2:
        uMin[i] = uMax[i] = uniform(rng, lo[i], hi[i]);
        break;
      case 3:
        uMin[i] = lo[i];
        uMax[i] = kInf;
        break;
      case 4:
        uMin[i] = -kInf;
        uMax[i] = hi[i];
        break;
      case 5:
        uMin[i] = -kInf;
        uMax[i] = kInf;
        break;
      default: {  // huge finite interval
        const double a = std::pow(10.0, uniform(rng, 0.0, 300.0));
        uMin[i] = -a;
        uMax[i] = a * uniform(rng, 0.5, 1.0);
      }
    }
  }
  if (chance(rng, 0.03)) {
    invalid = true;
    const int i = pick(rng, m);
    switch (pick(rng, 5)) {
      case 0:
        uMin[i] = uMax[i] = kInf;
        break;
      case 1:
        uMin[i] = uMax[i] = -kInf;
        break;
      case 2:
        uMin[i] = kNaN;
        break;
      case 3:
        uMax[i] = kNaN;
        break;
      default:
        uMin[i] = 2.0;
        uMax[i] = 1.0;
    }
  }
}

template <class S>
void randomSettings(Rng& rng, typename OnManifoldMpc<S>::Settings& s, const typename S::Input& lo,
                    const typename S::Input& hi, bool& invalid) {
  constexpr int n = S::State::kDim, m = S::kInputDim;
  s.horizon = 1 + pick(rng, 40);
  if (chance(rng, 0.35)) {  // ordinary settings (identity weights, the model's bounds, 10 ms)
    s.uMin = lo;
    s.uMax = hi;
    return;
  }
  static constexpr double dts[] = {1e-9, 1e-4, 0.005, 0.01, 0.05, 0.2, 1.0, 100.0, 1e6};
  s.dt = dts[pick(rng, 9)];
  s.Q = randomWeight<n>(rng);
  s.R = randomWeight<m>(rng);
  s.P = chance(rng, 0.5) ? s.Q : randomWeight<n>(rng);
  randomBounds<m>(rng, lo, hi, s.uMin, s.uMax, invalid);
  s.defect = chance(rng, 0.8) ? DefectHandling::Exact : DefectHandling::Off;
  s.discretization = chance(rng, 0.5) ? Discretization::Euler : Discretization::Midpoint;
  static constexpr JacobianMethod methods[] = {JacobianMethod::Best, JacobianMethod::Best,
                                               JacobianMethod::AutoDiff, JacobianMethod::Numeric};
  s.jacobians = methods[pick(rng, 4)];
  static constexpr qp::SolverKind kinds[] = {qp::SolverKind::Auto, qp::SolverKind::ActiveSet,
                                             qp::SolverKind::InteriorPoint};
  s.solver.kind = kinds[pick(rng, 3)];
  if (chance(rng, 0.2)) s.solver.maxIterations = 1 + pick(rng, 30);
  if (chance(rng, 0.2)) s.solver.tolerance = std::pow(10.0, uniform(rng, -12.0, -3.0));
  s.solver.validateInput = chance(rng, 0.8);
  s.warmStart = chance(rng, 0.7);
}

// ---- the two models: random points and inputs, with an injected defect now and then -------

struct QuadrotorCase {
  using S = models::Quadrotor;
  S sys;
  static const char* name() { return "quadrotor"; }
  S::Input lo() const { return sys.inputLowerBound(); }
  S::Input hi() const { return sys.inputUpperBound(); }
  /// A point; `defect` asks for an invalid one (NaN, non-unit quaternion, non-orthonormal
  /// matrix), whose construction or use must throw.
  S::Point point(Rng& rng, bool defect) const {
    S::Point x = sys.manifold().identity();
    Eigen::Vector3d p(normal(rng), normal(rng), normal(rng)),
        v(normal(rng), normal(rng), normal(rng));
    x.get<"p">() = magnitude(rng) * p;
    x.get<"v">() = magnitude(rng) * v;
    x.get<"R">() = Rotation::random(rng);
    if (defect) {
      switch (pick(rng, 5)) {
        case 0:
          x.get<"p">()[pick(rng, 3)] = kNaN;
          break;
        case 1:
          x.get<"v">()[pick(rng, 3)] = chance(rng, 0.5) ? kInf : kNaN;
          break;
        case 2:  // a matrix that is not orthonormal: the factory throws
          x.get<"R">() = Rotation::fromMatrix(x.get<"R">().matrix() * 1.01);
          break;
        case 3:  // zero quaternion smuggled in through the unchecked constructor
          x.get<"R">() = Rotation::fromUnitQuaternionUnchecked(Eigen::Quaterniond(0, 0, 0, 0));
          break;
        default:
          x.get<"R">() = Rotation::fromUnitQuaternionUnchecked(Eigen::Quaterniond(kNaN, 0, 0, 1));
      }
    }
    return x;
  }
  S::Input input(Rng& rng) const {
    S::Input u = sys.hoverInput();
    for (int i = 0; i < 4; ++i) u[i] += (chance(rng, 0.995) ? 1.0 : magnitude(rng)) * normal(rng);
    return u;
  }
};

struct GroundVehicleCase {
  using S = models::GroundVehicle;
  S sys;
  explicit GroundVehicleCase(Surface s) : sys(std::move(s)) {}
  static const char* name() { return "ground vehicle"; }
  S::Input lo() const { return S::Input(-2.0, -1.5); }
  S::Input hi() const { return S::Input(3.0, 1.5); }
  S::Point point(Rng& rng, bool defect) const {
    const Eigen::Vector2d xy(magnitude(rng) * normal(rng), magnitude(rng) * normal(rng));
    const double psi = chance(rng, 0.9) ? uniform(rng, -4.0, 4.0) : magnitude(rng) * normal(rng);
    S::Point x(sys.surface().point(xy), Angle::fromRadians(psi));  // DomainError off a box
    if (defect) {
      switch (pick(rng, 3)) {
        case 0:
          x.get<"p">() = SurfacePoint::fromPositionUnchecked(Eigen::Vector3d(kNaN, 0.0, 0.0));
          break;
        case 1: {  // above the surface: z != F(x, y)
          const Eigen::Vector3d p = x.get<"p">().position();
          x.get<"p">() = SurfacePoint::fromPositionUnchecked(
              p + Eigen::Vector3d(0, 0, 1.0 + 0.01 * std::abs(p.z())));
          break;
        }
        default:
          x.get<"R">() = Angle::fromRadiansUnchecked(kNaN);
      }
    }
    return x;
  }
  S::Input input(Rng& rng) const {
    S::Input u(uniform(rng, -1.0, 2.0), uniform(rng, -1.0, 1.0));
    if (chance(rng, 0.01)) u[pick(rng, 2)] = magnitude(rng) * normal(rng);
    return u;
  }
};

struct Tally {
  long steps = 0, solved = 0, fallback = 0, threwInvalid = 0, threwOther = 0, badSettings = 0;
  long controllers = 0;
  std::map<std::string, long> otherErrors;  ///< ommpc errors on valid input, by message head
  std::map<std::string, long> failures;     ///< why the safe command was used, by message
};

/// Runs `steps` steps over controllers with random settings; every outcome is checked.
template <class Case>
void runProperty(const Case& c, long steps, Rng& rng, Tally& t) {
  using S = typename Case::S;
  using Mpc = OnManifoldMpc<S>;
  using Point = typename S::Point;
  using Input = typename S::Input;
  const auto& M = c.sys.manifold();
  while (t.steps < steps) {
    typename Mpc::Settings set;
    bool invalidSettings = false;
    randomSettings<S>(rng, set, c.lo(), c.hi(), invalidSettings);
    std::unique_ptr<Mpc> mpc;
    try {
      mpc = std::make_unique<Mpc>(c.sys, set);
    } catch (const ConfigError&) {
      ASSERT_TRUE(invalidSettings) << "valid settings rejected";
      ++t.badSettings;
      continue;
    }
    ASSERT_FALSE(invalidSettings) << "invalid bounds accepted";
    ++t.controllers;
    const int N = set.horizon;
    std::vector<Point> xd(N + 1);
    std::vector<Input> ud(N);
    Point x = M.identity();
    bool haveX = false;
    const int episode = 1 + pick(rng, 60);
    for (int e = 0; e < episode && t.steps < steps; ++e, ++t.steps) {
      const bool defect = chance(rng, 0.03);
      const int where = pick(rng, 3);  // 0: the state, 1: a reference state, 2: a ref. input
      bool threw = false;
      try {
        // The state: the previous closed-loop state or a fresh draw.
        if (!haveX || chance(rng, 0.3)) x = c.point(rng, false);
        if (defect && where == 0) x = c.point(rng, true);
        // The reference: a rollout of the model, a constant, or independent points.
        const int kind = pick(rng, 3);
        xd[0] = c.point(rng, false);
        const Input u0 = c.input(rng);
        for (int k = 0; k < N; ++k) {
          ud[k] = kind == 0 ? u0 : c.input(rng);
          if (kind == 0) {
            try {
              xd[k + 1] = discreteStep(c.sys, xd[k], ud[k], set.dt, set.discretization);
            } catch (const Error&) {
              xd[k + 1] = xd[k];  // the model cannot propagate it: hold
            }
          } else {
            xd[k + 1] = kind == 1 ? xd[0] : c.point(rng, false);
          }
        }
        if (defect && where == 1) xd[pick(rng, N + 1)] = c.point(rng, true);
        if (defect && where == 2) ud[pick(rng, N)][pick(rng, S::kInputDim)] = kNaN;
      } catch (const Error&) {
        // drawing an invalid point threw already (a factory) or the draw left a surface's domain
        haveX = false;
        continue;
      }
      const typename Mpc::Result* r = nullptr;
      try {
        r = &mpc->step(x, xd, ud);
      } catch (const Error& err) {
        threw = true;
        if (!defect) ++t.otherErrors[std::string(err.what()).substr(0, 40)];
      } catch (const std::exception& ex) {
        FAIL() << "step threw a non-ommpc exception: " << ex.what();
      }
      if (threw) {
        (defect ? t.threwInvalid : t.threwOther) += 1;
        haveX = false;
        continue;
      }
      ASSERT_FALSE(defect) << "a NaN / off-manifold input returned a command instead of throwing";
      ASSERT_TRUE(r->u.allFinite()) << c.name() << ": non-finite command, status "
                                    << qp::toString(r->status) << " (" << r->message << ")";
      ASSERT_TRUE((r->u.array() >= set.uMin.array()).all() &&
                  (r->u.array() <= set.uMax.array()).all())
          << c.name() << ": command outside [u_min, u_max]: " << r->u.transpose();
      if (r->status == qp::Status::Solved) {
        ASSERT_FALSE(r->fallback);
        ++t.solved;
        for (const auto& p : r->predicted)
          ASSERT_TRUE(M.ambient(p).allFinite()) << c.name() << ": Solved, non-finite prediction";
        for (const auto& u : r->plan) ASSERT_TRUE(u.allFinite()) << c.name() << ": Solved plan";
      } else {
        ASSERT_TRUE(r->fallback);
        ++t.fallback;
        ++t.failures[std::string(qp::toString(r->status)) + ": " + r->message];
      }
      // Close the loop with the command (an error here: start from a fresh state).
      try {
        x = discreteStep(c.sys, x, r->u, set.dt, set.discretization);
        haveX = true;
      } catch (const Error&) {
        haveX = false;
      }
    }
  }
}

void report(const char* name, const Tally& t, double seconds) {
  std::printf(
      "[property] %s: %ld steps, %ld controllers (%ld settings rejected), %ld solved, %ld safe "
      "commands, %ld invalid inputs thrown, %ld other ommpc errors; %.1f s\n",
      name, t.steps, t.controllers, t.badSettings, t.solved, t.fallback, t.threwInvalid,
      t.threwOther, seconds);
  for (const auto& [head, count] : t.otherErrors)
    std::printf("[property]   %6ld x %s...\n", count, head.c_str());
  for (const auto& [why, count] : t.failures)
    std::printf("[property]   %6ld x safe command, %s\n", count, why.c_str());
}

TEST(ControllerProperty, CommandIsAlwaysFiniteQuadrotor) {
  const long steps = envLong("OMMPC_PROPERTY_STEPS", 20000);
  Rng rng(static_cast<std::uint64_t>(envLong("OMMPC_PROPERTY_SEED", 20240601)));
  Tally t;
  const auto t0 = std::chrono::steady_clock::now();
  runProperty(QuadrotorCase{}, (steps + 1) / 2, rng, t);
  report("quadrotor", t,
         std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  EXPECT_GT(t.solved, 0);
  EXPECT_GT(t.fallback, 0);
  EXPECT_GT(t.threwInvalid, 0);
}

TEST(ControllerProperty, CommandIsAlwaysFiniteGroundVehicle) {
  const long steps = envLong("OMMPC_PROPERTY_STEPS", 20000);
  Rng rng(static_cast<std::uint64_t>(envLong("OMMPC_PROPERTY_SEED", 20240601)) + 1);
  const Eigen::AlignedBox2d whole = FunctionSurface::wholePlane();
  const std::vector<Surface> surfaces = {Surface(makePlaneSurface(0.0, 0.0, 0.0, whole)),
                                         Surface(makePlaneSurface(1.0, 0.4, -0.3, whole)),
                                         Surface(makeHillsSurface(2.0, 15.0, 11.0, whole))};
  Tally t;
  const auto t0 = std::chrono::steady_clock::now();
  const long per = steps / 2 / static_cast<long>(surfaces.size()) + 1;
  for (std::size_t i = 0; i < surfaces.size(); ++i) {
    runProperty(GroundVehicleCase(surfaces[i]), per * static_cast<long>(i + 1), rng, t);
  }
  report("ground vehicle", t,
         std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  EXPECT_GT(t.solved, 0);
  EXPECT_GT(t.threwInvalid, 0);
}

}  // namespace
}  // namespace ommpc
