#pragma once
/// \file ground_vehicle.hpp
/// A ground vehicle on a surface z = F(x, y) (paper Sec. VI-B, eqs. 17–21): state S × SO(2) =
/// (p, ψ) with p on the surface and ψ the heading of the frame (x̃, ỹ, z) obtained by rotating the
/// world frame about z; input u = (v_x, ω_z), longitudinal speed and yaw rate about the body z
/// axis, which is the surface normal. With h = ∇F(p), d = R(ψ) e₁ = (cos ψ, sin ψ):
///   x_b = (d, hᵀd) / √(1 + (hᵀd)²),   z_b = (−h, 1) / √(1 + hᵀh),   y_b = z_b × x_b,
///   f(x, u) = [α d v_x ; β ω_z],   α = 1/√(1 + (hᵀd)²),   β = 1/√(1 + hᵀh)      (eqs. 18c, 19)
/// and the analytic Jacobians of eqs. (20)–(21) from F's gradient and Hessian.
#include <Eigen/Core>

#include "ommpc/manifold/product.hpp"
#include "ommpc/manifold/so2.hpp"
#include "ommpc/manifold/surface.hpp"

namespace ommpc::models {

class GroundVehicle {
 public:
  using State = Product<Named<"p", Surface>, Named<"R", SO2>>;
  using Point = State::Point;
  static constexpr int kInputDim = 2;
  using Input = Eigen::Matrix<double, 2, 1>;
  using Flow = State::Flow;

  explicit GroundVehicle(Surface surface) : state_(std::move(surface), SO2()) {}

  const State& manifold() const { return state_; }
  const Surface& surface() const { return state_.component<"p">(); }

  Flow flow(const Point& x, const Input& u) const {
    const SurfaceLocal L = surface().local(x.get<"p">());
    const Eigen::Vector2d d = heading(x);
    const double a = 1.0 / std::sqrt(1.0 + square(L.gradient.dot(d)));
    const double b = 1.0 / std::sqrt(1.0 + L.gradient.squaredNorm());
    Flow f;
    f.head<2>() = a * u[0] * d;
    f[2] = b * u[1];
    return f;
  }

  void flowJacobians(const Point& x, const Input& u, Eigen::Matrix3d& Jx,
                     Eigen::Matrix<double, 3, 2>& Ju) const {
    Flow f;
    flowAndJacobians(x, u, f, Jx, Ju);
  }

  /// f and its Jacobians from one evaluation of the surface.
  void flowAndJacobians(const Point& x, const Input& u, Flow& f, Eigen::Matrix3d& Jx,
                        Eigen::Matrix<double, 3, 2>& Ju) const {
    const SurfaceLocal L = surface().local(x.get<"p">());
    const Eigen::Vector2d& h = L.gradient;
    const Eigen::Matrix2d& H = L.hessian;
    const Eigen::Vector2d d = heading(x);     // R e₁
    const Eigen::Vector2d dp(-d.y(), d.x());  // R e₂
    const double s = h.dot(d);
    const double a = 1.0 / std::sqrt(1.0 + s * s);
    const double b2 = 1.0 + h.squaredNorm();
    const double b = 1.0 / std::sqrt(b2);
    const double a3 = a * a * a;
    const Eigen::RowVector2d da_dp = -s * a3 * (d.transpose() * H);                // eq. (21a)
    const double da_dR = -s * a3 * h.dot(dp);                                      // eq. (21b)
    const Eigen::RowVector2d db_dp = -(h.transpose() * H) / (b2 * std::sqrt(b2));  // eq. (21c)
    Jx.block<2, 2>(0, 0) = (u[0] * d) * da_dp;                                     // eq. (20a)
    Jx.block<2, 1>(0, 2) = u[0] * (da_dR * d + a * dp);
    Jx.block<1, 2>(2, 0) = u[1] * db_dp;
    Jx(2, 2) = 0.0;
    Ju.setZero();
    Ju.block<2, 1>(0, 0) = a * d;  // eq. (20b)
    Ju(2, 1) = b;
    f.head<2>() = a * u[0] * d;  // eq. (18c)
    f[2] = b * u[1];
  }

  /// f(x ⊞ δx, u) for a generic scalar. ∇F(p + δp) enters through its first-order expansion
  /// h + H δp, exact in value and first derivative at δx = 0 — all automatic differentiation needs.
  template <class T>
  Eigen::Matrix<T, 3, 1> flowLocal(const Point& x, const Eigen::Matrix<T, 3, 1>& dx,
                                   const Eigen::Matrix<T, 2, 1>& u) const {
    using std::cos;
    using std::sin;
    using std::sqrt;
    const SurfaceLocal L = surface().local(x.get<"p">());
    const Eigen::Matrix<T, 2, 1> h =
        L.gradient.cast<T>() + L.hessian.cast<T>() * dx.template head<2>();
    const T psi = T(x.get<"R">().radians()) + dx[2];
    const Eigen::Matrix<T, 2, 1> d(cos(psi), sin(psi));
    const T s = h.dot(d);
    Eigen::Matrix<T, 3, 1> f;
    f.template head<2>() = (u[0] / sqrt(T(1) + s * s)) * d;
    f[2] = u[1] / sqrt(T(1) + h.squaredNorm());
    return f;
  }

  /// (x_b, y_b, z_b) as the columns of a rotation matrix (body to world).
  Eigen::Matrix3d bodyAxes(const Point& x) const;
  /// The state above (x, y) with heading ψ (throws outside the surface's domain).
  Point makeState(const Eigen::Vector2d& xy, double psi) const {
    return Point(surface().point(xy), Angle::fromRadians(psi));
  }

 private:
  static double square(double v) { return v * v; }
  static Eigen::Vector2d heading(const Point& x) {
    const double psi = x.get<"R">().radians();
    return Eigen::Vector2d(std::cos(psi), std::sin(psi));
  }
  State state_;
};

}  // namespace ommpc::models
