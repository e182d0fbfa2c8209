#pragma once
/// \file
/// The geometric tracking controller on SE(3) of T. Lee, M. Leok and N. H. McClamroch
/// ("Geometric tracking control of a quadrotor UAV on SE(3)", IEEE CDC 2010) with differential-
/// flatness feed-forward, as the classic non-MPC baseline of the comparison study. Its position
/// and attitude loops are Lee's; since the plant takes body rates (a PX4-like rate loop), the
/// attitude loop commands the rate instead of Lee's torque, and the torque-level part of the
/// design is the plant's rate PID (docs/baselines.md).
///
/// Per step, with the reference x^d = (p^d, v^d, R^d), u^d = (a_T^d, ω^d), ω̇^d and the flat
/// output (a^d, j^d, ψ^d) of `ref.sampleFull(t)`, the model's gravity g and thrust sign s
/// (v̇ = g + s a_T R e₃; s = +1 ENU/FLU):
///
///   e_p = p − p^d,  e_v = v − v^d,  (optional) e_i = ∫ e_p dt (clamped)
///   a_fb = LPF(−k_x e_p − k_v e_v − k_i e_i)                 (first order, feedbackCutoff)
///   A   = a_fb + a^d − g                                      (Lee's F_d / m)
///   a_T = clip((A + τ j^d) · s R e₃, [thrustMin, thrustMax])  (F_d projected on the body axis)
///   b₃c = s A / |A|,  b₂c = b₃c × b₁d / |b₃c × b₁d|,  b₁c = b₂c × b₃c,  R_c = [b₁c b₂c b₃c]
///   e_R = ½ vee(R_cᵀ R − Rᵀ R_c)
///   ω   = clip(Rᵀ R_c ω_c − k_R e_R, |ω_i| ≤ rateMax)
///
/// ω_c, the desired angular velocity (AngularVelocity):
/// * `Reference` (default): the flatness reference's, taken in the world frame,
///   R_c ω_c = R^d (ω^d + τ ω̇^d), so ω = Rᵀ R^d (ω^d + τ ω̇^d) − k_R e_R. Taking it in the world
///   frame (not ω_c = ω^d) keeps it right when R_c and R^d differ in heading.
/// * `Differentiated`: Lee's ω_c = (R_cᵀ Ṙ_c)^∨ for the thrust axis: R_c ω_c = b₃c × ḃ₃c plus
///   the reference's rate about b₃c, ḃ₃c = s (I − ÂÂᵀ) Ȧ / |A| with Ȧ = −k_x e_v − k_v ė_v −
///   k_i e_p + j^d and ė_v from the model (g + s a_T R e₃ − a^d), not from a differentiated
///   measurement. Better attitude tracking on the realistic plant's flips, worse position
///   tracking (it feeds the rate loop's lag back through the tilt error); not the default.
/// Rotor drag: if the reference's model has drag D (models::QuadrotorParams::drag, the
/// drag-aware reference of flatness.hpp), A gains R^d D R^dᵀ v^d (Faessler et al. 2018: the
/// desired force also cancels the reference's drag, so A = â − g at zero error), the lead
/// and Ȧ its rate, and ė_v the model's −R D Rᵀ v. With D = 0 nothing changes.
/// τ = leadFraction · period advances the feed-forward to the middle of the zero-order hold
/// (first-order Taylor with j^d and ω̇^d). At zero tracking error (x = x^d, no integral)
/// R_c = R^d, e_R = 0 and the command is exactly (a_T^d, ω^d) advanced by τ.
///
/// The heading direction b₁d (HeadingMode):
/// * `Paper`: b₁d = (cos ψ^d, sin ψ^d, 0), exactly Lee's construction. Singular when b₃c ∥ b₁d,
///   which the pitch flips hit twice per loop (thrust horizontal along the heading). Across that
///   instant b₁c turns by 180° about b₃c: R_c jumps by a half turn of yaw.
/// * `Reference` (default): b₁d = R^d e₁, the body x axis of the flatness reference (whose
///   heading law realizes ψ^d wherever it is defined). Since R^d e₁ ⊥ R^d e₃ ≈ b₃c the
///   construction is singular only when the commanded thrust axis is 90° away from the
///   reference's, and R_c = R^d at zero error; Lee's formulas are otherwise unchanged.
/// In both modes, when |b₃c × b₁d| < singularityTolerance the previous R_c's b₁ (projected on
/// the plane ⊥ b₃c) replaces b₁d; if that is parallel too (or there is no previous R_c), R^d's
/// y axis gives b₁c = y^d × b₃c; the step then reports ok = false, failure "b1d ∥ b3c".
/// If |A| < 1e-6 |g| (the position loop asks for free fall) the previous b₃c is kept (failure
/// "F_d = 0"). The command is always finite.
///
/// step() never allocates; a non-finite time or state throws NonFiniteError.
#include <Eigen/Core>
#include <string>

