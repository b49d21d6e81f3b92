// Calibration against `sagitta synth` ground truth (CTest fixture synth_default: the dataset in
// <build>/testdata/synth_default/, docs/formats.md).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <yaml-cpp/yaml.h>

#include "calibration/calibrate.h"
#include "core/csv.h"
#include "core/error.h"

namespace sagitta {
namespace {
namespace fs = std::filesystem;

const fs::path kSynth = fs::path(SAGITTA_BINARY_DIR) / "testdata" / "synth_default";

struct Truth {
  cv::Matx33d k;
  std::vector<double> d;
  cv::Vec3d rvec, tvec;  // lab -> camera
  int width = 0, height = 0;
};

Truth ReadTruth() {
  cv::FileStorage f((kSynth / "camera_truth.yml").string(), cv::FileStorage::READ);
  EXPECT_TRUE(f.isOpened()) << "run the synth_default fixture first";
  Truth t;
  cv::Mat k, d, r, tv;
  f["camera_matrix"] >> k;
  f["distortion_coefficients"] >> d;
  f["rvec"] >> r;
  f["tvec"] >> tv;
  t.k = cv::Matx33d(k);
  d.convertTo(d, CV_64F);
  t.d.assign(d.begin<double>(), d.end<double>());
  r.convertTo(r, CV_64F);
  tv.convertTo(tv, CV_64F);
  t.rvec = cv::Vec3d(r.reshape(1, 3));
  t.tvec = cv::Vec3d(tv.reshape(1, 3));
  t.width = static_cast<int>(f["image_width"]);
  t.height = static_cast<int>(f["image_height"]);
  return t;
}

// The intrinsics and plane calibration of the synth dataset, done once per plane method.
CalibrateReport Calibrate(PlaneMethod method) {
  {
    const YAML::Node plane = YAML::LoadFile((kSynth / "calib" / "plane.yml").string());
    CalibrateOptions o;
    o.intrinsics_input = kSynth / "calib" / "views";
    o.plane_image = kSynth / "calib" / "plane.png";
    o.out = fs::path(SAGITTA_BINARY_DIR) / "test_out" / "calibrate_synth" / "calib.yml";
    o.intrinsics.board = ParseBoardSpec("9x6", 0.04);
    o.plane.board = ParseBoardSpec(plane["board"].as<std::string>(), plane["square_m"].as<double>());
    o.plane.origin_m = {plane["origin_m"][0].as<double>(), plane["origin_m"][1].as<double>()};
    o.plane.method = method;
    o.check_images = false;  // the CLI tests cover them
    o.out = o.out.parent_path() / Cat("calib_", ToString(method), ".yml");
    return RunCalibrate(o);
  }
}

const CalibrateReport& Calibrated(PlaneMethod method = PlaneMethod::kPose) {
  // ctest runs each test in its own process: calibrate only what the test needs.
  if (method == PlaneMethod::kPose) {
    static const CalibrateReport pose = Calibrate(PlaneMethod::kPose);
    return pose;
  }
  static const CalibrateReport homography = Calibrate(PlaneMethod::kHomography);
  return homography;
}

class CalibrateSynthPlane : public ::testing::TestWithParam<PlaneMethod> {};

TEST(CalibrateSynth, IntrinsicsMatchTruth) {
  const Truth t = ReadTruth();
  const CalibrateReport& r = Calibrated();
  const CameraModel& m = r.model;
  std::cout << "rms " << r.intrinsics.rms_px << " px, views " << r.summary["views_used"] << ", fx "
            << m.camera_matrix(0, 0) << " (truth " << t.k(0, 0) << "), k1 " << m.distortion[0] << " (truth "
            << t.d[0] << "), coverage " << r.intrinsics.coverage << "\n";
  EXPECT_EQ(m.image_width, t.width);
  EXPECT_EQ(m.image_height, t.height);
  EXPECT_NEAR(m.camera_matrix(0, 0), t.k(0, 0), 0.003 * t.k(0, 0));  // issue 3: fx within 0.3%
  EXPECT_NEAR(m.camera_matrix(1, 1), t.k(1, 1), 0.003 * t.k(1, 1));
  EXPECT_NEAR(m.distortion[0], t.d[0], 0.005);                        // issue 3: k1 within 0.005
}

// Lab points over a 3 m x 1.8 m field of the walking plane (z = 0), projected with the TRUE
// camera, mapped back with the calibrated one; the distances between them must agree.
TEST_P(CalibrateSynthPlane, DistancesOverThreeMetresWithinTwoMillimetres) {
  const Truth t = ReadTruth();
  const CalibrateReport& r = Calibrated(GetParam());
  ASSERT_TRUE(r.model.has_plane);
  // Centre the field on the lab point seen at the image centre.
  CameraModel truth_model;
  truth_model.camera_matrix = t.k;
  truth_model.distortion = t.d;
  const Eigen::Vector2d centre = PixelToLab(r.model, std::vector<Eigen::Vector2d>{{t.width / 2.0, t.height / 2.0}})[0];
  std::vector<cv::Point3d> obj;
  std::vector<Eigen::Vector2d> lab;
  for (double x = -1.5; x <= 1.5 + 1e-9; x += 0.25) {
    for (double y = -0.9; y <= 0.9 + 1e-9; y += 0.3) {
      lab.emplace_back(centre.x() + x, centre.y() + y);
      obj.emplace_back(lab.back().x(), lab.back().y(), 0.0);
    }
  }
  std::vector<cv::Point2d> img;
  cv::projectPoints(obj, t.rvec, t.tvec, cv::Mat(t.k), t.d, img);
  std::vector<Eigen::Vector2d> px;
  for (const auto& p : img) {
    ASSERT_TRUE(p.x >= 0 && p.x < t.width && p.y >= 0 && p.y < t.height) << "field outside the image: " << p;
    px.emplace_back(p.x, p.y);
  }
  const std::vector<Eigen::Vector2d> got = PixelToLab(r.model, px);
  double sum = 0, worst = 0, abs_sum = 0;
  int n = 0;
  for (size_t i = 0; i < lab.size(); ++i) {
    abs_sum += (got[i] - lab[i]).squaredNorm();
    for (size_t j = i + 1; j < lab.size(); ++j) {
      const double e = (got[i] - got[j]).norm() - (lab[i] - lab[j]).norm();
      sum += e * e;
      worst = std::max(worst, std::abs(e));
      ++n;
    }
  }
  const double rms_mm = 1000 * std::sqrt(sum / n);
  std::cout << "distance error over the 3 m field: RMS " << rms_mm << " mm, worst " << 1000 * worst
            << " mm; absolute position RMS " << 1000 * std::sqrt(abs_sum / lab.size()) << " mm\n";
  EXPECT_LE(rms_mm, 2.0);  // issue 3
}

// The same on the rendered markers: truth_px.csv (raw image) -> lab vs truth_m.csv.
TEST_P(CalibrateSynthPlane, MarkerTruthDistancesWithinTwoMillimetres) {
  const CalibrateReport& r = Calibrated(GetParam());
  const TimeSeries px = ReadTimeSeriesCsv(kSynth / "truth_px.csv");
  const TimeSeries m = ReadTimeSeriesCsv(kSynth / "truth_m.csv");
  ASSERT_EQ(px.rows(), m.rows());
  std::vector<Eigen::Vector2d> raw, lab;
  for (const char* name : {"shoulder", "trochanter", "condyle", "malleolus", "heel", "metatarsal"}) {
    const std::string s = name;
    const auto& u = px.Column(s + "_x_px");
    const auto& v = px.Column(s + "_y_px");
    const auto& x = m.Column(s + "_x_m");
    const auto& y = m.Column(s + "_y_m");
    const auto& visible = px.Column(s + "_visible");
    for (size_t i = 0; i < px.rows(); i += 10) {
      if (visible[i] == 1 && std::isfinite(u[i]) && std::isfinite(v[i]) && std::isfinite(x[i]) && std::isfinite(y[i])) {
        raw.emplace_back(u[i], v[i]);
        lab.emplace_back(x[i], y[i]);
      }
    }
  }
  ASSERT_GT(raw.size(), 20u);
  const std::vector<Eigen::Vector2d> got = PixelToLab(r.model, raw);
  double sum = 0, span = 0;
  int n = 0;
  for (size_t i = 0; i < lab.size(); ++i) {
    for (size_t j = i + 1; j < lab.size(); ++j) {
      const double e = (got[i] - got[j]).norm() - (lab[i] - lab[j]).norm();
      span = std::max(span, (lab[i] - lab[j]).norm());
      sum += e * e;
      ++n;
    }
  }
  const double rms_mm = 1000 * std::sqrt(sum / n);
  std::cout << ToString(GetParam()) << ": marker truth: " << raw.size() << " points spanning " << span << " m, distance RMS " << rms_mm
            << " mm\n";
  EXPECT_LE(rms_mm, 2.0);
}

INSTANTIATE_TEST_SUITE_P(Methods, CalibrateSynthPlane, ::testing::Values(PlaneMethod::kPose, PlaneMethod::kHomography),
                         [](const auto& info) { return std::string(ToString(info.param)); });

}  // namespace
}  // namespace sagitta
