// The extension module `ommpc._ommpc`: the exceptions, the array helpers, and the submodules
// (manifold, models, mpc, reference, sim), each bound in its own translation unit.
#include <sstream>

#include "common.hpp"
#include "ommpc/errors.hpp"
#include "ommpc/version.hpp"

namespace ommpc::py {

DArray asDoubleArray(pyb::handle obj, const char* name) {
  pyb::array arr = pyb::array::ensure(obj);
  if (!arr) {
    throw pyb::type_error(std::string(name) + ": expected an array of numbers, got " +
                          std::string(pyb::str(pyb::type::handle_of(obj).attr("__name__"))));
  }
  const char kind = arr.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u') {
    throw pyb::type_error(std::string(name) +
                          ": expected a real (float or integer) array, got dtype " +
                          std::string(pyb::str(arr.dtype())));
  }
  return DArray::ensure(arr);
}

std::string shapeString(const pyb::array& a) {
  std::ostringstream os;
  os << '(';
  for (pyb::ssize_t i = 0; i < a.ndim(); ++i) os << (i ? ", " : "") << a.shape(i);
  if (a.ndim() == 1) os << ',';
  os << ')';
  return os.str();
}

Eigen::Map<const Eigen::VectorXd> vectorArg(pyb::handle obj, const char* name, int size,
                                            DArray& holder) {
  holder = asDoubleArray(obj, name);
  if (holder.ndim() != 1 || holder.shape(0) != size) {
    throw pyb::value_error(std::string(name) + ": expected shape (" + std::to_string(size) +
                           ",), got " + shapeString(holder));
  }
  return Eigen::Map<const Eigen::VectorXd>(holder.data(), size);
}

ConstRowMap matrixArg(pyb::handle obj, const char* name, int rows, int cols, DArray& holder,
                      int minRows) {
  holder = asDoubleArray(obj, name);
  const bool shapeOk = holder.ndim() == 2 && holder.shape(1) == cols &&
                       (rows >= 0 ? holder.shape(0) == rows : holder.shape(0) >= minRows);
  if (!shapeOk) {
    const std::string want =
        rows >= 0 ? std::to_string(rows) : (minRows > 0 ? ">= " + std::to_string(minRows) : "k");
    throw pyb::value_error(std::string(name) + ": expected shape (" + want + ", " +
                           std::to_string(cols) + "), got " + shapeString(holder));
  }
  return ConstRowMap(holder.data(), holder.shape(0), cols);
}

Eigen::MatrixXd weightArg(pyb::handle obj, const char* name, int n) {
  DArray a = asDoubleArray(obj, name);
  if (a.ndim() == 1 && a.shape(0) == n) {
    return Eigen::Map<const Eigen::VectorXd>(a.data(), n).asDiagonal();
  }
  if (a.ndim() == 2 && a.shape(0) == n && a.shape(1) == n) return ConstRowMap(a.data(), n, n);
  throw pyb::value_error(std::string(name) + ": expected a diagonal of shape (" +
                         std::to_string(n) + ",) or a matrix of shape (" + std::to_string(n) +
                         ", " + std::to_string(n) + "), got " + shapeString(a));
}

Rotation rotationFromWxyz(const double* q, const char* what) {
  const Eigen::Quaterniond quat(q[0], q[1], q[2], q[3]);
  try {
    return Rotation::fromQuaternion(quat);
  } catch (const NotOnManifoldError& e) {
    throw NotOnManifoldError(std::string(what) + ": " + e.what());
  } catch (const NonFiniteError& e) {
    throw NonFiniteError(std::string(what) + ": " + e.what());
  }
}

void rotationToWxyz(const Rotation& r, double* q) {
  const Eigen::Quaterniond& quat = r.quaternion();
  q[0] = quat.w();
  q[1] = quat.x();
  q[2] = quat.y();
  q[3] = quat.z();
}

QuadPoint quadPointFrom(const double* a, const char* what) {
  QuadPoint x;
  x.get<"p">() = Eigen::Vector3d(a[0], a[1], a[2]);
  x.get<"v">() = Eigen::Vector3d(a[3], a[4], a[5]);
  x.get<"R">() = rotationFromWxyz(a + 6, what);
  return x;
}

void quadPointTo(const QuadPoint& x, double* a) {
  Eigen::Map<Eigen::Vector3d>{a} = x.get<"p">();
  Eigen::Map<Eigen::Vector3d>{a + 3} = x.get<"v">();
  rotationToWxyz(x.get<"R">(), a + 6);
}

