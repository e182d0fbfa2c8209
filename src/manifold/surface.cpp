#include "ommpc/manifold/surface.hpp"

#include <cmath>
#include <numbers>
#include <sstream>

namespace ommpc {

namespace {
std::string describe(const Eigen::Vector2d& xy, const SurfaceFunction& f) {
  std::ostringstream os;
  const Eigen::AlignedBox2d b = f.domainBox();
  os << "(x, y) = (" << xy.x() << ", " << xy.y() << ") is outside the domain of surface '"
     << f.name() << "' [" << b.min().x() << ", " << b.max().x() << "] x [" << b.min().y() << ", "
     << b.max().y() << "]";
  return os.str();
}
}  // namespace

void SurfaceFunction::requireInside(const Eigen::Vector2d& xy, const char* what) const {
  detail::requireFinite(xy, what);
  if (!contains(xy)) throw DomainError(std::string(what) + ": " + describe(xy, *this));
}

FunctionSurface::FunctionSurface(Height F, Gradient dF, Hessian ddF, Eigen::AlignedBox2d domain,
                                 std::string name)
    : F_(std::move(F)),
      dF_(std::move(dF)),
      ddF_(std::move(ddF)),
      domain_(domain),
      name_(std::move(name)) {
  if (!F_ || !dF_ || !ddF_) {
    throw ConfigError("FunctionSurface '" + name_ +
                      "': F, its gradient and its Hessian are all required");
  }
  if (domain_.isEmpty()) throw ConfigError("FunctionSurface '" + name_ + "': empty domain box");
}

SurfaceLocal FunctionSurface::evaluate(const Eigen::Vector2d& xy) const {
  return SurfaceLocal{F_(xy), dF_(xy), ddF_(xy)};
}

std::shared_ptr<const SurfaceFunction> makePlaneSurface(double c, double gx, double gy,
                                                        const Eigen::AlignedBox2d& domain) {
  return std::make_shared<FunctionSurface>(
      [=](const Eigen::Vector2d& p) { return c + gx * p.x() + gy * p.y(); },
      [=](const Eigen::Vector2d&) { return Eigen::Vector2d(gx, gy); },
      [](const Eigen::Vector2d&) { return Eigen::Matrix2d::Zero().eval(); }, domain, "plane");
}

std::shared_ptr<const SurfaceFunction> makeHillsSurface(double A, double lx, double ly,
                                                        const Eigen::AlignedBox2d& domain) {
  if (!(lx > 0.0) || !(ly > 0.0)) throw ConfigError("hills surface: wavelengths must be positive");
  const double kx = 2.0 * std::numbers::pi / lx, ky = 2.0 * std::numbers::pi / ly;
  return std::make_shared<FunctionSurface>(
      [=](const Eigen::Vector2d& p) { return A * std::sin(kx * p.x()) * std::cos(ky * p.y()); },
      [=](const Eigen::Vector2d& p) {
        return Eigen::Vector2d(A * kx * std::cos(kx * p.x()) * std::cos(ky * p.y()),
                               -A * ky * std::sin(kx * p.x()) * std::sin(ky * p.y()));
      },
      [=](const Eigen::Vector2d& p) {
        const double sx = std::sin(kx * p.x()), cx = std::cos(kx * p.x());
        const double sy = std::sin(ky * p.y()), cy = std::cos(ky * p.y());
        Eigen::Matrix2d H;
        H << -A * kx * kx * sx * cy, -A * kx * ky * cx * sy, -A * kx * ky * cx * sy,
            -A * ky * ky * sx * cy;
        return H;
      },
      domain, "hills");
}

Surface::Surface() : Surface(makePlaneSurface(0.0, 0.0, 0.0, FunctionSurface::wholePlane())) {}

Surface::Surface(std::shared_ptr<const SurfaceFunction> f) : f_(std::move(f)) {
  if (!f_) throw ConfigError("Surface: null surface function");
}

Surface::Point Surface::lift(const Eigen::Vector2d& xy, const char* what) const {
  f_->requireInside(xy, what);
  const double z = f_->height(xy);
  if (!std::isfinite(z)) throw NonFiniteError(std::string(what) + ": F(x, y) is not finite");
  return SurfacePoint::fromPositionUnchecked(Eigen::Vector3d(xy.x(), xy.y(), z));
}

Surface::Point Surface::point(const Eigen::Vector2d& xy) const {
  return lift(xy, "Surface::point");
}

Surface::Point Surface::identity() const {
  const Eigen::AlignedBox2d b = f_->domainBox();
  Eigen::Vector2d c = b.center();
  if (!c.allFinite()) c.setZero();
  return point(c);
}

void Surface::validate(const Point& x) const {
  detail::requireFinite(x.position(), "Surface point");
  f_->requireInside(x.xy(), "Surface point");
  const double F = f_->height(x.xy());
  if (!(std::abs(x.z() - F) <= 1e-6 * (1.0 + std::abs(x.z())))) {
    throw NotOnManifoldError("Surface point: z = " + std::to_string(x.z()) + " but F(x, y) = " +
                             std::to_string(F) + " on surface '" + f_->name() + "'");
  }
}

}  // namespace ommpc
