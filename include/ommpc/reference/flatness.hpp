#pragma once
/// \file flatness.hpp
/// Reference state and input of the quadrotor from a flat-output trajectory (differential
/// flatness), continuous through full flips.
///
/// For a trajectory p(t) (with v, a, j, s and a heading ψ_d(t), ψ̇_d(t)) and a models::Quadrotor
/// with v̇ = g + s a_T R e₃ (s = +1 for ENU/FLU, −1 for NED/FRD), the reference is
///
///   p^d = p,  v^d = v,  a_T^d = |a − g|,  z_b = R^d e₃ = s (a − g)/a_T,
///   ż_b = s (I − ẑẑᵀ) j / a_T   (ẑ = (a − g)/a_T),
///   Ṙ^d = R^d ⌊ω^d⌋,  ω^d = (−y_b·ż_b,  x_b·ż_b,  ω_z),
///
/// with x_b, y_b the columns of R^d. The first two body rates make R^d e₃ follow z_b(t) exactly
/// whatever ω_z is; ω_z is the heading rule below. R^d(t) is *propagated*, not built from a
/// chart: R^d(0) from z_b(0) and ψ_d(0) (x_b in the vertical plane of heading ψ_d(0)), then
/// Ṙ = R⌊ω(t, R)⌋ integrated with a 4th-order Runge–Kutta–Munthe-Kaas scheme on SO(3)
/// (R ← R Exp(u)) in steps of tableDt/substeps, every step stored (R and ω, 56 bytes a step);
/// sample(t) makes one RK step from the node at or before t. At every node and at every sample the
/// minimal rotation that puts R e₃ exactly on z_b(t) removes the (≈1e-13) drift.
/// There is no chart, so nothing is singular when the thrust axis is horizontal or points down.
///
/// Heading rule (ω_z). Two headings of a frame are used, with c = z_b·e₃ (1 upright; the same
/// formula in both conventions since e₃ is "down" in NED and z_b is "down" in FRD):
///  * the Euler (ZYX) yaw ψ_E(R) = atan2(x_b,y, x_b,x), the yaw of the body x axis projected on
///    the horizontal plane; ψ̇_E = (c ω_z + y_b,z ω_y)/ρ², ρ² = x_b,x² + x_b,y² ≥ c². Well
///    conditioned near upright; holding it at large tilt about a skewed axis needs ω_z ∝ tan(tilt);
///  * the twist yaw ψ_T(R) = 2 atan2(q_z, q_w) (R = S Rz(ψ_T), S the minimal rotation from e₃ to
///    z_b); ψ̇_T = ω_z + (ω_x(q_z q_x − q_w q_y) + ω_y(q_w q_x + q_z q_y))/(q_w² + q_z²) with
///    q_w² + q_z² = (1 + c)/2. Singular only at c = −1 (thrust axis straight down); it is
///    constant under parallel transport around any horizontal axis (loops in vertical planes),
///    and equals ψ_E whenever the tilt is about the body x axis (coordinated turns).
/// For each, ω_z is chosen so that the heading obeys ψ̇ = ψ̇_d + k_ψ sin(ψ_d − ψ) exactly (both
/// rates are affine in ω_z); sin e is smooth and 2π-periodic, so ω_z never jumps when the error
/// passes ±π. The two laws and pure transport (ω_z = 0, the minimal-rotation frame) are blended
/// with C² quintic smooth steps w(x) = 6x⁵ − 15x⁴ + 10x³ of c:
///
///   ω_z = w_T(c) [ w_E(c) ω_z^E + (1 − w_E(c)) ω_z^T ],
///   w_E = w((c − eulerBlendLow)/(eulerBlendHigh − eulerBlendLow))    (1 for tilt ≤ ≈26°),
///   w_T = w((c − twistBlendLow)/(twistBlendHigh − twistBlendLow))    (0 near inverted).
///
/// So near upright the Euler yaw follows ψ_d exactly; at larger tilts (up to ≈107° by default)
/// the twist yaw does; close to inverted the frame is transported and the heading recovered
/// afterwards at rate k_ψ. ω is the exact body rate of the produced R^d(t) (tested against
/// Log(R(t)ᵀR(t+Δt))/Δt), continuous in t and never NaN. The rule is covariant under
/// models::convertFrames (ψ_NED = π/2 − ψ_ENU for both headings): the NED reference of a
/// converted trajectory is the converted ENU reference.
///
/// ω̇ (sampleFull) is analytic: ω̇_x = ω_z ω_y − y_b·z̈_b, ω̇_y = −ω_z ω_x + x_b·z̈_b (z̈_b from the
/// snap) and the derivative of the heading law; ψ̈_d, which a FlatOutput does not carry, is a
/// central difference of ψ̇_d (step 1e-4 s).
///
/// Checks at construction, on the integration grid (tableDt/substeps): non-finite flat outputs
/// → NonFiniteError; a_T < thrustMin (free fall, low thrust), a_T > thrustMax or |ω_i| > rateMax
/// → DomainError naming the time and the value (the limit checks can be skipped with
/// checkLimits = false; a thrust below 1e-6 |g| or a thrust vector a − g that reverses between
/// nodes, where the attitude is undefined, is a DomainError regardless). sample() never throws
/// and never allocates.
///
/// Rotor drag. If the model has linear drag D = diag(d, d, d_z) (models::QuadrotorParams::drag;
/// d_x ≠ d_y is a ConfigError), v̇ = g + s a_T R e₃ − R D Rᵀ v and R D Rᵀ = d I + (d_z − d) z_b
/// z_bᵀ, so the thrust axis is that of the effective acceleration â = a + d v (Faessler et al.
/// 2018):
///   ẑ = (â − g)/c,  c = |â − g|,  a_T^d = c + (d_z − d)(ẑ·v),
/// and ż_b, z̈_b, ω, ω̇ follow from the formulas above with â and its derivatives
/// ĵ = j + d a, ŝ = s + d j in place of a, j, s (ż_b = s (I − ẑẑᵀ) ĵ / c). Full::thrustRate is
/// ȧ_T^d = ẑ·ĵ + (d_z − d)(ẑ̇·v + ẑ·a). Then (x^d, u^d) satisfies the model's flow with drag. With
/// D = 0 nothing changes (the same numbers bit for bit).
///
/// Time outside [0, duration()] is clamped: the reference holds its end state and input.
#include <Eigen/Core>
#include <vector>

