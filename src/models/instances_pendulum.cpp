// OnManifoldMpc<models::Pendulum> and its 5x3 QP solvers, compiled once for the library
// (declared in models/instances.hpp); one translation unit per model so they build in parallel.
#include "ommpc/models/instances.hpp"

OMMPC_INSTANTIATE_QP(5, 3);
OMMPC_INSTANTIATE(::ommpc::models::Pendulum);
