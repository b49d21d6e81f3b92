// Interpolating cubic spline y(t) through samples (t_i, y_i), with analytic first and second
// derivatives (velocity, acceleration of a trajectory) and resampling to any rate.
//
// Piecewise cubic, C2 at the knots; t strictly increasing (any spacing). Units: those of t and y
// (seconds and metres in the pipeline: FirstDerivative in m/s, SecondDerivative in m/s^2).
// Outside [t_0, t_{n-1}] the end cubics are extended (extrapolation; callers should not rely on it).
#pragma once

#include <span>
#include <vector>

namespace sagitta {

enum class SplineBoundary {
  // Third derivative continuous across the second and the second-to-last knots (the end cubic
  // pieces are one cubic). No assumption about the end derivatives: the default, because a
  // natural spline forces y'' = 0 at the ends, which is wrong for accelerations there.
  kNotAKnot,
  // y'' = 0 at both ends.
  kNatural,
  // y' given at both ends (CubicSpline::Options::start_slope / end_slope).
  kClamped,
};

// "not_a_knot", "natural", "clamped" (kinematics.json spelling).
const char* SplineBoundaryName(SplineBoundary b);

class CubicSpline {
 public:
  struct Options {
    SplineBoundary boundary = SplineBoundary::kNotAKnot;
    double start_slope = 0.0;  // kClamped only: y'(t_0), units of y per unit t
    double end_slope = 0.0;    // kClamped only: y'(t_{n-1})
  };

  CubicSpline() = default;
  // Requires t.size() == y.size() >= 2 (>= 4 for not-a-knot; with 2 or 3 points not-a-knot falls
  // back to the unique line / parabola through them), t strictly increasing, all finite
  // (InputError otherwise).
  CubicSpline(std::span<const double> t, std::span<const double> y, const Options& options);
  CubicSpline(std::span<const double> t, std::span<const double> y)
      : CubicSpline(t, y, Options{}) {}

  double Value(double t) const;
  double FirstDerivative(double t) const;
  double SecondDerivative(double t) const;

  // Values at t_start, t_start + 1/rate, ... up to t_end of the knots (inclusive within 1e-9 s).
  std::vector<double> ResampleTimes(double rate_hz) const;
  std::vector<double> Resample(double rate_hz) const;

  double t_min() const { return t_.front(); }
  double t_max() const { return t_.back(); }
  bool empty() const { return t_.empty(); }

 private:
  // Index of the piece containing t (clamped to the first / last piece).
  std::size_t Piece(double t) const;

  std::vector<double> t_, y_;
  std::vector<double> m_;  // second derivatives at the knots
};

}  // namespace sagitta
