// OnManifoldMpc<models::SlungLoad> and its 14x4 QP solvers, compiled once for the library
// (declared in models/instances.hpp); one translation unit per model so they build in parallel.
#include "ommpc/models/instances.hpp"

OMMPC_INSTANTIATE_QP(14, 4);
OMMPC_INSTANTIATE(::ommpc::models::SlungLoad);
