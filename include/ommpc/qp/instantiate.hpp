#pragma once
/// \file instantiate.hpp
/// Compile the structured QP solvers of one stage size (NX, NU) once. In one .cpp of yours:
///
///   #include "ommpc/qp/instantiate.hpp"
///   OMMPC_INSTANTIATE_QP(6, 3);
///
/// and, in the headers the other translation units include, OMMPC_DECLARE_QP(6, 3); so that
/// they link that copy instead of compiling the solvers again. (OMMPC_INSTANTIATE of
/// mpc/instantiate.hpp needs neither: it compiles the solvers its controller uses.)
#include "ommpc/qp/solver.hpp"

#define OMMPC_DECLARE_QP(NX, NU)                                        \
  extern template class ::ommpc::qp::InteriorPointSolver<NX, NU>;       \
  extern template class ::ommpc::qp::ActiveSetSolver<NX, NU>;           \
  extern template class ::ommpc::qp::AugmentedLagrangianSolver<NX, NU>; \
  extern template class ::ommpc::qp::Solver<NX, NU>

#define OMMPC_INSTANTIATE_QP(NX, NU)                             \
  template class ::ommpc::qp::InteriorPointSolver<NX, NU>;       \
  template class ::ommpc::qp::ActiveSetSolver<NX, NU>;           \
  template class ::ommpc::qp::AugmentedLagrangianSolver<NX, NU>; \
  template class ::ommpc::qp::Solver<NX, NU>
