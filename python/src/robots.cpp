// ommpc.models: the robots of the generic-robot work, the 3-D pendulum on S2 x R3 and the
// quadrotor with a slung load on R3 x R3 x SO(3) x S2 x R3, with their MPC.
#include "mpc_binding.hpp"

namespace ommpc::py {

namespace {

using PendPoint = models::Pendulum::Point;
using LoadPoint = models::SlungLoad::Point;

UnitVector3 unitFrom(const double* a, const char* what) {
  try {
    return UnitVector3::fromVector(Eigen::Vector3d(a[0], a[1], a[2]));
  } catch (const NotOnManifoldError& e) {
    throw NotOnManifoldError(std::string(what) + ": " + e.what());
  } catch (const NonFiniteError& e) {
    throw NonFiniteError(std::string(what) + ": " + e.what());
  }
}

struct PendTraits {
  static constexpr int kSize = 6;  // q (unit 3-vector), w (3)
  static PendPoint from(const models::Pendulum&, const double* a, const char* what) {
    PendPoint x;
    x.get<"q">() = unitFrom(a, what);
    x.get<"w">() = Eigen::Vector3d(a[3], a[4], a[5]);
    return x;
  }
  static void to(const PendPoint& x, double* a) {
    Eigen::Map<Eigen::Vector3d>{a} = x.get<"q">().vector();
    Eigen::Map<Eigen::Vector3d>{a + 3} = x.get<"w">();
  }
};

struct LoadTraits {
  static constexpr int kSize = 16;  // p, v (3 + 3), R (w, x, y, z), q (unit 3-vector), w (3)
  static LoadPoint from(const models::SlungLoad&, const double* a, const char* what) {
    LoadPoint x;
    x.get<"p">() = Eigen::Vector3d(a[0], a[1], a[2]);
    x.get<"v">() = Eigen::Vector3d(a[3], a[4], a[5]);
    x.get<"R">() = rotationFromWxyz(a + 6, what);
    x.get<"q">() = unitFrom(a + 10, what);
    x.get<"w">() = Eigen::Vector3d(a[13], a[14], a[15]);
    return x;
  }
  static void to(const LoadPoint& x, double* a) {
    Eigen::Map<Eigen::Vector3d>{a} = x.get<"p">();
    Eigen::Map<Eigen::Vector3d>{a + 3} = x.get<"v">();
    rotationToWxyz(x.get<"R">(), a + 6);
    Eigen::Map<Eigen::Vector3d>{a + 10} = x.get<"q">().vector();
    Eigen::Map<Eigen::Vector3d>{a + 13} = x.get<"w">();
  }
};

struct RateLoopTraits {
  static constexpr int kSize = 14;  // p, v (3 + 3), R (w, x, y, z), body rate w (3), thrust a_T
  using Point = models::QuadrotorRateLoop::Point;
  static Point from(const models::QuadrotorRateLoop&, const double* a, const char* what) {
    Point x;
    x.get<"p">() = Eigen::Vector3d(a[0], a[1], a[2]);
    x.get<"v">() = Eigen::Vector3d(a[3], a[4], a[5]);
    x.get<"R">() = rotationFromWxyz(a + 6, what);
    x.get<"w">() = Eigen::Vector3d(a[10], a[11], a[12]);
    x.get<"a">()[0] = a[13];
    return x;
  }
  static void to(const Point& x, double* a) {
    Eigen::Map<Eigen::Vector3d>{a} = x.get<"p">();
    Eigen::Map<Eigen::Vector3d>{a + 3} = x.get<"v">();
    rotationToWxyz(x.get<"R">(), a + 6);
    Eigen::Map<Eigen::Vector3d>{a + 10} = x.get<"w">();
    a[13] = x.get<"a">()[0];
  }
};

using PendMpc = MpcWrapper<models::Pendulum, PendTraits>;
using RateLoopMpc = MpcWrapper<models::QuadrotorRateLoop, RateLoopTraits>;
using LoadMpc = MpcWrapper<models::SlungLoad, LoadTraits>;

template <class Traits, class Model>
typename Model::Point pointArg(const Model& model, ArrayLike obj, const char* name) {
  DArray h;
  const auto v = vectorArg(obj, name, Traits::kSize, h);
  return Traits::from(model, v.data(), name);
}

template <class Traits, class Point>
pyb::array_t<double> pointArray(const Point& x) {
  double* d;
  auto a = newVector(Traits::kSize, &d);
  Traits::to(x, d);
  return a;
}

// flow, step and boxminus, shared by the two models
template <class Traits, class Model, class Cls>
void bindCommon(Cls& c, const char* name) {
  constexpr int m = Model::kInputDim;
  using Flow = typename Model::Flow;
  using Tangent = typename Model::State::Tangent;
  c.def(
       "flow",
       [name](const Model& s, ArrayLike x, ArrayLike u) {
         DArray h;
         const typename Model::Input uu = vectorArg(u, "u", m, h);
         detail::requireFinite(uu, (std::string(name) + ".flow: u").c_str());
         return Flow(s.flow(pointArg<Traits>(s, x, "x"), uu));
       },
       pyb::arg("x"), pyb::arg("u"), "f(x, u) (the flow of each component, docs/mpc.md).")
      .def(
          "step",
          [name](const Model& s, ArrayLike x, ArrayLike u, double dt) {
            DArray h;
            const typename Model::Input uu = vectorArg(u, "u", m, h);
            detail::requireFinite(uu, (std::string(name) + ".step: u").c_str());
            const auto xx = pointArg<Traits>(s, x, "x");
            return pointArray<Traits>(s.manifold().oplus(xx, dt * s.flow(xx, uu)));
          },
          pyb::arg("x"), pyb::arg("u"), pyb::arg("dt"), "One step x (+) dt f(x, u).")
      .def(
          "boxminus",
          [](const Model& s, ArrayLike y, ArrayLike x) {
            return Tangent(
                s.manifold().boxminus(pointArg<Traits>(s, y, "y"), pointArg<Traits>(s, x, "x")));
          },
          pyb::arg("y"), pyb::arg("x"), "y [-] x in the product's tangent coordinates.");
}

}  // namespace

void bindRobots(pyb::module_& m) {
  using PendModel = models::Pendulum;
  pyb::class_<PendModel> pend(m, "Pendulum",
                              "The 3-D pendulum on S2 x R3 (docs/adding-a-robot.md): states (6,) = "
                              "direction q (unit 3-vector) and angular velocity w; inputs (3,) = "
                              "angular acceleration. gravity_over_length: g / L (0: no gravity).");
  pend.def(pyb::init<double>(), pyb::arg("gravity_over_length") = 0.0)
      .def_property_readonly("gravity_over_length", &PendModel::gravityOverLength)
      .def_property_readonly_static("state_dim", [](pyb::object) { return 6; })
      .def_property_readonly_static("input_dim", [](pyb::object) { return 3; })
      .def(
          "input_for",
          [](const PendModel& p, ArrayLike q, ArrayLike alpha) {
            DArray h1, h2;
            return Eigen::Vector3d(
                p.inputFor(vectorArg(q, "q", 3, h1), vectorArg(alpha, "alpha", 3, h2)));
          },
          pyb::arg("q"), pyb::arg("alpha"), "The input giving angular acceleration alpha at q.");
  bindCommon<PendTraits, PendModel>(pend, "Pendulum");

  using LoadModel = models::SlungLoad;
  pyb::class_<LoadModel> load(
      m, "SlungLoad",
      "A quadrotor carrying a cable-suspended load (docs/slung-load.md): states "
      "(16,) = load position p (3) and velocity v (3), quadrotor attitude "
      "quaternion (w, x, y, z), cable direction q (unit 3-vector, load from "
      "quadrotor), its angular velocity w (3); inputs (4,) = (a_T, body rates).");
  load.def(pyb::init([](double gravity, double quadMass, double loadMass, double cableLength,
                        double thrustMin, double thrustMax, double rateMax) {
             models::SlungLoadParams p;
             p.gravity = gravity;
             p.quadMass = quadMass;
             p.loadMass = loadMass;
             p.cableLength = cableLength;
             p.thrustMin = thrustMin;
             p.thrustMax = thrustMax;
             p.rateMax = rateMax;
             return LoadModel(p);
           }),
           pyb::kw_only(), pyb::arg("gravity") = 9.81, pyb::arg("quad_mass") = 1.0,
           pyb::arg("load_mass") = 0.4, pyb::arg("cable_length") = 1.0,
           pyb::arg("thrust_min") = 0.5, pyb::arg("thrust_max") = 39.0, pyb::arg("rate_max") = 14.0)
      .def_property_readonly("mass_ratio", &LoadModel::massRatio)
      .def_property_readonly_static("state_dim", [](pyb::object) { return 16; })
      .def_property_readonly_static("input_dim", [](pyb::object) { return 4; });
  bindCommon<LoadTraits, LoadModel>(load, "SlungLoad");

  using RateModel = models::QuadrotorRateLoop;
  pyb::class_<RateModel> rl(
      m, "QuadrotorRateLoop",
      "The quadrotor with its first-order rate loop and thrust lag (the model `ommpc sim "
      "quadrotor` plans with on the realistic plant): states (14,) = p, v, quaternion (w, x, "
      "y, z), body rate w (3), thrust a_T; inputs (4,) = commanded (a_T, body rates).");
  rl.def(pyb::init([](const models::Quadrotor& q, double tauRate, double tauThrust, double tauYaw) {
           models::RateLoopParams p;
           p.tauRate = tauRate;
           p.tauThrust = tauThrust;
           p.tauYaw = tauYaw;
           return RateModel(q, p);
         }),
         pyb::arg("quadrotor") = models::Quadrotor(), pyb::kw_only(), pyb::arg("tau_rate") = 0.03,
         pyb::arg("tau_thrust") = 0.02, pyb::arg("tau_yaw") = 0.0)
      .def_property_readonly_static("state_dim", [](pyb::object) { return 14; })
      .def_property_readonly_static("input_dim", [](pyb::object) { return 4; });
  bindCommon<RateLoopTraits, RateModel>(rl, "QuadrotorRateLoop");
  const std::string rdoc = std::string("OnManifoldMpc for models.QuadrotorRateLoop: ") + kMpcDoc;
  pyb::class_<RateLoopMpc>(m, "QuadrotorRateLoopMpc", rdoc.c_str())
      .def(pyb::init([](const RateModel& model, OMMPC_PY_MPC_PARAMS) {
             const MpcKwargs k = OMMPC_PY_MPC_COLLECT;
             return std::make_unique<RateLoopMpc>(model, makeSettings<RateModel>(k));
           }),
           pyb::arg("model"),
           OMMPC_PY_MPC_KWARGS(pyb::none(), pyb::none(), pyb::none(), pyb::none(), pyb::none()))
      .def_property_readonly("horizon", &RateLoopMpc::horizon)
      .def("step", &RateLoopMpc::step, pyb::arg("x"), pyb::arg("xd"), pyb::arg("ud"),
           "One control step: x (14,), xd (N + 1, 14), ud (N, 4).")
      .def_property_readonly("dt", [](const RateLoopMpc& c) { return c.mpc().settings().dt; })
      .def("set_previous_input", &RateLoopMpc::setPreviousInput, pyb::arg("u"),
           "The command in force before the first step (the reference of the input-rate limits).")
      .def("reset", &RateLoopMpc::reset);

  const std::string pdoc = std::string("OnManifoldMpc for models.Pendulum: ") + kMpcDoc;
  pyb::class_<PendMpc>(m, "PendulumMpc", pdoc.c_str())
      .def(pyb::init([](const PendModel& model, OMMPC_PY_MPC_PARAMS) {
             const MpcKwargs k = OMMPC_PY_MPC_COLLECT;
             return std::make_unique<PendMpc>(model, makeSettings<PendModel>(k));
           }),
           pyb::arg("model"),
           OMMPC_PY_MPC_KWARGS(pyb::none(), pyb::none(), pyb::none(), pyb::none(), pyb::none()))
      .def_property_readonly("horizon", &PendMpc::horizon)
      .def("step", &PendMpc::step, pyb::arg("x"), pyb::arg("xd"), pyb::arg("ud"),
           "One control step: x (6,), xd (N + 1, 6), ud (N, 3).")
      .def_property_readonly("dt", [](const PendMpc& c) { return c.mpc().settings().dt; })
      .def("set_previous_input", &PendMpc::setPreviousInput, pyb::arg("u"),
           "The command in force before the first step (the reference of the input-rate limits).")
      .def("reset", &PendMpc::reset);
  const std::string ldoc = std::string("OnManifoldMpc for models.SlungLoad: ") + kMpcDoc;
  pyb::class_<LoadMpc>(m, "SlungLoadMpc", ldoc.c_str())
      .def(pyb::init([](const LoadModel& model, OMMPC_PY_MPC_PARAMS) {
             const MpcKwargs k = OMMPC_PY_MPC_COLLECT;
             return std::make_unique<LoadMpc>(model, makeSettings<LoadModel>(k));
           }),
           pyb::arg("model"),
           OMMPC_PY_MPC_KWARGS(pyb::none(), pyb::none(), pyb::none(), pyb::none(), pyb::none()))
      .def_property_readonly("horizon", &LoadMpc::horizon)
      .def("step", &LoadMpc::step, pyb::arg("x"), pyb::arg("xd"), pyb::arg("ud"),
           "One control step: x (16,), xd (N + 1, 16), ud (N, 4).")
      .def_property_readonly("dt", [](const LoadMpc& c) { return c.mpc().settings().dt; })
      .def("set_previous_input", &LoadMpc::setPreviousInput, pyb::arg("u"),
           "The command in force before the first step (the reference of the input-rate limits).")
      .def("reset", &LoadMpc::reset);
}

}  // namespace ommpc::py
