#include "ommpc/models/ground_vehicle.hpp"

namespace ommpc::models {

Eigen::Matrix3d GroundVehicle::bodyAxes(const Point& x) const {
  const Eigen::Vector2d h = surface().local(x.get<"p">()).gradient;
  const Eigen::Vector2d d = heading(x);
  const Eigen::Vector3d xb = Eigen::Vector3d(d.x(), d.y(), h.dot(d)).normalized();
  const Eigen::Vector3d zb = Eigen::Vector3d(-h.x(), -h.y(), 1.0).normalized();
  Eigen::Matrix3d B;
  B << xb, zb.cross(xb), zb;
  return B;
}

}  // namespace ommpc::models
