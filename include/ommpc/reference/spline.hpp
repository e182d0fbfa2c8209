#pragma once
/// \file
/// Piecewise polynomials of the flat outputs (x, y, z, ψ) and the minimum-snap Hermite spline
/// that min-snap trajectories and trajectory files are built from.
///
/// A PiecewisePolynomial has breaks t_0 < t_1 < … < t_S and on segment i a polynomial of degree
/// ≤ 9 in the local time τ = t − t_i (seconds) for each of four channels: x, y, z (m) and the
/// heading ψ (rad).  evaluate(t) finds the segment by binary search and evaluates the value and
/// the derivatives up to the fourth (snap) by Horner's rule; it does not allocate.
///
/// solveMinSnapSpline() builds one from knots: at each knot, each channel's derivatives of
/// orders 0..m (m = 3: degree 7 per segment, m = 4: degree 9) are either fixed or free; the free
/// ones minimise Σ_segments ∫ ‖d⁴p/dt⁴‖² dt, channel by channel (one banded symmetric positive
/// definite system, solved by a band Cholesky factorization shared by channels with the same
/// pattern of fixed values).  With the positions fixed and the interior
/// derivatives free, the result is the C⁶ septic spline of Mellinger & Kumar's minimum-snap
/// problem (the optimality conditions of the free interior derivatives are the continuity of
/// the derivatives 4..6), in the derivative form of Richter, Bry & Roy.  Time is
/// nondimensionalized segment by segment (the unknowns are h_k^r p^(r) at knot k with h_k the
/// local segment length), so knots from microseconds to minutes apart are handled alike.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "ommpc/reference/trajectory.hpp"

namespace ommpc::reference {

inline constexpr int kMaxPolynomialDegree = 9;
/// Channels of a flat-output polynomial: 0, 1, 2 = x, y, z (m), 3 = heading ψ (rad).
inline constexpr int kFlatChannels = 4;
/// Highest derivative a PiecewisePolynomial evaluates (snap).
inline constexpr int kMaxDerivative = 4;

class PiecewisePolynomial {
 public:
  /// One segment: row k multiplies τᵏ (τ = t − t_i in seconds), column c is channel c.
  using Coefficients = Eigen::Matrix<double, kMaxPolynomialDegree + 1, kFlatChannels>;
  /// Row r: the r-th time derivative (r = 0..4), column c: channel c.
  using Derivatives = Eigen::Matrix<double, kMaxDerivative + 1, kFlatChannels>;

  /// No segments; evaluate() returns zeros.
  PiecewisePolynomial() = default;
  /// breaks: S + 1 finite, strictly increasing times; coefficients: S segments of finite
  /// coefficients.  Throws ConfigError otherwise.
  PiecewisePolynomial(std::vector<double> breaks, std::vector<Coefficients> coefficients);

  int segmentCount() const { return static_cast<int>(coefficients_.size()); }
  /// The highest power with a nonzero coefficient in any segment (0 when empty).
  int degree() const { return degree_; }
  const std::vector<double>& breaks() const { return breaks_; }
  const Coefficients& coefficients(int segment) const { return coefficients_[segment]; }
  double startTime() const { return breaks_.empty() ? 0.0 : breaks_.front(); }
  double endTime() const { return breaks_.empty() ? 0.0 : breaks_.back(); }

  /// The segment i with t_i ≤ t < t_{i+1}, clamped to [0, S − 1] (binary search).
  int segmentAt(double t) const;
  /// Value and derivatives 0..4 at t, clamped to [startTime(), endTime()] (derivatives are
  /// those of the clamped time).  No allocation.
  Derivatives evaluate(double t) const;
  /// Value and derivatives of segment i at local time τ (not clamped): with τ = 0 and
  /// τ = t_{i+1} − t_i these are the one-sided limits at the segment's ends.
  Derivatives evaluateSegment(int segment, double tau) const;

 private:
  std::vector<double> breaks_;
  std::vector<Coefficients> coefficients_;
  int degree_ = 0;
};

/// ∫ Σ_c (d⁴x_c/dt⁴)² dt over the whole polynomial for the channels [first, first + count)
/// (exact, from the coefficients).  Default: the position channels.
double snapCost(const PiecewisePolynomial& poly, int firstChannel = 0, int channelCount = 3);
/// The same for one segment of length T.
double segmentSnapCost(const PiecewisePolynomial::Coefficients& c, double T, int firstChannel = 0,
                       int channelCount = 3);

/// The polynomial of degree 2m + 1 on [0, T] whose derivatives of orders 0..m at τ = 0 and
/// τ = T are the rows 0..m of start and end (m = order, 3 or 4).  ConfigError on bad input.
PiecewisePolynomial::Coefficients hermiteSegment(const PiecewisePolynomial::Derivatives& start,
                                                 const PiecewisePolynomial::Derivatives& end,
                                                 double T, int order);

/// A knot of solveMinSnapSpline: its time and, per channel (column) and derivative order
/// (row), a value and whether it is fixed.  Rows above the spline's order are ignored.
struct SplineKnot {
  double t = 0.0;
  PiecewisePolynomial::Derivatives value = PiecewisePolynomial::Derivatives::Zero();
  Eigen::Matrix<bool, kMaxDerivative + 1, kFlatChannels> fixed =
      Eigen::Matrix<bool, kMaxDerivative + 1, kFlatChannels>::Constant(false);
};

/// The minimum-snap Hermite spline through the knots (see the file comment): degree 2m + 1
/// per segment with m = order ∈ {3, 4}; at every knot the derivatives 0..m of each channel are
/// shared by the two adjacent segments (so the result is at least C^m), the fixed ones equal
/// their value, the free ones minimise the snap cost of that channel.  Needs ≥ 2 knots with
/// finite, strictly increasing times and finite fixed values.  Throws ConfigError on bad input
/// and when the free values are not determined (e.g. no position fixed in a channel).
PiecewisePolynomial solveMinSnapSpline(const std::vector<SplineKnot>& knots, int order = 3);

/// A Trajectory from a flat-output polynomial starting at t = 0: p = channels 0..2, heading =
/// channel 3 (continuous, not wrapped to (−π, π]), headingRate its derivative.
class PolynomialTrajectory : public Trajectory {
 public:
  /// ConfigError unless the polynomial has a segment and starts at t = 0.
  PolynomialTrajectory(std::string name, PiecewisePolynomial polynomial);
  std::string name() const override { return name_; }
  double duration() const override { return polynomial_.endTime(); }
  FlatOutput evaluate(double t) const override;
  const PiecewisePolynomial& polynomial() const { return polynomial_; }

 private:
  std::string name_;
  PiecewisePolynomial polynomial_;
};

/// The flat output stored in a Derivatives block (rows 0..4 of channels 0..2, heading and rate
/// from channel 3).
FlatOutput toFlatOutput(const PiecewisePolynomial::Derivatives& d);

}  // namespace ommpc::reference