#include "ommpc/control/quadrotor_controller.hpp"

namespace ommpc::control {

/// Lee's attitude error e_R = ½ vee(R_cᵀ R − Rᵀ R_c) (body frame of R). For R = R_c Exp(θ n)
/// it is sin θ · n: zero iff R = R_c (for θ < π), and −k_R e_R as a body rate reduces θ.
Eigen::Vector3d geometricAttitudeError(const Eigen::Matrix3d& Rc, const Eigen::Matrix3d& R);

class GeometricController final : public QuadrotorController {
 public:
  enum class HeadingMode { Reference, Paper };
  enum class AngularVelocity { Reference, Differentiated };

  struct Params {
    /// k_x, k_v (mass-normalized, 1/s² and 1/s): a critically damped second-order position
    /// loop ë = −k_v ė − k_x e with ω_n = 6 rad/s: k_x = ω_n², k_v = 2 ω_n.
    double positionGain = 36.0;
    double velocityGain = 12.0;
    /// k_i (1/s³) on ∫e_p dt, off by default; the integral is clamped per axis to
    /// ±integralLimit (m s) and frozen while the thrust is saturated.
    double integralGain = 0.0;
    double integralLimit = 0.5;
    /// k_R (1/s): the attitude error decays as exp(−k_R t) for small errors (time constant
    /// 62 ms, ≈ 2.7× faster than the position loop); tuned on the realistic plant's flips.
    double attitudeGain = 16.0;
    /// Output bounds, those of the study's MPC (a_T ∈ [0.5, 39] m/s², |ω_i| ≤ 12 rad/s).
    double thrustMin = 0.5;
    double thrustMax = 39.0;
    double rateMax = 12.0;
    double period = 0.0025;  ///< s (400 Hz, the rate loop's rate)
    /// First-order low-pass (Hz) on the position feedback −k_x e_p − k_v e_v − k_i e_i
    /// against estimation noise; 0: off.
    double feedbackCutoff = 15.0;
    /// τ = leadFraction · period: the feed-forward (a^d, ω^d) is advanced by τ with j^d and ω̇^d
    /// (0.5: the middle of the zero-order hold). In [0, 2].
    double leadFraction = 0.5;
    HeadingMode heading = HeadingMode::Reference;
    /// ω_c: Reference (R_c ω_c = R^d ω^d) or Differentiated (Lee's ω_c = (R_cᵀṘ_c)^∨ for the
    /// thrust axis, with the model's acceleration; see the file comment).
    AngularVelocity angularVelocity = AngularVelocity::Reference;
    /// |b₃c × b₁d| below which the heading construction falls back (in (0, 0.5]).
    double singularityTolerance = 0.02;
    void validate() const;  ///< throws ConfigError naming the field
  };

  /// Validates the parameters (ConfigError).
  explicit GeometricController(const Params& params);
  GeometricController();

  std::string name() const override { return "geometric"; }
  double period() const override { return params_.period; }
  ControlOutput step(double t, const models::Quadrotor::Point& x,
                     const reference::QuadrotorReference& ref) override;
  void reset() override;

  const Params& params() const { return params_; }
  /// Of the last step: the commanded attitude R_c, the attitude error e_R and whether the
  /// heading construction fell back (b₃c ∥ b₁d).
  const Eigen::Matrix3d& commandedAttitude() const { return Rc_; }
  const Eigen::Vector3d& attitudeError() const { return eR_; }
  bool lastStepSingular() const { return lastSingular_; }
  /// Steps since reset() at which the heading construction fell back.
  long singularSteps() const { return singularSteps_; }
  const Eigen::Vector3d& positionIntegral() const { return integral_; }

 private:
  Params params_;
  Eigen::Matrix3d Rc_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d eR_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d integral_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d feedback_ = Eigen::Vector3d::Zero();  // low-passed position feedback
  double feedbackAlpha_ = 1.0;
  bool haveFeedback_ = false;
  bool haveRc_ = false;
  bool lastSingular_ = false;
  long singularSteps_ = 0;
};

/// The geometric controller as a QuadrotorController ("geometric").
QuadrotorControllerPtr makeGeometricController(const GeometricController::Params& params = {});

}  // namespace ommpc::control
