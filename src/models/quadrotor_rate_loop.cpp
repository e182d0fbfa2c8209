#include "ommpc/models/quadrotor_rate_loop.hpp"

#include <cmath>
#include <string>

#include "ommpc/errors.hpp"

namespace ommpc::models {

void RateLoopParams::validate() const {
  if (!(std::isfinite(tauRate) && tauRate >= 1e-4 && tauRate <= 10.0))
    throw ConfigError("RateLoopParams: tauRate must lie in [1e-4, 10] s, got " +
                      std::to_string(tauRate));
  if (!(std::isfinite(tauThrust) && tauThrust >= 1e-4 && tauThrust <= 10.0))
    throw ConfigError("RateLoopParams: tauThrust must lie in [1e-4, 10] s, got " +
                      std::to_string(tauThrust));
  if (!(std::isfinite(tauYaw) && (tauYaw == 0.0 || (tauYaw >= 1e-4 && tauYaw <= 10.0))))
    throw ConfigError("RateLoopParams: tauYaw must be 0 (= tauRate) or lie in [1e-4, 10] s, got " +
                      std::to_string(tauYaw));
}

QuadrotorRateLoop::QuadrotorRateLoop(const Quadrotor& kinematic, const RateLoopParams& lag)
    : kin_(kinematic), lag_(lag) {
  lag_.validate();
  g_ = kin_.gravityVector();
  s_ = kin_.thrustSign();
  invTauW_ = lag_.rateTimeConstants().cwiseInverse();
  invTauT_ = 1.0 / lag_.tauThrust;
}

}  // namespace ommpc::models
