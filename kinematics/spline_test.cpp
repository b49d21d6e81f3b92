#include "kinematics/spline.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "core/error.h"

namespace sagitta {
namespace {

constexpr double kPi = std::numbers::pi;

// The bar: sin(2 pi 2 t) sampled at 25 Hz; analytic derivatives within 1% (velocity) and
// 3% (acceleration) of the true amplitude away from the ends (first/last 0.2 s excluded), checked
// at knots and between them.
TEST(CubicSpline, DerivativesOfSineAt25Hz) {
  const double fs = 25, f = 2;
  std::vector<double> t, y;
  for (int i = 0; i <= 75; ++i) {
    t.push_back(i / fs);
    y.push_back(std::sin(2 * kPi * f * t.back()));
  }
  for (SplineBoundary bc : {SplineBoundary::kNotAKnot, SplineBoundary::kNatural}) {
    CubicSpline s(t, y, {bc, 0, 0});
    const double w = 2 * kPi * f;
    double max_v = 0, max_a = 0, max_y = 0;
    for (double tt = 0.2; tt <= t.back() - 0.2; tt += 0.001) {
      max_y = std::max(max_y, std::abs(s.Value(tt) - std::sin(w * tt)));
      max_v = std::max(max_v, std::abs(s.FirstDerivative(tt) - w * std::cos(w * tt)) / w);
      max_a = std::max(max_a, std::abs(s.SecondDerivative(tt) + w * w * std::sin(w * tt)) / (w * w));
    }
    std::printf("boundary %d: max value err %.5f, velocity %.4f%%, acceleration %.4f%%\n", static_cast<int>(bc),
                max_y, 100 * max_v, 100 * max_a);
    EXPECT_LT(max_v, 0.01);
    EXPECT_LT(max_a, 0.03);
    // Interpolates the knots.
    for (std::size_t i = 0; i < t.size(); ++i) ASSERT_NEAR(s.Value(t[i]), y[i], 1e-12);
  }
}

// Not-a-knot reproduces any cubic exactly (it is one cubic); natural has y'' = 0 at the ends;
// clamped has the given end slopes. Non-uniform spacing.
TEST(CubicSpline, BoundaryConditions) {
  const std::vector<double> t = {0.0, 0.1, 0.25, 0.3, 0.5, 0.8, 0.85, 1.0};
  auto cubic = [](double x) { return 1 - 2 * x + 3 * x * x - 4 * x * x * x; };
  std::vector<double> y;
  for (double x : t) y.push_back(cubic(x));
  CubicSpline nak(t, y);
  for (double x = 0; x <= 1.0; x += 0.01) {
    EXPECT_NEAR(nak.Value(x), cubic(x), 1e-12);
    EXPECT_NEAR(nak.FirstDerivative(x), -2 + 6 * x - 12 * x * x, 1e-10);
    EXPECT_NEAR(nak.SecondDerivative(x), 6 - 24 * x, 1e-9);
  }
  CubicSpline nat(t, y, {SplineBoundary::kNatural, 0, 0});
  EXPECT_NEAR(nat.SecondDerivative(0.0), 0.0, 1e-12);
  EXPECT_NEAR(nat.SecondDerivative(1.0), 0.0, 1e-12);
  CubicSpline cl(t, y, {SplineBoundary::kClamped, -2.0, -8.0});
  EXPECT_NEAR(cl.FirstDerivative(0.0), -2.0, 1e-12);
  EXPECT_NEAR(cl.FirstDerivative(1.0), -8.0, 1e-12);
  // Clamped with the true slopes is also exact for a cubic.
  for (double x = 0; x <= 1.0; x += 0.01) EXPECT_NEAR(cl.Value(x), cubic(x), 1e-12);
}

TEST(CubicSpline, ResampleAndSmallInputs) {
  const std::vector<double> t = {0.0, 0.04, 0.08, 0.12};
  const std::vector<double> y = {0.0, 1.0, 2.0, 3.0};
  CubicSpline s(t, y);
  const std::vector<double> ts = s.ResampleTimes(100.0);
  ASSERT_EQ(ts.size(), 13u);
  const std::vector<double> r = s.Resample(100.0);
  for (std::size_t i = 0; i < ts.size(); ++i) EXPECT_NEAR(r[i], ts[i] * 25.0, 1e-12);
  // Two and three points: line and parabola.
  CubicSpline two(std::vector<double>{0, 1}, std::vector<double>{1, 3});
  EXPECT_NEAR(two.FirstDerivative(0.3), 2.0, 1e-12);
  CubicSpline three(std::vector<double>{0, 1, 2}, std::vector<double>{0, 1, 4});
  EXPECT_NEAR(three.SecondDerivative(1.7), 2.0, 1e-12);
  EXPECT_NEAR(three.Value(1.5), 2.25, 1e-12);
  EXPECT_THROW(CubicSpline(std::vector<double>{0, 0}, std::vector<double>{1, 2}), InputError);
  EXPECT_THROW(CubicSpline(std::vector<double>{0}, std::vector<double>{1}), InputError);
  EXPECT_THROW(CubicSpline(std::vector<double>{0, 1}, std::vector<double>{1, std::nan("")}), InputError);
}

}  // namespace
}  // namespace sagitta
