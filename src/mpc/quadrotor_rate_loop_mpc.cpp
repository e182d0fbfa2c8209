// OnManifoldMpc on the quadrotor with its rate loop, instantiated once (see controller.hpp).
#include "ommpc/mpc/controller.hpp"

namespace ommpc {
template class OnManifoldMpc<models::QuadrotorRateLoop>;
}  // namespace ommpc
