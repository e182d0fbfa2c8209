// OnManifoldMpc<models::GroundVehicle> and its 3x2 QP solvers, compiled once for the library
// (declared in models/instances.hpp); one translation unit per model so they build in parallel.
#include "ommpc/models/instances.hpp"

OMMPC_INSTANTIATE_QP(3, 2);
OMMPC_INSTANTIATE(::ommpc::models::GroundVehicle);
