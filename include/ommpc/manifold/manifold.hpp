#pragma once
/// \file manifold.hpp
/// All manifold primitives and products.
#include "ommpc/manifold/boxminus_jacobian.hpp"
#include "ommpc/manifold/concepts.hpp"
#include "ommpc/manifold/numeric.hpp"
#include "ommpc/manifold/product.hpp"
#include "ommpc/manifold/rn.hpp"
#include "ommpc/manifold/s2.hpp"
#include "ommpc/manifold/so2.hpp"
#include "ommpc/manifold/so3.hpp"
#include "ommpc/manifold/surface.hpp"
