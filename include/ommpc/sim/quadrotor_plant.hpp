#pragma once
/// \file quadrotor_plant.hpp
/// A quadrotor simulator to close the loop around the MPC, more honest than the MPC's model.
///
/// Frames: ENU world, FLU body (the default of models::Quadrotor), gravity (0, 0, −g).
/// Command interface: the MPC's input u = (a_T, ω): mass-normalized collective thrust (m/s²) and
/// body rates (rad/s).
///
/// * `PlantMode::Ideal`: exactly the MPC's model, ṗ = v, v̇ = g + a_T R e₃, Ṙ = R⌊ω⌋, with the
///   commanded (a_T, ω) applied at once and held (zero-order hold); no lag, latency, noise, drag.
/// * `PlantMode::Realistic`: a 6-DoF rigid body (mass, full inertia, Euler's equations) with
///   a PX4-like body-rate PID at `rate_controller.rate` (default 400 Hz) fed by a noisy, biased
///   gyro; an X-configuration mixer with airmode-like desaturation (roll/pitch torque first,
///   then yaw, the collective is shifted); four motors with first-order thrust lag (faster
///   spin-up than spin-down) clipped to [T_min, T_max]; linear rotor drag in the body frame
///   (plus optional thrust-proportional induced drag); command latency; and a noisy, biased state
///   estimate.
///
/// Integration: classical RK4 on SO(3) × R¹³ (Runge–Kutta–Munthe-Kaas: R = R₀ Exp(θ), the
/// local coordinate θ integrated with θ̇ = J_r⁻¹(θ) ω truncated after the θ² term, which keeps
/// order 4), at `integrator_rate` (default 2 kHz); the rate loop ticks on its own grid, the
/// integration steps are cut at its ticks. Everything after construction is allocation free and
/// deterministic for a given seed (std::mt19937_64, libstdc++'s normal_distribution).
///
/// Details, default values and their origin: docs/simulator.md; the defaults are also in
/// config/quadrotor.yaml.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <random>
#include <string>

#include "ommpc/manifold/so3.hpp"
#include "ommpc/models/quadrotor.hpp"

namespace ommpc::config {
class Reader;
class Writer;
template <class C>
class Schema;
}  // namespace ommpc::config

namespace ommpc::sim {

enum class PlantMode { Ideal, Realistic };

/// The longest closed-loop run the simulators accept, in control steps (ground vehicle) or 10 ms
/// metric samples (quadrotor): 10^6, i.e. 2.8 h of quadrotor flight. Checked before anything is
/// allocated; a run beyond it is a ConfigError naming this limit.
inline constexpr double kMaxRunSteps = 1e6;
/// "ideal" / "realistic"; ConfigError otherwise.
PlantMode parsePlantMode(const std::string& name);
const char* toString(PlantMode mode);

struct MotorParams {
  double thrustMin = 0.3;   ///< N per motor (idle)
  double thrustMax = 12.1;  ///< N per motor: 4 T_max / m = 44 m/s² ≈ 4.5 g at 1.1 kg
  double tauUp = 0.015;     ///< s, first-order time constant when the thrust rises
  double tauDown = 0.025;   ///< s, when it falls (propellers are braked by drag only)
};

struct MixerParams {
  double armLength = 0.17;              ///< m, centre to motor axis (X configuration)
  double yawMomentCoefficient = 0.016;  ///< m, rotor drag torque / thrust (κ = c_Q / c_T)
};

/// Body-rate PID in angular-acceleration units: τ = J α + ω̂ × J ω̂ with
/// α = K_p e + I − K_d LPF(dω̂/dt) + K_ff ω_c (+ dω_c/dt), e = ω_c − ω̂, İ = K_i e (anti-windup).
struct RateControllerParams {
  double rate = 400.0;                                     ///< Hz
  Eigen::Vector3d kp = Eigen::Vector3d(50.0, 50.0, 20.0);  ///< 1/s
  Eigen::Vector3d ki = Eigen::Vector3d(67.0, 67.0, 10.0);  ///< 1/s²
  Eigen::Vector3d kd = Eigen::Vector3d(0.6, 0.6, 0.0);     ///< dimensionless (s × 1/s)
  Eigen::Vector3d integratorLimit = Eigen::Vector3d(30.0, 30.0, 10.0);  ///< |I| bound, rad/s²
  Eigen::Vector3d feedForward = Eigen::Vector3d::Zero();                ///< K_ff, 1/s
  double derivativeCutoff = 30.0;     ///< Hz, first-order low-pass on the D term
  bool inertiaFeedForward = false;    ///< add J dω_c/dt (finite difference per tick)
  bool gyroscopicFeedForward = true;  ///< add ω̂ × J ω̂
};

/// a_drag = R (−D Rᵀv − k_ind (ΣT/m) P_xy Rᵀv), body-frame velocity Rᵀv.
struct DragParams {
  Eigen::Vector3d linear = Eigen::Vector3d(0.4, 0.4, 0.1);  ///< D, 1/s (per unit mass)
  double induced = 0.0;  ///< k_ind, s/m: horizontal drag proportional to the collective thrust
};

/// Standard deviations; each bias is drawn once per seed from N(0, σ_bias²) per axis.
struct NoiseParams {
  double position = 0.005;      ///< m
  double positionBias = 0.01;   ///< m
  double velocity = 0.02;       ///< m/s
  double velocityBias = 0.01;   ///< m/s
  double attitude = 0.003;      ///< rad (rotation vector, right perturbation)
  double attitudeBias = 0.005;  ///< rad
  double gyro = 0.01;           ///< rad/s per rate-loop sample
  double gyroBias = 0.003;      ///< rad/s
};

/// Leaving the envelope is an ommpc::Error (the simulation diverged).
struct EnvelopeParams {
  double maxPosition = 1e4;  ///< m
  double maxSpeed = 500.0;   ///< m/s
  double maxRate = 200.0;    ///< rad/s
};

struct QuadrotorPlantParams {
  double mass = 1.1;                                               ///< kg
  double gravity = 9.81;                                           ///< m/s²
  Eigen::Vector3d inertia = Eigen::Vector3d(0.010, 0.010, 0.018);  ///< J_xx, J_yy, J_zz, kg m²
  Eigen::Vector3d inertiaProducts = Eigen::Vector3d::Zero();       ///< J_xy, J_xz, J_yz, kg m²
  double integratorRate = 2000.0;                                  ///< Hz, RK4 steps per second
  double latency = 0.01;  ///< s, from command() to the rate loop using the command
  MotorParams motor;
  MixerParams mixer;
  RateControllerParams rateController;
  DragParams drag;
  NoiseParams noise;
  EnvelopeParams envelope;

