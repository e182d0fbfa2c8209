#pragma once
/// \file euler_mpc.hpp
/// The Euler-angle MPC baseline of the comparison study (issue 6): the same quadrotor, inputs
/// (a_T, ω), weights, bounds, horizon and QP machinery as the on-manifold MPC, but the attitude
/// is represented by roll-pitch-yaw (ZYX) Euler angles η = (φ, θ, ψ) in a vector space,
///   R(η) = R_z(ψ) R_y(θ) R_x(φ),
/// so the state is R³ × R³ × R³ = (p, v, η) and the error δη = η − η^d is linearized along the
/// reference ("Euler-angle MPC linearized along the reference").
///
/// Model (ENU world / FLU body, g = (0, 0, −g)):
///   ṗ = v,  v̇ = g + a_T R(η) e₃ (− R(η) D R(η)ᵀ v with rotor drag),  η̇ = W(η)⁻¹ ω,
///   W(η)⁻¹ = [[1, sφ tθ, cφ tθ], [0, cφ, −sφ], [0, sφ/cθ, cφ/cθ]],
/// with analytic Jacobians (and flowLocal<T> for automatic differentiation). W(η)⁻¹ is singular
/// at cos θ = 0 (pitch ±90°, gimbal lock): flow() and its Jacobians are not finite there, and
/// the controller refuses to linearize near it (see EulerMpcParams::singularityCos).
///
/// Euler angles of a rotation. eulerFromRotation gives the principal angles (φ, ψ ∈ [−π, π],
/// θ ∈ [−π/2, π/2]). Every rotation has two families of representations, (φ, θ, ψ) and
/// (φ + π, π − θ, ψ + π), each up to multiples of 2π per angle; eulerNearest picks the member
/// nearest a given η. Since η is a point of R³, not of a chart restricted to |θ| < 90°, the
/// reference is unwrapped continuously in time across φ, ψ = ±π *and* across the family change
/// that the principal angles make when θ passes ±90° (the gimbal-lock branch jump of φ and ψ
/// by π); θ may then leave [−90°, 90°] (a pitch loop is θ = 0 → 360° with φ, ψ constant).
#include <Eigen/Core>
#include <cmath>
#include <memory>
#include <string>

#include "ommpc/control/drag.hpp"
#include "ommpc/control/quadrotor_controller.hpp"
#include "ommpc/manifold/product.hpp"
#include "ommpc/manifold/rn.hpp"
#include "ommpc/models/quadrotor.hpp"

namespace ommpc::control {

// ---- ZYX Euler angles η = (φ, θ, ψ) -------------------------------------------------------

/// R(η) = R_z(ψ) R_y(θ) R_x(φ) for any real η.
Eigen::Matrix3d eulerToRotation(const Eigen::Vector3d& eta);
/// The principal angles of a rotation matrix: φ = atan2(R₂₁, R₂₂), θ = atan2(−R₂₀, |cos θ|),
/// ψ = atan2(R₁₀, R₀₀); at exact gimbal lock (|cos θ| < 1e-12) ψ = 0 and φ carries the whole
/// rotation about the vertical. Never NaN for a finite R.
Eigen::Vector3d eulerFromRotation(const Eigen::Matrix3d& R);
/// The representation of the rotation R(eta) nearest `near` (Euclidean distance) among both
/// families (φ, θ, ψ) and (φ + π, π − θ, ψ + π), each angle shifted by multiples of 2π.
Eigen::Vector3d eulerNearest(const Eigen::Vector3d& eta, const Eigen::Vector3d& near);
/// |cos θ| of a rotation matrix, √(R₀₀² + R₁₀²): the same for every representation.
double eulerCosPitch(const Eigen::Matrix3d& R);
/// W(η)⁻¹, body rates to Euler-angle rates: η̇ = W(η)⁻¹ ω. Not finite at cos θ = 0.
Eigen::Matrix3d eulerRateMatrix(const Eigen::Vector3d& eta);

/// Continuous unwrapping of a sampled rotation signal: next(R, ω, h) returns the Euler angles
/// of R nearest the Euler-rate prediction η_prev + h W(η_prev)⁻¹ ω_prev from the previous
/// sample (the previous angles themselves when |cos θ_prev| < cosFloor, where the prediction is
/// meaningless), and the first call after reset() the principal angles. The prediction follows
/// the fast φ/ψ motion near gimbal lock, where plain nearest-neighbour unwrapping would pick
/// the wrong branch. `lastJump()` is the distance between the result and the prediction (0 on
/// the first call): a large value means the signal jumped between branches.
class EulerUnwrapper {
 public:
  explicit EulerUnwrapper(double cosFloor = 0.05) : cosFloor_(cosFloor) {}
  void reset() { have_ = false; }
  bool hasPrevious() const { return have_; }
  /// R is the next sample, omega its body rate (used for the sample after it), h the time since
  /// the previous sample.
  Eigen::Vector3d next(const Eigen::Matrix3d& R, const Eigen::Vector3d& omega, double h);
  const Eigen::Vector3d& last() const { return eta_; }
  double lastJump() const { return jump_; }

