#include "pipeline/plot.h"

#include <cmath>

#include <gtest/gtest.h>

namespace sagitta {
namespace {

TEST(Plot, NiceTickSteps) {
  EXPECT_DOUBLE_EQ(NiceTickStep(0.0, 1.0, 5), 0.2);
  EXPECT_DOUBLE_EQ(NiceTickStep(0.0, 100.0, 6), 20.0);
  EXPECT_DOUBLE_EQ(NiceTickStep(-15.0, 65.0, 6), 10.0);
  EXPECT_DOUBLE_EQ(NiceTickStep(0.0, 4.0, 6), 0.5);
}

// A straight line y = x must be drawn where the axes put it: at the plot's horizontal middle the
// series colour lies at the vertical middle of the data range.
TEST(Plot, SeriesDrawnAtItsCoordinates) {
  PlotSeries s{"line", {0.0, 1.0}, {0.0, 1.0}, cv::Scalar(255, 0, 0), 1};
  PlotOptions o;
  const cv::Mat img = RenderLinePlot({s}, o);
  // Plot area as laid out in plot.cpp: left 70, right 20, top 36, bottom 50; y padded by 5%.
  const int left = 70, top = 36, w = o.width_px - 90, h = o.height_px - 86;
  const int col = left + w / 2;
  double sum = 0, n = 0;
  for (int r = top; r < top + h; ++r) {
    const cv::Vec3b p = img.at<cv::Vec3b>(r, col);
    if (p[0] > 200 && p[1] < 120 && p[2] < 120) {
      sum += r;
      ++n;
    }
  }
  ASSERT_GT(n, 0);
  const double expected_row = top + h * 0.5;  // y = 0.5 is the middle of the padded range
  EXPECT_NEAR(sum / n, expected_row, 1.5);
}

}  // namespace
}  // namespace sagitta
