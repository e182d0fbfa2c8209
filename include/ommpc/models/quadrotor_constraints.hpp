#pragma once
/// \file quadrotor_constraints.hpp
/// Robot constraints of the quadrotor as MPC stage constraints (mpc/constraints.hpp), for any
/// system whose state has the components "p" (R³, world), "v" (R³, world) and "R" (SO(3), body to
/// world): `models::Quadrotor` and `models::QuadrotorRateLoop`.
///
/// With up = −g/|g| the world's up direction and b = s R e₃ the thrust axis (s = ±1: the frame
/// convention of quadrotor.hpp), the rows h ≤ 0 and their Jacobians on the manifold
/// (x ⊞ ε: p + ε_p, v + ε_v, R Exp(ε_R)) are
///  * tilt cone, angle(b, up) ≤ θ:      h = cos θ − upᵀ b,            H_R = s ((Rᵀup) × e₃)ᵀ
///    (from R Exp(ε) e₃ ≈ R e₃ − R⌊e₃⌋ε and aᵀ⌊e₃⌋ε = εᵀ(a × e₃));
///  * box geofence, lo ≤ p ≤ hi (world axes; a floor is lo along up): one row per finite side,
///    h = ±(p_i − bound), H_p = ±e_iᵀ;
///  * speed, |v| ≤ v_max: h = |v| − v_max, H_v = vᵀ/|v| (the tangent plane of the ball at the
///    linearization point; a relaxation of the ball, 0 at v = 0);
///  * keep-out sphere (centre c, radius r) and vertical cylinder (axis through c along up,
///    radius r): h = r − |d|, H_p = −dᵀ/|d| with d = p − c (the cylinder: d projected on the
///    plane normal to up). Linearized at the predicted position this is the tangent half-space
///    of the obstacle there: the plan stays on the side where the previous plan was. At d = 0
///    the direction is undefined; the row then uses the reference's horizontal velocity turned
///    by 90° (a deterministic side) or, at rest, world x.
#include <Eigen/Core>
#include <cmath>
#include <string>
#include <vector>

#include "ommpc/mpc/constraints.hpp"

namespace ommpc::models {

/// The world's up direction and the thrust-axis sign of a kinematic quadrotor model.
struct QuadrotorFrame {
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  double thrustSign = 1.0;
};

template <System S>
class TiltConstraint final : public StageConstraint<S> {
 public:
  using Base = StageConstraint<S>;
  TiltConstraint(double maxTiltRad, QuadrotorFrame frame)
      : cosMax_(std::cos(maxTiltRad)), frame_(frame) {}
  int rows() const override { return 1; }
  std::string name() const override { return "tilt"; }
  double evaluate(int, const S& sys, const typename Base::Point& x, const typename Base::Input&,
                  const typename Base::Stage&, typename Base::RowX& Hx,
                  typename Base::RowU& Hu) const override {
    const Eigen::Matrix3d R = x.template get<"R">().matrix();
    const Eigen::Vector3d a = R.transpose() * frame_.up;
    Hx.setZero();
    Hu.setZero();
    sys.manifold().template segment<"R">(Hx) =
        (frame_.thrustSign * a.cross(Eigen::Vector3d::UnitZ())).transpose();
    return cosMax_ - frame_.thrustSign * a.z();
  }

 private:
  double cosMax_;
  QuadrotorFrame frame_;
};

template <System S>
class BoxGeofence final : public StageConstraint<S> {
 public:
  using Base = StageConstraint<S>;
  /// lo, hi: world-frame bounds of p (−inf / +inf: none on that side).
  BoxGeofence(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
    for (int i = 0; i < 3; ++i) {
      if (std::isfinite(lo[i])) sides_.push_back({i, -1.0, lo[i]});
      if (std::isfinite(hi[i])) sides_.push_back({i, 1.0, hi[i]});
    }
  }
  int rows() const override { return static_cast<int>(sides_.size()); }
  std::string name() const override { return "geofence"; }
  double evaluate(int j, const S& sys, const typename Base::Point& x, const typename Base::Input&,
                  const typename Base::Stage&, typename Base::RowX& Hx,
                  typename Base::RowU& Hu) const override {
    const Side& s = sides_[j];
    Hx.setZero();
    Hu.setZero();
    sys.manifold().template segment<"p">(Hx)[s.axis] = s.sign;
    return s.sign * (x.template get<"p">()[s.axis] - s.bound);
  }

 private:
  struct Side {
    int axis;
    double sign, bound;
  };
  std::vector<Side> sides_;
};

template <System S>
class SpeedConstraint final : public StageConstraint<S> {
 public:
  using Base = StageConstraint<S>;
  explicit SpeedConstraint(double vMax) : vMax_(vMax) {}
  int rows() const override { return 1; }
  std::string name() const override { return "speed"; }
  double evaluate(int, const S& sys, const typename Base::Point& x, const typename Base::Input&,
                  const typename Base::Stage&, typename Base::RowX& Hx,
                  typename Base::RowU& Hu) const override {
    const Eigen::Vector3d v = x.template get<"v">();
    const double s = v.norm();
    Hx.setZero();
    Hu.setZero();
    if (s > 1e-9) sys.manifold().template segment<"v">(Hx) = (v / s).transpose();
    return s - vMax_;
  }

 private:
  double vMax_;
};

/// A keep-out sphere (vertical = false) or an infinite vertical cylinder (vertical = true).
template <System S>
class KeepOutConstraint final : public StageConstraint<S> {
 public:
  using Base = StageConstraint<S>;
  KeepOutConstraint(const Eigen::Vector3d& centre, double radius, bool vertical,
                    QuadrotorFrame frame, std::string name)
      : c_(centre), r_(radius), vertical_(vertical), up_(frame.up), name_(std::move(name)) {}
  int rows() const override { return 1; }
  std::string name() const override { return name_; }
  double evaluate(int, const S& sys, const typename Base::Point& x, const typename Base::Input&,
                  const typename Base::Stage& stage, typename Base::RowX& Hx,
                  typename Base::RowU& Hu) const override {
    Eigen::Vector3d d = x.template get<"p">() - c_;
    if (vertical_) d -= up_ * up_.dot(d);
    const double dist = d.norm();
    Eigen::Vector3d nrm;
    if (dist > 1e-9) {
      nrm = d / dist;
    } else {
      Eigen::Vector3d vr =
          stage.xd ? Eigen::Vector3d(stage.xd->template get<"v">()) : Eigen::Vector3d::Zero();
      vr -= up_ * up_.dot(vr);
      nrm = vr.norm() > 1e-9 ? up_.cross(vr).normalized() : Eigen::Vector3d::UnitX();
      if (vertical_) nrm = (nrm - up_ * up_.dot(nrm)).normalized();
    }
    Hx.setZero();
    Hu.setZero();
    sys.manifold().template segment<"p">(Hx) = -nrm.transpose();
    return r_ - dist;
  }

 private:
  Eigen::Vector3d c_;
  double r_;
  bool vertical_;
  Eigen::Vector3d up_;
  std::string name_;
};

}  // namespace ommpc::models
