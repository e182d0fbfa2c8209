// ommpc.models.QuadrotorMpc (OnManifoldMpc<models::Quadrotor>) and the step result.
#include "mpc_binding.hpp"
#include "ommpc/reference/flatness.hpp"

namespace ommpc::py {

const char* const kMpcDoc =
    "The on-manifold MPC (paper Secs. III-IV; C++ OnManifoldMpc). Settings are keyword "
    "arguments, validated at construction (ConfigError): horizon N, dt, weights Q, R, P (a "
    "diagonal or a full symmetric positive definite matrix; identity by default), input "
    "bounds u_min, u_max (None: unbounded), u_rate_max (None: no input-rate limit), defect "
    "('exact' | 'off'), jacobians ('best' | 'analytic' | 'autodiff' | 'numeric'), "
    "discretization ('euler' | 'midpoint'), linearize_about ('reference' | 'plan'), solver "
    "('auto' | 'active-set' | 'interior-point'), warm_start, sqp_iterations, sqp_time_budget "
    "(s), sqp_line_search, sqp_tolerance, solver_max_iterations, solver_tolerance, "
    "max_horizon. step() releases the GIL while it solves; one controller is stepped by one "
    "thread at a time (a lock), distinct controllers run in parallel.";

int pickName(const std::string& key, const std::string& value,
             std::initializer_list<const char*> names) {
  int i = 0;
  std::string list;
  for (const char* n : names) {
    if (value == n) return i;
    list += (i ? ", " : "") + std::string(n);
    ++i;
  }
  throw ConfigError("MPC settings: " + key + " must be one of " + list + ", got '" + value + "'");
}

void bindStepResult(pyb::module_& m) {
  pyb::class_<StepResult>(m, "StepResult",
                          "One control step: the command u, the solver status, the plan and the "
                          "predicted states, and the time of each phase (ns). The arrays are "
                          "read-only views into this object.")
      .def_readonly("u", &StepResult::u, "The command u_0 (or the safe command when fallback).")
      .def_property_readonly(
          "status", [](const StepResult& r) { return r.status; },
          "The QP status: 'Solved', 'MaxIterations', 'Infeasible', 'NumericalFailure', "
          "'InvalidInput'.")
      .def_property_readonly(
          "ok", [](const StepResult& r) { return !r.fallback; }, "True when the QP was solved.")
      .def_property_readonly(
          "message", [](const StepResult& r) { return r.message; }, "The solver's message.")
      .def_readonly("fallback", &StepResult::fallback, "True when u is the safe command.")
      .def_readonly("iterations", &StepResult::iterations, "QP iterations (all SQP iterations).")
      .def_readonly("sqp_iterations", &StepResult::sqpIterations, "QP solves this step.")
      .def_readonly("predicted", &StepResult::predicted,
                    "Predicted states, (N + 1, state size) (the reference after a failure).")
      .def_readonly("plan", &StepResult::plan, "Planned inputs, (N, m).")
      .def_readonly("linearize_ns", &StepResult::linearizeNs)
      .def_readonly("build_ns", &StepResult::buildNs)
      .def_readonly("solve_ns", &StepResult::solveNs)
      .def_readonly("total_ns", &StepResult::totalNs, "The whole step in C++, ns.")
      .def_property_readonly(
          "timing",
          [](const StepResult& r) {
            pyb::dict d;
            d["linearize_ns"] = r.linearizeNs;
            d["build_ns"] = r.buildNs;
            d["solve_ns"] = r.solveNs;
            d["total_ns"] = r.totalNs;
            return d;
          },
          "The four times as a dict.")
      .def("__repr__", [](const StepResult& r) {
        std::ostringstream os;
        os << "<ommpc.StepResult status=" << r.status << " u=[";
        for (int i = 0; i < r.u.size(); ++i) os << (i ? ", " : "") << r.u[i];
        os << "] total_us=" << 1e-3 * static_cast<double>(r.totalNs) << ">";
        return os.str();
      });
}

namespace {

struct QuadTraits {
  static constexpr int kSize = 10;
  static QuadPoint from(const models::Quadrotor&, const double* a, const char* what) {
    return quadPointFrom(a, what);
  }
  static void to(const QuadPoint& x, double* a) { quadPointTo(x, a); }
};

using QuadMpc = MpcWrapper<models::Quadrotor, QuadTraits>;

}  // namespace

void bindMpcQuadrotor(pyb::module_& m) {
  bindStepResult(m);
  const std::string doc = std::string("OnManifoldMpc for models.Quadrotor: ") + kMpcDoc +
                          " States are (10,) rows (p, v, quaternion w x y z), inputs (4,).";
  pyb::class_<QuadMpc>(m, "QuadrotorMpc", doc.c_str())
      .def(pyb::init([](const models::Quadrotor& model, OMMPC_PY_MPC_PARAMS) {
             const MpcKwargs k = OMMPC_PY_MPC_COLLECT;
             return std::make_unique<QuadMpc>(model, makeSettings<models::Quadrotor>(k));
           }),
           pyb::arg("model"),
           OMMPC_PY_MPC_KWARGS(pyb::none(), pyb::none(), pyb::none(), pyb::none(), pyb::none()))
      .def_property_readonly("horizon", &QuadMpc::horizon)
      .def_property_readonly("dt", [](const QuadMpc& c) { return c.mpc().settings().dt; })
      .def_property_readonly("model", [](const QuadMpc& c) { return c.mpc().system(); })
      .def_property_readonly("jacobian_method",
                             [](const QuadMpc& c) { return toString(c.mpc().jacobianMethod()); })
      .def("step", &QuadMpc::step, pyb::arg("x"), pyb::arg("xd"), pyb::arg("ud"),
           "One control step: measured state x (10,), reference window xd (N + 1, 10) and ud "
           "(N, 4) (extra rows are ignored). Returns a StepResult. Raises NonFiniteError / "
           "NotOnManifoldError for a state or reference that is not finite or not on the "
           "manifold.")
      .def("step_reference", &QuadMpc::stepReference<reference::QuadrotorReference>, pyb::arg("x"),
           pyb::arg("t"), pyb::arg("reference"),
           "One control step with the window sampled from a reference.QuadrotorReference at "
           "t + k dt (warm start shifted by the elapsed time, as the C++ callable step).")
      .def("reset", &QuadMpc::reset, "Forget the warm start, the plan and the last command.")
      .def("set_previous_input", &QuadMpc::setPreviousInput, pyb::arg("u"),
           "The command applied before the next step (seeds the input-rate limit).");
}

}  // namespace ommpc::py
