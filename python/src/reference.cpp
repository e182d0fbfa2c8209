// ommpc.reference: the trajectory library, trajectory files, min-snap, flatness references,
// planar paths and the ground-vehicle reference.
#include "common.hpp"
#include "ommpc/reference/flatness.hpp"
#include "ommpc/reference/ground_vehicle_reference.hpp"
#include "ommpc/reference/min_snap.hpp"
#include "ommpc/reference/path2d.hpp"
#include "ommpc/reference/registry.hpp"
#include "ommpc/reference/trajectory_file.hpp"

namespace ommpc::py {

namespace {

using reference::FlatOutput;
using reference::Trajectory;
using reference::TrajectoryPtr;

pyb::dict flatDict(const FlatOutput& f) {
  pyb::dict d;
  d["p"] = Eigen::Vector3d(f.p);
  d["v"] = Eigen::Vector3d(f.v);
  d["a"] = Eigen::Vector3d(f.a);
  d["j"] = Eigen::Vector3d(f.j);
  d["s"] = Eigen::Vector3d(f.s);
  d["heading"] = f.heading;
  d["heading_rate"] = f.headingRate;
  return d;
}

// A time or an arc length: NonFiniteError naming it when it is NaN or infinite (the C++
// references clamp such a value to an end, which would hide the caller's mistake).
double finiteArg(double v, const char* what) {
  if (!std::isfinite(v)) throw NonFiniteError(std::string(what) + " is not finite");
  return v;
}

// The 1-D array of times t: ValueError for another shape, NonFiniteError naming the first entry
// that is NaN or infinite.
DArray timesArg(pyb::handle times) {
  DArray h = asDoubleArray(times, "t");
  if (h.ndim() != 1)
    throw pyb::value_error("t: expected a 1-D array of times, got " + shapeString(h));
  for (pyb::ssize_t i = 0; i < h.shape(0); ++i)
    if (!std::isfinite(h.data()[i]))
      throw NonFiniteError("t[" + std::to_string(i) + "] is not finite");
  return h;
}

// The flat outputs at many times: a dict of arrays (k, 3) and (k,).
pyb::dict sampleFlat(const Trajectory& tr, ArrayLike times) {
  DArray h = timesArg(times);
  const pyb::ssize_t k = h.shape(0);
  double *p, *v, *a, *j, *s, *psi, *psiDot;
  auto P = newArray(k, 3, &p), V = newArray(k, 3, &v), A = newArray(k, 3, &a),
       J = newArray(k, 3, &j), S = newArray(k, 3, &s);
  auto Psi = newVector(k, &psi), PsiDot = newVector(k, &psiDot);
  const double* t = h.data();
  {
    pyb::gil_scoped_release release;
    for (pyb::ssize_t i = 0; i < k; ++i) {
      const FlatOutput f = tr.evaluate(t[i]);
      for (int c = 0; c < 3; ++c) {
        p[3 * i + c] = f.p[c];
        v[3 * i + c] = f.v[c];
        a[3 * i + c] = f.a[c];
        j[3 * i + c] = f.j[c];
        s[3 * i + c] = f.s[c];
      }
      psi[i] = f.heading;
      psiDot[i] = f.headingRate;
    }
  }
  pyb::dict d;
  d["t"] = h;
  d["p"] = P;
  d["v"] = V;
  d["a"] = A;
  d["j"] = J;
  d["s"] = S;
  d["heading"] = Psi;
  d["heading_rate"] = PsiDot;
  return d;
}

reference::HeadingMode headingMode(const std::string& s) {
  if (s == "auto") return reference::HeadingMode::Auto;
  if (s == "constant") return reference::HeadingMode::Constant;
  if (s == "waypoints") return reference::HeadingMode::Waypoints;
  if (s == "velocity") return reference::HeadingMode::Velocity;
  throw ConfigError(
      "min_snap: heading_mode must be one of auto, constant, waypoints, velocity, got '" + s + "'");
}

// Optional per-waypoint values (None or NaN entries: not given).
std::vector<std::optional<double>> optionalColumn(pyb::handle obj, const char* name,
                                                  pyb::ssize_t k) {
  std::vector<std::optional<double>> out(static_cast<std::size_t>(k));
  if (obj.is_none()) return out;
  DArray h;
  const auto v = vectorArg(obj, name, static_cast<int>(k), h);
  for (pyb::ssize_t i = 0; i < k; ++i)
    if (!std::isnan(v[i])) out[static_cast<std::size_t>(i)] = v[i];
  return out;
}

template <class Ref>
pyb::tuple window(const Ref& ref, double t0, int N, double dt, int xs, int us,
                  void (*toX)(const typename Ref::Point&, double*)) {
  constexpr int kMaxWindow = 1'000'000;  // stages: (N + 1) x size stays far from overflow
  if (N < 1 || N > kMaxWindow)
    throw ConfigError("window: N must be in [1, " + std::to_string(kMaxWindow) + "], got " +
                      std::to_string(N));
  if (!(std::isfinite(dt) && dt > 0.0)) throw ConfigError("window: dt must be positive and finite");
  if (!std::isfinite(t0)) throw NonFiniteError("window: t0 is not finite");
  double *xd, *ud;
  auto X = newArray(N + 1, xs, &xd);
  auto U = newArray(N, us, &ud);
  {
    pyb::gil_scoped_release release;
    typename Ref::Point x;
    typename Ref::Input u;
    for (pyb::ssize_t k = 0; k <= N; ++k) {
      ref.sample(t0 + static_cast<double>(k) * dt, x, u);
      toX(x, xd + k * xs);
      if (k < N)
        for (int i = 0; i < us; ++i) ud[k * us + i] = u[i];
    }
  }
  return pyb::make_tuple(X, U);
}

template <class Ref>
pyb::tuple sampleMany(const Ref& ref, pyb::handle times, int xs, int us,
                      void (*toX)(const typename Ref::Point&, double*)) {
  DArray h = timesArg(times);
  const pyb::ssize_t k = h.shape(0);
  double *xd, *ud;
  auto X = newArray(k, xs, &xd);
  auto U = newArray(k, us, &ud);
  const double* t = h.data();
  {
    pyb::gil_scoped_release release;
    typename Ref::Point x;
    typename Ref::Input u;
    for (pyb::ssize_t i = 0; i < k; ++i) {
      ref.sample(t[i], x, u);
      toX(x, xd + i * xs);
      for (int j = 0; j < us; ++j) ud[i * us + j] = u[j];
    }
  }
  return pyb::make_tuple(X, U);
}

void bindTrajectories(pyb::module_& m) {
  pyb::class_<Trajectory, std::shared_ptr<Trajectory>>(
      m, "Trajectory",
      "A flat-output trajectory: position (m) up to snap and heading psi (rad), as a function of "
      "time on [0, duration] (held at the ends).")
      .def_property_readonly("name", &Trajectory::name)
      .def_property_readonly("duration", &Trajectory::duration, "s")
      .def(
          "evaluate",
          [](const Trajectory& t, double time) {
            return flatDict(t.evaluate(finiteArg(time, "Trajectory.evaluate: t")));
          },
          pyb::arg("t"), "The flat output at t: dict p, v, a, j, s (3,), heading, heading_rate.")
      .def("sample", &sampleFlat, pyb::arg("t"),
           "The flat outputs at the times t (k,): dict of arrays p, v, a, j, s (k, 3), heading, "
           "heading_rate (k,).")
      .def(
          "write",
          [](const Trajectory& t, const std::string& path, double dt) {
            reference::writeTrajectoryFile(path, t, dt);
          },
          pyb::arg("path"), pyb::arg("dt") = 0.01,
          "Write the trajectory as a CSV trajectory file (docs/trajectory-files.md).")
      .def("__repr__", [](const Trajectory& t) {
        return "<ommpc.reference.Trajectory '" + t.name() + "' " + std::to_string(t.duration()) +
               " s>";
      });

  pyb::class_<reference::MinSnapTrajectory, Trajectory,
              std::shared_ptr<reference::MinSnapTrajectory>>(
      m, "MinSnapTrajectory", "A minimum-snap trajectory through waypoints.")
      .def_property_readonly(
          "waypoint_times", [](const reference::MinSnapTrajectory& t) { return t.waypointTimes(); })
      .def_property_readonly("snap_cost", &reference::MinSnapTrajectory::snapCost)
      .def_property_readonly("peak_speed", &reference::MinSnapTrajectory::peakSpeed)
      .def_property_readonly("peak_acceleration", &reference::MinSnapTrajectory::peakAcceleration);

  m.def("names", &reference::trajectoryNames, "The names of the built-in trajectories.");
  m.def(
      "trajectory",
      [](const std::string& nameOrFile, const std::string& waypointFile) {
        reference::TrajectoryOptions o;
        o.waypointFile = waypointFile;
        // the library's trajectories are const; Python sees them through the base class
        return std::const_pointer_cast<Trajectory>(reference::makeTrajectory(nameOrFile, o));
      },
      pyb::arg("name_or_file"), pyb::arg("waypoint_file") = "",
      "A built-in trajectory by name (names()) or a trajectory / waypoint CSV file, as "
      "`ommpc sim quadrotor --trajectory`.");
  m.def(
      "read_trajectory_file",
      [](const std::string& path, bool checkThrust) {
        reference::TrajectoryFileOptions o;
        o.checkThrust = checkThrust;
        return std::const_pointer_cast<Trajectory>(reference::readTrajectoryFile(path, o));
      },
      pyb::arg("path"), pyb::arg("check_thrust") = true,
      "A CSV trajectory file (docs/trajectory-files.md); ConfigError names file, line and column.");
  m.def(
      "min_snap",
      [](ArrayLike waypoints, ArrayLike times, ArrayLike headings, double maxSpeed,
         double maxAcceleration, double duration, const std::string& mode, double heading,
         const std::string& name, int refinement) {
        DArray h;
        const ConstRowMap W = matrixArg(waypoints, "waypoints", -1, 3, h, 2);
        const pyb::ssize_t k = W.rows();
        const auto ts = optionalColumn(times, "times", k);
        const auto hs = optionalColumn(headings, "headings", k);
        reference::MinSnapParams p;
        for (pyb::ssize_t i = 0; i < k; ++i) {
          reference::Waypoint w;
          w.p = W.row(i).transpose();
          w.t = ts[static_cast<std::size_t>(i)];
          w.heading = hs[static_cast<std::size_t>(i)];
          p.waypoints.push_back(w);
        }
        p.maxSpeed = maxSpeed;
        p.maxAcceleration = maxAcceleration;
        p.duration = duration;
        p.headingMode = headingMode(mode);
        p.heading = heading;
        p.name = name;
        p.timeRefinementIterations = refinement;
        pyb::gil_scoped_release release;
        return std::make_shared<reference::MinSnapTrajectory>(p);
      },
      pyb::arg("waypoints"), pyb::kw_only(), pyb::arg("times") = pyb::none(),
      pyb::arg("headings") = pyb::none(), pyb::arg("max_speed") = 3.5,
      pyb::arg("max_acceleration") = 8.0, pyb::arg("duration") = 0.0,
      pyb::arg("heading_mode") = "auto", pyb::arg("heading") = 0.0, pyb::arg("name") = "min-snap",
      pyb::arg("time_refinement_iterations") = 20,
      "A minimum-snap trajectory through waypoints (k, 3), k >= 2, starting and ending at rest; "
      "times / headings: optional per-waypoint values (k,) (NaN: free). Times are allocated "
      "from max_speed and max_acceleration, or fill `duration` when > 0.");

  pyb::class_<reference::QuadrotorReference>(
      m, "QuadrotorReference",
      "The quadrotor's reference state and input along a trajectory by differential flatness "
      "(the attitude propagated on SO(3): continuous through flips). States (10,) are (p, v, "
      "quaternion w x y z); inputs (4,) are (a_T, w).")
      .def(pyb::init([](const std::shared_ptr<Trajectory>& t, const models::Quadrotor* model,
                        bool checkLimits) {
             reference::QuadrotorReference::Options o;
             o.checkLimits = checkLimits;
             pyb::gil_scoped_release release;
             return std::make_unique<reference::QuadrotorReference>(
                 t, model ? *model : models::Quadrotor(), o);
           }),
           pyb::arg("trajectory"), pyb::arg("model") = pyb::none(), pyb::kw_only(),
           pyb::arg("check_limits") = true,
           "The reference of `trajectory` for `model` (default: models.Quadrotor()); "
           "check_limits: ConfigError when the reference exceeds the model's thrust or rate "
           "bounds.")
      .def_property_readonly("duration", &reference::QuadrotorReference::duration)
      .def(
          "sample",
          [](const reference::QuadrotorReference& r, double t) {
            QuadPoint x;
            models::Quadrotor::Input u;
            r.sample(finiteArg(t, "QuadrotorReference.sample: t"), x, u);
            double* d;
            auto X = newVector(10, &d);
            quadPointTo(x, d);
            return pyb::make_tuple(X, Eigen::Vector4d(u));
          },
          pyb::arg("t"), "(x (10,), u (4,)) at time t.")
      .def(
          "sample_many",
          [](const reference::QuadrotorReference& r, ArrayLike t) {
            return sampleMany(r, t, 10, 4, &quadPointTo);
          },
          pyb::arg("t"), "(X (k, 10), U (k, 4)) at the times t (k,).")
      .def(
          "window",
          [](const reference::QuadrotorReference& r, double t0, int N, double dt) {
            return window(r, t0, N, dt, 10, 4, &quadPointTo);
          },
          pyb::arg("t0"), pyb::arg("N"), pyb::arg("dt"),
          "The MPC's reference window at t0 + k dt: (xd (N + 1, 10), ud (N, 4)).");
}

void bindPaths(pyb::module_& m) {
  using reference::Path2d;
  pyb::class_<Path2d, std::shared_ptr<Path2d>>(
      m, "Path2d", "A planar path through waypoints (C2 spline by arc length), closed or open.")
      .def(pyb::init([](ArrayLike waypoints, bool closed, const std::string& name) {
             DArray h;
             const ConstRowMap W = matrixArg(waypoints, "waypoints", -1, 2, h, 2);
             std::vector<Eigen::Vector2d> w;
             for (Eigen::Index i = 0; i < W.rows(); ++i) w.emplace_back(W(i, 0), W(i, 1));
             return std::make_shared<Path2d>(std::move(w), closed, name);
           }),
           pyb::arg("waypoints"), pyb::arg("closed") = false, pyb::arg("name") = "path")
      .def_property_readonly("name", &Path2d::name)
      .def_property_readonly("closed", &Path2d::closed)
      .def_property_readonly("length", &Path2d::length, "m")
      .def(
          "evaluate",
          [](const Path2d& p, double s) {
            const auto e = p.evaluate(finiteArg(s, "Path2d.evaluate: s"));
            pyb::dict d;
            d["s"] = e.s;
            d["position"] = Eigen::Vector2d(e.position);
            d["tangent"] = Eigen::Vector2d(e.tangent);
            d["heading"] = e.heading;
            d["curvature"] = e.curvature;
            d["curvature_rate"] = e.curvatureRate;
            return d;
          },
          pyb::arg("s"), "The path at arc length s: position, tangent, heading, curvature.");
  m.def(
      "path",
      [](const std::string& nameOrFile) {
        return std::const_pointer_cast<Path2d>(reference::makePath(nameOrFile));
      },
      pyb::arg("name_or_file"),
      "A built-in path (figure-eight, s-curve, road-loop) or a CSV file, as `ommpc sim ugv "
      "--path`.");

  pyb::class_<reference::GroundVehicleReference>(
      m, "GroundVehicleReference",
      "The ground vehicle's reference along a path at a speed: states (x, y, yaw), inputs "
      "(v_x, w_z).")
      .def(pyb::init([](const std::shared_ptr<Path2d>& path, const models::GroundVehicle& model,
                        double speed, double rampUp, int loops, double start) {
             reference::GroundVehicleReference::Options o;
             o.rampUpTime = rampUp;
             o.loops = loops;
             o.startArcLength = start;
             return std::make_unique<reference::GroundVehicleReference>(path, model, speed, o);
           }),
           pyb::arg("path"), pyb::arg("model"), pyb::arg("speed"), pyb::kw_only(),
           pyb::arg("ramp_up_time") = 0.0, pyb::arg("loops") = 1,
           pyb::arg("start_arc_length") = 0.0)
      .def_property_readonly("duration", &reference::GroundVehicleReference::duration)
      .def(
          "sample",
          [](const reference::GroundVehicleReference& r, double t) {
            UgvPoint x;
            models::GroundVehicle::Input u;
            r.sample(finiteArg(t, "GroundVehicleReference.sample: t"), x, u);
            double* d;
            auto X = newVector(3, &d);
            ugvPointTo(x, d);
            return pyb::make_tuple(X, Eigen::Vector2d(u));
          },
          pyb::arg("t"))
      .def(
          "window",
          [](const reference::GroundVehicleReference& r, double t0, int N, double dt) {
            return window(r, t0, N, dt, 3, 2, &ugvPointTo);
          },
          pyb::arg("t0"), pyb::arg("N"), pyb::arg("dt"));
}

}  // namespace

void bindReference(pyb::module_& m) {
  bindTrajectories(m);
  bindPaths(m);
}

}  // namespace ommpc::py