 private:
  double cosFloor_;
  bool have_ = false;
  Eigen::Vector3d eta_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d omega_ = Eigen::Vector3d::Zero();
  double jump_ = 0.0;
};

// ---- the Euler-angle quadrotor model ------------------------------------------------------

/// The quadrotor with Euler-angle attitude, a System (system/system.hpp) on R³ × R³ × R³.
class EulerQuadrotor {
 public:
  using State = Product<Named<"p", R3>, Named<"v", R3>, Named<"eta", R3>>;
  using Point = State::Point;
  static constexpr int kInputDim = 4;
  using Input = Eigen::Matrix<double, 4, 1>;  ///< (a_T, ω_x, ω_y, ω_z), as models::Quadrotor
  using Flow = State::Flow;
  using JacobianX = Eigen::Matrix<double, 9, 9>;
  using JacobianU = Eigen::Matrix<double, 9, 4>;

  EulerQuadrotor() = default;
  /// |g| in m/s²; ConfigError unless positive and finite. drag: the linear rotor drag D
  /// (body frame, 1/s, each >= 0), v̇ gains −R(η) D R(η)ᵀ v (drag.hpp); zero: none.
  explicit EulerQuadrotor(double gravity, const Eigen::Vector3d& drag = Eigen::Vector3d::Zero());

  const State& manifold() const { return state_; }
  double gravity() const { return gravity_; }
  const Eigen::Vector3d& drag() const { return drag_; }

  /// f = (v, g + a_T R(η) e₃, W(η)⁻¹ ω). Not finite at cos θ = 0.
  Flow flow(const Point& x, const Input& u) const;
  /// J_x = ∂f/∂(p, v, η) and J_u = ∂f/∂(a_T, ω), analytic:
  ///   ∂v̇/∂η = a_T ∂(R(η)e₃)/∂η,  ∂v̇/∂a_T = R(η) e₃,  ∂η̇/∂ω = W(η)⁻¹,
  ///   ∂η̇/∂η: with a = sφ ω_y + cφ ω_z and b = cφ ω_y − sφ ω_z,
  ///   [[b tθ, a/cθ², 0], [−a, 0, 0], [b/cθ, a sθ/cθ², 0]].
  void flowJacobians(const Point& x, const Input& u, JacobianX& Jx, JacobianU& Ju) const;
  /// f and its Jacobians in one pass (what the linearization calls).
  void flowAndJacobians(const Point& x, const Input& u, Flow& f, JacobianX& Jx,
                        JacobianU& Ju) const;

  /// f(x ⊞ δx, u) = f(x + δx, u) for a generic scalar (automatic differentiation).
  template <class T>
  Eigen::Matrix<T, 9, 1> flowLocal(const Point& x, const Eigen::Matrix<T, 9, 1>& dx,
                                   const Eigen::Matrix<T, 4, 1>& u) const {
    using std::cos;
    using std::sin;
    const Eigen::Matrix<T, 3, 1> eta = x.get<"eta">().cast<T>() + dx.template segment<3>(6);
    const T sf = sin(eta[0]), cf = cos(eta[0]);
    const T st = sin(eta[1]), ct = cos(eta[1]);
    const T sp = sin(eta[2]), cp = cos(eta[2]);
    Eigen::Matrix<T, 9, 1> f;
    f.template segment<3>(0) = x.get<"v">().cast<T>() + dx.template segment<3>(3);
    f[3] = u[0] * (cp * st * cf + sp * sf);
    f[4] = u[0] * (sp * st * cf - cp * sf);
    f[5] = u[0] * (ct * cf) - T(gravity_);
    const T a = sf * u[2] + cf * u[3];
    f[6] = u[1] + (st / ct) * a;
    f[7] = cf * u[2] - sf * u[3];
    f[8] = a / ct;
    if (hasDrag_) {
      f.template segment<3>(3) += drag::acceleration<T>(drag::zyx<T>(eta[0], eta[1], eta[2]), drag_,
                                                        f.template segment<3>(0).eval());
    }
    return f;
  }

  /// (p, v, R) → (p, v, η) with η the representation of R nearest etaNear.
  static Point fromQuadrotor(const models::Quadrotor::Point& x, const Eigen::Vector3d& etaNear);
  /// (p, v, η) → (p, v, R(η)).
  static models::Quadrotor::Point toQuadrotor(const Point& x);