#include "ommpc/models/quadrotor.hpp"
#include "ommpc/reference/trajectory.hpp"

namespace ommpc::reference {

class QuadrotorReference {
 public:
  using Point = models::Quadrotor::Point;
  using Input = models::Quadrotor::Input;

  struct Options {
    double tableDt = 0.005;        ///< table interval, s; integration step tableDt/substeps
    int substeps = 8;              ///< RK4 steps per interval (every step is stored)
    double headingGain = 2.0;      ///< k_ψ, 1/s
    double eulerBlendLow = 0.75;   ///< c below which the Euler-yaw law is off
    double eulerBlendHigh = 0.9;   ///< c above which only the Euler-yaw law acts
    double twistBlendLow = -0.7;   ///< c below which ω_z = 0 (transport)
    double twistBlendHigh = -0.3;  ///< c above which the heading laws act fully
    bool checkLimits = true;       ///< check thrust and rate limits of the model at build
    void validate() const;         ///< throws ConfigError
  };

  /// Everything sample() gives and the body angular acceleration ω̇ (involves the snap) and
  /// the flat output at the (clamped) time.
  struct Full {
    Point x;
    Input u = Input::Zero();
    Eigen::Vector3d omegaDot = Eigen::Vector3d::Zero();
    double thrustRate = 0.0;  ///< ȧ_T^d, m/s³
    FlatOutput flat;
  };

