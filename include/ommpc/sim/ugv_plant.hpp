#pragma once
/// \file ugv_plant.hpp
/// A ground-vehicle simulator on a surface z = F(x, y) to close the loop around the MPC, more
/// honest than the MPC's model (models::GroundVehicle, paper Sec. VI-B, eqs. 17–21).
///
/// Command interface: the MPC's input u = (v_x, ω_z): longitudinal speed (m/s) and yaw rate about
/// the body z axis, the surface normal (rad/s). State: p_xy on the surface (z = F(p_xy)) and the
/// heading ψ of the body x axis projected on the X–Y plane; with h = ∇F, d = (cos ψ, sin ψ),
/// α = 1/√(1 + (hᵀd)²), β = 1/√(1 + hᵀh), the model's kinematics are
///   ṗ_xy = α d v_x,   ψ̇ = β ω_z                                                  (eq. 18c)
///
/// * `PlantMode::Ideal`: exactly the MPC's model, the commanded (v_x, ω_z) applied at once and held
///   (zero-order hold); no lag, latency, noise, slip or saturation.
/// * `PlantMode::Realistic`: the actual speed v and yaw rate ω follow the (saturated) command
///   through first-order lags (speed: time constant 0.3 s with acceleration and deceleration
///   limits; yaw rate: 0.1 s); the command arrives after a latency (ring buffer); the vehicle
///   slips sideways along the body y axis (an Ornstein–Uhlenbeck lateral velocity proportional to
///   the speed, plus an outward drift proportional to the lateral acceleration v ω); and the
///   controller gets a noisy, biased localization estimate. Kinematics: the model's (default), or
///   `UgvKinematics::Exact`, the rolling kinematics in which ω is the body's true rotation rate
///   about the surface normal (the geodesic curvature of the path times v; see
///   docs/ugv-simulator.md).
///
/// Integration: classical RK4 on (x, y, ψ, v, ω) at `integrator_rate` (default 500 Hz), steps cut
/// at the instants delayed commands take effect. Leaving the surface's domain throws
/// LeftDomainError (an ommpc::DomainError) and keeps the last state inside: the simulation stops
/// at the boundary and never extrapolates F. Everything after construction is allocation free
/// and deterministic for a given seed (std::mt19937_64, libstdc++'s normal_distribution).
///
/// Details, default values and their origin: docs/ugv-simulator.md; the defaults are also in
/// config/ugv.yaml (section `plant:`).
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>
#include <random>
#include <string>

#include "ommpc/errors.hpp"
#include "ommpc/models/ground_vehicle.hpp"
#include "ommpc/sim/quadrotor_plant.hpp"  // PlantMode

namespace ommpc::config {
class Reader;
class Writer;
template <class C>
class Schema;
}  // namespace ommpc::config

