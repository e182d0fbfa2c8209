// ommpc.models.GroundVehicleMpc (OnManifoldMpc<models::GroundVehicle>).
#include "mpc_binding.hpp"
#include "ommpc/reference/ground_vehicle_reference.hpp"

namespace ommpc::py {

namespace {

struct UgvTraits {
  static constexpr int kSize = 3;
  static UgvPoint from(const models::GroundVehicle& g, const double* a, const char* what) {
    return ugvPointFrom(g.surface(), a, what);
  }
  static void to(const UgvPoint& x, double* a) { ugvPointTo(x, a); }
};

using UgvMpc = MpcWrapper<models::GroundVehicle, UgvTraits>;

}  // namespace

void bindMpcGroundVehicle(pyb::module_& m) {
  const std::string doc = std::string("OnManifoldMpc for models.GroundVehicle: ") + kMpcDoc +
                          " States are (3,) rows (x, y, yaw), inputs (2,) (v_x, w_z).";
  pyb::class_<UgvMpc>(m, "GroundVehicleMpc", doc.c_str())
      .def(pyb::init([](const models::GroundVehicle& model, OMMPC_PY_MPC_PARAMS) {
             const MpcKwargs k = OMMPC_PY_MPC_COLLECT;
             return std::make_unique<UgvMpc>(model, makeSettings<models::GroundVehicle>(k));
           }),
           pyb::arg("model"),
           OMMPC_PY_MPC_KWARGS(pyb::none(), pyb::none(), pyb::none(), pyb::none(), pyb::none()))
      .def_property_readonly("horizon", &UgvMpc::horizon)
      .def_property_readonly("dt", [](const UgvMpc& c) { return c.mpc().settings().dt; })
      .def("step", &UgvMpc::step, pyb::arg("x"), pyb::arg("xd"), pyb::arg("ud"),
           "One control step: x (3,), xd (N + 1, 3), ud (N, 2). Returns a StepResult.")
      .def("step_reference", &UgvMpc::stepReference<reference::GroundVehicleReference>,
           pyb::arg("x"), pyb::arg("t"), pyb::arg("reference"),
           "One control step with the window sampled from a reference.GroundVehicleReference.")
      .def("reset", &UgvMpc::reset)
      .def("set_previous_input", &UgvMpc::setPreviousInput, pyb::arg("u"));
}

}  // namespace ommpc::py
