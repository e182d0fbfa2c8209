// The ground vehicle's replay data: the surface mesh, the vehicle on it, the plots.
#include <Eigen/Geometry>
#include <cmath>
#include <limits>

#include "json_util.hpp"
#include "ommpc/errors.hpp"
#include "replay.hpp"

namespace ommpc::app::replay {

namespace {

using detail::push3;
using detail::pushQuat;
using detail::rounded;
using Json = nlohmann::json;
using Log = std::vector<sim::UgvLogRow>;

/// The attitude of a vehicle at p heading `yaw`: body z along the surface normal, body x the
/// heading projected onto the tangent plane (yaw only outside the surface's domain).
Eigen::Quaterniond attitude(const SurfaceFunction& surface, const Eigen::Vector3d& p, double yaw) {
  const Eigen::Vector3d h(std::cos(yaw), std::sin(yaw), 0.0);
  const Eigen::Vector2d xy = p.head<2>();
  Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
  if (surface.contains(xy)) {
    const Eigen::Vector2d g = surface.evaluate(xy).gradient;
    const Eigen::Vector3d m(-g.x(), -g.y(), 1.0);
    if (m.allFinite()) n = m.normalized();
  }
  Eigen::Vector3d x = h - h.dot(n) * n;
  if (x.norm() < 1e-9) return Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  x.normalize();
  Eigen::Matrix3d R;
  R.col(0) = x;
  R.col(1) = n.cross(x);
  R.col(2) = n;
  return Eigen::Quaterniond(R);
}

/// The surface around the path as a grid of heights (null outside its domain).
Json surfaceGrid(const SurfaceFunction& surface, const Log& log) {
  Eigen::AlignedBox2d area;
  for (const auto& r : log) {
    area.extend(Eigen::Vector2d(r.pRef.x(), r.pRef.y()));
    area.extend(Eigen::Vector2d(r.p.x(), r.p.y()));
  }
  if (area.isEmpty()) return nullptr;
  const Eigen::AlignedBox2d box = surface.domainBox();
  area.min() = (area.min().array() - 3.0).max(box.min().array());
  area.max() = (area.max().array() + 3.0).min(box.max().array());
  constexpr int n = 96;
  const Eigen::Vector2d d = (area.max() - area.min()) / n;
  Json z = Json::array();
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const Eigen::Vector2d xy = area.min() + Eigen::Vector2d(i * d.x(), j * d.y());
      z.push_back(surface.contains(xy) ? rounded(surface.height(xy), 1e4)
                                       : std::numeric_limits<double>::quiet_NaN());
    }
  return Json{{"nx", n + 1}, {"ny", n + 1}, {"x0", area.min().x()}, {"y0", area.min().y()},
              {"dx", d.x()}, {"dy", d.y()}, {"z", std::move(z)}};
}

Json series(const char* label, const Log& log, const std::vector<std::size_t>& idx,
            double (*value)(const sim::UgvLogRow&), double scale, bool dashed = false) {
  Json s{{"label", label}, {"vehicle", 0}};
  Json y = Json::array();
  for (const std::size_t i : idx) y.push_back(rounded(value(log[i]), scale));
  s["y"] = std::move(y);
  if (dashed) s["dashed"] = true;
  return s;
}

}  // namespace

std::string ugvPage(const UgvInfo& info, const Log& log, const SurfaceFunction& surface) {
  requireBundle();
  if (log.empty()) throw Error("replay: the ground vehicle's log is empty");
  const std::vector<std::size_t> idx = frameIndices(log.size());
  Json data;
  data["format"] = 1;
  data["kind"] = "ugv";
  data["title"] = info.path + " on " + info.surface;
  data["subtitle"] = "ommpc \u00b7 " + info.plant + " plant";
  data["period"] = log.size() > 1 ? log[1].t - log[0].t : 0.01;
  data["maxFrames"] = kMaxFrames;
  Json t = Json::array(), p = Json::array(), q = Json::array();
  Json rt = Json::array(), rp = Json::array(), rq = Json::array();
  for (const std::size_t i : idx) {
    const sim::UgvLogRow& r = log[i];
    t.push_back(rounded(r.t, 1e6));
    push3(p, r.p, 1e5);
    pushQuat(q, attitude(surface, r.p, r.yaw));
    rt.push_back(rounded(r.t, 1e6));
    push3(rp, r.pRef, 1e5);
    pushQuat(rq, attitude(surface, r.pRef, r.yawRef));
  }
  data["vehicles"] = Json::array({Json{{"name", "ommpc"},
                                       {"rows", log.size()},
                                       {"t", std::move(t)},
                                       {"p", std::move(p)},
                                       {"q", std::move(q)}}});
  data["reference"] = Json{{"t", std::move(rt)}, {"p", std::move(rp)}, {"q", std::move(rq)}};
  data["surface"] = surfaceGrid(surface, log);

  const auto posErr = [](const sim::UgvLogRow& r) { return r.posErr; };
  const auto yawErr = [](const sim::UgvLogRow& r) { return r.yawErrDeg; };
  const auto vx = [](const sim::UgvLogRow& r) { return r.u[0]; };
  const auto vxRef = [](const sim::UgvLogRow& r) { return r.uRef[0]; };
  const auto vxActual = [](const sim::UgvLogRow& r) { return r.speed; };
  const auto wz = [](const sim::UgvLogRow& r) { return r.u[1]; };
  const auto wzRef = [](const sim::UgvLogRow& r) { return r.uRef[1]; };
  Json pos{{"title", "position error"}, {"unit", "m"}, {"zero", true}};
  pos["series"] = Json::array({series("", log, idx, posErr, 1e5)});
  Json yaw{{"title", "yaw error"}, {"unit", "deg"}, {"zero", true}};
  yaw["series"] = Json::array({series("", log, idx, yawErr, 1e3)});
  Json speed{{"title", "speed command v_x"}, {"unit", "m/s"}};
  speed["series"] = Json::array({series("command", log, idx, vx, 1e4),
                                 series("reference", log, idx, vxRef, 1e4, true),
                                 series("actual", log, idx, vxActual, 1e4)});
  if (info.speedMax > info.speedMin) speed["bounds"] = Json::array({info.speedMin, info.speedMax});
  Json yawRate{{"title", "yaw-rate command \u03c9_z"}, {"unit", "rad/s"}};
  yawRate["series"] = Json::array(
      {series("command", log, idx, wz, 1e4), series("reference", log, idx, wzRef, 1e4, true)});
  if (info.yawRateMax > 0) yawRate["bounds"] = Json::array({-info.yawRateMax, info.yawRateMax});
  data["plots"] =
      Json::array({std::move(pos), std::move(yaw), std::move(speed), std::move(yawRate)});
  return page(info.path + " on " + info.surface, detail::dumpJson(data));
}

}  // namespace ommpc::app::replay
