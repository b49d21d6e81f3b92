// Rendering: marker discs where the truth says, occlusion as the truth says, checkerboards
// whose corners are where the camera projects them.
#include <cmath>
#include <iostream>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "synth/checkerboard.h"
#include "synth/marker_measure.h"
#include "synth/synth.h"

namespace sagitta::synth {
namespace {

using testing::BrightFraction;
using testing::MarkerCentroid;

TEST(Scene, BlurredDiscCentroidIsItsCentre) {
  for (const cv::Point2d c : {cv::Point2d(40.3, 30.7), cv::Point2d(41.5, 29.25)}) {
    cv::Mat img(64, 80, CV_8UC3, cv::Scalar(40, 40, 40));
    // Motion blur: samples along a straight line; the centroid is their mean.
    DrawBlurredDisc(img, {c - cv::Point2d(2, 1), c, c + cv::Point2d(2, 1)}, 3.8, 0.7, cv::Vec3b(245, 245, 245));
    const cv::Point2d m = MarkerCentroid(img, c, 10);
    EXPECT_LT(cv::norm(m - c), 0.03) << c << " measured " << m;
  }
}

class SceneFrames : public ::testing::Test {
 protected:
  static SynthOptions CleanOptions() {
    SynthOptions o;  // defaults, but no noise and no motion blur: the marker is the exact disc
    o.noise = 0;
    o.exposure_s = 0;
    return o;
  }
};

TEST_F(SceneFrames, VisibleMarkerCentroidsMatchTruthAndHiddenOnesAreCovered) {
  const SynthScene scene(CleanOptions());
  const cv::Point2d ball = scene.camera().Project(scene.renderer().distractor_lab());
  cv::Mat img;
  int measured = 0, hidden_checked = 0;
  double worst = 0;
  for (int f = 0; f < scene.frames(); f += 2) {
    const FrameTruth t = scene.RenderFrame(f, img);
    for (int i = 0; i < kNumLandmarks; ++i) {
      const double r = t.radius_px[i];
      if (t.visible[i] && t.covered[i] == 0.0 && cv::norm(t.px[i] - ball) > 3 * r + 8) {
        const cv::Point2d m = MarkerCentroid(img, t.px[i], r + 3);
        worst = std::max(worst, cv::norm(m - t.px[i]));
        EXPECT_LT(cv::norm(m - t.px[i]), 0.2) << "frame " << f << " " << kLandmarkNames[i];
        EXPECT_GT(BrightFraction(img, t.px[i], r - 1), 0.9) << "frame " << f << " " << kLandmarkNames[i];
        ++measured;
      }
      if (t.arm_covered[i] > 0.5) {
        // Hidden by the arm: at most the uncovered part of the disc still shows the marker.
        EXPECT_LT(BrightFraction(img, t.px[i], r), 0.5) << "frame " << f << " " << kLandmarkNames[i];
        EXPECT_FALSE(t.visible[i]);
        ++hidden_checked;
      }
    }
  }
  EXPECT_GT(measured, 200);
  EXPECT_GE(hidden_checked, 3);  // the arm hides the trochanter in several frames
  RecordProperty("worst_centroid_error_px", std::to_string(worst));
  std::cout << "[ measured ] noise-free rendered centroid error max " << worst << " px over " << measured
            << " marker-frames, " << hidden_checked << " arm-hidden checked\n";
}

TEST_F(SceneFrames, NoOcclusionOptionHidesNothingInView) {
  SynthOptions o = CleanOptions();
  o.occlusion = false;
  const SynthScene scene(o);
  cv::Mat img;
  for (int f = 0; f < scene.frames(); f += 2) {
    const FrameTruth t = scene.RenderFrame(f, img);
    for (int i = 0; i < kNumLandmarks; ++i) EXPECT_EQ(t.arm_covered[i], 0.0);
  }
}

TEST(Checkerboard, DetectedCornersAreTheProjectedCorners) {
  const CameraModel cam = MakeSynthCamera(1280, 720);
  const cv::Mat rays = UndistortedRayMap(cam);
  BoardSpec board;
  const auto poses = CalibrationViewPoses(cam, rays, board);
  ASSERT_GE(poses.size(), 15u);
  // Together the views reach all four image quadrants' corners (within 15% of the size).
  bool corner_hit[4] = {false, false, false, false};
  const auto inner = board.InnerCorners();
  for (std::size_t v = 0; v < poses.size(); ++v) {
    cv::Vec3d rvec;
    cv::Rodrigues(poses[v].r, rvec);
    std::vector<cv::Point2d> truth;
    cv::projectPoints(inner, rvec, poses[v].t, cam.camera_matrix, cam.distortion, truth);
    for (const auto& p : truth) {
      const bool l = p.x < 0.15 * cam.width, r = p.x > 0.85 * cam.width;
      const bool t = p.y < 0.15 * cam.height, b = p.y > 0.85 * cam.height;
      if (l && t) corner_hit[0] = true;
      if (r && t) corner_hit[1] = true;
      if (l && b) corner_hit[2] = true;
      if (r && b) corner_hit[3] = true;
    }
    if (v % 7 != 0) continue;  // detection is the slow part: check three views
    cv::Mat img(cam.height, cam.width, CV_8UC3, cv::Scalar(120, 120, 120));
    RenderBoard(cam, rays, board, poses[v].r, poses[v].t, img);
    cv::Mat grey;
    cv::cvtColor(img, grey, cv::COLOR_BGR2GRAY);
    std::vector<cv::Point2f> found;
    ASSERT_TRUE(cv::findChessboardCornersSB(grey, cv::Size(board.cols, board.rows), found, cv::CALIB_CB_ACCURACY))
        << "view " << v;
    ASSERT_EQ(found.size(), truth.size());
    // The detector may order the grid from either end.
    const bool reversed = cv::norm(cv::Point2d(found[0]) - truth[0]) > 5.0;
    cv::Point2d bias(0, 0);
    double worst = 0;
    for (std::size_t i = 0; i < found.size(); ++i) {
      const cv::Point2d d = cv::Point2d(found[i]) - truth[reversed ? truth.size() - 1 - i : i];
      bias += d * (1.0 / found.size());
      worst = std::max(worst, cv::norm(d));
    }
    // No systematic offset (a half-pixel convention error would show as 0.5 px); the single
    // worst corner is limited by the detector on strongly distorted, large squares.
    EXPECT_LT(cv::norm(bias), 0.03) << "view " << v;
    EXPECT_LT(worst, 0.3) << "view " << v;
  }
  for (int c = 0; c < 4; ++c) EXPECT_TRUE(corner_hit[c]) << "image corner " << c;
}

}  // namespace
}  // namespace sagitta::synth
