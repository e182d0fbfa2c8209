// The QP solvers of the attitude-command MPC (state R^8, inputs 3), instantiated apart from
// attitude_mpc.cpp so that the two compile in parallel.
#include "ommpc/qp/qp.hpp"

namespace ommpc::qp {

template class InteriorPointSolver<8, 3>;
template class ActiveSetSolver<8, 3>;
template class Solver<8, 3>;

}  // namespace ommpc::qp
