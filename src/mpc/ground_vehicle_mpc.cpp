// OnManifoldMpc on the ground vehicle, instantiated once for the whole library (controller.hpp).
#include "ommpc/mpc/controller.hpp"

namespace ommpc {
template class OnManifoldMpc<models::GroundVehicle>;
}  // namespace ommpc
