#pragma once
/// \file
/// Umbrella header of the structured OCP-QP layer (Eigen only, no manifold dependency).
#include "ommpc/qp/active_set_solver.hpp"
#include "ommpc/qp/ipm_solver.hpp"
#include "ommpc/qp/kkt.hpp"
#include "ommpc/qp/ocp_qp.hpp"
#include "ommpc/qp/solver.hpp"
