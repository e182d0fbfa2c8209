#include "ommpc/sim/identify.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <istream>
#include <limits>
#include <map>
#include <sstream>

#include <Eigen/Geometry>

#include "ommpc/errors.hpp"
#include "ommpc/reference/trajectory_file.hpp"

namespace ommpc::sim {

LagFit fitFirstOrderLag(const std::vector<const std::vector<double>*>& commands,
                        const std::vector<const std::vector<double>*>& responses, double dt,
                        int maxDelay) {
  if (commands.size() != responses.size() || commands.empty())
    throw ConfigError("fitFirstOrderLag: one response per command needed");
  if (!(std::isfinite(dt) && dt > 0.0)) throw ConfigError("fitFirstOrderLag: bad sample period");
  LagFit best;
  double bestRes = std::numeric_limits<double>::infinity();
  for (int d = 0; d <= maxDelay; ++d) {
    double sxx = 0, sxy = 0, syy = 0;
    int n = 0;
    for (std::size_t j = 0; j < commands.size(); ++j) {
      const auto& c = *commands[j];
      const auto& y = *responses[j];
      for (std::size_t k = static_cast<std::size_t>(d); k + 1 < y.size() && k < c.size(); ++k) {
        const double x = c[k - d] - y[k];
        const double dy = y[k + 1] - y[k];
        sxx += x * x;
        sxy += x * dy;
        syy += dy * dy;
        ++n;
      }
    }
    if (n < 10 || !(sxx > 1e-12)) continue;
    const double beta = sxy / sxx;
    const double res = std::sqrt(std::max(0.0, syy - beta * sxy) / n);
    if (beta > 0.0 && beta < 1.0 && res < bestRes) {
      bestRes = res;
      best.tau = -dt / std::log(1.0 - beta);
      best.delay = d * dt;
      best.rmsResidual = res;
      best.samples = n;
    }
  }
  if (!std::isfinite(bestRes))
    throw ConfigError(
        "fitFirstOrderLag: the command does not excite the response enough to fit a lag");
  return best;
}

DragFit fitLinearDrag(const std::vector<std::array<double, 3>>& v,
                      const std::vector<std::array<double, 4>>& q,
                      const std::vector<double>& thrust, double dt, double gravity) {
  DragFit fit;
  const std::size_t n = std::min({v.size(), q.size(), thrust.size()});
  if (n < 3 || !(dt > 0.0)) return fit;
  std::array<double, 3> sxy{0, 0, 0}, sxx{0, 0, 0}, syy{0, 0, 0};
  int m = 0;
  for (std::size_t k = 1; k + 1 < n; ++k) {
    const Eigen::Quaterniond qk(q[k][0], q[k][1], q[k][2], q[k][3]);
    if (!(qk.norm() > 0.5)) continue;
    const Eigen::Matrix3d R = qk.normalized().toRotationMatrix();
    const Eigen::Vector3d vk(v[k][0], v[k][1], v[k][2]);
    const Eigen::Vector3d a = (Eigen::Vector3d(v[k + 1][0], v[k + 1][1], v[k + 1][2]) -
                               Eigen::Vector3d(v[k - 1][0], v[k - 1][1], v[k - 1][2])) /
                              (2.0 * dt);
    const Eigen::Vector3d r = a - Eigen::Vector3d(0, 0, -gravity) - thrust[k] * R.col(2);
    const Eigen::Vector3d rb = R.transpose() * r, b = R.transpose() * vk;
    if (!(rb.allFinite() && b.allFinite())) continue;
    for (int i = 0; i < 3; ++i) {
      sxy[i] += -rb[i] * b[i];
      sxx[i] += b[i] * b[i];
      syy[i] += rb[i] * rb[i];
    }
    ++m;
  }
  if (m < 10) return fit;
  double res = 0.0;
  for (int i = 0; i < 3; ++i) {
    if (!(sxx[i] > 1e-9 * m)) return fit;  // no motion along this body axis
    fit.linear[i] = sxy[i] / sxx[i];
    res += std::max(0.0, syy[i] - fit.linear[i] * sxy[i]);
  }
  fit.fitted = true;
  fit.rmsResidual = std::sqrt(res / m);
  fit.samples = m;
  return fit;
}

namespace {

InnerLoopFit identifyFromTable(const reference::CsvTable& table, double maxDelay) {
  const char* need[] = {"t",       "u.a_T",   "u.wx",    "u.wy",         "u.wz",
                        "omega.x", "omega.y", "omega.z", "thrust_actual"};
  std::map<std::string, std::vector<double>> v;
  for (const char* k : need) {
    std::string lower = k;  // the table's names are lower-cased
    for (char& ch : lower) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    const int c = table.find({lower});
    if (c < 0) throw ConfigError(table.where(-1) + ": missing column '" + k + "'");
    std::vector<double>& col = v[k];
    col.reserve(static_cast<std::size_t>(table.rowCount()));
    for (int r = 0; r < table.rowCount(); ++r) col.push_back(table.at(r, c));
  }
  const auto& t = v["t"];
  if (t.size() < 20) throw ConfigError(table.path + ": fewer than 20 rows");
  const double dt = (t.back() - t.front()) / static_cast<double>(t.size() - 1);
  if (!(dt > 0.0 && std::isfinite(dt))) throw ConfigError(table.path + ": t does not increase");
  for (std::size_t k = 1; k < t.size(); ++k)
    if (std::abs(t[k] - t[k - 1] - dt) > 1e-6 + 1e-3 * dt)
      throw ConfigError(table.where(static_cast<int>(k)) + ": rows are not evenly spaced in t");
  if (!(std::isfinite(maxDelay) && maxDelay >= 0.0))
    throw ConfigError("identify: the largest delay must be a finite number >= 0");
  // at most the log's length: a delay beyond it leaves nothing to fit
  const int md = static_cast<int>(std::min(std::round(maxDelay / dt), double(t.size())));
  InnerLoopFit fit;
  fit.rate = fitFirstOrderLag({&v["u.wx"], &v["u.wy"]}, {&v["omega.x"], &v["omega.y"]}, dt, md);
  fit.yaw = fitFirstOrderLag({&v["u.wz"]}, {&v["omega.z"]}, dt, md);
  fit.thrust = fitFirstOrderLag({&v["u.a_T"]}, {&v["thrust_actual"]}, dt, md);
  // rotor drag, when the log has the velocity and the attitude
  const char* kin[] = {"v.x", "v.y", "v.z", "r.qw", "r.qx", "r.qy", "r.qz"};
  int cols[7];
  bool have = true;
  for (int i = 0; i < 7; ++i) have = have && (cols[i] = table.find({kin[i]})) >= 0;
  if (have) {
    const std::size_t n = static_cast<std::size_t>(table.rowCount());
    std::vector<std::array<double, 3>> vel(n);
    std::vector<std::array<double, 4>> quat(n);
    for (std::size_t r = 0; r < n; ++r) {
      const int ri = static_cast<int>(r);
      for (int i = 0; i < 3; ++i) vel[r][i] = table.at(ri, cols[i]);
      for (int i = 0; i < 4; ++i) quat[r][i] = table.at(ri, cols[3 + i]);
    }
    fit.drag = fitLinearDrag(vel, quat, v["thrust_actual"], dt);
  }
  return fit;
}

}  // namespace

InnerLoopFit identifyInnerLoop(std::istream& in, const std::string& name, double maxDelay) {
  std::ostringstream text;
  text << in.rdbuf();
  return identifyFromTable(reference::parseNumericCsv(text.str(), name), maxDelay);
}

InnerLoopFit identifyInnerLoopFile(const std::string& path, double maxDelay) {
  return identifyFromTable(reference::readNumericCsv(path), maxDelay);
}

}  // namespace ommpc::sim
