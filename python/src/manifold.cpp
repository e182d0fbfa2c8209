// ommpc.manifold: SO(3), S2, SO(2) and surfaces, with the C++ conventions (docs/manifolds.md).
#include "common.hpp"
#include "ommpc/manifold/s2.hpp"
#include "ommpc/manifold/so2.hpp"
#include "ommpc/manifold/so3.hpp"
#include "ommpc/manifold/surface.hpp"
#include "ommpc/sim/ugv_scenario.hpp"

namespace ommpc::py {

namespace {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

Vec3 vec3(ArrayLike obj, const char* name) {
  DArray h;
  return vectorArg(obj, name, 3, h);
}
Vec2 vec2(ArrayLike obj, const char* name) {
  DArray h;
  return vectorArg(obj, name, 2, h);
}
Mat3 mat3(ArrayLike obj, const char* name) {
  DArray h;
  return matrixArg(obj, name, 3, 3, h);
}

// A rotation given as a unit quaternion (w, x, y, z), shape (4,), or a rotation matrix (3, 3).
Rotation rotation(ArrayLike obj, const char* name) {
  DArray a = asDoubleArray(obj, name);
  if (a.ndim() == 1 && a.shape(0) == 4) {
    const double* q = a.data();
    return Rotation::fromQuaternion(Eigen::Quaterniond(q[0], q[1], q[2], q[3]));
  }
  if (a.ndim() == 2 && a.shape(0) == 3 && a.shape(1) == 3)
    return Rotation::fromMatrix(ConstRowMap(a.data(), 3, 3));
  throw pyb::value_error(std::string(name) +
                         ": expected a quaternion (w, x, y, z) of shape (4,) or a rotation "
                         "matrix of shape (3, 3), got " +
                         shapeString(a));
}

pyb::array_t<double> quat(const Rotation& r) {
  double* d;
  auto a = newVector(4, &d);
  rotationToWxyz(r, d);
  return a;
}

UnitVector3 unit(ArrayLike obj, const char* name) {
  return UnitVector3::fromVector(vec3(obj, name));
}

constexpr const char* kQuatDoc =
    "Rotations are unit quaternions as NumPy arrays of shape (4,) in the order (w, x, y, z), "
    "scalar first (Eigen's constructor order; Eigen stores x, y, z, w internally, Python always "
    "gets w first). q and -q are the same rotation; no sign is imposed on w. Wherever a rotation "
    "is an argument, a (3, 3) rotation matrix is accepted too; it must be orthonormal with "
    "det > 0 to 1e-6 (NotOnManifoldError otherwise), and a quaternion must be unit to 1e-6.";

void bindSO3(pyb::module_& m) {
  pyb::class_<SO3> c(m, "SO3",
                     (std::string("SO(3) with right perturbations (paper Table I): x [+] d = x "
                                  "Exp(d), y [-] x = Log(x^-1 y), x (+) v = x Exp(v), "
                                  "G_x = Exp(-v), G_f = J_r(v). ") +
                      kQuatDoc)
                         .c_str());
  c.def_static(
       "exp", [](ArrayLike w) { return quat(Rotation::exp(vec3(w, "w"))); }, pyb::arg("w"),
       "Exp(w): the rotation of the rotation vector w (axis * angle, rad) as a quaternion "
       "(w, x, y, z).")
      .def_static(
          "log", [](ArrayLike q) { return Vec3(rotation(q, "q").log()); }, pyb::arg("q"),
          "Log(q) in R^3 with |Log(q)| in [0, pi].")
      .def_static(
          "exp_matrix", [](ArrayLike w) { return Mat3(so3::expMatrix(vec3(w, "w"))); },
          pyb::arg("w"), "Exp(w) as a rotation matrix (Rodrigues).")
      .def_static(
          "matrix", [](ArrayLike q) { return Mat3(rotation(q, "q").matrix()); }, pyb::arg("q"),
          "The rotation matrix of q (maps body to world for an attitude).")
      .def_static(
          "from_matrix", [](ArrayLike R) { return quat(Rotation::fromMatrix(mat3(R, "R"))); },
          pyb::arg("R"),
          "The quaternion (w, x, y, z) of a rotation matrix (NotOnManifoldError unless "
          "orthonormal with det > 0).")
      .def_static(
          "hat", [](ArrayLike w) { return Mat3(so3::hat(vec3(w, "w"))); }, pyb::arg("w"),
          "The skew-symmetric matrix [w]x with [w]x a = w x a.")
      .def_static(
          "vee", [](ArrayLike W) { return Vec3(so3::vee(mat3(W, "W"))); }, pyb::arg("W"),
          "The inverse of hat (of the antisymmetric part of W).")
      .def_static(
          "right_jacobian", [](ArrayLike w) { return Mat3(so3::rightJacobian(vec3(w, "w"))); },
          pyb::arg("w"), "J_r(w): Exp(w + d) ~ Exp(w) Exp(J_r(w) d).")
      .def_static(
          "right_jacobian_inverse",
          [](ArrayLike w) { return Mat3(so3::rightJacobianInverse(vec3(w, "w"))); }, pyb::arg("w"),
          "J_r(w)^-1 (|w| < 2 pi).")
      .def_static(
          "left_jacobian", [](ArrayLike w) { return Mat3(so3::leftJacobian(vec3(w, "w"))); },
          pyb::arg("w"), "J_l(w) = J_r(w)^T = A(w) of the paper's eq. (24).")
      .def_static(
          "boxplus",
          [](ArrayLike x, ArrayLike d) {
            return quat(SO3().boxplus(rotation(x, "x"), vec3(d, "delta")));
          },
          pyb::arg("x"), pyb::arg("delta"), "x [+] delta = x Exp(delta).")
      .def_static(
          "boxminus",
          [](ArrayLike y, ArrayLike x) {
            return Vec3(SO3().boxminus(rotation(y, "y"), rotation(x, "x")));
          },
          pyb::arg("y"), pyb::arg("x"), "y [-] x = Log(x^-1 y), |y [-] x| <= pi.")
      .def_static(
          "oplus",
          [](ArrayLike x, ArrayLike v) {
            return quat(SO3().oplus(rotation(x, "x"), vec3(v, "v")));
          },
          pyb::arg("x"), pyb::arg("v"), "x (+) v = x Exp(v) (v: body rate times the step).")
      .def_static(
          "Gx",
          [](ArrayLike x, ArrayLike v) { return Mat3(SO3().Gx(rotation(x, "x"), vec3(v, "v"))); },
          pyb::arg("x"), pyb::arg("v"), "G_x(x, v) = Exp(-v) (eq. 23a).")
      .def_static(
          "Gf",
          [](ArrayLike x, ArrayLike v) { return Mat3(SO3().Gf(rotation(x, "x"), vec3(v, "v"))); },
          pyb::arg("x"), pyb::arg("v"), "G_f(x, v) = J_r(v) (eq. 23b).");
}

void bindS2(pyb::module_& m) {
  pyb::class_<S2> c(m, "S2",
                    "The unit sphere S2: points are unit 3-vectors (NotOnManifoldError unless "
                    "|x| = 1 to 1e-6), tangent vectors are 2-vectors in the basis "
                    "tangent_basis(x), flows are rotation-vector rates w (x (+) v = Exp(v) x).");
  c.def_static(
       "tangent_basis", [](ArrayLike x) { return S2::tangentBasis(unit(x, "x").vector()); },
       pyb::arg("x"), "The (3, 2) orthonormal basis of the tangent plane at x used by [+], [-].")
      .def_static(
          "boxplus",
          [](ArrayLike x, ArrayLike d) {
            return Vec3(S2().boxplus(unit(x, "x"), vec2(d, "delta")).vector());
          },
          pyb::arg("x"), pyb::arg("delta"), "x [+] delta = Exp(B(x) delta) x.")
      .def_static(
          "boxminus",
          [](ArrayLike y, ArrayLike x) { return Vec2(S2().boxminus(unit(y, "y"), unit(x, "x"))); },
          pyb::arg("y"), pyb::arg("x"), "y [-] x in the tangent basis of x.")
      .def_static(
          "oplus",
          [](ArrayLike x, ArrayLike v) {
            return Vec3(S2().oplus(unit(x, "x"), vec3(v, "v")).vector());
          },
          pyb::arg("x"), pyb::arg("v"), "x (+) v = Exp(v) x.")
      .def_static(
          "Gx",
          [](ArrayLike x, ArrayLike v) {
            return Eigen::Matrix2d(S2().Gx(unit(x, "x"), vec3(v, "v")));
          },
          pyb::arg("x"), pyb::arg("v"), "G_x(x, v), (2, 2).")
      .def_static(
          "Gf",
          [](ArrayLike x, ArrayLike v) {
            return Eigen::Matrix<double, 2, 3>(S2().Gf(unit(x, "x"), vec3(v, "v")));
          },
          pyb::arg("x"), pyb::arg("v"), "G_f(x, v), (2, 3).");
}

void bindSO2(pyb::module_& m) {
  pyb::class_<SO2> c(m, "SO2",
                     "SO(2): points are angles in rad, wrapped to (-pi, pi]; [+], (+) add, [-] "
                     "is the wrapped difference.");
  c.def_static(
       "wrap", [](double a) { return Angle::fromRadians(a).radians(); }, pyb::arg("angle"),
       "The angle wrapped to (-pi, pi] (NonFiniteError for NaN or inf).")
      .def_static(
          "boxplus",
          [](double x, double d) {
            return SO2().boxplus(Angle::fromRadians(x), SO2::Tangent::Constant(d)).radians();
          },
          pyb::arg("x"), pyb::arg("delta"))
      .def_static(
          "boxminus",
          [](double y, double x) {
            return SO2().boxminus(Angle::fromRadians(y), Angle::fromRadians(x))[0];
          },
          pyb::arg("y"), pyb::arg("x"))
      .def_static(
          "oplus",
          [](double x, double v) {
            return SO2().oplus(Angle::fromRadians(x), SO2::Flow::Constant(v)).radians();
          },
          pyb::arg("x"), pyb::arg("v"))
      .def_static(
          "matrix", [](double a) { return Eigen::Matrix2d(Angle::fromRadians(a).matrix()); },
          pyb::arg("angle"), "The 2x2 rotation matrix.");
}

void bindSurface(pyb::module_& m) {
  pyb::class_<Surface> c(m, "Surface",
                         "A surface z = F(x, y) as a manifold: points are 3-vectors (x, y, z) "
                         "with z = F(x, y) (NotOnManifoldError otherwise, DomainError outside "
                         "the domain), tangent vectors and flows are (dx, dy).");
  c.def(pyb::init(
            [](const std::string& nameOrFile) { return Surface(sim::makeSurface(nameOrFile)); }),
        pyb::arg("name_or_file"),
        "A built-in surface (plane, slope, hills, saddle, road) or a file (.csv elevation grid, "
        ".pgm heightmap, .ply / .xyz point cloud), as `ommpc sim ugv --surface`.")
      .def_property_readonly("name", [](const Surface& s) { return s.function().name(); })
      .def_property_readonly(
          "domain",
          [](const Surface& s) {
            const auto b = s.function().domainBox();
            return pyb::make_tuple(Vec2(b.min()), Vec2(b.max()));
          },
          "(lower corner, upper corner) of the domain box.")
      .def(
          "height",
          [](const Surface& s, ArrayLike xy) {
            const Vec2 p = vec2(xy, "xy");
            s.function().requireInside(p, "Surface.height");
            return s.function().height(p);
          },
          pyb::arg("xy"), "F(x, y).")
      .def(
          "local",
          [](const Surface& s, ArrayLike xy) {
            const Vec2 p = vec2(xy, "xy");
            s.function().requireInside(p, "Surface.local");
            const SurfaceLocal L = s.function().evaluate(p);
            return pyb::make_tuple(L.height, Vec2(L.gradient), Eigen::Matrix2d(L.hessian));
          },
          pyb::arg("xy"), "(F, gradient (2,), Hessian (2, 2)) at (x, y).")
      .def(
          "point",
          [](const Surface& s, ArrayLike xy) { return Vec3(s.point(vec2(xy, "xy")).position()); },
          pyb::arg("xy"), "The point (x, y, F(x, y)).")
      .def(
          "validate",
          [](const Surface& s, ArrayLike p) {
            s.validate(SurfacePoint::fromPositionUnchecked(vec3(p, "p")));
          },
          pyb::arg("p"), "Raises unless p = (x, y, F(x, y)) inside the domain.")
      .def(
          "boxplus",
          [](const Surface& s, ArrayLike p, ArrayLike d) {
            const auto x = SurfacePoint::fromPositionUnchecked(vec3(p, "x"));
            s.validate(x);
            return Vec3(s.boxplus(x, vec2(d, "delta")).position());
          },
          pyb::arg("x"), pyb::arg("delta"), "(x + dx, y + dy, F(x + dx, y + dy)).")
      .def(
          "boxminus",
          [](const Surface& s, ArrayLike py, ArrayLike px) {
            const auto y = SurfacePoint::fromPositionUnchecked(vec3(py, "y"));
            const auto x = SurfacePoint::fromPositionUnchecked(vec3(px, "x"));
            s.validate(y);
            s.validate(x);
            return Vec2(s.boxminus(y, x));
          },
          pyb::arg("y"), pyb::arg("x"), "The horizontal difference (dx, dy).")
      .def(
          "oplus",
          [](const Surface& s, ArrayLike p, ArrayLike v) {
            const auto x = SurfacePoint::fromPositionUnchecked(vec3(p, "x"));
            s.validate(x);
            return Vec3(s.oplus(x, vec2(v, "v")).position());
          },
          pyb::arg("x"), pyb::arg("v"))
      .def("__repr__", [](const Surface& s) {
        return "<ommpc.manifold.Surface '" + s.function().name() + "'>";
      });
}

}  // namespace

void bindManifold(pyb::module_& m) {
  bindSO3(m);
  bindS2(m);
  bindSO2(m);
  bindSurface(m);
}

}  // namespace ommpc::py
