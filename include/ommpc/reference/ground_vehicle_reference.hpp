#pragma once
/// \file ground_vehicle_reference.hpp
/// The reference state and input of the ground vehicle (models::GroundVehicle, paper Sec.
/// VI-B) following a planar path mapped onto the surface at constant longitudinal speed.
///
/// The vehicle drives along a Path2d (horizontal arc length s, unit tangent d(s), curvature
/// κ(s)) with longitudinal speed v_x^d(t) — the commanded speed along its body x axis, i.e. along
/// the surface: v(t) = speed after an optional C² ramp-up from 0 over `rampUpTime`
/// (v = speed · w(t/T), w(x) = 6x⁵ − 15x⁴ + 10x³). The model's ṗ_xy = α d v_x (eq. 18c) with the
/// heading along the path tangent gives the horizontal progress
///
///   ṡ = α(s) v(t),   α = 1/√(1 + (hᵀd)²),   h = ∇F(p_xy(s)),
///
/// integrated once at construction with RK4 in steps of `tableDt` (shortened so that a step
/// ends where the ramp does). Every step stores s, ṡ and s̈ = α'(s) ṡ v + α v̇ (α' from ∇²F and
/// κ; 24 bytes a step), and sample(t) evaluates the C² quintic Hermite interpolant of the step
/// containing t: one path and one surface evaluation a sample. The heading is the path
/// tangent's (continuous, unwrapped) angle ψ^d = ψ_path(s(t)), and from ψ̇ = κ ṡ and the
/// model's ψ̇ = β ω_z (eq. 19), β = 1/√(1 + hᵀh), the yaw-rate input is ω_z^d = κ α v / β. So
///
///   x^d(t) = (surface point above p_xy(s(t)), ψ^d(t)),   u^d(t) = (v(t), κ α v / β)
///
/// satisfies the model up to the integration and interpolation errors (finite differences of
/// ṗ_xy agree to ≈ 1e-8 m/s), and the vehicle's 3-D speed |d/dt (p_xy, F(p_xy))| =
/// ṡ √(1 + (hᵀd)²) equals v(t).
///
/// A closed path is driven `loops` times from `startArcLength`; an open one once, from
/// `startArcLength` to its end. Time outside [0, duration()] is clamped: before 0 the start
/// state with u(0); from duration() on the end state with zero input (the vehicle stops).
/// sample() does not allocate and does not throw.
#include <Eigen/Core>
#include <vector>

#include "ommpc/models/ground_vehicle.hpp"
#include "ommpc/reference/path2d.hpp"

namespace ommpc::reference {

class GroundVehicleReference {
 public:
  using Point = models::GroundVehicle::Point;
  using Input = models::GroundVehicle::Input;

  struct Options {
    double rampUpTime = 0.0;        ///< s; 0: full speed from t = 0
    int loops = 1;                  ///< laps of a closed path (an open path: must be 1)
    double startArcLength = 0.0;    ///< m; closed: any (wrapped); open: in [0, length)
    double tableDt = 0.01;          ///< RK4 step of the s(t) table, s
    double domainCheckStep = 0.05;  ///< m between the points checked against the domain
    void validate() const;          ///< ConfigError naming the field
  };

  /// Everything at one (clamped) time.
  struct Full {
    double t = 0.0;
    double s = 0.0;          ///< arc length along the path from its start (not wrapped)
    double sDot = 0.0;       ///< ṡ = α v, m/s
    double speed = 0.0;      ///< v_x^d, m/s (0 from duration() on)
    double heading = 0.0;    ///< ψ^d, unwrapped
    double curvature = 0.0;  ///< κ(s)
    double alpha = 1.0;      ///< 1/√(1 + (hᵀd)²)
    double beta = 1.0;       ///< 1/√(1 + hᵀh)
    Eigen::Vector2d tangent = Eigen::Vector2d::UnitX();
    Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< (p_xy, F(p_xy))
    Point x;
    Input u = Input::Zero();
  };

  /// Integrates s(t) and checks the driven part of the path against the surface's domain.
  /// ConfigError: null path, speed not positive and finite, bad options (loops ≠ 1 on an open
  /// path, start not before the end). DomainError naming the arc length and the point where
  /// the path leaves the domain (or where ∇F is not finite).
  GroundVehicleReference(Path2dPtr path, const models::GroundVehicle& model, double speed,
                         const Options& options);
  /// With the default Options.
  GroundVehicleReference(Path2dPtr path, const models::GroundVehicle& model, double speed);

  double duration() const { return duration_; }
  /// The commanded longitudinal speed v_x^d (after the ramp).
  double speed() const { return speed_; }
  /// Reference state and input at t (see the file comment). No allocation, no throw.
  void sample(double t, Point& x, Input& u) const;
  /// The callable form the controller takes: mpc.step(x, t0, ref).
  void operator()(double t, Point& x, Input& u) const { sample(t, x, u); }
  /// sample() with the intermediate quantities. No allocation.
  Full sampleFull(double t) const;
  /// The 3-D position (p_xy, F(p_xy)) at t, for plots.
  Eigen::Vector3d position3d(double t) const { return sampleFull(t).position; }
  /// s(t): arc length along the path (from startArcLength, not wrapped).
  double arcLength(double t) const { return sampleFull(t).s; }
  /// ψ^d(t), continuous (not wrapped to (−π, π]).
  double heading(double t) const { return sampleFull(t).heading; }
  /// v_x^d(t) before the end (with the ramp); 0 from duration() on.
  double speedAt(double t) const;

  double startArcLength() const { return s0_; }
  double endArcLength() const { return sEnd_; }
  const Path2d& path() const { return *path_; }
  const Path2dPtr& pathPtr() const { return path_; }
  const models::GroundVehicle& model() const { return model_; }
  const Options& options() const { return opt_; }

 private:
  struct Node {
    double s = 0.0, sd = 0.0, sdd = 0.0;  // s, ṡ, s̈ at t_k
  };
  double ramp(double t) const;      // v(t) before the end
  double rampRate(double t) const;  // v̇(t)
  double sDot(double t, double s) const;
  Node rates(double t, double s) const;  // ṡ and s̈ at (t, s)
  // One RK4 step of length h from (t, s), k1 = ṡ(t, s).
  double stepFrom(double t, double s, double h, double k1) const;
  void fill(double t, double s, bool moving, Full& f) const;

  Path2dPtr path_;
  models::GroundVehicle model_;
  double speed_ = 0.0;
  Options opt_;
  double s0_ = 0.0, sEnd_ = 0.0;
  double dt_ = 0.01;
  double duration_ = 0.0;
  std::vector<Node> nodes_;  // at t_k = k dt_ (k < size − 1); the last one at duration_
};

}  // namespace ommpc::reference