UgvPoint ugvPointFrom(const Surface& s, const double* a, const char* what) {
  UgvPoint x;
  try {
    x.get<"p">() = s.point(Eigen::Vector2d(a[0], a[1]));
    x.get<"R">() = Angle::fromRadians(a[2]);
  } catch (const DomainError& e) {
    throw DomainError(std::string(what) + ": " + e.what());
  } catch (const NonFiniteError& e) {
    throw NonFiniteError(std::string(what) + ": " + e.what());
  }
  return x;
}

void ugvPointTo(const UgvPoint& x, double* a) {
  a[0] = x.get<"p">().position().x();
  a[1] = x.get<"p">().position().y();
  a[2] = x.get<"R">().radians();
}

pyb::array_t<double> newArray(pyb::ssize_t rows, pyb::ssize_t cols, double** data) {
  pyb::array_t<double> a({rows, cols});
  *data = a.mutable_data();
  return a;
}

pyb::array_t<double> newVector(pyb::ssize_t size, double** data) {
  pyb::array_t<double> a(size);
  *data = a.mutable_data();
  return a;
}

namespace {

// The exception types, created once with the module and kept for the process's life.
PyObject* gError = nullptr;
PyObject* gNonFinite = nullptr;
PyObject* gNotOnManifold = nullptr;
PyObject* gDomain = nullptr;
PyObject* gConfig = nullptr;
PyObject* gIo = nullptr;

PyObject* makeException(pyb::module_& m, const char* name, PyObject* base, const char* doc) {
  const std::string qualified = std::string("ommpc.") + name;
  PyObject* type = PyErr_NewExceptionWithDoc(qualified.c_str(), doc, base, nullptr);
  if (!type) throw pyb::error_already_set();
  m.add_object(name, pyb::handle(type));  // add_object steals nothing: the module keeps a ref
  Py_INCREF(type);                        // and so does this translation unit
  return type;
}

void bindErrors(pyb::module_& m) {
  gError = makeException(m, "Error", PyExc_RuntimeError,
                         "Base of every error ommpc reports (C++ ommpc::Error); a RuntimeError.");
  gNonFinite = makeException(m, "NonFiniteError", gError,
                             "A NaN or infinity given as a point, tangent vector, flow or input.");
  gNotOnManifold = makeException(
      m, "NotOnManifoldError", gError,
      "A value that is not a point of the manifold (non-unit quaternion, non-orthonormal "
      "rotation, non-unit S2 vector, z != F(x, y)).");
  gDomain = makeException(m, "DomainError", gError,
                          "A point or step that leaves the domain of a surface z = F(x, y).");
  gConfig = makeException(m, "ConfigError", gError,
                          "Malformed settings, parameters or configuration (the message names "
                          "the key, and the file and line where there is one).");
  gIo = makeException(m, "IoError", gError,
                      "A file that cannot be read or written, or a process that cannot start.");
  pyb::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const NonFiniteError& e) {
      PyErr_SetString(gNonFinite, e.what());
    } catch (const NotOnManifoldError& e) {
      PyErr_SetString(gNotOnManifold, e.what());
    } catch (const DomainError& e) {
      PyErr_SetString(gDomain, e.what());
    } catch (const ConfigError& e) {
      PyErr_SetString(gConfig, e.what());
    } catch (const IoError& e) {
      PyErr_SetString(gIo, e.what());
    } catch (const Error& e) {
      PyErr_SetString(gError, e.what());
    }
  });
}

}  // namespace

}  // namespace ommpc::py

PYBIND11_MODULE(_ommpc, m) {
  namespace py = ommpc::py;
  m.doc() =
      "The compiled core of the ommpc package (import ommpc, not this module): manifolds, "
      "models, the on-manifold MPC, references and simulations.";
  m.attr("__version__") = ommpc::kVersionString;
  py::bindErrors(m);
  auto manifold = m.def_submodule("manifold", "SO(3), S2, SO(2) and surfaces z = F(x, y).");
  auto models = m.def_submodule(
      "models", "The robots (Quadrotor, GroundVehicle, Pendulum, SlungLoad) and their MPC.");
  auto reference = m.def_submodule("reference", "Trajectories, min-snap, paths.");
  auto sim = m.def_submodule("sim", "Closed-loop simulations (the CLI's sim commands).");
  auto testing = m.def_submodule("_testing", "C++ reference results for the test suite.");
  py::bindManifold(manifold);
  py::bindModels(models);
  py::bindReference(reference);  // before the MPCs: their step_reference signatures name it
  py::bindMpcQuadrotor(models);
  py::bindMpcGroundVehicle(models);
  py::bindRobots(models);
  py::bindSim(sim);
  py::bindSimRobots(sim);
  py::bindTesting(testing);
}
