#include "ommpc/surfaces/analytic.hpp"

#include <cmath>
#include <numbers>
#include <sstream>

#include "ommpc/errors.hpp"

namespace ommpc::surfaces {

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

[[noreturn]] void fail(const char* surface, const std::string& what) {
  throw ConfigError(std::string(surface) + " surface: " + what);
}

void requireFiniteValue(const char* surface, const char* field, double v) {
  if (!std::isfinite(v)) fail(surface, std::string(field) + " must be finite");
}

void requirePositive(const char* surface, const char* field, double v) {
  if (!std::isfinite(v) || !(v > 0.0)) {
    std::ostringstream os;
    os << field << " must be positive and finite (got " << v << ")";
    fail(surface, os.str());
  }
}

void requireDomain(const char* surface, const Eigen::AlignedBox2d& d) {
  if (!d.min().allFinite() || !d.max().allFinite()) fail(surface, "the domain must be finite");
  if (!(d.min().x() < d.max().x()) || !(d.min().y() < d.max().y())) {
    fail(surface, "the domain box must have min < max in x and in y");
  }
}

}  // namespace

Eigen::AlignedBox2d squareBox(double lo, double hi) {
  return Eigen::AlignedBox2d(Eigen::Vector2d(lo, lo), Eigen::Vector2d(hi, hi));
}

void PlaneParams::validate() const {
  requireFiniteValue("plane", "height", height);
  requireDomain("plane", domain);
}

SlopeParams SlopeParams::fromPercent(double percent, double azimuth) {
  SlopeParams p;
  p.grade = percent / 100.0;
  p.azimuth = azimuth;
  p.validate();
  return p;
}

SlopeParams SlopeParams::fromAngle(double angle, double azimuth) {
  if (!std::isfinite(angle) || !(angle >= 0.0) || !(angle < 0.5 * std::numbers::pi)) {
    std::ostringstream os;
    os << "the inclination angle must lie in [0, pi/2) radians (got " << angle << ")";
    fail("slope", os.str());
  }
  SlopeParams p;
  p.grade = std::tan(angle);
  p.azimuth = azimuth;
  p.validate();
  return p;
}

void SlopeParams::validate() const {
  requireFiniteValue("slope", "height", height);
  requireFiniteValue("slope", "azimuth", azimuth);
  if (!std::isfinite(grade) || !(grade >= 0.0)) {
    std::ostringstream os;
    os << "grade must be finite and >= 0 (got " << grade
       << "); turn the azimuth by pi for a descent";
    fail("slope", os.str());
  }
  requireDomain("slope", domain);
}

void HillsParams::validate() const {
  requireFiniteValue("hills", "amplitude", amplitude);
  requirePositive("hills", "wavelength_x", wavelength_x);
  requirePositive("hills", "wavelength_y", wavelength_y);
  requireDomain("hills", domain);
}

void SaddleParams::validate() const {
  requirePositive("saddle", "radius", radius);
  requireDomain("saddle", domain);
}

void RoadParams::validate() const {
  requireFiniteValue("road", "rolling_amplitude", rolling_amplitude);
  requirePositive("road", "rolling_wavelength", rolling_wavelength);
  requireFiniteValue("road", "rolling_phase", rolling_phase);
  requireFiniteValue("road", "cross_amplitude", cross_amplitude);
  requirePositive("road", "cross_wavelength", cross_wavelength);
  requireFiniteValue("road", "cross_phase", cross_phase);
  requireFiniteValue("road", "bank", bank);
  requirePositive("road", "bank_wavelength", bank_wavelength);
  requireDomain("road", domain);
}

AnalyticSurface::AnalyticSurface(const Eigen::AlignedBox2d& domain, std::string name)
    : domain_(domain), name_(std::move(name)) {}

// ---- plane ---------------------------------------------------------------------------------

PlaneSurface::PlaneSurface(const PlaneParams& p) : AnalyticSurface(p.domain, "plane"), p_(p) {
  p_.validate();
}

SurfaceLocal PlaneSurface::evaluate(const Eigen::Vector2d&) const {
  SurfaceLocal L;
  L.height = p_.height;
  return L;
}

// ---- slope ---------------------------------------------------------------------------------

SlopeSurface::SlopeSurface(const SlopeParams& p) : AnalyticSurface(p.domain, "slope"), p_(p) {
  p_.validate();
  g_ = p_.grade * Eigen::Vector2d(std::cos(p_.azimuth), std::sin(p_.azimuth));
}

SurfaceLocal SlopeSurface::evaluate(const Eigen::Vector2d& xy) const {
  SurfaceLocal L;
  L.height = p_.height + g_.dot(xy);
  L.gradient = g_;
  return L;
}

