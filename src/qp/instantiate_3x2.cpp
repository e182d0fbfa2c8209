// Explicit instantiation of the solvers for the 3x2 problems of the library's models (declared
// extern in solver.hpp); one translation unit per size so that they compile in parallel.
#include "ommpc/qp/qp.hpp"

namespace ommpc::qp {

template class InteriorPointSolver<3, 2>;
template class ActiveSetSolver<3, 2>;
template class AugmentedLagrangianSolver<3, 2>;
template class Solver<3, 2>;

}  // namespace ommpc::qp
