#pragma once
/// \file
/// The attitude-command MPC baseline, after Kamel, Stastny, Alexis and Siegwart, "Model
/// Predictive Control for Trajectory Tracking of Unmanned Aerial Vehicles Using Robot Operating
/// System" (2017), the linear / nonlinear MPC of the mav_control_rw package: an MPC that commands
/// roll, pitch and thrust to an attitude loop that is modelled as a first-order response.
///
/// Model (AttitudeCommandModel), state x = (p, v, φ, θ) ∈ R⁸, input u = (φ_cmd, θ_cmd, a_T):
///
///   ṗ = v,   v̇ = a_T R(φ, θ, ψ) e₃ + g (− R D Rᵀ v with rotor drag),   φ̇ = (k_φ φ_cmd − φ)/τ_φ, θ̇
///   = (k_θ θ_cmd − θ)/τ_θ,
///
/// with R(φ, θ, ψ) = R_z(ψ) R_y(θ) R_x(φ) (ZYX Euler angles, ENU world / FLU body as
/// models::Quadrotor), g = (0, 0, −|g|) and the yaw ψ a constant of the model (the current
/// measured yaw, held over the horizon; yaw itself is controlled outside, by a yaw-rate loop).
/// With `discretizationDt` = h > 0 the model's flow is the *mean* flow of one classical RK4 step
/// of length h (`substeps` RK4 steps of h/substeps), f̄(x, u) = (Φ_h(x, u) − x)/h, so that the
/// canonical discrete model x + h f̄(x, u) used by OnManifoldMpc is the RK4 step itself (the
/// reference implementation discretizes its model exactly / with an RK integrator as well); the
/// analytic Jacobians of f̄ follow the RK4 stages by the chain rule.
///
/// Controller (AttitudeMpc, name "attitude-mpc"): step() runs at the inner-loop rate
/// (period() = innerPeriod, 400 Hz by default) and re-solves the MPC every `mpcEvery`-th call
/// (100 Hz by default, as mav_control_rw). Each solve
///  * measures roll, pitch, yaw (ZYX) of the estimate and works in the heading frame, the world
///    frame turned by the measured yaw ψ₀ about z (p' = R_z(ψ₀)ᵀp, v' = R_z(ψ₀)ᵀv); gravity and
///    the translational dynamics are invariant under that turn, so this *is* the model with ψ₀
///    held, and the commanded roll and pitch are those relative to the current heading;
///  * samples the flatness reference at t + kΔt, k = 0..N: p^d, v^d (turned), the roll and pitch
///    that put R(φ^d, θ^d, ψ₀) e₃ on the reference thrust axis R^d e₃, the thrust a_T^d, and (by
///    default) the roll/pitch-rate feed-forward φ_cmd^d = (φ^d + τ_φ φ̇^d)/k_φ (likewise θ), so
///    that the reference satisfies the model;
///  * solves the LTV MPC OnManifoldMpc<AttitudeCommandModel> (on R⁸ it is ordinary linear
///    time-varying MPC, linearized along the reference window, with the reference defect), with
///    input bounds |φ_cmd|, |θ_cmd| ≤ maxTilt (45°) and a_T ∈ [thrustMin, thrustMax]; the
///    terminal weight is the discrete LQR cost-to-go at hover (DARE) unless one is given.
/// Between solves the command (φ_cmd, θ_cmd, a_T) is held. The inner loop, every call:
///   φ̇_des = (k_φ φ_cmd − φ)/τ_φ,  θ̇_des = (k_θ θ_cmd − θ)/τ_θ,
///   ψ̇_des = ψ̇_d + K_ψ wrap(ψ_d − ψ)           (ψ_d, ψ̇_d: the flat output's heading),
///   ω = E(φ, θ) (φ̇_des, θ̇_des, ψ̇_des)           (ZYX Euler rates to body rates), clipped,
/// which makes the closed attitude loop exactly the model's first-order response on a plant
/// that tracks body rates instantly (the ideal plant), and close to it on the realistic plant.
///
/// Limits. A reference that needs more tilt than |φ|, |θ| ≤ maxTilt (flips, steep turns) cannot
/// be represented: the reference roll/pitch are clamped to ±maxTilt (their feed-forward rate
/// dropped), the vehicle flies saturated, and every step whose current reference (stage 0)
/// needs more reports ok = false with a message (the thrust axis inverted, or the roll/pitch
/// needed and the time). A QP that is not solved gives the MPC's safe command and ok = false.
/// The command is always finite.
///
/// Errors. Params::validate() throws ConfigError naming the field; a non-finite estimate throws
/// NonFiniteError (a non-unit quaternion NotOnManifoldError). step() does not allocate (except
/// for the failure message when ok = false).
#include <Eigen/Core>
#include <cmath>
#include <memory>

#include "ommpc/control/drag.hpp"
#include "ommpc/control/quadrotor_controller.hpp"
#include "ommpc/manifold/rn.hpp"
#include "ommpc/qp/ocp_qp.hpp"