namespace ommpc::sim {

/// How the heading responds to the yaw rate in Realistic mode.
enum class UgvKinematics {
  Model,  ///< ψ̇ = β ω, the MPC's model (eq. 18c)
  Exact,  ///< ψ̇ = (β/α²) ω − β² (hᵀd⊥)(dᵀ H ṗ_xy): ω is the true rate about the normal
};
/// "model" / "exact"; ConfigError otherwise.
UgvKinematics parseUgvKinematics(const std::string& name);
const char* toString(UgvKinematics kinematics);

/// Longitudinal speed: v̇ = (sat(v_c) − v) / τ, clipped to max_acceleration while |v| grows and to
/// max_deceleration while it shrinks; sat clips to [−max, max].
struct UgvSpeedParams {
  double timeConstant = 0.3;     ///< s
  double max = 3.0;              ///< m/s, |v| bound (forwards and backwards)
  double maxAcceleration = 2.0;  ///< m/s²
  double maxDeceleration = 3.0;  ///< m/s²
};

/// Yaw rate: ω̇ = (sat(ω_c) − ω) / τ_ω, sat clips to [−max, max].
struct UgvYawRateParams {
  double timeConstant = 0.1;  ///< s
  double max = 3.0;           ///< rad/s
};

/// Lateral slip velocity along the body y axis (tangent to the surface):
///   s = sigma (|v| / reference_speed) ξ − lateral_acceleration_gain · v ω,
/// ξ a unit-variance Ornstein–Uhlenbeck process with correlation time `correlation_time`
/// (discretized exactly per integration step, held within a step). The second term drifts the
/// vehicle out of a turn (positive gain).
struct UgvSlipParams {
  double sigma = 0.015;                   ///< m/s at reference_speed
  double referenceSpeed = 1.0;            ///< m/s
  double correlationTime = 0.5;           ///< s
  double lateralAccelerationGain = 0.01;  ///< s: m/s of outward slip per m/s² of v ω
};

/// The estimate: x + b_x + n_x, y + b_y + n_y, ψ + b_ψ + n_ψ (white Gaussian n, constant biases b
/// drawn once per seed from N(0, σ_bias²)), z = F of the noisy (x, y).
struct UgvLocalizationParams {
  double position = 0.02;      ///< m, per axis (x, y)
  double positionBias = 0.03;  ///< m
  double heading = 0.005;      ///< rad
  double headingBias = 0.01;   ///< rad
};

struct UgvPlantParams {
  double integratorRate = 500.0;  ///< Hz, RK4 steps per second (>= 200)
  double latency = 0.03;          ///< s, from command() to the lags using the command
  UgvKinematics kinematics = UgvKinematics::Model;
  UgvSpeedParams speed;
  UgvYawRateParams yawRate;
  UgvSlipParams slip;
  UgvLocalizationParams localization;

  /// Throws ConfigError naming the first inconsistent parameter.
  void validate() const;
  /// Overrides the values present in the `plant` section (see config/ugv.yaml), checks their
  /// ranges, rejects unknown keys (finish()) and validates the result; every error names the
  /// file, line and key.
  void read(const config::Reader& plantSection);
  /// Writes every parameter with the key names read() accepts.
  void write(config::Writer& plantSection) const;
};
/// The key table of UgvPlantParams (section plant:): read, validate, write and --keys.
const config::Schema<UgvPlantParams>& ugvPlantSchema();

/// The vehicle left the surface's domain. The plant keeps its last state inside the domain.
class LeftDomainError : public DomainError {
 public:
  LeftDomainError(const std::string& message, double time, const Eigen::Vector2d& lastInside)
      : DomainError(message), time_(time), lastInside_(lastInside) {}
  /// Simulation time of the last state inside the domain, s.
  double time() const { return time_; }
  /// (x, y) of the last state inside the domain.
  const Eigen::Vector2d& lastInside() const { return lastInside_; }

 private:
  double time_;
  Eigen::Vector2d lastInside_;
};

class UgvPlant {
 public:
  using Model = models::GroundVehicle;
  using Point = Model::Point;
  using Input = Model::Input;
  /// Commands that may wait for their latency at the same time.
  static constexpr int kCommandBufferCapacity = 256;

  /// Validates the parameters (ConfigError). The vehicle starts at rest at the centre of the
  /// domain box (the origin when unbounded), heading 0.
  UgvPlant(const UgvPlantParams& params, PlantMode mode, std::uint64_t seed, Model model);
  UgvPlant(const UgvPlantParams& params, PlantMode mode, std::uint64_t seed,
           std::shared_ptr<const SurfaceFunction> surface);

  /// Time 0, state x0 (validated: finite, inside the domain, on the surface), the actual speed
  /// and yaw rate u0 (Realistic: clipped to the limits) and u0 as the command in effect; the
  /// latency buffer emptied; the noise streams, biases and the slip process re-drawn from the
  /// seed (so a reset plant repeats its run bit for bit).
  void reset(const Point& x0, const Input& u0 = Input::Zero());

