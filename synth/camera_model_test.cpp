// The synthetic camera: framing, distortion, pose, file round trip, ray map.
#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>

#include "synth/camera_model.h"

namespace sagitta::synth {
namespace {

TEST(CameraModel, FramesTheWalkwayAsSpecified) {
  const CameraModel cam = MakeSynthCamera(1280, 720);
  const FramingOptions f;
  // The framing target is seen at the principal point (no distortion there).
  const cv::Point2d c = cam.Project(cv::Point3d(f.centre_x_m, f.centre_y_m, 0));
  EXPECT_NEAR(c.x, cam.camera_matrix(0, 2), 1e-6);
  EXPECT_NEAR(c.y, cam.camera_matrix(1, 2), 1e-6);
  // A 1.56 m subject spans 60-70% of the image height.
  const double ppm = cam.PixelsPerMetre(cv::Point3d(f.centre_x_m, f.centre_y_m, 0));
  EXPECT_GT(1.56 * ppm / 720, 0.60);
  EXPECT_LT(1.56 * ppm / 720, 0.70);
  // The image spans 3.5-5.5 m of the walking plane at mid height (barrel widens the edges).
  cv::Mat rays = UndistortedRayMap(cam);
  const cv::Vec3d centre = cam.CentreLab();
  const cv::Matx33d rt = cam.R().t();
  auto lab_x = [&](int u) {
    const cv::Vec2d r = rays.at<cv::Vec2d>(int(cam.camera_matrix(1, 2)), u);
    const cv::Vec3d d = rt * cv::Vec3d(r[0], r[1], 1.0);
    return centre[0] + (-centre[2] / d[2]) * d[0];
  };
  const double span = lab_x(cam.width - 1) - lab_x(0);
  EXPECT_GT(span, 3.5);
  EXPECT_LT(span, 5.5);
}

TEST(CameraModel, PoseIsNotParallelToTheWalkingPlane) {
  const CameraModel cam = MakeSynthCamera(1280, 720);
  const cv::Vec3d axis = cam.R().t() * cv::Vec3d(0, 0, 1);  // optical axis in the lab
  const double off_deg = std::acos(-axis[2]) * 180.0 / M_PI;
  EXPECT_GT(off_deg, 2.0);
  EXPECT_LT(off_deg, 8.0);
}

TEST(CameraModel, HasNoticeableBarrelDistortion) {
  const CameraModel cam = MakeSynthCamera(1280, 720);
  EXPECT_NEAR(cam.distortion(0), -0.25, 1e-12);
  // The image corner is pulled in by several percent relative to the pinhole position.
  cv::Mat rays = UndistortedRayMap(cam);
  const cv::Vec2d r = rays.at<cv::Vec2d>(0, 0);
  const double fx = cam.camera_matrix(0, 0), cx = cam.camera_matrix(0, 2), cy = cam.camera_matrix(1, 2);
  const double pinhole = std::hypot(r[0] * fx, r[1] * fx), distorted = std::hypot(cx, cy);
  EXPECT_GT(pinhole / distorted, 1.05);
}

TEST(CameraModel, RayMapInvertsTheProjectionEverywhere) {
  const CameraModel cam = MakeSynthCamera(1280, 720);
  const cv::Mat rays = UndistortedRayMap(cam);
  std::vector<cv::Point3d> pts;
  std::vector<cv::Point2d> want;
  for (int v : {0, 100, 359, 719}) {
    for (int u : {0, 1, 640, 1279}) {
      const cv::Vec2d r = rays.at<cv::Vec2d>(v, u);
      pts.emplace_back(r[0], r[1], 1.0);
      want.emplace_back(u, v);
    }
  }
  std::vector<cv::Point2d> got;
  cv::projectPoints(pts, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), cam.camera_matrix, cam.distortion, got);
  for (std::size_t i = 0; i < got.size(); ++i) EXPECT_LT(cv::norm(got[i] - want[i]), 1e-6) << want[i];
}

TEST(CameraModel, YamlRoundTrip) {
  const CameraModel cam = MakeSynthCamera(1920, 1080);
  const auto path = std::filesystem::temp_directory_path() / "sagitta_synth_camera_test.yml";
  WriteCameraYaml(path, cam);
  const CameraModel back = ReadCameraYaml(path);
  std::filesystem::remove(path);
  EXPECT_EQ(back.width, 1920);
  EXPECT_EQ(back.height, 1080);
  EXPECT_LT(cv::norm(back.camera_matrix - cam.camera_matrix), 1e-9);
  EXPECT_LT(cv::norm(back.distortion - cam.distortion), 1e-12);
  EXPECT_LT(cv::norm(back.rvec - cam.rvec), 1e-12);
  EXPECT_LT(cv::norm(back.tvec - cam.tvec), 1e-12);
}

}  // namespace
}  // namespace sagitta::synth
