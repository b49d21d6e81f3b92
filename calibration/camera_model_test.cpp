#include "calibration/camera_model.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>

#include "core/error.h"

namespace sagitta {
namespace {
namespace fs = std::filesystem;

// A side-view camera 4 m in front of the walking plane, slightly yawed and pitched, with a
// strong (action-camera-like) barrel distortion. The truth is an explicit pose, so the expected
// pixels come from cv::projectPoints of 3-D lab points: a path independent of the homography.
struct TruthCamera {
  CameraModel model;
  cv::Vec3d rvec, tvec;  // lab -> camera
};

TruthCamera MakeTruthCamera(std::vector<double> distortion) {
  TruthCamera t;
  t.model.image_width = 1280;
  t.model.image_height = 720;
  t.model.camera_matrix = cv::Matx33d(900, 0, 645.5, 0, 900, 356.25, 0, 0, 1);
  t.model.distortion = std::move(distortion);
  // Lab (x right, y up, z toward camera) -> camera (x right, y down, z forward) is a half turn
  // about x; then a small yaw and pitch.
  cv::Matx33d flip(1, 0, 0, 0, -1, 0, 0, 0, -1), tilt;
  cv::Rodrigues(cv::Vec3d(0.06, -0.1, 0.02), tilt);
  const cv::Matx33d r = tilt * flip;
  const cv::Vec3d centre_lab(1.5, 0.9, 4.0);
  t.tvec = -(r * centre_lab);
  cv::Rodrigues(r, t.rvec);
  // Homography lab (x, y, 1) -> undistorted px is K [r1 r2 t]; the model stores its inverse.
  cv::Matx33d k_r1r2t;
  for (int i = 0; i < 3; ++i) {
    k_r1r2t(i, 0) = r(i, 0);
    k_r1r2t(i, 1) = r(i, 1);
    k_r1r2t(i, 2) = t.tvec[i];
  }
  const cv::Matx33d h = (t.model.camera_matrix * k_r1r2t).inv();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) t.model.lab_from_undistorted_px(i, j) = h(i, j);
  }
  t.model.has_plane = true;
  return t;
}

std::vector<Eigen::Vector2d> LabGrid() {
  std::vector<Eigen::Vector2d> lab;
  for (double x = 0.0; x <= 3.0; x += 0.25) {
    for (double y = 0.0; y <= 1.8; y += 0.2) lab.emplace_back(x, y);
  }
  return lab;
}

std::vector<Eigen::Vector2d> ProjectTruth(const TruthCamera& t, const std::vector<Eigen::Vector2d>& lab) {
  std::vector<cv::Point3d> obj;
  for (const auto& p : lab) obj.emplace_back(p.x(), p.y(), 0.0);
  std::vector<cv::Point2d> img;
  cv::projectPoints(obj, t.rvec, t.tvec, cv::Mat(t.model.camera_matrix), t.model.distortion, img);
  std::vector<Eigen::Vector2d> out;
  for (const auto& p : img) out.emplace_back(p.x, p.y);
  return out;
}

class CameraModelTest : public ::testing::TestWithParam<std::vector<double>> {};

TEST_P(CameraModelTest, PixelToLabMatchesIndependentProjection) {
  const TruthCamera t = MakeTruthCamera(GetParam());
  const std::vector<Eigen::Vector2d> lab = LabGrid();
  const std::vector<Eigen::Vector2d> px = ProjectTruth(t, lab);
  const std::vector<Eigen::Vector2d> back = PixelToLab(t.model, px);
  ASSERT_EQ(back.size(), lab.size());
  for (size_t i = 0; i < lab.size(); ++i) {
    // 1e-6 px of undistortion residual at ~4 m and fx = 900 is ~5 nm.
    EXPECT_NEAR(back[i].x(), lab[i].x(), 1e-7) << i;
    EXPECT_NEAR(back[i].y(), lab[i].y(), 1e-7) << i;
  }
}

TEST_P(CameraModelTest, LabToPixelMatchesIndependentProjection) {
  const TruthCamera t = MakeTruthCamera(GetParam());
  const std::vector<Eigen::Vector2d> lab = LabGrid();
  const std::vector<Eigen::Vector2d> px = ProjectTruth(t, lab);
  const std::vector<Eigen::Vector2d> got = LabToPixel(t.model, lab);
  for (size_t i = 0; i < lab.size(); ++i) {
    EXPECT_NEAR(got[i].x(), px[i].x(), 1e-8) << i;
    EXPECT_NEAR(got[i].y(), px[i].y(), 1e-8) << i;
  }
}

TEST_P(CameraModelTest, RoundTripOverWholeImage) {
  const TruthCamera t = MakeTruthCamera(GetParam());
  std::vector<Eigen::Vector2d> px;
  for (double u = 0; u <= 1279; u += 63.95) {
    for (double v = 0; v <= 719; v += 35.95) px.emplace_back(u, v);
  }
  const std::vector<Eigen::Vector2d> lab = PixelToLab(t.model, px);
  const std::vector<Eigen::Vector2d> again = LabToPixel(t.model, lab);
  double worst = 0;
  for (size_t i = 0; i < px.size(); ++i) worst = std::max(worst, (again[i] - px[i]).norm());
  EXPECT_LT(worst, 1e-5) << "worst raw -> lab -> raw error, px";
}

INSTANTIATE_TEST_SUITE_P(
    Lenses, CameraModelTest,
    ::testing::Values(std::vector<double>{},                                       // pinhole
                      std::vector<double>{-0.12, 0.05, 0.0008, -0.0004, -0.01},    // phone
                      std::vector<double>{-0.32, 0.11, 0.001, -0.0006, -0.018},    // action cam
                      std::vector<double>{-0.3, 0.08, 0.001, -0.0005, 0.0, 0.05, 0.01, 0.002}));

