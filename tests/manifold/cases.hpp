#pragma once
// Test cases (manifold + points near its chart boundary) shared by the manifold tests.
#include <numbers>

#include "manifold/manifold_suite.hpp"

namespace ommpc::testing {

inline constexpr double kPi = std::numbers::pi;

inline Eigen::AlignedBox2d box(double lo, double hi) {
  return Eigen::AlignedBox2d(Eigen::Vector2d(lo, lo), Eigen::Vector2d(hi, hi));
}

// z = 3 sin(x) cos(1.5 y) + 0.2 x y: slopes up to ~5 (79°).
inline std::shared_ptr<const SurfaceFunction> steepSurface() {
  return std::make_shared<FunctionSurface>(
      [](const Eigen::Vector2d& p) {
        return 3 * std::sin(p.x()) * std::cos(1.5 * p.y()) + 0.2 * p.x() * p.y();
      },
      [](const Eigen::Vector2d& p) {
        return Eigen::Vector2d(3 * std::cos(p.x()) * std::cos(1.5 * p.y()) + 0.2 * p.y(),
                               -4.5 * std::sin(p.x()) * std::sin(1.5 * p.y()) + 0.2 * p.x());
      },
      [](const Eigen::Vector2d& p) {
        Eigen::Matrix2d H;
        const double xy = -4.5 * std::cos(p.x()) * std::sin(1.5 * p.y()) + 0.2;
        H << -3 * std::sin(p.x()) * std::cos(1.5 * p.y()), xy, xy,
            -6.75 * std::sin(p.x()) * std::cos(1.5 * p.y());
        return H;
      },
      box(-4.0, 4.0), "steep");
}

struct R3Case {
  using M = R3;
  static M make() { return M(); }
  static auto boundary(const M& m, std::mt19937_64& rng) {
    return shellTangents(m, rng, 100.0, 50);
  }
  static constexpr double kBoundaryTol = 1e-12;
};

struct RXCase {
  using M = RX;
  static M make() { return M(5); }
  static auto boundary(const M& m, std::mt19937_64& rng) {
    return shellTangents(m, rng, 100.0, 50);
  }
  static constexpr double kBoundaryTol = 1e-12;
};

struct SO2Case {
  using M = SO2;
  static M make() { return M(); }
  static auto boundary(const M& m, std::mt19937_64& rng) {
    auto out = shellTangents(m, rng, kPi - 1e-9, 50);
    auto more = shellTangents(m, rng, kPi - 1e-3, 50);
    out.insert(out.end(), more.begin(), more.end());
    return out;
  }
  static constexpr double kBoundaryTol = 1e-12;
};

struct SO3Case {
  using M = SO3;
  static M make() { return M(); }
  static auto boundary(const M& m, std::mt19937_64& rng) {
    auto out = shellTangents(m, rng, kPi - 1e-6, 100);
    auto more = shellTangents(m, rng, kPi - 1e-3, 100);
    out.insert(out.end(), more.begin(), more.end());
    return out;
  }
  static constexpr double kBoundaryTol = 1e-9;
};

struct S2Case {
  using M = S2;
  static M make() { return M(); }
  static auto boundary(const M& m, std::mt19937_64& rng) {
    // Near-antipodal targets, also from both poles and the equator where the basis switches.
    auto out = shellTangents(m, rng, kPi - 1e-6, 100);
    auto more = shellTangents(m, rng, kPi - 1e-3, 100);
    out.insert(out.end(), more.begin(), more.end());
    for (const Eigen::Vector3d& p : {Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0, 0, -1),
                                     Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0.6, 0.8, 0)}) {
      for (const auto& [x, d] : shellTangents(m, rng, kPi - 1e-6, 20)) {
        (void)x;
        out.emplace_back(UnitVector3::fromVector(p), d);
      }
    }
    return out;
  }
  // Near the antipode the chart is ill-conditioned: a rounding error ε in the point moves δ by
  // about ε/(π − |δ|), i.e. ~1e-10 rad at π − 1e-6.
  static constexpr double kBoundaryTol = 1e-8;
};

// Steps that end within 1e-9 of the domain's edge, on the steep surface.
template <class M>
std::vector<std::pair<Surface::Point, Surface::Tangent>> surfaceEdge(const M& m,
                                                                     std::mt19937_64& rng) {
  std::vector<std::pair<Surface::Point, Surface::Tangent>> out;
  const Eigen::AlignedBox2d b = m.function().domainBox();
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < 100; ++i) {
    const auto x = m.random(rng);
    Eigen::Vector2d target(b.min().x() + u(rng) * b.sizes().x(),
                           b.min().y() + u(rng) * b.sizes().y());
    if (i % 4 == 0) target.x() = b.max().x() - 1e-9;
    if (i % 4 == 1) target.x() = b.min().x() + 1e-9;
    if (i % 4 == 2) target.y() = b.max().y() - 1e-9;
    if (i % 4 == 3) target.y() = b.min().y() + 1e-9;
    out.emplace_back(x, target - x.xy());
  }
  return out;
}

struct HillsCase {
  using M = Surface;
  static M make() { return M(makeHillsSurface(1.5, 8.0, 10.0, box(-20.0, 20.0))); }
  static auto boundary(const M& m, std::mt19937_64& rng) { return surfaceEdge(m, rng); }
  static constexpr double kBoundaryTol = 1e-12;
};

struct SteepCase {
  using M = Surface;
  static M make() { return M(steepSurface()); }
  static auto boundary(const M& m, std::mt19937_64& rng) { return surfaceEdge(m, rng); }
  static constexpr double kBoundaryTol = 1e-12;
};

}  // namespace ommpc::testing
