// ommpc.models: the Quadrotor and GroundVehicle models (flow, discrete step, state helpers).
#include "common.hpp"
#include "ommpc/sim/ugv_scenario.hpp"

namespace ommpc::py {

namespace {

constexpr const char* kQuadStateDoc =
    "A quadrotor state is a float64 array of shape (10,): position p (3, m, world), velocity v "
    "(3, m/s, world), attitude quaternion (w, x, y, z) (scalar first; body to world), which "
    "must be unit to 1e-6. Inputs are (a_T, wx, wy, wz): mass-normalized collective thrust "
    "(m/s^2) and body rates (rad/s). Tangent vectors (9,) are (dp, dv, dtheta).";

pyb::array_t<double> quadArray(const QuadPoint& x) {
  double* d;
  auto a = newVector(10, &d);
  quadPointTo(x, d);
  return a;
}

QuadPoint quadArg(ArrayLike obj, const char* name) {
  DArray h;
  const auto v = vectorArg(obj, name, 10, h);
  return quadPointFrom(v.data(), name);
}

models::Quadrotor::Input quadInput(ArrayLike obj, const char* name) {
  DArray h;
  return vectorArg(obj, name, 4, h);
}

pyb::array_t<double> ugvArray(const UgvPoint& x) {
  double* d;
  auto a = newVector(3, &d);
  ugvPointTo(x, d);
  return a;
}

UgvPoint ugvArg(const models::GroundVehicle& g, ArrayLike obj, const char* name) {
  DArray h;
  const auto v = vectorArg(obj, name, 3, h);
  return ugvPointFrom(g.surface(), v.data(), name);
}

models::FrameConvention parseFrame(const std::string& s) {
  if (s == "enu-flu") return models::FrameConvention::EnuFlu;
  if (s == "ned-frd") return models::FrameConvention::NedFrd;
  throw ConfigError("Quadrotor: frame must be 'enu-flu' or 'ned-frd', got '" + s + "'");
}

void bindQuadrotor(pyb::module_& m) {
  using Q = models::Quadrotor;
  pyb::class_<Q> c(m, "Quadrotor",
                   (std::string("The quadrotor of paper Sec. VI-A on R3 x R3 x SO(3): "
                                "p' = v, v' = g + s a_T R e3, R' = R [w]x (s = +1 ENU/FLU, "
                                "-1 NED/FRD). ") +
                    kQuadStateDoc)
                       .c_str());
  c.def(pyb::init([](double gravity, const std::string& frame, double thrustMin, double thrustMax,
                     double rateMax, double hoverThrottle) {
          models::QuadrotorParams p;
          p.gravity = gravity;
          p.frame = parseFrame(frame);
          p.thrustMin = thrustMin;
          p.thrustMax = thrustMax;
          p.rateMax = rateMax;
          p.hoverThrottle = hoverThrottle;
          return Q(p);
        }),
        pyb::kw_only(), pyb::arg("gravity") = 9.81, pyb::arg("frame") = "enu-flu",
        pyb::arg("thrust_min") = 0.5, pyb::arg("thrust_max") = 39.0, pyb::arg("rate_max") = 14.0,
        pyb::arg("hover_throttle") = 0.5,
        "The model with its parameters (ConfigError for invalid ones). frame: 'enu-flu' "
        "(default, ROS REP-103) or 'ned-frd' (the paper's).")
      .def_property_readonly("gravity", [](const Q& q) { return q.params().gravity; })
      .def_property_readonly(
          "frame",
          [](const Q& q) {
            return q.params().frame == models::FrameConvention::EnuFlu ? "enu-flu" : "ned-frd";
          })
      .def_property_readonly("thrust_min", [](const Q& q) { return q.params().thrustMin; })
      .def_property_readonly("thrust_max", [](const Q& q) { return q.params().thrustMax; })
      .def_property_readonly("rate_max", [](const Q& q) { return q.params().rateMax; })
      .def_property_readonly("hover_throttle", [](const Q& q) { return q.params().hoverThrottle; })
      .def_property_readonly_static("state_dim", [](pyb::object) { return 10; })
      .def_property_readonly_static("tangent_dim", [](pyb::object) { return 9; })
      .def_property_readonly_static("input_dim", [](pyb::object) { return 4; })
      .def(
          "state",
          [](const Q& q, ArrayLike p, ArrayLike v, ArrayLike att) {
            DArray hp, hv, ha;
            const Eigen::Vector3d pp = vectorArg(p, "p", 3, hp);
            const Eigen::Vector3d vv = vectorArg(v, "v", 3, hv);
            ha = asDoubleArray(att, "attitude");
            Rotation R;
            if (ha.ndim() == 1 && ha.shape(0) == 4)
              R = rotationFromWxyz(ha.data(), "attitude");
            else if (ha.ndim() == 2 && ha.shape(0) == 3 && ha.shape(1) == 3)
              R = Rotation::fromMatrix(ConstRowMap(ha.data(), 3, 3));
            else
              throw pyb::value_error(
                  "attitude: expected a quaternion (w, x, y, z) of shape (4,) or a rotation "
                  "matrix of shape (3, 3), got " +
                  shapeString(ha));
            return quadArray(q.makeState(pp, vv, R));
          },
          pyb::arg("p") = Eigen::Vector3d::Zero().eval(),
          pyb::arg("v") = Eigen::Vector3d::Zero().eval(),
          pyb::arg("attitude") = Eigen::Vector4d(1, 0, 0, 0).eval(),
          "A validated state (10,) from p, v and a quaternion (w, x, y, z) or rotation matrix.")
      .def(
          "flow",
          [](const Q& q, ArrayLike x, ArrayLike u) {
            const auto uu = quadInput(u, "u");
            detail::requireFinite(uu, "Quadrotor.flow: u");
            return Eigen::Matrix<double, 9, 1>(q.flow(quadArg(x, "x"), uu));
          },
          pyb::arg("x"), pyb::arg("u"), "f(x, u) = (v, g + s a_T R e3, w), shape (9,).")
      .def(
          "step",
          [](const Q& q, ArrayLike x, ArrayLike u, double dt) {
            const QuadPoint xx = quadArg(x, "x");
            const auto uu = quadInput(u, "u");
            detail::requireFinite(uu, "Quadrotor.step: u");
            return quadArray(q.manifold().oplus(xx, dt * q.flow(xx, uu)));
          },
          pyb::arg("x"), pyb::arg("u"), pyb::arg("dt"),
          "One explicit step x (+) dt f(x, u) on the manifold (the MPC's Euler prediction).")
      .def(
          "boxplus",
          [](const Q& q, ArrayLike x, ArrayLike d) {
            DArray h;
            const Eigen::Matrix<double, 9, 1> dd = vectorArg(d, "delta", 9, h);
            return quadArray(q.manifold().boxplus(quadArg(x, "x"), dd));
          },
          pyb::arg("x"), pyb::arg("delta"), "x [+] delta (delta = (dp, dv, dtheta)).")
      .def(
          "boxminus",
          [](const Q& q, ArrayLike y, ArrayLike x) {
            return Eigen::Matrix<double, 9, 1>(
                q.manifold().boxminus(quadArg(y, "y"), quadArg(x, "x")));
          },
          pyb::arg("y"), pyb::arg("x"), "y [-] x = (dp, dv, Log(R_x^T R_y)), shape (9,).")
      .def("hover_input", [](const Q& q) { return Eigen::Vector4d(q.hoverInput()); })
      .def("input_lower_bound", [](const Q& q) { return Eigen::Vector4d(q.inputLowerBound()); })
      .def("input_upper_bound", [](const Q& q) { return Eigen::Vector4d(q.inputUpperBound()); })
      .def(
          "convert_frames",
          [](const Q&, ArrayLike x) { return quadArray(models::convertFrames(quadArg(x, "x"))); },
          pyb::arg("x"), "A state between ENU/FLU and NED/FRD (an involution).")
      .def("__repr__", [](const Q& q) {
        return std::string("<ommpc.models.Quadrotor frame=") +
               (q.params().frame == models::FrameConvention::EnuFlu ? "enu-flu" : "ned-frd") + ">";
      });
  m.def(
      "paper_state_weight",
      []() { return Eigen::Matrix<double, 9, 1>(models::paperStateWeight().diagonal()); },
      "The diagonal of the paper's Q = P: (15000 x3, 40 x3, 80 x3).");
  m.def(
      "paper_input_weight", []() { return Eigen::Vector4d(models::paperInputWeight().diagonal()); },
      "The diagonal of the paper's R: (0.5, 0.6, 0.6, 0.6).");
}

void bindGroundVehicle(pyb::module_& m) {
  using G = models::GroundVehicle;
  pyb::class_<G> c(m, "GroundVehicle",
                   "The ground vehicle of paper Sec. VI-B on a surface S x SO(2). A state is a "
                   "float64 array (x, y, yaw) of shape (3,) (z follows the surface; "
                   "DomainError outside it); inputs are (v_x, w_z) in m/s and rad/s; tangent "
                   "vectors are (dx, dy, dyaw).");
  c.def(pyb::init([](pyb::object surface) {
          if (pyb::isinstance<Surface>(surface)) return G(surface.cast<Surface>());
          return G(Surface(sim::makeSurface(surface.cast<std::string>())));
        }),
        pyb::arg("surface"),
        "On a surface: an ommpc.manifold.Surface or a name / file as `ommpc sim ugv --surface`.")
      .def_property_readonly("surface", [](const G& g) { return g.surface(); })
      .def_property_readonly_static("state_dim", [](pyb::object) { return 3; })
      .def_property_readonly_static("input_dim", [](pyb::object) { return 2; })
      .def(
          "state",
          [](const G& g, double x, double y, double yaw) {
            const double a[3] = {x, y, yaw};
            return ugvArray(ugvPointFrom(g.surface(), a, "state"));
          },
          pyb::arg("x"), pyb::arg("y"), pyb::arg("yaw"), "A validated state (x, y, yaw).")
      .def(
          "position",
          [](const G& g, ArrayLike x) {
            return Eigen::Vector3d(ugvArg(g, x, "x").get<"p">().position());
          },
          pyb::arg("x"), "The 3-D position (x, y, F(x, y)) of a state.")
      .def(
          "flow",
          [](const G& g, ArrayLike x, ArrayLike u) {
            DArray h;
            const Eigen::Vector2d uu = vectorArg(u, "u", 2, h);
            detail::requireFinite(uu, "GroundVehicle.flow: u");
            return Eigen::Vector3d(g.flow(ugvArg(g, x, "x"), uu));
          },
          pyb::arg("x"), pyb::arg("u"), "f(x, u), shape (3,) (eq. 18c).")
      .def(
          "step",
          [](const G& g, ArrayLike x, ArrayLike u, double dt) {
            DArray h;
            const Eigen::Vector2d uu = vectorArg(u, "u", 2, h);
            detail::requireFinite(uu, "GroundVehicle.step: u");
            const UgvPoint xx = ugvArg(g, x, "x");
            return ugvArray(g.manifold().oplus(xx, dt * g.flow(xx, uu)));
          },
          pyb::arg("x"), pyb::arg("u"), pyb::arg("dt"), "One step x (+) dt f(x, u).")
      .def(
          "boxminus",
          [](const G& g, ArrayLike y, ArrayLike x) {
            return Eigen::Vector3d(g.manifold().boxminus(ugvArg(g, y, "y"), ugvArg(g, x, "x")));
          },
          pyb::arg("y"), pyb::arg("x"));
}

}  // namespace

void bindModels(pyb::module_& m) {
  bindQuadrotor(m);
  bindGroundVehicle(m);
}

}  // namespace ommpc::py
