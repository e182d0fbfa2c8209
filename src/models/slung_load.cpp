#include "ommpc/models/slung_load.hpp"

#include <cmath>
#include <string>

#include "ommpc/errors.hpp"
#include "ommpc/manifold/so3.hpp"

namespace ommpc::models {

void SlungLoadParams::validate() const {
  const auto require = [](bool ok, const std::string& what) {
    if (!ok) throw ConfigError("SlungLoadParams: " + what);
  };
  require(std::isfinite(gravity) && gravity > 0.0, "gravity must be positive and finite");
  require(std::isfinite(quadMass) && quadMass > 0.0, "quadMass must be positive and finite");
  require(std::isfinite(loadMass) && loadMass >= 0.0, "loadMass must be finite and >= 0");
  require(std::isfinite(cableLength) && cableLength > 0.0,
          "cableLength must be positive and finite");
  require(std::isfinite(thrustMin) && thrustMin >= 0.0, "thrustMin must be >= 0");
  require(std::isfinite(thrustMax) && thrustMax > thrustMin, "thrustMax must exceed thrustMin");
  require(thrustMax * quadMass > gravity * (quadMass + loadMass),
          "thrustMax must exceed (quadMass + loadMass) g / quadMass (it must be able to hover)");
  require(std::isfinite(rateMax) && rateMax > 0.0, "rateMax must be positive and finite");
}

SlungLoad::SlungLoad(const SlungLoadParams& params) : params_(params) {
  params_.validate();
  rho_ = params_.quadMass / (params_.quadMass + params_.loadMass);
  L_ = params_.cableLength;
}

// With z = R e₃, c = ω × q, s = q·z, a = a_T s − L|c|² and the ⊞ of each primitive
// (R Exp(δθ), Exp(B(q) δq) q):
//   ∂z/∂δθ = Z = [−R e₂, R e₁, 0],  ∂q/∂δq = D = −⌊q⌋ B(q),  ∂c/∂δq = ⌊ω⌋ D,  ∂c/∂ω = −⌊q⌋;
//   v̇ = g + ρ a q:   ∂/∂δθ = ρ a_T q qᵀ Z,  ∂/∂δq = ρ (a D + q (a_T zᵀ D − 2L cᵀ⌊ω⌋ D)),
//                    ∂/∂ω = 2 ρ L q cᵀ ⌊q⌋,  ∂/∂a_T = ρ s q;
//   ω̇ = −(a_T/L) ⌊q⌋ z:  ∂/∂δθ = −(a_T/L) ⌊q⌋ Z,  ∂/∂δq = (a_T/L) ⌊z⌋ D,  ∂/∂a_T = −q × z / L;
//   ṗ = v, Ṙ ↦ Ω and q ↦ ω are identities.
void SlungLoad::flowJacobians(const Point& x, const Input& u, Eigen::Matrix<double, 15, 14>& Jx,
                              Eigen::Matrix<double, 15, 4>& Ju) const {
  const Eigen::Matrix3d R = x.get<"R">().matrix();
  const Eigen::Vector3d& q = x.get<"q">().vector();
  const Eigen::Vector3d& w = x.get<"w">();
  const Eigen::Vector3d z = R.col(2), c = w.cross(q);
  const double aT = u[0], s = q.dot(z), a = aT * s - L_ * c.squaredNorm();
  Eigen::Matrix3d Z;
  Z << -R.col(1), R.col(0), Eigen::Vector3d::Zero();
  const Eigen::Matrix<double, 3, 2> D = -so3::hat(q) * S2::tangentBasis(q);
  const Eigen::Matrix3d Q = so3::hat(q);
  Jx.setZero();
  Jx.block<3, 3>(0, 3).setIdentity();
  Jx.block<3, 3>(3, 6) = (rho_ * aT) * q * (q.transpose() * Z);
  Jx.block<3, 2>(3, 9) =
      rho_ * (a * D + q * (aT * z.transpose() * D - 2.0 * L_ * c.transpose() * so3::hat(w) * D));
  Jx.block<3, 3>(3, 11) = (2.0 * rho_ * L_) * q * (c.transpose() * Q);
  Jx.block<3, 3>(9, 11).setIdentity();
  Jx.block<3, 3>(12, 6) = (-aT / L_) * Q * Z;
  Jx.block<3, 2>(12, 9) = (aT / L_) * so3::hat(z) * D;
  Ju.setZero();
  Ju.block<3, 1>(3, 0) = (rho_ * s) * q;
  Ju.block<3, 3>(6, 1).setIdentity();
  Ju.block<3, 1>(12, 0) = -q.cross(z) / L_;
}

double SlungLoad::tension(const Point& x, const Input& u) const {
  const Eigen::Vector3d& q = x.get<"q">().vector();
  const Eigen::Vector3d z = x.get<"R">().matrix().col(2);
  return params_.loadMass * rho_ * (L_ * x.get<"w">().cross(q).squaredNorm() - u[0] * q.dot(z));
}

SlungLoad::Input SlungLoad::inputLowerBound() const {
  return Input(params_.thrustMin, -params_.rateMax, -params_.rateMax, -params_.rateMax);
}
SlungLoad::Input SlungLoad::inputUpperBound() const {
  return Input(params_.thrustMax, params_.rateMax, params_.rateMax, params_.rateMax);
}

SlungLoad::Point SlungLoad::makeState(const Eigen::Vector3d& p, const Eigen::Vector3d& v,
                                      const Eigen::Matrix3d& R, const Eigen::Vector3d& q,
                                      const Eigen::Vector3d& w) const {
  detail::requireFinite(p, "SlungLoad::makeState: p");
  detail::requireFinite(v, "SlungLoad::makeState: v");
  detail::requireFinite(w, "SlungLoad::makeState: w");
  Point x;
  x.get<"p">() = p;
  x.get<"v">() = v;
  x.get<"R">() = Rotation::fromMatrix(R);
  x.get<"q">() = UnitVector3::fromVector(q);
  x.get<"w">() = w;
  M_.validate(x);
  return x;
}

}  // namespace ommpc::models
