#include "ommpc/models/quadrotor.hpp"

#include <cmath>
#include <string>

namespace ommpc::models {

void QuadrotorParams::validate() const {
  auto require = [](bool ok, const std::string& what) {
    if (!ok) throw ConfigError("QuadrotorParams: " + what);
  };
  require(std::isfinite(gravity) && gravity > 0.0, "gravity must be positive and finite");
  require(std::isfinite(thrustMin) && thrustMin >= 0.0, "thrustMin must be >= 0");
  require(std::isfinite(thrustMax) && thrustMax > thrustMin, "thrustMax must exceed thrustMin");
  require(thrustMax > gravity, "thrustMax must exceed gravity (the vehicle must be able to hover)");
  require(std::isfinite(rateMax) && rateMax > 0.0, "rateMax must be positive");
  require(std::isfinite(hoverThrottle) && hoverThrottle > 0.0 && hoverThrottle < 1.0,
          "hoverThrottle must lie in (0, 1)");
  require(drag.allFinite() && (drag.array() >= 0.0).all() && (drag.array() <= 100.0).all(),
          "drag must lie in [0, 100] 1/s on each body axis (got " + std::to_string(drag.x()) +
              ", " + std::to_string(drag.y()) + ", " + std::to_string(drag.z()) + ")");
}

Quadrotor::Quadrotor(const QuadrotorParams& params) : params_(params) {
  params_.validate();
  s_ = params_.frame == FrameConvention::EnuFlu ? 1.0 : -1.0;
  g_ = Eigen::Vector3d(0.0, 0.0, -s_ * params_.gravity);
  hasDrag_ = (params_.drag.array() != 0.0).any();
}

Quadrotor::Input Quadrotor::inputLowerBound() const {
  return Input(params_.thrustMin, -params_.rateMax, -params_.rateMax, -params_.rateMax);
}
Quadrotor::Input Quadrotor::inputUpperBound() const {
  return Input(params_.thrustMax, params_.rateMax, params_.rateMax, params_.rateMax);
}

Quadrotor::Point Quadrotor::makeState(const Eigen::Vector3d& p, const Eigen::Vector3d& v,
                                      const Rotation& R) const {
  Point x(p, v, R);
  state_.validate(x);
  return x;
}

namespace {
const Eigen::Matrix3d& worldSwap() {
  static const Eigen::Matrix3d T = (Eigen::Matrix3d() << 0, 1, 0, 1, 0, 0, 0, 0, -1).finished();
  return T;
}
const Eigen::Matrix3d& bodySwap() {
  static const Eigen::Matrix3d F = Eigen::Vector3d(1, -1, -1).asDiagonal();
  return F;
}
}  // namespace

Quadrotor::Point convertFrames(const Quadrotor::Point& x) {
  const Eigen::Matrix3d& T = worldSwap();
  const Eigen::Matrix3d& F = bodySwap();
  const Eigen::Matrix3d R = T * x.get<"R">().matrix() * F;
  return Quadrotor::Point(T * x.get<"p">(), T * x.get<"v">(), Rotation::fromMatrix(R));
}

Quadrotor::Input convertFrames(const Quadrotor::Input& u) {
  Quadrotor::Input out;
  out[0] = u[0];
  out.tail<3>() = bodySwap() * u.tail<3>();
  return out;
}

}  // namespace ommpc::models
