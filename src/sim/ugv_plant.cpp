// UgvPlant: ground vehicle on a surface with speed and yaw-rate lags, saturation, latency,
// lateral slip and localization noise. See include/ommpc/sim/ugv_plant.hpp and
// docs/ugv-simulator.md.
#include "ommpc/sim/ugv_plant.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

namespace ommpc::sim {

namespace {

constexpr double kTimeEps = 1e-9;  // s: times closer than this are the same instant

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

std::string fmt(double x) {
  std::ostringstream os;
  os.precision(6);
  os << x;
  return os.str();
}

std::string fmt(const Eigen::Vector2d& xy) {
  return "(" + fmt(xy.x()) + ", " + fmt(xy.y()) + ")";
}

}  // namespace

UgvPlant::UgvPlant(const UgvPlantParams& params, PlantMode mode, std::uint64_t seed, Model model)
    : params_(params), mode_(mode), seed_(seed), model_(std::move(model)) {
  params_.validate();
  f_ = &model_.surface().function();
  h_ = 1.0 / params_.integratorRate;
  ouDecay_ = std::exp(-h_ / params_.slip.correlationTime);
  ouDiffuse_ = std::sqrt(1.0 - ouDecay_ * ouDecay_);
  reset(Point(model_.surface().identity(), Angle()));
}

UgvPlant::UgvPlant(const UgvPlantParams& params, PlantMode mode, std::uint64_t seed,
                   std::shared_ptr<const SurfaceFunction> surface)
    : UgvPlant(params, mode, seed, Model(Surface(std::move(surface)))) {}

UgvPlant::Input UgvPlant::saturated(const Input& u) const {
  if (mode_ == PlantMode::Ideal) return u;
  const double vm = params_.speed.max, wm = params_.yawRate.max;
  return Input(std::clamp(u[0], -vm, vm), std::clamp(u[1], -wm, wm));
}

void UgvPlant::reseed() {
  estimateRng_.seed(seed_);
  slipRng_.seed(splitmix64(seed_));
  estimateNormal_.reset();
  slipNormal_.reset();
  if (mode_ == PlantMode::Ideal) {
    bias_.setZero();
    xi_ = 0.0;
    return;
  }
  const UgvLocalizationParams& n = params_.localization;
  const double bx = estimateNormal_(estimateRng_);
  const double by = estimateNormal_(estimateRng_);
  const double bp = estimateNormal_(estimateRng_);
  bias_ = Eigen::Vector3d(n.positionBias * bx, n.positionBias * by, n.headingBias * bp);
  xi_ = slipNormal_(slipRng_);  // the slip process starts in its stationary distribution
}

void UgvPlant::reset(const Point& x0, const Input& u0) {
  detail::requireFinite(u0, "UgvPlant::reset: u0");
  model_.manifold().validate(x0);  // finite, inside the domain, on the surface
  const Input a = saturated(u0);
  y_ << x0.get<"p">().xy(), x0.get<"R">().radians(), a[0], a[1];
  p3_ = Eigen::Vector3d(y_[0], y_[1], f_->height(y_.head<2>()));
  t_ = 0.0;
  applied_ = u0;
  target_ = a;
  cmdHead_ = 0;
  cmdCount_ = 0;
  reseed();
}

void UgvPlant::command(const Input& u) {
  detail::requireFinite(u, "UgvPlant::command: u");
  if (mode_ == PlantMode::Ideal) {
    applied_ = u;
    target_ = u;
    y_[3] = u[0];
    y_[4] = u[1];
    return;
  }
  if (params_.latency == 0.0) {
    // Takes effect now and supersedes anything that was still waiting.
    cmdCount_ = 0;
    applied_ = u;
    target_ = saturated(u);
    return;
  }
  if (cmdCount_ == kCommandBufferCapacity) {
    throw Error("UgvPlant::command: more than " + std::to_string(kCommandBufferCapacity) +
                " commands wait for their latency (" + fmt(params_.latency) +
                " s); advance the plant between commands");
  }
  const auto idx = static_cast<std::size_t>((cmdHead_ + cmdCount_) % kCommandBufferCapacity);
  cmdTime_[idx] = t_ + params_.latency;
  cmd_[idx] = u;
  ++cmdCount_;
}

void UgvPlant::leftDomain(const Eigen::Vector2d& xy) const {
  const Eigen::AlignedBox2d b = f_->domainBox();
  throw LeftDomainError("UgvPlant: the vehicle leaves the domain of surface '" + f_->name() +
                            "' [" + fmt(b.min().x()) + ", " + fmt(b.max().x()) + "] x [" +
                            fmt(b.min().y()) + ", " + fmt(b.max().y()) + "] after t = " + fmt(t_) +
                            " s (next point (x, y) = " + fmt(xy) +
                            "); the simulation stops at the last point inside, (x, y) = " +
                            fmt(Eigen::Vector2d(y_.head<2>())),
                        t_, y_.head<2>());
}

void UgvPlant::derivative(const Vec5& y, Vec5& dy) const {
  const Eigen::Vector2d xy = y.head<2>();
  if (!y.allFinite()) [[unlikely]] {
    throw Error("UgvPlant: the simulation diverged after t = " + fmt(t_) +
                " s: the state became non-finite (NaN or infinity)");
  }
  if (!f_->contains(xy)) [[unlikely]] {
    leftDomain(xy);
  }
  const SurfaceLocal L = f_->evaluate(xy);
  const Eigen::Vector2d& g = L.gradient;
  const Eigen::Vector2d d(std::cos(y[2]), std::sin(y[2]));
  const Eigen::Vector2d dp(-d.y(), d.x());
  const double s = g.dot(d);
  const double a = 1.0 / std::sqrt(1.0 + s * s);
  const double b = 1.0 / std::sqrt(1.0 + g.squaredNorm());
  if (mode_ == PlantMode::Ideal) {
    dy.head<2>() = (a * applied_[0]) * d;
    dy[2] = b * applied_[1];
    dy[3] = 0.0;
    dy[4] = 0.0;
    return;
  }
  const double v = y[3], w = y[4];
  // Lags toward the saturated command, the speed's rate limited.
  const UgvSpeedParams& sp = params_.speed;
  double dv = (target_[0] - v) / sp.timeConstant;
  const bool growing = v > 0.0 ? dv > 0.0 : (v < 0.0 ? dv < 0.0 : true);
  const double limit = growing ? sp.maxAcceleration : sp.maxDeceleration;
  dv = std::clamp(dv, -limit, limit);
  dy[3] = dv;
  dy[4] = (target_[1] - w) / params_.yawRate.timeConstant;
  // Kinematics: v x_b + slip y_b, projected on the X–Y plane. y_b's (x, y) part is
  // αβ (d⊥ + (hᵀd) h⊥) with h⊥ = (−h_y, h_x).
  const UgvSlipParams& sl = params_.slip;
  const double slip =
      sl.sigma * (std::abs(v) / sl.referenceSpeed) * xi_ - sl.lateralAccelerationGain * v * w;
  Eigen::Vector2d vel = (a * v) * d;
  if (slip != 0.0) vel += (slip * a * b) * (dp + s * Eigen::Vector2d(-g.y(), g.x()));
  dy.head<2>() = vel;
  if (params_.kinematics == UgvKinematics::Model) {
    dy[2] = b * w;
  } else {
    // ω = ẋ_b · y_b = (α²/β) ψ̇ + α²β (hᵀd⊥)(dᵀ H ṗ_xy), solved for ψ̇ (docs/ugv-simulator.md).
    dy[2] = (b / (a * a)) * w - b * b * g.dot(dp) * d.dot(L.hessian * vel);
  }
}

void UgvPlant::step(double h) {
  Vec5 k1, k2, k3, k4, yi;
  derivative(y_, k1);
  yi = y_ + (0.5 * h) * k1;
  derivative(yi, k2);
  yi = y_ + (0.5 * h) * k2;
  derivative(yi, k3);
  yi = y_ + h * k3;
  derivative(yi, k4);
  Vec5 next = y_ + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  if (!next.allFinite()) [[unlikely]] {
    throw Error("UgvPlant: the simulation diverged after t = " + fmt(t_) +
                " s: the state became non-finite (NaN or infinity)");
  }
  const Eigen::Vector2d xy = next.head<2>();
  if (!f_->contains(xy)) [[unlikely]] {
    leftDomain(xy);
  }
  const double z = f_->height(xy);
  if (!std::isfinite(z)) [[unlikely]] {
    throw Error("UgvPlant: F(x, y) is not finite at (x, y) = " + fmt(xy) + " on surface '" +
                f_->name() + "'");
  }
  next[2] = wrapAngle(next[2]);
  y_ = next;
  p3_ = Eigen::Vector3d(xy.x(), xy.y(), z);
  if (mode_ == PlantMode::Realistic) {
    // Exact discretization of the unit Ornstein–Uhlenbeck process over the step.
    double decay = ouDecay_, diffuse = ouDiffuse_;
    if (std::abs(h - h_) > 1e-9 * h_) {  // a cut step (a full one may differ from h_ by ulps)
      decay = std::exp(-h / params_.slip.correlationTime);
      diffuse = std::sqrt(1.0 - decay * decay);
    }
    xi_ = decay * xi_ + diffuse * slipNormal_(slipRng_);
  }
}

void UgvPlant::advance(double duration) {
  if (!std::isfinite(duration)) {
    throw NonFiniteError("UgvPlant::advance: duration is not finite");
  }
  if (duration < 0.0) {
    throw Error("UgvPlant::advance: duration must be >= 0, got " + fmt(duration));
  }
  const double target = t_ + duration;
  while (true) {
    // Commands whose latency has passed, in order (the last one wins).
    while (cmdCount_ > 0 && cmdTime_[static_cast<std::size_t>(cmdHead_)] <= t_ + kTimeEps) {
      applied_ = cmd_[static_cast<std::size_t>(cmdHead_)];
      target_ = saturated(applied_);
      cmdHead_ = (cmdHead_ + 1) % kCommandBufferCapacity;
      --cmdCount_;
    }
    if (target - t_ <= kTimeEps) break;
    double tEnd = std::min(t_ + h_, target);
    if (cmdCount_ > 0) tEnd = std::min(tEnd, cmdTime_[static_cast<std::size_t>(cmdHead_)]);
    step(tEnd - t_);
    t_ = tEnd;
  }
  t_ = std::max(t_, target);
}

UgvPlant::Point UgvPlant::trueState() const {
  return Point(SurfacePoint::fromPositionUnchecked(p3_), Angle::fromRadiansUnchecked(y_[2]));
}

UgvPlant::Point UgvPlant::estimate() {
  if (mode_ == PlantMode::Ideal) return trueState();
  const UgvLocalizationParams& n = params_.localization;
  const double nx = estimateNormal_(estimateRng_);
  const double ny = estimateNormal_(estimateRng_);
  const double np = estimateNormal_(estimateRng_);
  const Eigen::Vector2d truth = y_.head<2>();
  const Eigen::Vector2d offset = bias_.head<2>() + n.position * Eigen::Vector2d(nx, ny);
  Eigen::Vector2d xy = truth + offset;
  if (!f_->contains(xy)) {
    // Bisection on the segment from the truth (inside) to the noisy point.
    double lo = 0.0, hi = 1.0;
    for (int i = 0; i < 50; ++i) {
      const double mid = 0.5 * (lo + hi);
      if (f_->contains(truth + mid * offset)) {
        lo = mid;
      } else {
        hi = mid;
      }
    }
    xy = truth + lo * offset;
  }
  const double psi = y_[2] + bias_[2] + n.heading * np;
  return Point(SurfacePoint::fromPositionUnchecked(Eigen::Vector3d(xy.x(), xy.y(), f_->height(xy))),
               Angle::fromRadiansUnchecked(psi));
}

UgvPlant::Input UgvPlant::actualInput() const {
  if (mode_ == PlantMode::Ideal) return applied_;
  return Input(y_[3], y_[4]);
}

double UgvPlant::slipVelocity() const {
  if (mode_ == PlantMode::Ideal) return 0.0;
  const UgvSlipParams& sl = params_.slip;
  return sl.sigma * (std::abs(y_[3]) / sl.referenceSpeed) * xi_ -
         sl.lateralAccelerationGain * y_[3] * y_[4];
}

Eigen::Vector3d UgvPlant::velocity3d() const {
  Vec5 dy;
  derivative(y_, dy);
  const Eigen::Vector2d g = f_->evaluate(y_.head<2>()).gradient;
  return Eigen::Vector3d(dy[0], dy[1], g.dot(dy.head<2>()));
}

}  // namespace ommpc::sim
