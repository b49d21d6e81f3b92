#include "tracker/camera_motion.h"

#include <random>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "tracker/test_clip.h"

namespace sagitta {
namespace {

// A textured scene `width` px wide seen through a 640 x 360 window whose left edge is at
// `offset_x` (the background moves by -offset_x in the image), with a bright "walker" crossing it
// and sensor noise.
cv::Mat3b View(const cv::Mat1f& scene, double offset_x, double walker_x, std::mt19937& rng) {
  cv::Mat1f view;
  const cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, -offset_x, 0, 1, 0);
  cv::warpAffine(scene, view, shift, cv::Size(640, 360), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  cv::rectangle(view, cv::Rect(static_cast<int>(walker_x), 80, 60, 220), 170, cv::FILLED);
  return testclip::ToFrame(view, 2.0, rng);
}

// A fixed camera: the walker crosses a third of the view, the background stays: the measured
// shift stays far below the "moved" bar (3 px).
TEST(CameraMotion, FixedCameraWithAWalkerDoesNotMove) {
  std::mt19937 rng(3);
  const cv::Mat1f scene = testclip::Background({1400, 360}, 9);
  CameraMotionOptions every_frame;
  every_frame.interval_s = 0;
  CameraMotion m(every_frame);
  for (int f = 0; f < 100; ++f) m.Add(View(scene, 0.0, 100 + 4.0 * f, rng), f / 25.0);
  const CameraMotionSummary s = m.Summary();
  EXPECT_FALSE(s.moved);
  std::printf("[ figures  ] fixed camera: largest measured shift %.3f px\n", s.max_shift_px);
  EXPECT_LT(s.max_shift_px, 1.0);
  EXPECT_EQ(s.frames, 100);
}

// A pan of 6 px per frame over 100 frames (600 px, about the view's width: keyframes change on
// the way): the background's displacement is measured to within a few px of the truth, sign
// included (the background moves left in the image when the camera turns right).
TEST(CameraMotion, PanIsMeasuredAcrossKeyframes) {
  std::mt19937 rng(4);
  const cv::Mat1f scene = testclip::Background({1400, 360}, 10);
  CameraMotion m;  // the default interval (0.2 s): every frame of this 5 fps clip measured
  const int n = 100;
  const double per_frame = 6.0;
  for (int f = 0; f < n; ++f) m.Add(View(scene, per_frame * f, 290 + 0.5 * f, rng), f * 0.2);
  const CameraMotionSummary s = m.Summary();
  EXPECT_TRUE(s.moved);
  EXPECT_EQ(s.frames, n);
  const double truth = -per_frame * (n - 1);
  std::printf("[ figures  ] pan of %.0f px measured as %.2f px (%lld frames)\n", truth, s.final_shift_px.x, s.frames);
  EXPECT_NEAR(s.final_shift_px.x, truth, 0.01 * std::abs(truth) + 2.0);
  EXPECT_NEAR(s.final_shift_px.y, 0.0, 2.0);
  EXPECT_NEAR(s.max_shift_px, std::abs(truth), 0.01 * std::abs(truth) + 2.0);
}

// The default measures at most every 0.2 s: 20 of the 100 frames of a 4 s clip at 25 fps.
TEST(CameraMotion, MeasuresAtTheInterval) {
  std::mt19937 rng(5);
  const cv::Mat1f scene = testclip::Background({700, 360}, 11);
  CameraMotion m;
  for (int f = 0; f < 100; ++f) m.Add(View(scene, 0.0, 100 + 4.0 * f, rng), f / 25.0);
  EXPECT_EQ(m.Summary().frames, 20);
  EXPECT_FALSE(m.Summary().moved);
}

}  // namespace
}  // namespace sagitta
