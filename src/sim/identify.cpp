#include "ommpc/sim/identify.hpp"

#include <cmath>
#include <istream>
#include <limits>
#include <map>
#include <sstream>

#include "ommpc/errors.hpp"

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

InnerLoopFit identifyInnerLoop(std::istream& in, const std::string& name, double maxDelay) {
  std::string line;
  int lineNo = 1;
  if (!std::getline(in, line)) throw ConfigError(name + ": empty log");
  std::map<std::string, int> col;
  {
    std::stringstream ss(line);
    std::string h;
    int i = 0;
    while (std::getline(ss, h, ',')) col[h] = i++;
  }
  const char* need[] = {"t",       "u.a_T",   "u.wx",    "u.wy",         "u.wz",
                        "omega.x", "omega.y", "omega.z", "thrust_actual"};
  for (const char* k : need)
    if (!col.count(k)) throw ConfigError(name + ":1: missing column '" + k + "'");
  std::map<std::string, std::vector<double>> v;
  while (std::getline(in, line)) {
    ++lineNo;
    if (line.empty()) continue;
    std::vector<double> row;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) {
      char* end = nullptr;
      const double x = std::strtod(cell.c_str(), &end);
      if (end == cell.c_str() || *end != '\0' || !std::isfinite(x))
        throw ConfigError(name + ":" + std::to_string(lineNo) + ": not a finite number: '" + cell +
                          "'");
      row.push_back(x);
    }
    for (const char* k : need) {
      const int c = col[k];
      if (c >= static_cast<int>(row.size()))
        throw ConfigError(name + ":" + std::to_string(lineNo) + ": missing column '" + k + "'");
      v[k].push_back(row[static_cast<std::size_t>(c)]);
    }
  }
  const auto& t = v["t"];
  if (t.size() < 20) throw ConfigError(name + ": fewer than 20 rows");
  const double dt = (t.back() - t.front()) / static_cast<double>(t.size() - 1);
  for (std::size_t k = 1; k < t.size(); ++k)
    if (std::abs(t[k] - t[k - 1] - dt) > 1e-6 + 1e-3 * dt)
      throw ConfigError(name + ":" + std::to_string(k + 2) + ": rows are not evenly spaced in t");
  const int md = static_cast<int>(std::lround(maxDelay / dt));
  InnerLoopFit fit;
  fit.rate = fitFirstOrderLag({&v["u.wx"], &v["u.wy"]}, {&v["omega.x"], &v["omega.y"]}, dt, md);
  fit.yaw = fitFirstOrderLag({&v["u.wz"]}, {&v["omega.z"]}, dt, md);
  fit.thrust = fitFirstOrderLag({&v["u.a_T"]}, {&v["thrust_actual"]}, dt, md);
  return fit;
}

}  // namespace ommpc::sim
