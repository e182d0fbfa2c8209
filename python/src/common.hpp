#pragma once
// Shared helpers of the bindings: NumPy arrays checked and viewed as Eigen matrices (no copy for
// a float64 C-contiguous array), and the conversions of the library's points to flat vectors.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <Eigen/Core>
#include <string>

#include "ommpc/manifold/so3.hpp"
#include "ommpc/models/ground_vehicle.hpp"
#include "ommpc/models/quadrotor.hpp"

namespace ommpc::py {

namespace pyb = pybind11;

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using ConstRowMap = Eigen::Map<const RowMatrix>;
/// An array argument as it comes (a NumPy array, a list, ...), checked and converted by the
/// helpers below; its own type caster names it `numpy.typing.ArrayLike` in signatures.
struct ArrayLike {
  pyb::handle obj;
  operator pyb::handle() const { return obj; }  // NOLINT: the helpers take handles
};

/// A float64 C-contiguous NumPy array (what every array argument is turned into).
using DArray = pyb::array_t<double, pyb::array::c_style | pyb::array::forcecast>;

/// A float64 C-contiguous array from any array-like: a float64 C-contiguous NumPy array is
/// passed through (no copy); integer and float arrays (and lists of numbers) are converted.
/// TypeError for other dtypes (bool, complex, object, strings), with `name` in the message.
DArray asDoubleArray(pyb::handle obj, const char* name);

/// The shape as "(a, b)" for messages.
std::string shapeString(const pyb::array& a);

/// A vector of exactly `size` entries (shape (size,)); ValueError naming `name` otherwise.
/// The array is kept alive by `holder`.
Eigen::Map<const Eigen::VectorXd> vectorArg(pyb::handle obj, const char* name, int size,
                                            DArray& holder);
/// A matrix of shape (rows, cols); rows < 0: any number of rows (at least minRows).
ConstRowMap matrixArg(pyb::handle obj, const char* name, int rows, int cols, DArray& holder,
                      int minRows = 0);
/// A square weight: a (n,) diagonal or an (n, n) matrix.
Eigen::MatrixXd weightArg(pyb::handle obj, const char* name, int n);

/// Quadrotor state as 10 numbers: p (3), v (3), quaternion (w, x, y, z) — scalar first.
using QuadPoint = models::Quadrotor::Point;
QuadPoint quadPointFrom(const double* a, const char* what);
void quadPointTo(const QuadPoint& x, double* a);
/// A rotation from a quaternion (w, x, y, z) that must be unit (NotOnManifoldError otherwise).
Rotation rotationFromWxyz(const double* q, const char* what);
void rotationToWxyz(const Rotation& r, double* q);

/// Ground-vehicle state as 3 numbers: x, y, yaw (z follows the surface).
using UgvPoint = models::GroundVehicle::Point;
UgvPoint ugvPointFrom(const Surface& s, const double* a, const char* what);
void ugvPointTo(const UgvPoint& x, double* a);

/// A new (rows, cols) float64 array (rows-major) and a pointer to its data.
pyb::array_t<double> newArray(pyb::ssize_t rows, pyb::ssize_t cols, double** data);
pyb::array_t<double> newVector(pyb::ssize_t size, double** data);

// The parts of the module, one translation unit each.
void bindManifold(pyb::module_& m);
void bindModels(pyb::module_& m);
void bindMpcQuadrotor(pyb::module_& m);
void bindMpcGroundVehicle(pyb::module_& m);
void bindReference(pyb::module_& m);
void bindSim(pyb::module_& m);
void bindRobots(pyb::module_& m);
void bindSimRobots(pyb::module_& m);
void bindTesting(pyb::module_& m);

}  // namespace ommpc::py

namespace pybind11::detail {
template <>
struct type_caster<ommpc::py::ArrayLike> {
  PYBIND11_TYPE_CASTER(ommpc::py::ArrayLike, const_name("numpy.typing.ArrayLike"));
  bool load(handle src, bool) {
    value.obj = src;
    return static_cast<bool>(src);
  }
  static handle cast(const ommpc::py::ArrayLike& a, return_value_policy, handle) {
    return a.obj.inc_ref();
  }
};
}  // namespace pybind11::detail