TEST(CameraModel, NonFiniteInGivesNaNOutAtSameIndex) {
  const TruthCamera t = MakeTruthCamera({-0.2, 0.05, 0, 0, 0});
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<Eigen::Vector2d> px = {{640, 360}, {nan, 100}, {300, 200}, {1.0, INFINITY}};
  const std::vector<Eigen::Vector2d> lab = PixelToLab(t.model, px);
  ASSERT_EQ(lab.size(), 4u);
  EXPECT_TRUE(lab[0].allFinite());
  EXPECT_TRUE(std::isnan(lab[1].x()) && std::isnan(lab[1].y()));
  EXPECT_TRUE(lab[2].allFinite());
  EXPECT_TRUE(std::isnan(lab[3].x()) && std::isnan(lab[3].y()));
  const std::vector<Eigen::Vector2d> px2 = LabToPixel(t.model, lab);
  EXPECT_NEAR((px2[0] - px[0]).norm(), 0.0, 1e-6);
  EXPECT_TRUE(std::isnan(px2[1].x()));
  EXPECT_NEAR((px2[2] - px[2]).norm(), 0.0, 1e-6);
  EXPECT_TRUE(std::isnan(px2[3].y()));
  EXPECT_TRUE(PixelToLab(t.model, std::vector<Eigen::Vector2d>{}).empty());
}

TEST(CameraModel, WithoutPlaneMappingIsAnInputError) {
  TruthCamera t = MakeTruthCamera({});
  t.model.has_plane = false;
  const std::vector<Eigen::Vector2d> px = {{1, 2}};
  EXPECT_THROW(PixelToLab(t.model, px), InputError);
  EXPECT_THROW(LabToPixel(t.model, px), InputError);
}

fs::path TempDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("sagitta_camera_model_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(CameraModel, FileRoundTripIsExact) {
  const fs::path dir = TempDir("roundtrip");
  const TruthCamera t = MakeTruthCamera({-0.32, 0.11, 0.001, -0.0006, -0.018});
  WriteCalibrationFile(dir / "calib.yml", t.model, [](cv::FileStorage& f) { f << "rms" << 0.25; });
  const CameraModel m = ReadCalibrationFile(dir / "calib.yml");
  EXPECT_EQ(m.image_width, 1280);
  EXPECT_EQ(m.image_height, 720);
  EXPECT_EQ(m.camera_matrix, t.model.camera_matrix);
  EXPECT_EQ(m.distortion, t.model.distortion);
  EXPECT_TRUE(m.has_plane);
  EXPECT_EQ(m.lab_from_undistorted_px, t.model.lab_from_undistorted_px);
  cv::FileStorage f((dir / "calib.yml").string(), cv::FileStorage::READ);
  EXPECT_EQ(static_cast<double>(f["rms"]), 0.25);
  // Nothing but the file itself is left in the directory (atomic write, temp file renamed).
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
}

TEST(CameraModel, ReadsOpenCvSampleIntrinsicsWithoutPlane) {
  const CameraModel m = ReadCalibrationFile(fs::path(SAGITTA_TESTDATA_DIR) / "opencv_calib_left/left_intrinsics.yml");
  EXPECT_EQ(m.image_width, 640);
  EXPECT_NEAR(m.camera_matrix(0, 0), 535.9157, 1e-3);
  ASSERT_EQ(m.distortion.size(), 5u);
  EXPECT_NEAR(m.distortion[0], -0.266373, 1e-6);
  EXPECT_FALSE(m.has_plane);
}

std::string ErrorOf(const fs::path& p) {
  try {
    ReadCalibrationFile(p);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(CameraModel, BadFilesNameFileAndKey) {
  const fs::path dir = TempDir("bad");
  const TruthCamera t = MakeTruthCamera({-0.1, 0.01, 0, 0, 0});
  WriteCalibrationFile(dir / "good.yml", t.model);
  std::string text;
  {
    std::ifstream in(dir / "good.yml");
    text.assign(std::istreambuf_iterator<char>(in), {});
  }
  auto write = [&](const std::string& name, const std::string& content) {
    std::ofstream(dir / name) << content;
    return dir / name;
  };
  // Drop the camera_matrix key by renaming it.
  std::string no_k = text;
  no_k.replace(no_k.find("camera_matrix"), 13, "camera_matrxx");
  std::string msg = ErrorOf(write("no_k.yml", no_k));
  EXPECT_NE(msg.find("no_k.yml"), std::string::npos) << msg;
  EXPECT_NE(msg.find("'camera_matrix'"), std::string::npos) << msg;

  std::string bad_w = text;
  bad_w.replace(bad_w.find("image_width: 1280"), 17, "image_width: abc");
  msg = ErrorOf(write("bad_w.yml", bad_w));
  EXPECT_NE(msg.find("'image_width'"), std::string::npos) << msg;

  msg = ErrorOf(write("garbage.yml", "this: [is not: closed\n"));
  EXPECT_NE(msg.find("garbage.yml"), std::string::npos) << msg;
  msg = ErrorOf(dir / "missing.yml");
  EXPECT_NE(msg.find("missing.yml"), std::string::npos) << msg;
  for (const std::string& m : {ErrorOf(dir / "no_k.yml"), ErrorOf(dir / "garbage.yml")}) {
    EXPECT_EQ(m.find('\n'), std::string::npos) << "one line: " << m;
  }
}

}  // namespace
}  // namespace sagitta
