#pragma once
/// \file surface.hpp
/// A surface S = {(x, y, z) : z = F(x, y)} (paper Sec. II-C Example 3, Table I, Appendix D).
/// Chart (n = 2) in the X–Y plane: x ⊞ δ = (xy + δ, F(xy + δ)), y ⊟ x = E₁₂ᵀ(y − x),
/// flow (l = 2): x ⊕ v = x ⊞ v, and G_x = G_f = I₂. F is supplied by the user as a
/// SurfaceFunction together with its gradient and Hessian (the ground-vehicle model needs F', F'')
/// and its domain; an operation whose result leaves the domain throws DomainError.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <string_view>

#include "ommpc/errors.hpp"

namespace ommpc {

/// F, ∇F and ∇²F at one point.
struct SurfaceLocal {
  double height = 0.0;
  Eigen::Vector2d gradient = Eigen::Vector2d::Zero();
  Eigen::Matrix2d hessian = Eigen::Matrix2d::Zero();
};

/// A height function z = F(x, y) with derivatives and a domain. Implement `evaluate` and
/// `domainBox`; override `contains` when the domain is not the whole box.
class SurfaceFunction {
 public:
  virtual ~SurfaceFunction() = default;
  /// F, ∇F, ∇²F at xy, which the caller guarantees is inside the domain.
  virtual SurfaceLocal evaluate(const Eigen::Vector2d& xy) const = 0;
  /// An axis-aligned box containing the domain (the domain itself unless `contains` says less).
  virtual Eigen::AlignedBox2d domainBox() const = 0;
  virtual bool contains(const Eigen::Vector2d& xy) const { return domainBox().contains(xy); }
  virtual std::string name() const { return "surface"; }

  /// F alone (override when it is cheaper than evaluate()).
  virtual double height(const Eigen::Vector2d& xy) const { return evaluate(xy).height; }
  /// Throws DomainError naming `what` and the point unless xy is finite and inside the domain.
  void requireInside(const Eigen::Vector2d& xy, const char* what) const;
};

/// A surface from three callables and a box domain (the default box is the whole plane).
class FunctionSurface final : public SurfaceFunction {
 public:
  using Height = std::function<double(const Eigen::Vector2d&)>;
  using Gradient = std::function<Eigen::Vector2d(const Eigen::Vector2d&)>;
  using Hessian = std::function<Eigen::Matrix2d(const Eigen::Vector2d&)>;
  FunctionSurface(Height F, Gradient dF, Hessian ddF, Eigen::AlignedBox2d domain = wholePlane(),
                  std::string name = "function");
  SurfaceLocal evaluate(const Eigen::Vector2d& xy) const override;
  double height(const Eigen::Vector2d& xy) const override { return F_(xy); }
  Eigen::AlignedBox2d domainBox() const override { return domain_; }
  std::string name() const override { return name_; }
  static Eigen::AlignedBox2d wholePlane() {
    const double inf = std::numeric_limits<double>::infinity();
    return Eigen::AlignedBox2d(Eigen::Vector2d(-inf, -inf), Eigen::Vector2d(inf, inf));
  }

 private:
  Height F_;
  Gradient dF_;
  Hessian ddF_;
  Eigen::AlignedBox2d domain_;
  std::string name_;
};

/// z = c + gx·x + gy·y on a box.
std::shared_ptr<const SurfaceFunction> makePlaneSurface(double c, double gx, double gy,
                                                        const Eigen::AlignedBox2d& domain);
/// z = A sin(2πx/λx) cos(2πy/λy) on a box: sinusoidal hills.
std::shared_ptr<const SurfaceFunction> makeHillsSurface(double amplitude, double wavelength_x,
                                                        double wavelength_y,
                                                        const Eigen::AlignedBox2d& domain);

/// A point of a surface: its position (x, y, F(x, y)) in the embedding space.
class SurfacePoint {
 public:
  SurfacePoint() = default;
  const Eigen::Vector3d& position() const { return p_; }
  Eigen::Vector2d xy() const { return p_.head<2>(); }
  double z() const { return p_.z(); }
  static SurfacePoint fromPositionUnchecked(const Eigen::Vector3d& p) {
    SurfacePoint s;
    s.p_ = p;
    return s;
  }