 private:
  State state_{};
  double gravity_ = 9.81;
  Eigen::Vector3d drag_ = Eigen::Vector3d::Zero();
  bool hasDrag_ = false;
};

// ---- the controller -----------------------------------------------------------------------

struct EulerMpcParams {
  int horizon = 8;   ///< N
  double dt = 0.01;  ///< Δt, s; also the controller's period
  /// Diagonal weights on (δp, δv, δη), (δa_T, δω) and the terminal δx: the paper's
  /// Q = P = diag(15000×3, 40×3, 80×3), R = diag(0.5, 0.6, 0.6, 0.6), the attitude block on δη.
  Eigen::Matrix<double, 9, 1> q = models::paperStateWeight().diagonal();
  Eigen::Vector4d r = models::paperInputWeight().diagonal();
  Eigen::Matrix<double, 9, 1> p = models::paperStateWeight().diagonal();
  double gravity = 9.81;  ///< |g|, m/s²
  /// Linear rotor drag D the model assumes (models::QuadrotorParams::drag), 1/s.
  Eigen::Vector3d drag = Eigen::Vector3d::Zero();
  double thrustMin = 0.5;  ///< a_T bounds, m/s²
  double thrustMax = 39.0;
  double rateMax = 12.0;  ///< |ω_i| bound, rad/s
  /// Singularity threshold: the step fails (ok = false) when |cos θ| of the measured attitude
  /// or of any reference sample of the horizon is below it. 0.05: |θ| within 2.87° of 90°,
  /// where 1/cos θ = 20 and the Jacobian terms in 1/cos²θ reach 400.
  double singularityCos = 0.05;
  /// Largest distance (rad) between an unwrapped reference sample and its Euler-rate prediction
  /// from the previous sample before the step fails with "Euler-angle branch jump".
  double branchJumpTolerance = 0.5;
  /// Reference defect c_k = y_k − x^d_{k+1} in the error system (DefectHandling::Exact), as the
  /// on-manifold MPC does by default.
  bool defect = true;
  void validate() const;  ///< throws ConfigError naming the parameter
};

/// The Euler-angle MPC as a QuadrotorController, name "euler-mpc", period dt.
///
/// Each step samples the flatness reference at t + kΔt (k = 0..N), converts R^d_k to Euler
/// angles unwrapped continuously in time (EulerUnwrapper, carried over from the previous step
/// when that was less than 10 dt ago), converts the estimate's attitude to the
/// representation nearest η^d_0, and runs OnManifoldMpc<EulerQuadrotor> on the window.
///
/// Failure (ok = false, a finite command, never an exception or NaN):
///  * |cos θ| < singularityCos for the estimate or a reference sample: "Euler-angle singularity:
///    pitch -88.9° at t = 1.670 s (reference sample 8 of the horizon, |cos θ| = 0.0191 < 0.05)";
///    command: u^d_0 clipped to the bounds; the warm start is dropped.
///  * a reference branch jump (see branchJumpTolerance): "Euler-angle branch jump: ...";
///    command u^d_0 clipped.
///  * the QP not solved: "Euler-angle MPC: QP not solved at t = ... (status: message)"; command:
///    OnManifoldMpc's safe command (previous plan's next input or u^d_0, clipped).
///  * a non-finite command: u^d_0 clipped.
/// Only the failure path allocates (the message). A non-finite estimate or time throws
/// NonFiniteError.
class EulerMpc final : public QuadrotorController {
 public:
  using Params = EulerMpcParams;
  using Input = models::Quadrotor::Input;

  explicit EulerMpc(const Params& params = {});
  ~EulerMpc() override;
  EulerMpc(const EulerMpc&) = delete;
  EulerMpc& operator=(const EulerMpc&) = delete;

  std::string name() const override { return "euler-mpc"; }
  double period() const override { return params_.dt; }
  ControlOutput step(double t, const models::Quadrotor::Point& x,
                     const reference::QuadrotorReference& ref) override;
  void reset() override;
  void predictedPositions(std::vector<Eigen::Vector3d>& out) const override;

  const Params& params() const { return params_; }
  const EulerQuadrotor& model() const;
  /// η^d_k of the last step's reference window (k = 0..N) and the estimate's η.
  const Eigen::Vector3d& referenceEuler(int k) const;
  const Eigen::Vector3d& measuredEuler() const;

 private:
  struct Impl;
  Params params_;
  std::unique_ptr<Impl> impl_;
};

QuadrotorControllerPtr makeEulerMpc(const EulerMpcParams& params = {});

}  // namespace ommpc::control
