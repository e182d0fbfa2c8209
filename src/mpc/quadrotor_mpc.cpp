// OnManifoldMpc on the quadrotor, instantiated once for the whole library (see controller.hpp).
#include "ommpc/mpc/controller.hpp"

namespace ommpc {
template class OnManifoldMpc<models::Quadrotor>;
}  // namespace ommpc
