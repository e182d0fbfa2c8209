#pragma once
/// \file so2.hpp
/// SO(2) (paper Table I, Appendix C): a planar rotation stored as its angle wrapped to (−π, π].
/// x ⊞ δ = wrap(x + δ), y ⊟ x = wrap(y − x), x ⊕ v = wrap(x + v), G_x = G_f = 1.
#include <Eigen/Core>
#include <cmath>
#include <numbers>
#include <random>
#include <string_view>

#include "ommpc/errors.hpp"

namespace ommpc {

/// Wraps an angle to (−π, π].
inline double wrapAngle(double a) {
  double r = std::remainder(a, 2.0 * std::numbers::pi);  // in [−π, π]
  if (r <= -std::numbers::pi) r += 2.0 * std::numbers::pi;
  return r;
}

/// A point of SO(2): an angle in (−π, π].
class Angle {
 public:
  Angle() = default;
  /// Any finite angle; it is wrapped. Throws NonFiniteError otherwise.
  static Angle fromRadians(double a) {
    if (!std::isfinite(a)) throw NonFiniteError("Angle::fromRadians: angle is not finite");
    return Angle(wrapAngle(a));
  }
  static Angle fromRadiansUnchecked(double a) { return Angle(wrapAngle(a)); }
  double radians() const { return a_; }
  /// The 2×2 rotation matrix.
  Eigen::Matrix2d matrix() const {
    const double c = std::cos(a_), s = std::sin(a_);
    return (Eigen::Matrix2d() << c, -s, s, c).finished();
  }

 private:
  explicit Angle(double a) : a_(a) {}
  double a_ = 0.0;
};

struct SO2 {
  using Point = Angle;
  static constexpr int kDim = 1;
  static constexpr int kFlowDim = 1;
  static constexpr int kAmbientDim = 2;
  using Tangent = Eigen::Matrix<double, 1, 1>;
  using Flow = Eigen::Matrix<double, 1, 1>;
  using Ambient = Eigen::Matrix<double, 2, 1>;
  using Jacobian = Eigen::Matrix<double, 1, 1>;
  static constexpr double kChartRadius = std::numbers::pi;
  static constexpr std::string_view kTypeName = "SO(2)";
  static constexpr std::string_view kFlowMeaning = "the angular rate (rad/s) of the angle";

  int dim() const { return 1; }
  int flowDim() const { return 1; }
  double chartRadius() const { return kChartRadius; }
  Point identity() const { return Angle(); }
  template <class Rng>
  Point random(Rng& rng) const {
    std::uniform_real_distribution<double> u(-std::numbers::pi, std::numbers::pi);
    return Angle::fromRadiansUnchecked(u(rng));
  }

  Point boxplus(const Point& x, const Tangent& d, Jacobian* J_delta = nullptr) const {
    detail::requireFinite(d, "SO2::boxplus: delta");
    if (J_delta) J_delta->setOnes();
    return Angle::fromRadiansUnchecked(x.radians() + d[0]);
  }
  Tangent boxminus(const Point& y, const Point& x) const {
    return Tangent(wrapAngle(y.radians() - x.radians()));
  }
  Point oplus(const Point& x, const Flow& v) const {
    detail::requireFinite(v, "SO2::oplus: v");
    return Angle::fromRadiansUnchecked(x.radians() + v[0]);
  }
  /// x ⊞ δ and x ⊕ v for a generic scalar: the angle, not wrapped (HasGenericBoxplus).
  template <class T>
  T boxplusT(const Point& x, const Eigen::Matrix<T, 1, 1>& d) const {
    return T(x.radians()) + d[0];
  }
  template <class T>
  T oplusT(const Point& x, const Eigen::Matrix<T, 1, 1>& v) const {
    return T(x.radians()) + v[0];
  }
  Jacobian Gx(const Point&, const Flow&) const { return Jacobian::Ones(); }
  Jacobian Gf(const Point&, const Flow&) const { return Jacobian::Ones(); }
  Ambient ambient(const Point& x) const {
    return Ambient(std::cos(x.radians()), std::sin(x.radians()));
  }
  void validate(const Point& x) const {
    if (!std::isfinite(x.radians())) throw NonFiniteError("SO2 point: angle is not finite");
  }
};

}  // namespace ommpc
