// Velocity and acceleration of a sampled trajectory, per finite run (never across a NaN gap).
//
// Two methods:
//  - kSpline (the pipeline's default): analytic first and second derivatives of an interpolating
//    cubic spline of each run (kinematics/spline.h). For a sinusoid of angular frequency w sampled
//    every h, the spline's second derivative at the knots is w^2 (1 + (w h)^2 / 12 + ...): 1.7%
//    high for a 5 Hz component at 70 Hz.
//  - kCentralDifference: the three-point central differences of Winter (2009, Ch. 3) and of his
//    Appendix A tables (A.2's vx, ax are central differences of A.2's x):
//        v_i, a_i = first and second derivative at t_i of the parabola through samples i-1, i, i+1
//    (on a uniform grid the textbook (x_{i+1} - x_{i-1}) / 2h and (x_{i+1} - 2 x_i + x_{i-1}) / h^2). The gain on a sinusoid is
//    sin(w h) / (w h) for v and 2 (1 - cos(w h)) / (w h)^2 for a: 1.7% low at 5 Hz / 70 Hz.
//    The two end samples of each run have no central difference: they take the spline's
//    derivatives of that run (documented in docs/kinematics.md).
// Units: those of t and x (s, m: v in m/s, a in m/s^2).
#pragma once

#include <string>
#include <vector>

#include "kinematics/spline.h"

namespace sagitta {

enum class DerivativeMethod { kSpline, kCentralDifference };

// "spline" / "central_difference" (the kinematics.json and CLI spelling).
std::string DerivativeMethodName(DerivativeMethod m);
// Inverse of DerivativeMethodName; InputError naming `field` and the value otherwise.
DerivativeMethod ParseDerivativeMethod(const std::string& name, const std::string& field);

// Position (a copy of x), velocity and acceleration at the sample times.
struct Derivatives {
  std::vector<double> p, v, a;
};

// x and t of equal size, t strictly increasing (InputError otherwise). Samples of runs shorter
// than 2 get NaN derivatives; spline end conditions `boundary` (kClamped is not allowed here:
// there are no end slopes to give).
Derivatives ComputeDerivatives(const std::vector<double>& x, const std::vector<double>& t,
                               DerivativeMethod method, SplineBoundary boundary);

}  // namespace sagitta