  /// The MPC command at the current time(); the plant uses it from time() + latency on (Ideal
  /// mode: immediately). NonFiniteError for NaN/∞; ommpc::Error when more than
  /// kCommandBufferCapacity commands wait for their latency.
  void command(const Input& u);
  /// Integrates from time() to time() + duration (duration >= 0, finite). LeftDomainError when
  /// the vehicle would leave the surface's domain, ommpc::Error if the state became non-finite;
  /// in both cases the state stays at the last good step and time() at its time.
  void advance(double duration);

  double time() const { return t_; }
  /// (p, R) of the true state, a point of the model's manifold.
  Point trueState() const;
  /// The localization estimate the controller gets (Ideal mode: the true state). Advances the
  /// estimate's noise stream (separate from the slip's, so how often it is called does not
  /// change the motion). A noisy (x, y) that falls outside the domain is pulled back towards the
  /// true one onto the domain's edge.
  Point estimate();
  /// The actual (v, ω) (Ideal: the command).
  Input actualInput() const;
  /// The actual longitudinal speed v, m/s.
  double speed() const { return actualInput()[0]; }
  /// The command the lags currently track (after latency, before saturation).
  const Input& appliedCommand() const { return applied_; }
  /// (x, y, F(x, y)).
  const Eigen::Vector3d& position3d() const { return p3_; }
  /// The 3-D velocity now: v x_b + s y_b, tangent to the surface.
  Eigen::Vector3d velocity3d() const;
  /// The lateral slip velocity s along y_b now, m/s (0 in Ideal mode).
  double slipVelocity() const;
  /// (x_b, y_b, z_b) of the true state as columns (body to world).
  Eigen::Matrix3d bodyAxes() const { return model_.bodyAxes(trueState()); }

  const UgvPlantParams& params() const { return params_; }
  PlantMode mode() const { return mode_; }
  /// The command latency in effect (0 in Ideal mode).
  double latency() const { return mode_ == PlantMode::Realistic ? params_.latency : 0.0; }
  std::uint64_t seed() const { return seed_; }
  const Model& model() const { return model_; }
  /// The constant localization biases drawn for this seed, (b_x, b_y, b_ψ) (zero in Ideal mode).
  const Eigen::Vector3d& localizationBias() const { return bias_; }

 private:
  using Vec5 = Eigen::Matrix<double, 5, 1>;  // x, y, ψ, v, ω
  void reseed();
  void derivative(const Vec5& y, Vec5& dy) const;
  void step(double h);
  [[noreturn]] void leftDomain(const Eigen::Vector2d& xy) const;
  Input saturated(const Input& u) const;

  UgvPlantParams params_;
  PlantMode mode_;
  std::uint64_t seed_;
  Model model_;
  const SurfaceFunction* f_;  // owned by model_

  double h_ = 0.0;          // integrator step
  double ouDecay_ = 0.0;    // exp(−h / correlation_time) for a full step
  double ouDiffuse_ = 0.0;  // √(1 − ouDecay_²)

  // State.
  double t_ = 0.0;
  Vec5 y_ = Vec5::Zero();
  Eigen::Vector3d p3_ = Eigen::Vector3d::Zero();
  Input applied_ = Input::Zero();
  Input target_ = Input::Zero();  // saturated applied_ (Realistic)
  double xi_ = 0.0;               // unit OU process of the slip

  // Latency ring buffer: the time each command takes effect.
  std::array<double, kCommandBufferCapacity> cmdTime_{};
  std::array<Input, kCommandBufferCapacity> cmd_{};
  int cmdHead_ = 0;
  int cmdCount_ = 0;

  // Noise.
  std::mt19937_64 estimateRng_;
  std::mt19937_64 slipRng_;
  std::normal_distribution<double> estimateNormal_;
  std::normal_distribution<double> slipNormal_;
  Eigen::Vector3d bias_ = Eigen::Vector3d::Zero();
};

}  // namespace ommpc::sim
