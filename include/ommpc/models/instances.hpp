#pragma once
/// \file instances.hpp
/// The library's models with their controllers and QP solvers compiled once, in
/// src/models/instances_*.cpp: include this (rather than mpc/controller.hpp) wherever
/// OnManifoldMpc<models::...> is used, and the translation unit links those copies.
#include "ommpc/models/ground_vehicle.hpp"
#include "ommpc/models/pendulum.hpp"
#include "ommpc/models/quadrotor.hpp"
#include "ommpc/models/quadrotor_rate_loop.hpp"
#include "ommpc/models/slung_load.hpp"
#include "ommpc/mpc/instantiate.hpp"
#include "ommpc/qp/instantiate.hpp"

OMMPC_DECLARE_QP(9, 4);   // models::Quadrotor
OMMPC_DECLARE_QP(13, 4);  // models::QuadrotorRateLoop
OMMPC_DECLARE_QP(3, 2);   // models::GroundVehicle
OMMPC_DECLARE_QP(5, 3);   // models::Pendulum
OMMPC_DECLARE_QP(14, 4);  // models::SlungLoad
OMMPC_DECLARE(::ommpc::models::Quadrotor);
OMMPC_DECLARE(::ommpc::models::QuadrotorRateLoop);
OMMPC_DECLARE(::ommpc::models::GroundVehicle);
OMMPC_DECLARE(::ommpc::models::Pendulum);
OMMPC_DECLARE(::ommpc::models::SlungLoad);
