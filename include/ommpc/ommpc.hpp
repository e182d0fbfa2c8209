#pragma once
/// \file ommpc.hpp
/// Umbrella header of ommpc, on-manifold model predictive control.
#include "ommpc/errors.hpp"
#include "ommpc/manifold/manifold.hpp"
#include "ommpc/models/ground_vehicle.hpp"
#include "ommpc/models/quadrotor.hpp"
#include "ommpc/mpc/controller.hpp"
#include "ommpc/mpc/linearize.hpp"
#include "ommpc/qp/qp.hpp"
#include "ommpc/system/jacobians.hpp"
#include "ommpc/system/system.hpp"
#include "ommpc/version.hpp"