// ---- hills ---------------------------------------------------------------------------------

HillsSurface::HillsSurface(const HillsParams& p) : AnalyticSurface(p.domain, "hills"), p_(p) {
  p_.validate();
  kx_ = kTwoPi / p_.wavelength_x;
  ky_ = kTwoPi / p_.wavelength_y;
}

double HillsSurface::height(const Eigen::Vector2d& xy) const {
  return p_.amplitude * std::sin(kx_ * xy.x()) * std::cos(ky_ * xy.y());
}

SurfaceLocal HillsSurface::evaluate(const Eigen::Vector2d& xy) const {
  const double A = p_.amplitude;
  const double sx = std::sin(kx_ * xy.x()), cx = std::cos(kx_ * xy.x());
  const double sy = std::sin(ky_ * xy.y()), cy = std::cos(ky_ * xy.y());
  SurfaceLocal L;
  L.height = A * sx * cy;
  L.gradient = Eigen::Vector2d(A * kx_ * cx * cy, -A * ky_ * sx * sy);
  const double hxy = -A * kx_ * ky_ * cx * sy;
  L.hessian << -A * kx_ * kx_ * sx * cy, hxy, hxy, -A * ky_ * ky_ * sx * cy;
  return L;
}

// ---- saddle --------------------------------------------------------------------------------

SaddleSurface::SaddleSurface(const SaddleParams& p) : AnalyticSurface(p.domain, "saddle"), p_(p) {
  p_.validate();
}

double SaddleSurface::height(const Eigen::Vector2d& xy) const {
  return (xy.x() * xy.x() - xy.y() * xy.y()) / (2.0 * p_.radius);
}

SurfaceLocal SaddleSurface::evaluate(const Eigen::Vector2d& xy) const {
  const double k = 1.0 / p_.radius;
  SurfaceLocal L;
  L.height = height(xy);
  L.gradient = Eigen::Vector2d(k * xy.x(), -k * xy.y());
  L.hessian << k, 0.0, 0.0, -k;
  return L;
}

// ---- road ----------------------------------------------------------------------------------

RoadSurface::RoadSurface(const RoadParams& p) : AnalyticSurface(p.domain, "road"), p_(p) {
  p_.validate();
  kr_ = kTwoPi / p_.rolling_wavelength;
  kc_ = kTwoPi / p_.cross_wavelength;
  kb_ = kTwoPi / p_.bank_wavelength;
}

double RoadSurface::height(const Eigen::Vector2d& xy) const {
  const double x = xy.x(), y = xy.y();
  return p_.rolling_amplitude * std::sin(kr_ * x + p_.rolling_phase) +
         p_.cross_amplitude * std::sin(kc_ * y + p_.cross_phase) + p_.bank * y * std::cos(kb_ * x);
}

SurfaceLocal RoadSurface::evaluate(const Eigen::Vector2d& xy) const {
  const double x = xy.x(), y = xy.y();
  const double Ar = p_.rolling_amplitude, Ac = p_.cross_amplitude, b = p_.bank;
  const double sr = std::sin(kr_ * x + p_.rolling_phase), cr = std::cos(kr_ * x + p_.rolling_phase);
  const double sc = std::sin(kc_ * y + p_.cross_phase), cc = std::cos(kc_ * y + p_.cross_phase);
  const double sb = std::sin(kb_ * x), cb = std::cos(kb_ * x);
  SurfaceLocal L;
  L.height = Ar * sr + Ac * sc + b * y * cb;
  L.gradient = Eigen::Vector2d(Ar * kr_ * cr - b * y * kb_ * sb, Ac * kc_ * cc + b * cb);
  const double hxy = -b * kb_ * sb;
  L.hessian << -Ar * kr_ * kr_ * sr - b * y * kb_ * kb_ * cb, hxy, hxy, -Ac * kc_ * kc_ * sc;
  return L;
}

// ---- registry ------------------------------------------------------------------------------

std::vector<std::string> analyticSurfaceNames() {
  return {"plane", "slope", "hills", "saddle", "road"};
}

std::shared_ptr<const SurfaceFunction> makeAnalyticSurface(const std::string& name) {
  if (name == "plane") return std::make_shared<PlaneSurface>();
  if (name == "slope") return std::make_shared<SlopeSurface>();
  if (name == "hills") return std::make_shared<HillsSurface>();
  if (name == "saddle") return std::make_shared<SaddleSurface>();
  if (name == "road") return std::make_shared<RoadSurface>();
  std::string valid;
  for (const std::string& n : analyticSurfaceNames()) valid += (valid.empty() ? "" : ", ") + n;
  throw ConfigError("unknown analytic surface '" + name + "'; valid names: " + valid);
}

}  // namespace ommpc::surfaces
