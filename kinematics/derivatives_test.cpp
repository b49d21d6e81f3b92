#include "kinematics/derivatives.h"

#include <cmath>
#include <limits>
#include <numbers>

#include <gtest/gtest.h>

#include "core/error.h"

namespace sagitta {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Central differences of sin(w t) sampled every h are exactly sin(w h)/(w h) * w cos(w t) and
// -2 (1 - cos(w h))/h^2 * sin(w t): an analytic check of the stencil (not of the method's
// accuracy), at 25 Hz for a 2 Hz sine (gains 0.9583 and 0.9791).
TEST(Derivatives, CentralDifferenceGainsOnASineAreTheClosedForm) {
  const double fs = 25, h = 1 / fs, w = 2 * kPi * 2;
  std::vector<double> t, x;
  for (int i = 0; i < 60; ++i) {
    t.push_back(0.3 + i * h);
    x.push_back(std::sin(w * t.back()));
  }
  const Derivatives d =
      ComputeDerivatives(x, t, DerivativeMethod::kCentralDifference, SplineBoundary::kNotAKnot);
  const double gv = std::sin(w * h) / (w * h);
  const double ga = 2 * (1 - std::cos(w * h)) / (w * h * w * h);
  for (std::size_t i = 1; i + 1 < t.size(); ++i) {
    EXPECT_NEAR(d.v[i], gv * w * std::cos(w * t[i]), 1e-12) << i;
    EXPECT_NEAR(d.a[i], -ga * w * w * std::sin(w * t[i]), 1e-10) << i;
    EXPECT_EQ(d.p[i], x[i]);
  }
  // The end samples take the spline's derivatives of the run.
  const CubicSpline s(t, x);
  EXPECT_DOUBLE_EQ(d.v.front(), s.FirstDerivative(t.front()));
  EXPECT_DOUBLE_EQ(d.a.back(), s.SecondDerivative(t.back()));
}

// On a non-uniform grid the three-point formulas are exact for a parabola.
TEST(Derivatives, CentralDifferenceIsExactForAParabolaOnAnUnevenGrid) {
  const std::vector<double> t = {0.0, 0.014, 0.029, 0.043, 0.058, 0.072};
  std::vector<double> x;
  for (double tt : t) x.push_back(1.5 - 0.7 * tt + 4.2 * tt * tt);
  const Derivatives d =
      ComputeDerivatives(x, t, DerivativeMethod::kCentralDifference, SplineBoundary::kNatural);
  for (std::size_t i = 1; i + 1 < t.size(); ++i) {
    EXPECT_NEAR(d.v[i], -0.7 + 8.4 * t[i], 1e-12) << i;
    EXPECT_NEAR(d.a[i], 8.4, 1e-9) << i;
  }
}

// The spline method is the cubic spline's analytic derivatives: the 1% / 3% bar on
// sin(2 pi 2 t) at 25 Hz away from the ends (the spline itself is tested in spline_test.cpp).
TEST(Derivatives, SplineMethodMeetsTheDerivativeBarOnASine) {
  const double fs = 25, w = 2 * kPi * 2;
  std::vector<double> t, x;
  for (int i = 0; i <= 75; ++i) {
    t.push_back(i / fs);
    x.push_back(std::sin(w * t.back()));
  }
  const Derivatives d = ComputeDerivatives(x, t, DerivativeMethod::kSpline, SplineBoundary::kNotAKnot);
  for (std::size_t i = 5; i + 5 < t.size(); ++i) {
    EXPECT_NEAR(d.v[i], w * std::cos(w * t[i]), 0.01 * w) << i;
    EXPECT_NEAR(d.a[i], -w * w * std::sin(w * t[i]), 0.03 * w * w) << i;
  }
}

// Never across a gap: each finite run is differentiated on its own; a lone sample gets NaN.
TEST(Derivatives, RunsAreDifferentiatedSeparately) {
  std::vector<double> t, x;
  for (int i = 0; i < 12; ++i) {
    t.push_back(0.04 * i);
    x.push_back(i < 5 ? 2.0 * t.back() : (i == 5 || i == 7) ? kNaN : 10.0 - 3.0 * t.back());
  }
  for (DerivativeMethod m : {DerivativeMethod::kSpline, DerivativeMethod::kCentralDifference}) {
    const Derivatives d = ComputeDerivatives(x, t, m, SplineBoundary::kNotAKnot);
    for (int i = 0; i < 5; ++i) EXPECT_NEAR(d.v[i], 2.0, 1e-9) << i;
    for (int i = 8; i < 12; ++i) EXPECT_NEAR(d.v[i], -3.0, 1e-9) << i;
    EXPECT_TRUE(std::isnan(d.v[5]) && std::isnan(d.v[6]) && std::isnan(d.a[6]) && std::isnan(d.v[7]));
  }
}

TEST(Derivatives, BadInputIsAnInputError) {
  EXPECT_THROW(ComputeDerivatives({1, 2}, {0, 1, 2}, DerivativeMethod::kSpline, SplineBoundary::kNotAKnot),
               InputError);
  EXPECT_THROW(ComputeDerivatives({1, 2, 3}, {0, 1, 1}, DerivativeMethod::kSpline, SplineBoundary::kNotAKnot),
               InputError);
  EXPECT_THROW(ParseDerivativeMethod("finite", "derivatives"), InputError);
  EXPECT_EQ(ParseDerivativeMethod(DerivativeMethodName(DerivativeMethod::kCentralDifference), "x"),
            DerivativeMethod::kCentralDifference);
}

}  // namespace
}  // namespace sagitta
