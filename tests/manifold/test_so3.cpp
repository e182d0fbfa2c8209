// SO(3) specifics: Exp/Log against Eigen's AngleAxis, the chart up to π − 1e-6, Jacobian
// identities, drift-free flows, validation of user input.
#include <gtest/gtest.h>

#include <numbers>
#include <ommpc/manifold/numeric.hpp>
#include <ommpc/manifold/so3.hpp>
#include <random>

namespace ommpc {
namespace {

constexpr double kPi = std::numbers::pi;

Eigen::Vector3d randomUnit(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
}

TEST(SO3, ExpMatchesAngleAxis) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(0.0, kPi);
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector3d axis = randomUnit(rng);
    const double angle = i < 10 ? std::pow(10.0, -i) : u(rng);
    const Eigen::Matrix3d ref = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
    EXPECT_LT((so3::expMatrix(angle * axis) - ref).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_LT((so3::expQuaternion(angle * axis).toRotationMatrix() - ref).cwiseAbs().maxCoeff(),
              1e-14);
  }
}

TEST(SO3, LogMatchesAngleAxisAndInvertsExp) {
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(0.0, kPi - 1e-6);
  std::vector<double> angles{0.0, 1e-300,     1e-12,      1e-8,      1e-4,
                             0.5, kPi - 1e-3, kPi - 1e-5, kPi - 1e-6};
  for (int i = 0; i < 1000; ++i) angles.push_back(u(rng));
  for (double angle : angles) {
    const Eigen::Vector3d axis = randomUnit(rng);
    const Eigen::Vector3d w = angle * axis;
    // Independent construction: Eigen's AngleAxis → matrix → our Log.
    const Eigen::Matrix3d R = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
    EXPECT_LT((so3::logMatrix(R) - w).norm(), 1e-9 + 1e-12 / std::max(kPi - angle, 1e-12))
        << "angle " << angle;
    EXPECT_LT((so3::logQuaternion(so3::expQuaternion(w)) - w).norm(), 1e-12) << "angle " << angle;
    EXPECT_TRUE(so3::logQuaternion(so3::expQuaternion(w)).allFinite());
  }
}

TEST(SO3, LogNeverNaNNearIdentityOrHalfTurn) {
  // Quaternions whose norm is a few ulps off one (what accumulated products produce).
  for (double e : {0.0, 1e-16, -1e-16, 4e-16, -4e-16}) {
    const Eigen::Quaterniond q(1.0 + e, 1e-17, 0.0, 0.0);
    EXPECT_TRUE(so3::logQuaternion(q).allFinite());
    EXPECT_LT(so3::logQuaternion(q).norm(), 1e-15);
    const Eigen::Quaterniond h(1e-17, 1.0 + e, 0.0, 0.0);  // half turn about x
    const Eigen::Vector3d w = so3::logQuaternion(h);
    EXPECT_NEAR(std::abs(w.x()), kPi, 1e-12);
  }
  // Both signs of the quaternion give the same rotation vector (below π).
  const Eigen::Quaterniond q = so3::expQuaternion(Eigen::Vector3d(0.3, -2.0, 1.0));
  const Eigen::Quaterniond mq(-q.w(), -q.x(), -q.y(), -q.z());
  EXPECT_LT((so3::logQuaternion(q) - so3::logQuaternion(mq)).norm(), 1e-14);
}

TEST(SO3, HatVee) {
  const Eigen::Vector3d a(0.3, -1.2, 2.0), b(-0.7, 0.1, 0.4);
  EXPECT_LT((so3::hat(a) * b - a.cross(b)).norm(), 1e-15);
  EXPECT_LT((so3::vee(so3::hat(a)) - a).norm(), 1e-15);
}

TEST(SO3, JacobiansAgreeWithDefinitionsAndInverses) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, kPi - 1e-3);
  const SO3 m;
  for (int i = 0; i < 500; ++i) {
    const double angle = i < 8 ? std::pow(10.0, -i - 1) : u(rng);
    const Eigen::Vector3d w = angle * randomUnit(rng);
    const Eigen::Matrix3d Jr = so3::rightJacobian(w);
    // J_r(w) = ∂ Log(Exp(w)⁻¹ Exp(w + δ)) / ∂δ, by central differences.
    Eigen::Matrix3d Jfd;
    for (int j = 0; j < 3; ++j) {
      const Eigen::Vector3d e = 1e-6 * Eigen::Vector3d::Unit(j);
      Jfd.col(j) = (m.boxminus(Rotation::exp(w + e), Rotation::exp(w)) -
                    m.boxminus(Rotation::exp(w - e), Rotation::exp(w))) /
                   2e-6;
    }
    EXPECT_LT((Jr - Jfd).cwiseAbs().maxCoeff(), 1e-8) << "angle " << angle;
    EXPECT_LT(
        (Jr * so3::rightJacobianInverse(w) - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(),
        1e-10);
    EXPECT_LT((so3::leftJacobian(w) - Jr.transpose()).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_LT((so3::leftJacobian(w) * so3::leftJacobianInverse(w) - Eigen::Matrix3d::Identity())
                  .cwiseAbs()
                  .maxCoeff(),
              1e-10);
    // J_l = Exp(w) J_r
    EXPECT_LT((so3::leftJacobian(w) - so3::expMatrix(w) * Jr).cwiseAbs().maxCoeff(), 1e-14);
  }
}

// J_r⁻¹ switches to its series below θ = 0.1 (the size of a typical defect): on both sides of the
// switch it must be the inverse of J_r to round-off, not just to the 1e-10 above (a series cut
// two terms short is off by ~8e-15 near the switch; its last term alone is below round-off).
TEST(SO3, RightJacobianInverseIsExactAcrossItsSeriesSwitch) {
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> u(1e-5, 0.2);
  for (int i = 0; i < 2000; ++i) {
    const double angle = i < 2 ? 0.1 * (1.0 + (i == 0 ? -1e-12 : 1e-12)) : u(rng);
    const Eigen::Vector3d w = angle * randomUnit(rng);
    const Eigen::Matrix3d E = so3::rightJacobian(w) * so3::rightJacobianInverse(w);
    EXPECT_LT((E - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-15) << "angle " << angle;
  }
}

// Below θ = 0.1 Exp, Log and J_r use Taylor series instead of sin/cos/atan2: on both sides of
// that switch they must agree with the closed forms evaluated in long double to round-off.
TEST(SO3, SeriesBranchesMatchLongDoubleClosedForms) {
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> u(1e-6, 0.2);
  double eq = 0.0, eR = 0.0, eJ = 0.0, eLog = 0.0;
  for (int i = 0; i < 4000; ++i) {
    const double angle = i < 2 ? 0.1 * (1.0 + (i == 0 ? -1e-12 : 1e-12)) : u(rng);
    const Eigen::Vector3d w = angle * randomUnit(rng);
    const long double t = std::sqrt(static_cast<long double>(w.squaredNorm()));
    const long double c = std::cos(t / 2), sh = std::sin(t / 2);
    // (b as 2 sin²(θ/2)/θ²: 1 − cos θ would cancel; the cancellation in θ − sin θ is harmless
    // here, d multiplies θ²)
    const long double a = std::sin(t) / t, b = 2 * sh * sh / (t * t),
                      d = (t - std::sin(t)) / (t * t * t);
    const Eigen::Quaterniond q = so3::expQuaternion(w);
    eq = std::max(eq, std::abs(static_cast<double>(q.w() - c)));
    for (int j = 0; j < 3; ++j)
      eq = std::max(eq, std::abs(static_cast<double>(q.vec()[j] - sh / t * w[j])) / angle);
    const Eigen::Matrix3d W = so3::hat(w), W2 = W * W;
    Eigen::Matrix3d Rref, Jref;
    for (int r = 0; r < 3; ++r) {
      for (int k = 0; k < 3; ++k) {
        const long double id = r == k ? 1 : 0;
        Rref(r, k) = static_cast<double>(id + a * W(r, k) + b * W2(r, k));
        Jref(r, k) = static_cast<double>(id - b * W(r, k) + d * W2(r, k));
      }
    }
    eR = std::max(eR, (so3::expMatrix(w) - Rref).cwiseAbs().maxCoeff());
    eJ = std::max(eJ, (so3::rightJacobian(w) - Jref).cwiseAbs().maxCoeff());
    Eigen::Quaterniond qf;
    Eigen::Matrix3d Rf, Jf;
    so3::expWithRightJacobian(w, qf, Rf, Jf);
    eR = std::max(eR, (Rf - Rref).cwiseAbs().maxCoeff());
    eJ = std::max(eJ, (Jf - Jref).cwiseAbs().maxCoeff());
    eq = std::max(eq, (qf.coeffs() - q.coeffs()).cwiseAbs().maxCoeff());
    // Log of the unit quaternion (and of its negative, the other hemisphere) against 2 atan2 in
    // long double.
    const Eigen::Quaterniond ql(std::cos(angle / 2), std::sin(angle / 2) * w.x() / angle,
                                std::sin(angle / 2) * w.y() / angle,
                                std::sin(angle / 2) * w.z() / angle);
    const long double n = std::sqrt(static_cast<long double>(ql.vec().squaredNorm()));
    const long double scale = 2 * std::atan2(n, static_cast<long double>(ql.w())) / n;
    const Eigen::Vector3d lg = so3::logQuaternion(ql);
    const Eigen::Vector3d lgNeg =
        so3::logQuaternion(Eigen::Quaterniond(-ql.w(), -ql.x(), -ql.y(), -ql.z()));
    for (int j = 0; j < 3; ++j) {
      const long double ref = scale * ql.vec()[j];
      eLog = std::max(eLog, std::abs(static_cast<double>(lg[j] - ref)) / angle);
      eLog = std::max(eLog, std::abs(static_cast<double>(lgNeg[j] - ref)) / angle);
    }
  }
  EXPECT_LT(eq, 4e-16);
  EXPECT_LT(eR, 5e-16);
  EXPECT_LT(eJ, 5e-16);
  EXPECT_LT(eLog, 4e-16);
}

TEST(SO3, PaperEq24MatchesRightJacobianTransposed) {
  // A(θ) of eq. (24), written out independently.
  auto A = [](const Eigen::Vector3d& t) {
    const double n = t.norm();
    const Eigen::Matrix3d K = so3::hat(t / n);
    return (Eigen::Matrix3d::Identity() + (1 - std::cos(n)) / n * K + (1 - std::sin(n) / n) * K * K)
        .eval();
  };
  for (const Eigen::Vector3d& t :
       {Eigen::Vector3d(0.1, 0.2, -0.3), Eigen::Vector3d(1.0, -2.0, 0.5)}) {
    EXPECT_LT((A(t).transpose() - so3::rightJacobian(t)).cwiseAbs().maxCoeff(), 1e-14);
  }
}

TEST(SO3, FlowStaysOrthonormalForAMillionSteps) {
  std::mt19937_64 rng(4);
  std::normal_distribution<double> n(0.0, 0.5);
  const SO3 m;
  Rotation R = Rotation::random(rng);
  for (int i = 0; i < 1000000; ++i) R = m.oplus(R, Eigen::Vector3d(n(rng), n(rng), n(rng)));
  const Eigen::Matrix3d M = R.matrix();
  EXPECT_LT((M.transpose() * M - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_NEAR(M.determinant(), 1.0, 1e-12);
}

TEST(SO3, BadInputIsRejectedWithClearErrors) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(Rotation::fromQuaternion(Eigen::Quaterniond(nan, 0, 0, 0)), NonFiniteError);
  EXPECT_THROW(Rotation::fromQuaternion(Eigen::Quaterniond(1.1, 0, 0, 0)), NotOnManifoldError);
  EXPECT_THROW(Rotation::fromQuaternion(Eigen::Quaterniond(0, 0, 0, 0)), NotOnManifoldError);
  Eigen::Matrix3d skewed = Eigen::Matrix3d::Identity();
  skewed(0, 1) = 0.01;
  EXPECT_THROW(Rotation::fromMatrix(skewed), NotOnManifoldError);
  EXPECT_THROW(Rotation::fromMatrix(-Eigen::Matrix3d::Identity()), NotOnManifoldError);  // det −1
  Eigen::Matrix3d inf = Eigen::Matrix3d::Identity();
  inf(2, 2) = std::numeric_limits<double>::infinity();
  EXPECT_THROW(Rotation::fromMatrix(inf), NonFiniteError);
  EXPECT_THROW(Rotation::exp(Eigen::Vector3d(nan, 0, 0)), NonFiniteError);
  try {
    Rotation::fromMatrix(skewed);
    FAIL() << "no exception";
  } catch (const NotOnManifoldError& e) {
    EXPECT_NE(std::string(e.what()).find("not orthonormal"), std::string::npos) << e.what();
  }
  // Accepted: a slightly drifted but valid rotation is renormalized.
  const Rotation r = Rotation::fromQuaternion(Eigen::Quaterniond(1.0 + 1e-9, 0, 0, 0));
  EXPECT_NEAR(r.quaternion().norm(), 1.0, 1e-15);
  EXPECT_NO_THROW(SO3().validate(r));
}

}  // namespace
}  // namespace ommpc

namespace ommpc {
namespace {
TEST(SO3, FusedFlowAndJacobiansEqualSeparateCalls) {
  std::mt19937_64 rng(5);
  const SO3 m;
  for (double scale : {0.0, 1e-9, 1e-4, 1e-2, 0.5, 2.0, 3.1}) {
    for (int i = 0; i < 50; ++i) {
      const Rotation x = Rotation::random(rng);
      const Eigen::Vector3d v = scale * randomUnit(rng);
      Eigen::Matrix3d Gx, Gf;
      const Rotation y = m.oplusWithJacobians(x, v, Gx, Gf);
      EXPECT_LT((y.matrix() - m.oplus(x, v).matrix()).cwiseAbs().maxCoeff(), 1e-15);
      EXPECT_LT((Gx - m.Gx(x, v)).cwiseAbs().maxCoeff(), 1e-15);
      EXPECT_LT((Gf - m.Gf(x, v)).cwiseAbs().maxCoeff(), 1e-15);
      const Eigen::Vector3d d = std::min(scale, 3.0) * randomUnit(rng);
      Eigen::Matrix3d J;
      (void)m.boxplus(x, d, &J);
      EXPECT_LT(
          (m.boxplusJacobianInverse(x, d) * J - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(),
          1e-9);
    }
  }
}
}  // namespace
}  // namespace ommpc
