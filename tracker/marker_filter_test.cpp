#include "tracker/marker_filter.h"

#include <random>

#include <gtest/gtest.h>

namespace sagitta {
namespace {

// A marker moving at constant velocity with 0.3 px noise: after a few frames the prediction is
// within a pixel, and the Mahalanobis distance of the true next measurement averages ~2 (chi^2 with
// 2 dof), i.e. the filter's covariance is honest.
TEST(MarkerFilter, ConstantVelocityPredictionAndConsistentCovariance) {
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0, 0.3);
  MarkerFilter f;
  const cv::Point2d v(120, -35);  // px/s
  f.Init({100, 200}, 0.0, 10.0, 0.3, 200);
  double d2 = 0, worst_err = 0;
  int n = 0;
  for (int k = 1; k <= 200; ++k) {
    const double t = k * 0.04;
    const cv::Point2d truth = cv::Point2d(100, 200) + v * t;
    const cv::Point2d pred = f.Predict(t);
    const cv::Point2d z = truth + cv::Point2d(noise(rng), noise(rng));
    if (k > 10) {
      worst_err = std::max(worst_err, cv::norm(pred - truth));
      d2 += f.Mahalanobis2(z);
      ++n;
    }
    f.Correct(z);
  }
  EXPECT_LT(worst_err, 1.0);
  EXPECT_NEAR(d2 / n, 2.0, 0.5);
  EXPECT_NEAR(f.velocity().x, v.x, 5.0);
  EXPECT_NEAR(f.velocity().y, v.y, 5.0);
}

// Coasting without measurements keeps extrapolating and widens the uncertainty.
TEST(MarkerFilter, CoastingGrowsUncertainty) {
  MarkerFilter f;
  f.Init({0, 0}, 0.0, 1000.0, 0.3, 10);
  f.SetVelocity({50, 0});
  f.Predict(0.04);
  const double s1 = f.InnovationCovariance()(0, 0);
  const cv::Point2d p = f.Predict(0.2);
  EXPECT_GT(f.InnovationCovariance()(0, 0), 5 * s1);
  EXPECT_NEAR(p.x, 10.0, 1e-9);
}

}  // namespace
}  // namespace sagitta