namespace ommpc::control {

struct AttitudeCommandModelParams {
  double gravity = 9.81;          ///< |g|, m/s²
  double tauRoll = 0.1;           ///< τ_φ, s
  double tauPitch = 0.1;          ///< τ_θ, s
  double gainRoll = 1.0;          ///< k_φ
  double gainPitch = 1.0;         ///< k_θ
  double yaw = 0.0;               ///< ψ held over the horizon, rad
  double discretizationDt = 0.0;  ///< h, s; 0: flow() is the continuous vector field
  int substeps = 1;               ///< RK4 steps per h
  /// Linear rotor drag D (body frame, 1/s): v̇ gains −R D Rᵀ v (drag.hpp). Zero: none.
  Eigen::Vector3d drag = Eigen::Vector3d::Zero();
  void validate() const;  ///< throws ConfigError
};

class AttitudeCommandModel {
 public:
  using Params = AttitudeCommandModelParams;
  using State = Rn<8>;
  using Point = Eigen::Matrix<double, 8, 1>;
  static constexpr int kInputDim = 3;
  using Input = Eigen::Matrix<double, 3, 1>;
  using Flow = Point;
  using JacobianX = Eigen::Matrix<double, 8, 8>;
  using JacobianU = Eigen::Matrix<double, 8, 3>;
  /// State layout: p (0..2), v (3..5), φ (6), θ (7); input: φ_cmd (0), θ_cmd (1), a_T (2).
  static constexpr int kPos = 0, kVel = 3, kRoll = 6, kPitch = 7;
  static constexpr int kRollCmd = 0, kPitchCmd = 1, kThrust = 2;

  AttitudeCommandModel() : AttitudeCommandModel(Params{}) {}
  explicit AttitudeCommandModel(const Params& params);

  const State& manifold() const { return state_; }
  const Params& params() const { return params_; }

  /// The continuous vector field f_c(x, u) and its Jacobians.
  Flow continuousFlow(const Point& x, const Input& u) const { return field<double>(x, u); }
  void continuousJacobians(const Point& x, const Input& u, JacobianX& Jx, JacobianU& Ju) const;

  /// f_c (discretizationDt = 0) or the mean RK4 flow f̄ (discretizationDt > 0).
  Flow flow(const Point& x, const Input& u) const {
    return params_.discretizationDt > 0.0 ? meanFlow<double>(x, u) : field<double>(x, u);
  }
  /// Analytic Jacobians of flow(): ∂f/∂δx (8×8) and ∂f/∂δu (8×3).
  void flowJacobians(const Point& x, const Input& u, JacobianX& Jx, JacobianU& Ju) const;
  void flowAndJacobians(const Point& x, const Input& u, Flow& f, JacobianX& Jx,
                        JacobianU& Ju) const;
  /// flow(x + δx, u) for a generic scalar (automatic differentiation; tests).
  template <class T>
  Eigen::Matrix<T, 8, 1> flowLocal(const Point& x, const Eigen::Matrix<T, 8, 1>& dx,
                                   const Eigen::Matrix<T, 3, 1>& u) const {
    const Eigen::Matrix<T, 8, 1> xt = x.cast<T>() + dx;
    return params_.discretizationDt > 0.0 ? meanFlow<T>(xt, u) : field<T>(xt, u);
  }

  /// R(φ, θ, ψ) e₃ with ψ = params().yaw.
  Eigen::Vector3d thrustAxis(double roll, double pitch) const;

