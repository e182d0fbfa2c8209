// Explicit instantiations for the sizes used by the MPC layer (quadrotor 9x4, ground vehicle
// 3x2); other sizes are instantiated implicitly from the headers.
#include "ommpc/qp/qp.hpp"

namespace ommpc::qp {

template class InteriorPointSolver<9, 4>;
template class ActiveSetSolver<9, 4>;
template class Solver<9, 4>;
template class InteriorPointSolver<3, 2>;
template class ActiveSetSolver<3, 2>;
template class Solver<3, 2>;

}  // namespace ommpc::qp
