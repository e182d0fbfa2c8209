#pragma once
/// \file ommpc.hpp
/// Umbrella header of ommpc, on-manifold model predictive control.
#include "ommpc/errors.hpp"
#include "ommpc/manifold/manifold.hpp"
#include "ommpc/version.hpp"
