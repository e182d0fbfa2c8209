#pragma once
/// \file analytic.hpp
/// Analytic surfaces z = F(x, y) for the ground vehicle, each with closed-form ∇F and ∇²F:
///
/// | name     | F(x, y)                                                              |
/// |----------|----------------------------------------------------------------------|
/// | `plane`  | c                                                                    |
/// | `slope`  | c + g (cos φ · x + sin φ · y), grade g = tan(angle) = percent / 100  |
/// | `hills`  | A sin(2πx/λx) cos(2πy/λy)                                            |
/// | `saddle` | (x² − y²) / (2a)                                                     |
/// | `road`   | rolling hills along x, a cross profile along y, banking b·y·cos(k x) |
///
/// Every parameter struct has `validate()` (ConfigError naming the field) and a finite,
/// non-empty default domain. `evaluate` does not check the domain (the formulas hold
/// everywhere); the manifold layer (`Surface`) rejects points outside `domainBox()`.
/// The functions make no heap allocation.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

#include "ommpc/manifold/surface.hpp"

namespace ommpc::surfaces {

/// [lo, hi]² as a box.
Eigen::AlignedBox2d squareBox(double lo, double hi);

/// z = height.
struct PlaneParams {
  double height = 0.0;
  Eigen::AlignedBox2d domain = squareBox(-40.0, 40.0);
  void validate() const;
};

/// An inclined plane z = height + grade · (cos(azimuth) x + sin(azimuth) y): it rises with
/// `grade` (rise over run) in the direction `azimuth` (radians from the x axis).
struct SlopeParams {
  double height = 0.0;
  double grade = 0.10;
  double azimuth = 0.0;
  Eigen::AlignedBox2d domain = squareBox(-40.0, 40.0);
  /// The grade from a percentage (10 % = 0.1).
  static SlopeParams fromPercent(double percent, double azimuth = 0.0);
  /// The grade from the inclination angle in radians, in [0, π/2).
  static SlopeParams fromAngle(double angle, double azimuth = 0.0);
  void validate() const;
};

/// z = amplitude · sin(2π x / wavelength_x) · cos(2π y / wavelength_y).
struct HillsParams {
  double amplitude = 1.0;
  double wavelength_x = 20.0;
  double wavelength_y = 20.0;
  Eigen::AlignedBox2d domain = squareBox(-40.0, 40.0);
  void validate() const;
};

/// z = (x² − y²) / (2 radius): a saddle with principal curvatures ±1/radius at the origin.
struct SaddleParams {
  double radius = 20.0;
  Eigen::AlignedBox2d domain = squareBox(-10.0, 10.0);
  void validate() const;
};

/// A road-like terrain for a ~100 m loop in an 80 m × 80 m domain:
///   z = A_r sin(2π x/λ_r + φ_r) + A_c sin(2π y/λ_c + φ_c) + b · y · cos(2π x/λ_b).
/// Rolling hills along x, a cross profile along y and banking (cross-slope b that changes sign
/// along x). The defaults span about 7.5 m of height (−3.9 … 3.7 m) with grades up to 31 %.
struct RoadParams {
  double rolling_amplitude = 2.0;
  double rolling_wavelength = 60.0;
  double rolling_phase = 0.0;
  double cross_amplitude = 1.5;
  double cross_wavelength = 80.0;
  double cross_phase = 0.5;
  double bank = 0.03;
  double bank_wavelength = 80.0;
  Eigen::AlignedBox2d domain = squareBox(-40.0, 40.0);
  void validate() const;
};

/// Common part: a box domain and a name.
class AnalyticSurface : public SurfaceFunction {
 public:
  Eigen::AlignedBox2d domainBox() const override { return domain_; }
  std::string name() const override { return name_; }

 protected:
  AnalyticSurface(const Eigen::AlignedBox2d& domain, std::string name);

 private:
  Eigen::AlignedBox2d domain_;
  std::string name_;
};

class PlaneSurface final : public AnalyticSurface {
 public:
  explicit PlaneSurface(const PlaneParams& p = {});
  SurfaceLocal evaluate(const Eigen::Vector2d& xy) const override;
  double height(const Eigen::Vector2d&) const override { return p_.height; }
  const PlaneParams& params() const { return p_; }

 private:
  PlaneParams p_;
};

class SlopeSurface final : public AnalyticSurface {
 public:
  explicit SlopeSurface(const SlopeParams& p = {});
  SurfaceLocal evaluate(const Eigen::Vector2d& xy) const override;
  double height(const Eigen::Vector2d& xy) const override { return p_.height + g_.dot(xy); }
  const SlopeParams& params() const { return p_; }

 private:
  SlopeParams p_;
  Eigen::Vector2d g_;
};

class HillsSurface final : public AnalyticSurface {
 public:
  explicit HillsSurface(const HillsParams& p = {});
  SurfaceLocal evaluate(const Eigen::Vector2d& xy) const override;
  double height(const Eigen::Vector2d& xy) const override;
  const HillsParams& params() const { return p_; }

 private:
  HillsParams p_;
  double kx_, ky_;
};

class SaddleSurface final : public AnalyticSurface {
 public:
  explicit SaddleSurface(const SaddleParams& p = {});
  SurfaceLocal evaluate(const Eigen::Vector2d& xy) const override;
  double height(const Eigen::Vector2d& xy) const override;
  const SaddleParams& params() const { return p_; }

 private:
  SaddleParams p_;
};

class RoadSurface final : public AnalyticSurface {
 public:
  explicit RoadSurface(const RoadParams& p = {});
  SurfaceLocal evaluate(const Eigen::Vector2d& xy) const override;
  double height(const Eigen::Vector2d& xy) const override;
  const RoadParams& params() const { return p_; }

 private:
  RoadParams p_;
  double kr_, kc_, kb_;
};

/// {"plane", "slope", "hills", "saddle", "road"}.
std::vector<std::string> analyticSurfaceNames();
/// The named surface with its default parameters; an unknown name is a ConfigError that lists
/// the valid ones.
std::shared_ptr<const SurfaceFunction> makeAnalyticSurface(const std::string& name);

}  // namespace ommpc::surfaces