 private:
  template <class T>
  Eigen::Matrix<T, 8, 1> field(const Eigen::Matrix<T, 8, 1>& x,
                               const Eigen::Matrix<T, 3, 1>& u) const {
    using std::cos;
    using std::sin;
    const T cr = cos(x[kRoll]), sr = sin(x[kRoll]);
    const T cp = cos(x[kPitch]), sp = sin(x[kPitch]);
    // R_z(ψ) (sθ cφ, −sφ, cθ cφ)
    const T bx = sp * cr, by = -sr;
    Eigen::Matrix<T, 8, 1> f;
    f.template segment<3>(kPos) = x.template segment<3>(kVel);
    f[kVel + 0] = u[kThrust] * (cy_ * bx - sy_ * by);
    f[kVel + 1] = u[kThrust] * (sy_ * bx + cy_ * by);
    f[kVel + 2] = u[kThrust] * (cp * cr) - params_.gravity;
    if (hasDrag_) {
      const Eigen::Matrix<T, 3, 3> R = drag::zyx<T>(x[kRoll], x[kPitch], T(params_.yaw));
      f.template segment<3>(kVel) +=
          drag::acceleration<T>(R, params_.drag, x.template segment<3>(kVel).eval());
    }
    f[kRoll] = (params_.gainRoll * u[kRollCmd] - x[kRoll]) / params_.tauRoll;
    f[kPitch] = (params_.gainPitch * u[kPitchCmd] - x[kPitch]) / params_.tauPitch;
    return f;
  }
  template <class T>
  Eigen::Matrix<T, 8, 1> meanFlow(const Eigen::Matrix<T, 8, 1>& x0,
                                  const Eigen::Matrix<T, 3, 1>& u) const {
    const double h = params_.discretizationDt / params_.substeps;
    Eigen::Matrix<T, 8, 1> x = x0;
    for (int s = 0; s < params_.substeps; ++s) {
      const Eigen::Matrix<T, 8, 1> k1 = field<T>(x, u);
      const Eigen::Matrix<T, 8, 1> k2 = field<T>((x + (0.5 * h) * k1).eval(), u);
      const Eigen::Matrix<T, 8, 1> k3 = field<T>((x + (0.5 * h) * k2).eval(), u);
      const Eigen::Matrix<T, 8, 1> k4 = field<T>((x + h * k3).eval(), u);
      x += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
    return (x - x0) / params_.discretizationDt;
  }

  Params params_{};
  State state_{};
  double cy_ = 1.0, sy_ = 0.0;  // cos ψ, sin ψ
  bool hasDrag_ = false;
};

struct AttitudeMpcParams {
  using Vec8 = Eigen::Matrix<double, 8, 1>;
  // --- the attitude response the MPC assumes and the inner loop realizes
  double tauRoll = 0.1;    ///< τ_φ, s
  double tauPitch = 0.1;   ///< τ_θ, s
  double gainRoll = 1.0;   ///< k_φ
  double gainPitch = 1.0;  ///< k_θ
  double gravity = 9.81;   ///< |g|, m/s²
  /// Linear rotor drag D the model assumes (models::QuadrotorParams::drag), 1/s.
  Eigen::Vector3d drag = Eigen::Vector3d::Zero();
  // --- MPC
  int horizon = 20;  ///< N
  double dt = 0.05;  ///< Δt, s (prediction step)
  int mpcEvery = 4;  ///< the MPC is solved every mpcEvery-th step() (100 Hz by default)
  int substeps = 1;  ///< RK4 steps per Δt in the model's discretization
  /// Stage weight on (δp, δv, δφ, δθ) (diagonal) and on (δφ_cmd, δθ_cmd, δa_T).
  Vec8 stateWeight = (Vec8() << 3200, 3200, 3200, 30, 30, 30, 5, 5).finished();
  Eigen::Vector3d inputWeight = Eigen::Vector3d(80.0, 80.0, 0.5);
  /// Terminal weight: the DARE solution at hover when true, else diag(terminalWeight).
  bool terminalFromRiccati = true;
  Vec8 terminalWeight = (Vec8() << 3200, 3200, 3200, 30, 30, 30, 5, 5).finished();
  double maxTilt = 0.7853981633974483;  ///< |φ_cmd|, |θ_cmd| bound, rad (45°)
  double thrustMin = 0.5;               ///< a_T bounds, m/s²
  double thrustMax = 39.0;
  bool attitudeRateFeedForward = true;  ///< φ_cmd^d = (φ^d + τ φ̇^d)/k instead of φ^d/k
  qp::SolverSettings solver{};
  // --- inner attitude loop
  double innerPeriod = 0.0025;  ///< s, period() (400 Hz)
  double yawGain = 1.8;         ///< K_ψ, 1/s (mav_control_rw's K_yaw)
  double rateMax = 12.0;        ///< |ω_i| bound of the rate command, rad/s
  void validate() const;        ///< throws ConfigError naming the field
  /// The model these parameters describe (yaw 0, discretized with Δt).
  AttitudeCommandModelParams model() const;
};

class AttitudeMpc final : public QuadrotorController {
 public:
  using Params = AttitudeMpcParams;
  using Point = models::Quadrotor::Point;
  using Input = models::Quadrotor::Input;

  explicit AttitudeMpc(const Params& params = Params());
  ~AttitudeMpc() override;
  AttitudeMpc(const AttitudeMpc&) = delete;
  AttitudeMpc& operator=(const AttitudeMpc&) = delete;

  std::string name() const override { return "attitude-mpc"; }
  double period() const override;
  ControlOutput step(double t, const Point& x, const reference::QuadrotorReference& ref) override;
  void reset() override;

  const Params& params() const;
  /// The command (φ_cmd, θ_cmd, a_T) of the last MPC solve (hover before the first).
  Eigen::Vector3d attitudeCommand() const;
  /// MPC solves since construction / reset().
  long solves() const;

  /// The inner loop: (a_T, ω) for attitude R (body to world), the command (φ_cmd, θ_cmd, a_T)
  /// and the heading reference ψ_d, ψ̇_d (see the file comment). Thrust clipped to
  /// [thrustMin, thrustMax], rates to ±rateMax. Allocation free, never NaN for finite input.
  static Input innerLoop(const Params& p, const Eigen::Matrix3d& R, const Eigen::Vector3d& command,
                         double yawRef, double yawRateRef);
  /// ZYX Euler angles (roll φ, pitch θ, yaw ψ) of R = R_z(ψ) R_y(θ) R_x(φ); θ ∈ [−π/2, π/2].
  static Eigen::Vector3d eulerZyx(const Eigen::Matrix3d& R);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

QuadrotorControllerPtr makeAttitudeMpc(const AttitudeMpcParams& params = {});

}  // namespace ommpc::control
