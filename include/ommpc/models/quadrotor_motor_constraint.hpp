#pragma once
/// \file quadrotor_motor_constraint.hpp
/// Motor-thrust rows for the rate-loop quadrotor model (models::QuadrotorRateLoop): the four
/// motor thrusts the plant's X mixer would set for the stage's command, kept inside
/// [T_min, T_max]. Configured by `mpc.constraints.motor_thrust` (docs/constraints.md); the
/// recovery study uses them (docs/large-errors.md).
///
/// The rate-loop model commands (a_c, ω_c) and sees neither the torque its rate command makes the
/// flight controller demand nor the motors it shares with the collective. These rows model them
/// to first order. The roll/pitch torque the model's closed rate loop implies is
///     τ = k J T_ω⁻¹ (ω_c − ω)  (+ γ ω × J ω),   J = diag(J_x, J_y, J_z),
/// T_ω = diag(t_x, t_y, t_z) the lag's time constants (RateLoopParams), k a torque gain and
/// γ ∈ {0, 1} the gyroscopic term. k = 1 is the torque of the model's own first-order lag; the
/// plant's rate PID demands J K_p e (K_p = 50/s) on a rate error e, about K_p t_x ≈ 2.25 times
/// that at the recovery's t_x = 45 ms, but on the 26 hardest recovery starts (with the MPC's
/// earlier bounds, 39 m/s² and 12 rad/s, and the solver's earlier subproblem cap) k = 2.25
/// recovered 5 and k = 1 14: the larger torque makes the rows cut the commands the vehicle
/// needs. So 1 is the default. The mixer's unsaturated motor thrusts (sim::QuadrotorPlant::mix, arm
/// factor a = arm/√2, sign patterns s_x = (−1, 1, 1, −1), s_y = (−1, 1, −1, 1)) for the collective
/// m a_c are
///     T_i = m a_c / 4 + (s_x,i τ_x + s_y,i τ_y) / (4 a).
/// Yaw is left out: the mixer gives it only the headroom roll, pitch and thrust leave (last in
/// its priority), so it does not cut the collective.
/// Rows (8, using the input, stages k = 0..N−1): j = 0..3: T_j − (T_max − margin) ≤ 0;
/// j = 4..7: (T_min + margin) − T_{j−4} ≤ 0. Jacobians (local coordinates of the rate-loop
/// model; ω lives in R³, so the ω block is the plain derivative):
///     ∂T_i/∂a_c = m/4,  ∂T_i/∂ω_c = (s_x,i k J_x/t_x, s_y,i k J_y/t_y, 0)/(4a),
///     ∂T_i/∂ω = (s_x,i ∂τ_x/∂ω + s_y,i ∂τ_y/∂ω)/(4a), with
///     ∂τ_x/∂ω = (−k J_x/t_x, γ(J_z−J_y)ω_z, γ(J_z−J_y)ω_y),
///     ∂τ_y/∂ω = (γ(J_x−J_z)ω_z, −k J_y/t_y, γ(J_x−J_z)ω_x).
/// Real time: evaluate() does not allocate.
#include <Eigen/Core>
#include <cmath>
#include <string>

#include "ommpc/mpc/constraints.hpp"

namespace ommpc::models {

struct MotorThrustParams {
  double thrustMin = 0.3;   ///< N per motor
  double thrustMax = 12.1;  ///< N per motor
  double armLength = 0.17;  ///< m, centre to motor axis (X configuration)
  double mass = 1.1;        ///< kg
  Eigen::Vector3d inertia = Eigen::Vector3d(0.010, 0.010, 0.018);  ///< J_x, J_y, J_z, kg m²
  double torqueGain = 1.0;                                         ///< k
  bool gyroscopic = true;                                          ///< add ω × J ω to the torque
  double margin = 0.0;  ///< N taken off both ends of [T_min, T_max]
};

/// S: a system with the rate-loop model's components "w" (body rate) and input (a_c, ω_c) and
/// `lag().rateTimeConstants()` (models::QuadrotorRateLoop).
template <System S>
class MotorThrustConstraint final : public StageConstraint<S> {
 public:
  using Base = StageConstraint<S>;
  explicit MotorThrustConstraint(const MotorThrustParams& p)
      : p_(p), armA_(p.armLength / std::sqrt(2.0)) {}
  int rows() const override { return 8; }
  std::string name() const override { return "motor thrust"; }
  bool usesInput() const override { return true; }

  /// Sign patterns of the X mixer (as sim::QuadrotorPlant): τ_x = a s_x·T, τ_y = a s_y·T.
  static constexpr double kSx[4] = {-1.0, 1.0, 1.0, -1.0};
  static constexpr double kSy[4] = {-1.0, 1.0, -1.0, 1.0};

  /// The roll/pitch torque (τ_x, τ_y) at body rate w for the rate command wc.
  Eigen::Vector2d torque(const S& sys, const Eigen::Vector3d& w, const Eigen::Vector3d& wc) const {
    const Eigen::Vector3d tc = sys.lag().rateTimeConstants();
    const Eigen::Vector3d& J = p_.inertia;
    Eigen::Vector2d t(p_.torqueGain * J.x() * (wc.x() - w.x()) / tc.x(),
                      p_.torqueGain * J.y() * (wc.y() - w.y()) / tc.y());
    if (p_.gyroscopic) {
      t.x() += (J.z() - J.y()) * w.y() * w.z();
      t.y() += (J.x() - J.z()) * w.x() * w.z();
    }
    return t;
  }

  double evaluate(int j, const S& sys, const typename Base::Point& x, const typename Base::Input& u,
                  const typename Base::Stage&, typename Base::RowX& Hx,
                  typename Base::RowU& Hu) const override {
    const int i = j % 4;
    const bool upper = j < 4;
    const double sign = upper ? 1.0 : -1.0;
    const Eigen::Vector3d w = x.template get<"w">();
    const Eigen::Vector3d wc = u.template tail<3>();
    const Eigen::Vector3d tc = sys.lag().rateTimeConstants();
    const Eigen::Vector3d& J = p_.inertia;
    const double k = p_.torqueGain;
    const double c = 1.0 / (4.0 * armA_);
    const Eigen::Vector2d tau = torque(sys, w, wc);
    const double T = 0.25 * p_.mass * u[0] + c * (kSx[i] * tau.x() + kSy[i] * tau.y());
    // ∂τ_x/∂ω, ∂τ_y/∂ω
    Eigen::Vector3d dtx(-k * J.x() / tc.x(), 0.0, 0.0), dty(0.0, -k * J.y() / tc.y(), 0.0);
    if (p_.gyroscopic) {
      dtx.y() = (J.z() - J.y()) * w.z();
      dtx.z() = (J.z() - J.y()) * w.y();
      dty.x() = (J.x() - J.z()) * w.z();
      dty.z() = (J.x() - J.z()) * w.x();
    }
    Hx.setZero();
    sys.manifold().template segment<"w">(Hx) =
        (sign * c * (kSx[i] * dtx + kSy[i] * dty)).transpose();
    Hu.setZero();
    Hu[0] = sign * 0.25 * p_.mass;
    Hu[1] = sign * c * kSx[i] * k * J.x() / tc.x();
    Hu[2] = sign * c * kSy[i] * k * J.y() / tc.y();
    return upper ? T - (p_.thrustMax - p_.margin) : (p_.thrustMin + p_.margin) - T;
  }

  const MotorThrustParams& params() const { return p_; }

 private:
  MotorThrustParams p_;
  double armA_;
};

}  // namespace ommpc::models
