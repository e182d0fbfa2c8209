#include "ommpc/models/pendulum.hpp"

#include <cmath>
#include <string>

#include "ommpc/errors.hpp"
#include "ommpc/manifold/so3.hpp"

namespace ommpc::models {

Pendulum::Pendulum(double gravityOverLength) : gamma_(gravityOverLength) {
  if (!(std::isfinite(gamma_) && gamma_ >= 0.0))
    throw ConfigError("Pendulum: gravity_over_length must be finite and >= 0, got " +
                      std::to_string(gamma_));
}

void Pendulum::flowJacobians(const Point& x, const Input& /*u*/, Eigen::Matrix<double, 6, 5>& Jx,
                             Eigen::Matrix<double, 6, 3>& Ju) const {
  const Eigen::Vector3d& q = x.get<"q">().vector();
  Jx.setZero();
  Jx.block<3, 3>(0, 2).setIdentity();
  if (gamma_ != 0.0)
    Jx.block<3, 2>(3, 0) =
        -gamma_ * so3::hat(Eigen::Vector3d::UnitZ()) * so3::hat(q) * S2::tangentBasis(q);
  Ju.setZero();
  Ju.block<3, 3>(3, 0).setIdentity();
}

Pendulum::Point Pendulum::makeState(const Eigen::Vector3d& q, const Eigen::Vector3d& w) const {
  detail::requireFinite(w, "Pendulum::makeState: w");
  Point x;
  x.get<"q">() = UnitVector3::fromVector(q);
  x.get<"w">() = w;
  return x;
}

}  // namespace ommpc::models
