#pragma once
/// \file ground_vehicle_constraints.hpp
/// Robot constraints of the ground vehicle (S × SO(2), input (v_x, ω_z)) as MPC stage
/// constraints (mpc/constraints.hpp).
///  * Lane corridor, |e| ≤ w: e = n_dᵀ(p_xy − p^d_xy) is the lateral offset from the reference
///    point of the stage along the normal n_d = (−sin ψ_d, cos ψ_d) of the reference heading (the
///    reference runs along the lane's centre line, so this is the distance from the lane centre
///    to first order). Two rows ±e − w, H_p = ±n_dᵀ (the surface chart is (x, y): ⊞ adds to
///    them), linear in the state: exact.
///  * Lateral acceleration, |v_x ω_z| ≤ a_max (the centripetal acceleration of the planar
///    unicycle, what makes a car slide): two rows ±v ω − a_max, linearized in the input at the
///    plan, H_u = ±(ω̄, v̄).
#include <Eigen/Core>
#include <cmath>
#include <string>

#include "ommpc/models/ground_vehicle.hpp"
#include "ommpc/mpc/constraints.hpp"

namespace ommpc::models {

class LaneConstraint final : public StageConstraint<GroundVehicle> {
 public:
  explicit LaneConstraint(double halfWidth) : w_(halfWidth) {}
  int rows() const override { return 2; }
  std::string name() const override { return "lane"; }
  /// The normal of the reference heading, and the signed lateral offset of x from x^d along it
  /// (what the simulator reports as the lane offset).
  static Eigen::Vector2d normal(const Point& xd) {
    const double psi = xd.get<"R">().radians();
    return Eigen::Vector2d(-std::sin(psi), std::cos(psi));
  }
  static double offset(const Point& x, const Point& xd) {
    return normal(xd).dot(x.get<"p">().xy() - xd.get<"p">().xy());
  }
  double evaluate(int j, const GroundVehicle& sys, const Point& x, const Input&, const Stage& stage,
                  RowX& Hx, RowU& Hu) const override {
    const Eigen::Vector2d nrm = normal(*stage.xd);
    const double e = offset(x, *stage.xd);
    const double sign = j == 0 ? 1.0 : -1.0;
    Hx.setZero();
    Hu.setZero();
    sys.manifold().segment<"p">(Hx) = sign * nrm.transpose();
    return sign * e - w_;
  }

 private:
  double w_;
};

class LateralAccelerationConstraint final : public StageConstraint<GroundVehicle> {
 public:
  explicit LateralAccelerationConstraint(double aMax) : a_(aMax) {}
  int rows() const override { return 2; }
  std::string name() const override { return "lateral acceleration"; }
  bool usesInput() const override { return true; }
  double evaluate(int j, const GroundVehicle&, const Point&, const Input& u, const Stage&, RowX& Hx,
                  RowU& Hu) const override {
    const double sign = j == 0 ? 1.0 : -1.0;
    Hx.setZero();
    Hu = sign * RowU(u[1], u[0]);
    return sign * u[0] * u[1] - a_;
  }

 private:
  double a_;
};

}  // namespace ommpc::models
