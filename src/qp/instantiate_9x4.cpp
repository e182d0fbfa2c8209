// Explicit instantiation of the solvers for the 9x4 problems of the library's models (declared
// extern in solver.hpp); one translation unit per size so that they compile in parallel.
#include "ommpc/qp/qp.hpp"

namespace ommpc::qp {

template class InteriorPointSolver<9, 4>;
template class ActiveSetSolver<9, 4>;
template class AugmentedLagrangianSolver<9, 4>;
template class Solver<9, 4>;

}  // namespace ommpc::qp
