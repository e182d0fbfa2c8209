// Explicit instantiation of the solvers for the 13x4 problems of the quadrotor with its rate loop (declared
// extern in solver.hpp); one translation unit per size so that they compile in parallel.
#include "ommpc/qp/qp.hpp"

namespace ommpc::qp {

template class InteriorPointSolver<13, 4>;
template class ActiveSetSolver<13, 4>;
template class AugmentedLagrangianSolver<13, 4>;
template class Solver<13, 4>;

}  // namespace ommpc::qp