 private:
  Eigen::Vector3d p_ = Eigen::Vector3d::Zero();
};

class Surface {
 public:
  using Point = SurfacePoint;
  static constexpr int kDim = 2;
  static constexpr int kFlowDim = 2;
  static constexpr int kAmbientDim = 3;
  using Tangent = Eigen::Matrix<double, 2, 1>;
  using Flow = Eigen::Matrix<double, 2, 1>;
  using Ambient = Eigen::Matrix<double, 3, 1>;
  /// The chart covers the whole domain of F.
  static constexpr double kChartRadius = std::numeric_limits<double>::infinity();
  static constexpr std::string_view kTypeName = "surface";
  static constexpr std::string_view kFlowMeaning =
      "the rate (x', y') of the horizontal coordinates (z follows the surface)";

  /// The flat plane z = 0 over all of R² (so that products containing a surface are default
  /// constructible); give a real surface for real work.
  Surface();
  explicit Surface(std::shared_ptr<const SurfaceFunction> f);

  const SurfaceFunction& function() const { return *f_; }
  const std::shared_ptr<const SurfaceFunction>& functionPtr() const { return f_; }
  int dim() const { return kDim; }
  int flowDim() const { return kFlowDim; }
  double chartRadius() const { return kChartRadius; }

  /// The point above (x, y); throws DomainError outside the domain.
  Point point(const Eigen::Vector2d& xy) const;
  /// F, ∇F, ∇²F at a point.
  SurfaceLocal local(const Point& p) const { return f_->evaluate(p.xy()); }

  /// The domain box's centre (or the origin when unbounded).
  Point identity() const;
  /// Uniform in the domain box (rejection against `contains`).
  template <class Rng>
  Point random(Rng& rng) const;

  Point boxplus(const Point& x, const Tangent& delta, Eigen::Matrix2d* J_delta = nullptr) const {
    detail::requireFinite(delta, "Surface::boxplus: delta");
    if (J_delta) J_delta->setIdentity();
    return lift(x.xy() + delta, "Surface::boxplus: x ⊞ δ");
  }
  Tangent boxminus(const Point& y, const Point& x) const { return y.xy() - x.xy(); }
  /// x ⊞ δ and x ⊕ v for a generic scalar: the horizontal coordinates (x, y) (the height needs
  /// F, which is double only: use local() for F and its derivatives at x).
  template <class T>
  Eigen::Matrix<T, 2, 1> boxplusT(const Point& x, const Eigen::Matrix<T, 2, 1>& d) const {
    return x.xy().cast<T>() + d;
  }
  template <class T>
  Eigen::Matrix<T, 2, 1> oplusT(const Point& x, const Eigen::Matrix<T, 2, 1>& v) const {
    return x.xy().cast<T>() + v;
  }
  Point oplus(const Point& x, const Flow& v) const {
    detail::requireFinite(v, "Surface::oplus: v");
    return lift(x.xy() + v, "Surface::oplus: x ⊕ v");
  }
  Eigen::Matrix2d Gx(const Point&, const Flow&) const { return Eigen::Matrix2d::Identity(); }
  Eigen::Matrix2d Gf(const Point&, const Flow&) const { return Eigen::Matrix2d::Identity(); }
  Ambient ambient(const Point& x) const { return x.position(); }
  /// Finite, inside the domain and |z − F(x, y)| ≤ 1e-6 (1 + |z|).
  void validate(const Point& x) const;

 private:
  Point lift(const Eigen::Vector2d& xy, const char* what) const;
  std::shared_ptr<const SurfaceFunction> f_;
};

template <class Rng>
Surface::Point Surface::random(Rng& rng) const {
  const Eigen::AlignedBox2d box = f_->domainBox();
  auto draw = [&rng](double lo, double hi) {
    if (!std::isfinite(lo) || !std::isfinite(hi)) {
      std::normal_distribution<double> n(0.0, 10.0);
      return n(rng);
    }
    std::uniform_real_distribution<double> u(lo, hi);
    return u(rng);
  };
  for (int attempt = 0; attempt < 10000; ++attempt) {
    const Eigen::Vector2d xy(draw(box.min().x(), box.max().x()),
                             draw(box.min().y(), box.max().y()));
    if (f_->contains(xy)) return point(xy);
  }
  throw DomainError("Surface::random: could not sample a point inside the domain of " + f_->name());
}

}  // namespace ommpc