  /// The symmetric inertia matrix [[Jxx, Jxy, Jxz], [Jxy, Jyy, Jyz], [Jxz, Jyz, Jzz]].
  Eigen::Matrix3d inertiaMatrix() const;
  /// 4 T_max / m, the largest collective the plant can produce (m/s²).
  double maxThrustAcceleration() const { return 4.0 * motor.thrustMax / mass; }

  /// Throws ConfigError naming the first inconsistent parameter.
  void validate() const;
  /// Overrides the values present in the `plant` section (see config/quadrotor.yaml), checks
  /// their ranges, rejects unknown keys (finish()) and validates the result; every error names
  /// the file, line and key.
  void read(const config::Reader& plantSection);
  /// Writes every parameter with the key names read() accepts.
  void write(config::Writer& plantSection) const;
};
/// The key table of QuadrotorPlantParams (section plant:): read, validate, write and --keys.
const config::Schema<QuadrotorPlantParams>& quadrotorPlantSchema();

struct PlantState {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();            ///< world position, m
  Eigen::Vector3d v = Eigen::Vector3d::Zero();            ///< world velocity, m/s
  Rotation R;                                             ///< body to world
  Eigen::Vector3d omega = Eigen::Vector3d::Zero();        ///< body rate, rad/s
  Eigen::Vector4d motorThrust = Eigen::Vector4d::Zero();  ///< N (Ideal: m a_T / 4 each)
};

class QuadrotorPlant {
 public:
  using Point = models::Quadrotor::Point;
  using Input = models::Quadrotor::Input;
  /// Commands that may wait for their latency at the same time.
  static constexpr int kCommandBufferCapacity = 256;

  /// Validates the parameters (ConfigError). The plant starts at rest at the origin, hovering.
  QuadrotorPlant(const QuadrotorPlantParams& params, PlantMode mode, std::uint64_t seed);

  /// Time 0, state x0 at rest (ω = 0), the command u0 (default: hover, a_T = g, ω = 0) in
  /// effect and the motors in steady state for it, controller memory cleared, the noise streams
  /// and biases re-drawn from the seed (so a reset plant repeats its run bit for bit).
  void reset(const Point& x0);
  void reset(const Point& x0, const Input& u0);
  /// Like reset(x0, u0) but with the full state (rates, motor thrusts); Realistic mode only for
  /// non-zero rates and arbitrary motor thrusts, which must lie in [T_min, T_max].
  void reset(const PlantState& state, const Input& u0);

  /// The MPC command at the current time(); the rate loop uses it from time() + latency on
  /// (Ideal mode: immediately). NonFiniteError for NaN/∞; ommpc::Error when more than
  /// kCommandBufferCapacity commands wait for their latency.
  void command(const Input& u);
  /// Integrates from time() to time() + duration (duration ≥ 0, finite). ommpc::Error if the
  /// simulation diverges (non-finite state, or outside the envelope); the state is then left at
  /// the last good step.
  void advance(double duration);

