// The one translation unit that compiles OnManifoldMpc<PointingDevice> (and its QP solvers).
#include "system.hpp"

OMMPC_INSTANTIATE(PointingDevice);
