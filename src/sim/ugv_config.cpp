// UgvMpcConfig, SurfaceFileConfig and UgvSimConfig: their key tables (sections mpc, surface, sim
// and, through UgvPlantParams, plant of config/ugv.yaml), read, validate and write.
#include <string>

#include "ommpc/config/reader.hpp"
#include "ommpc/config/schema.hpp"
#include "ommpc/errors.hpp"
#include "ommpc/sim/ugv_scenario.hpp"

namespace ommpc::sim {

const config::Schema<UgvMpcConfig>& ugvMpcSchema() {
  using M = UgvMpcConfig;
  static const config::Schema<M> schema{
      {"", "horizon", &M::horizon, 1, 1000, "prediction steps N"},
      {"", "dt", &M::dt, 1e-4, 1.0, "prediction step, s"},
      {"", "q", &M::q, 1e-9, 1e12, "state weights"},
      {"", "r", &M::r, 1e-9, 1e12, "input weights (v_x, w_z)"},
      {"", "p", &M::p, 1e-9, 1e12, "terminal weights"},
      {"", "defect", &M::defect, "handle the reference defect c_k"},
      {"", "latency_compensation", &M::latencyCompensation,
       "predict the estimate over the command latency"},
      {"", "speed_min", &M::speedMin, -50.0, 50.0, "bound on v_x, m/s"},
      {"", "speed_max", &M::speedMax, -50.0, 50.0, "bound on v_x, m/s"},
      {"", "yaw_rate_max", &M::yawRateMax, 1e-3, 50.0, "bound on |w_z|, rad/s"},
      {"", "lane_half_width", &M::laneHalfWidth, 0.0, 100.0,
       "lane corridor around the reference, m (0: none)"},
      {"", "lateral_accel_max", &M::lateralAccelMax, 0.0, 100.0, "|v_x w_z|, m/s^2 (0: none)"},
      {"", "constraint_soft_weight", &M::softWeight, 0.0, 1e12,
       "L1 weight of the lane rows (0: hard)"},
      {"",
       "linearize",
       &M::linearize,
       {"auto", "reference", "plan"},
       "linearization (auto: plan with the lane)"},
  };
  return schema;
}

const config::Schema<SurfaceFileConfig>& surfaceFileSchema() {
  using F = SurfaceFileConfig;
  static const config::Schema<F> schema{
      {"", "pgm_scale", &F::pgmScale, 1e-9, 1e6, ".pgm height per count, m"},
      {"", "pgm_offset", &F::pgmOffset, -1e6, 1e6, ".pgm height offset, m"},
      {"", "pgm_origin", &F::pgmOrigin, -1e7, 1e7, ".pgm x, y of the first pixel, m"},
      {"", "pgm_spacing", &F::pgmSpacing, 1e-6, 1e6, ".pgm pixel spacing, m"},
      {"", "fit_spacing", &F::fitSpacing, 1e-3, 1e3, "point clouds: ground-fit grid spacing, m"},
  };
  return schema;
}

const config::Schema<UgvSimConfig>& ugvSimSchema() {
  using S = UgvSimConfig;
  static const config::Schema<S> schema = [] {
    config::Schema<S> s{
        {"sim", "plant", &S::plant, {"ideal", "realistic"}, "the plant (truth) the MPC drives"},
        {"sim", "seed", &S::seed, "seed of the plant's noise"},
        {"sim", "speed", &S::speed, S::kSpeedMin, S::kSpeedMax, "longitudinal speed v_x^d, m/s"},
        {"sim", "loops", &S::loops, 1, 100, "laps of a closed path"},
        {"sim", "settle", &S::settle, 0.0, 60.0, "driven after the reference's end, s"},
        {"sim", "diverge_distance", &S::divergeDistance, 0.01, 1e4,
         "position error that ends a run as diverged, m"},
    };
    s.nest("mpc", &S::mpc, ugvMpcSchema(), &UgvMpcConfig::read);
    s.nest("surface", &S::surfaceFiles, surfaceFileSchema(), &SurfaceFileConfig::read);
    s.nest("plant", &S::plantParams, ugvPlantSchema(), &UgvPlantParams::read);
    return s;
  }();
  return schema;
}

void UgvMpcConfig::validate() const {
  ugvMpcSchema().validate(*this, "UgvMpcConfig", "mpc.");  // every key's range
  if (!(speedMin < speedMax)) throw ConfigError("mpc.speed_min must be below mpc.speed_max");
}

void UgvMpcConfig::read(const config::Reader& s) {
  ugvMpcSchema().read(s, *this);
  if (!(speedMin < speedMax)) s.fail("speed_min", "must be below speed_max");
}

void UgvMpcConfig::write(config::Writer& w) const {
  ugvMpcSchema().write(w, *this);
}

void SurfaceFileConfig::read(const config::Reader& s) {
  surfaceFileSchema().read(s, *this);
}

void SurfaceFileConfig::write(config::Writer& w) const {
  surfaceFileSchema().write(w, *this);
}

UgvSimConfig UgvSimConfig::load(const std::string& path) {
  return config::loadFile<UgvSimConfig>(path);
}

void UgvSimConfig::read(const config::Reader& root) {
  ugvSimSchema().read(root, *this);  // plant, mpc, surface: through their read()
  root.finish();
  mpc.validate();
}

void UgvSimConfig::write(std::ostream& os) const {
  config::Writer w;
  ugvSimSchema().write(w, *this);
  w.write(os, "ommpc sim ugv: the resolved configuration of this run");
}

}  // namespace ommpc::sim