  /// Builds the attitude table and checks the whole trajectory (see the file comment).
  /// Throws ConfigError (null trajectory, bad options), NonFiniteError, DomainError.
  QuadrotorReference(TrajectoryPtr trajectory, const models::Quadrotor& model,
                     const Options& options);
  /// With the default Options.
  QuadrotorReference(TrajectoryPtr trajectory, const models::Quadrotor& model);

  double duration() const { return duration_; }
  /// Reference state and input at t (clamped to [0, duration()]). No allocation, no throw.
  void sample(double t, Point& x, Input& u) const;
  /// The callable form the controller takes: mpc.step(x, t0, ref).
  void operator()(double t, Point& x, Input& u) const { sample(t, x, u); }
  /// sample() plus ω̇ and the flat output. No allocation.
  Full sampleFull(double t) const;

  const Trajectory& trajectory() const { return *traj_; }
  const TrajectoryPtr& trajectoryPtr() const { return traj_; }
  const Options& options() const { return opt_; }
  const models::Quadrotor& model() const { return model_; }

  /// ψ_E(R): yaw of the body x axis projected on the horizontal plane, atan2(R₁₀, R₀₀).
  static double heading(const Eigen::Matrix3d& R);
  /// ψ_T(R) = 2 atan2(q_z, q_w): the twist of R about the vertical after the minimal tilt.
  static double twistHeading(const Eigen::Quaterniond& q);

 private:
  struct Kin {        // thrust quantities of the flat output at one time
    double aT = 0.0;  // a_T = c + (d_z − d)(ẑ·v)
    double c = 0.0;   // |a + d v − g|
    Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
    Eigen::Vector3d zdot = Eigen::Vector3d::Zero();
  };
  Kin kinematics(const FlatOutput& f, const Eigen::Vector3d& zFallback) const;
  // The flat output with the drag-effective a + d v, j + d a, s + d j (f itself without drag).
  FlatOutput effective(const FlatOutput& f) const;
  double yawRate(const Eigen::Quaterniond& q, const Eigen::Matrix3d& R, double wx, double wy,
                 const FlatOutput& f) const;
  double yawAcceleration(const Eigen::Quaterniond& q, const Eigen::Matrix3d& R,
                         const Eigen::Vector3d& w, double wxd, double wyd, double cd,
                         const FlatOutput& f, double psiDdot) const;
  Eigen::Vector3d bodyRate(const Eigen::Quaterniond& q, const Eigen::Matrix3d& R, const Kin& k,
                           const FlatOutput& f) const;
  // One RKMK4 step of length h from q (body rate w0 there) with the flat outputs at the
  // middle and the end.
  Eigen::Quaterniond rkStep(const Eigen::Quaterniond& q, const Eigen::Vector3d& w0,
                            const FlatOutput& fm, const FlatOutput& f1, double h) const;
  static Eigen::Quaterniond projectOnto(const Eigen::Quaterniond& q, const Eigen::Vector3d& z);
  double clampTime(double t) const;
  Eigen::Quaterniond attitudeAt(double t, FlatOutput& f) const;
  void checkThrust(double t, double c, double aT) const;
  void checkRates(double t, const Eigen::Vector3d& w) const;

  TrajectoryPtr traj_;
  models::Quadrotor model_;
  Options opt_;
  double duration_ = 0.0;
  double dt_ = 0.0;  // node spacing: duration / intervals_ ≤ tableDt / substeps
  int intervals_ = 0;
  Eigen::Vector3d g_ = Eigen::Vector3d::Zero();
  double s_ = 1.0;
  bool hasDrag_ = false;
  double drag_ = 0.0;   // d = d_x = d_y
  double dragZ_ = 0.0;  // d_z − d
  struct Node {
    Eigen::Quaterniond q;  // R at t_k = k dt_ (projected)
    Eigen::Vector3d w;     // ω at t_k
  };
  std::vector<Node> table_;  // k = 0..intervals_
};

}  // namespace ommpc::reference