  double time() const { return t_; }
  const PlantState& trueState() const { return state_; }
  /// (p, v, R) of the true state.
  Point trueModelState() const;
  /// The state estimate the controller gets: p + b_p + n_p, v + b_v + n_v, R Exp(b_θ + n_θ),
  /// with white Gaussian n and constant biases b. Advances the estimate's noise stream
  /// (separate from the gyro's, so how often it is called does not change the flight). Ideal
  /// mode: the true state.
  Point estimate();
  /// (Σ T_i / m, true body rates): what an IMU-based observer would see. Ideal: the command.
  Input actualInput() const;
  /// The command the rate loop currently uses (after latency).
  const Input& appliedCommand() const { return applied_; }
  /// The motor thrust setpoints currently held (mixer output, or the override).
  const Eigen::Vector4d& motorSetpoints() const { return setpoints_; }

  /// Open loop (Realistic mode): the motors track these setpoints (clipped to [T_min, T_max])
  /// instead of the mixer's output until releaseMotors() or reset(). For tests and motor-level
  /// experiments; the rate loop keeps running but its output is ignored.
  void overrideMotors(const Eigen::Vector4d& setpoints);
  void releaseMotors();

  const QuadrotorPlantParams& params() const { return params_; }
  PlantMode mode() const { return mode_; }
  std::uint64_t seed() const { return seed_; }
  /// The constant biases drawn for this seed (zero in Ideal mode).
  const Eigen::Vector3d& gyroBias() const { return gyroBias_; }
  Eigen::Matrix<double, 9, 1> estimateBias() const;

  /// Motor layout (PX4 quad X, FLU body, a = arm/√2): 1 front-right (a, −a), 2 rear-left (−a, a),
  /// 3 front-left (a, a), 4 rear-right (−a, −a); 1 and 2 spin counter-clockwise (yaw torque −κT),
  /// 3 and 4 clockwise (+κT). The collective force and body torque of four motor thrusts:
  Eigen::Vector4d wrench(const Eigen::Vector4d& thrust) const;  ///< (ΣT, τ_x, τ_y, τ_z)
  /// The mixer: motor setpoints in [T_min, T_max] for a collective force F (N) and body torque
  /// τ (N m). Priorities: roll/pitch torque first (scaled down only when it alone exceeds the
  /// motor range; the collective is shifted to make it fit, as PX4's airmode does), then yaw in
  /// the headroom left (scaled down, never moving the collective); the collective gives way.
  /// `saturation` (optional) gets +1/−1 per axis when the torque about it was cut in that
  /// direction, 0 otherwise.
  Eigen::Vector4d mix(double collective, const Eigen::Vector3d& torque,
                      Eigen::Vector3d* saturation = nullptr) const;

 private:
  using Vec16 = Eigen::Matrix<double, 16, 1>;  // p, v, θ, ω, T
  void reseed();
  void rateLoopTick();
  void derivative(const Eigen::Matrix3d& R0, const Vec16& y, Vec16& dy) const;
  void integrate(double h);
  void checkEnvelope(const PlantState& s) const;

  QuadrotorPlantParams params_;
  PlantMode mode_;
  std::uint64_t seed_;

  // Derived constants.
  Eigen::Matrix3d J_, Jinv_;
  double h_ = 0.0;     // integrator step
  double tick_ = 0.0;  // rate-loop period
  double armA_ = 0.0;  // arm / √2
  Eigen::Vector3d gravity_;

  // State.
  double t_ = 0.0;
  long long nextTick_ = 0;  // index of the next rate-loop tick (at nextTick_ × tick_)
  PlantState state_;
  Input applied_;
  Eigen::Vector4d setpoints_ = Eigen::Vector4d::Zero();
  bool motorsOverridden_ = false;

  // Rate controller memory.
  Eigen::Vector3d integral_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d derivFiltered_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d prevGyro_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d prevRateCommand_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d saturation_ = Eigen::Vector3d::Zero();
  bool firstTick_ = true;

  // Latency ring buffer.
  std::array<double, kCommandBufferCapacity> cmdTime_{};
  std::array<Input, kCommandBufferCapacity> cmd_{};
  int cmdHead_ = 0;
  int cmdCount_ = 0;

  // Noise.
  std::mt19937_64 estimateRng_;
  std::mt19937_64 gyroRng_;
  std::normal_distribution<double> estimateNormal_;
  std::normal_distribution<double> gyroNormal_;
  Eigen::Vector3d positionBias_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocityBias_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d attitudeBias_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyroBias_ = Eigen::Vector3d::Zero();
};

}  // namespace ommpc::sim
