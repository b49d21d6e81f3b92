// End-to-end checks of rendered datasets (CTest fixtures synth_default and synth_rtl_50fps,
// rendered by `sagitta synth` into <build>/testdata/): the files agree with each other, with the
// camera, with the pixels of the decoded clip, and with Winter's published numbers.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <yaml-cpp/yaml.h>

#include "core/csv.h"
#include "core/io.h"
#include "core/landmark_table.h"
#include "core/subject.h"
#include "synth/camera_model.h"
#include "synth/marker_measure.h"

namespace sagitta::synth {
namespace {
namespace fs = std::filesystem;

fs::path Dataset(const std::string& name) { return fs::path(SAGITTA_BINARY_DIR) / "testdata" / name; }

TimeSeries Read(const fs::path& p) {
  CsvReadOptions o;
  o.require_frame = p.filename() != "forces.csv";
  return ReadTimeSeriesCsv(p, o);
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

class Dataset_ : public ::testing::TestWithParam<std::string> {
 protected:
  fs::path dir() const { return Dataset(GetParam()); }
};

TEST_P(Dataset_, HasEveryFileOfTheContract) {
  for (const char* f : {"clip.mp4", "truth_px.csv", "truth_m.csv", "truth_angles.csv", "forces.csv", "subject.yml",
                        "camera_truth.yml", "calib/plane.png", "calib/plane.yml", "synth.json"}) {
    EXPECT_TRUE(fs::is_regular_file(dir() / f)) << f;
  }
  for (int i = 1; i <= 15; ++i) {
    EXPECT_TRUE(fs::is_regular_file(dir() / "calib" / "views" / Cat("view_", i < 10 ? "0" : "", i, ".png"))) << i;
  }
  const auto j = ReadJsonFile(dir() / "synth.json");
  const int fps = j["fps"];
  EXPECT_EQ(j["frames"].get<int>(), 4 * fps);
  EXPECT_EQ(Read(dir() / "truth_px.csv").rows(), std::size_t(4 * fps));
  EXPECT_NEAR(ReadSubjectYaml(dir() / "subject.yml").mass_kg, 56.7, 1e-12);
  EXPECT_DOUBLE_EQ(j["shoulder"]["distance_from_trochanter_m"].get<double>(), 0.48);
}

TEST_P(Dataset_, TruthMetresProjectToTruthPixels) {
  const CameraModel cam = ReadCameraYaml(dir() / "camera_truth.yml");
  const LandmarkTable m = ReadLandmarkCsv(dir() / "truth_m.csv");
  const LandmarkTable px = ReadLandmarkCsv(dir() / "truth_px.csv");
  ASSERT_EQ(m.unit, "m");
  ASSERT_EQ(px.unit, "px");
  double worst = 0;
  for (const auto l : kAllLandmarks) {
    const int i = LandmarkIndex(l);
    std::vector<cv::Point3d> pts;
    for (std::size_t r = 0; r < m.rows(); ++r) pts.emplace_back(m.x[i][r], m.y[i][r], 0.0);
    const auto proj = cam.Project(pts);
    for (std::size_t r = 0; r < m.rows(); ++r) {
      worst = std::max(worst, cv::norm(proj[r] - cv::Point2d(px.x[i][r], px.y[i][r])));
    }
  }
  EXPECT_LT(worst, 1e-3);
}

TEST_P(Dataset_, DecodedClipShowsMarkersAtTruthAndHidesOccludedOnes) {
  const auto j = ReadJsonFile(dir() / "synth.json");
  const TimeSeries px = Read(dir() / "truth_px.csv");
  cv::VideoCapture cap((dir() / "clip.mp4").string());
  ASSERT_TRUE(cap.isOpened());
  const double radius = 0.5 * j["markers"]["diameter_px_at_centre"].get<double>();
  const auto& ball_lab = j["distractors"]["ball_lab_m"];
  const CameraModel cam = ReadCameraYaml(dir() / "camera_truth.yml");
  const cv::Point2d ball = cam.Project(cv::Point3d(ball_lab[0], ball_lab[1], ball_lab[2]));
  cv::Mat img;
  int frame = 0, measured = 0, hidden = 0;
  std::vector<double> err;
  while (cap.read(img)) {
    ASSERT_EQ(img.cols, j["options"]["width"].get<int>());
    for (const auto l : kAllLandmarks) {
      const std::string n(LandmarkName(l));
      const cv::Point2d p(px.Column(n + "_x_px")[frame], px.Column(n + "_y_px")[frame]);
      const double covered = px.Column(n + "_covered")[frame];
      if (px.Column(n + "_visible")[frame] == 1.0 && covered == 0.0 && cv::norm(p - ball) > 6 * radius + 8) {
        const cv::Point2d c = testing::MarkerCentroid(img, p, radius + 3);
        err.push_back(cv::norm(c - p));
        EXPECT_LT(err.back(), 0.3) << "frame " << frame << " " << n;
        ++measured;
      }
      if (px.Column(n + "_visible")[frame] == 0.0 && p.x > 2 * radius && p.y > 2 * radius &&
          p.x < img.cols - 2 * radius && p.y < img.rows - 2 * radius) {
        EXPECT_LT(testing::BrightFraction(img, p, radius, 180), 0.5) << "frame " << frame << " " << n;
        ++hidden;
      }
    }
    ++frame;
  }
  EXPECT_EQ(frame, j["frames"].get<int>());
  EXPECT_GT(measured, 3 * frame);
  EXPECT_GE(hidden, 3);
  double ss = 0;
  for (double e : err) ss += e * e;
  RecordProperty("centroid_rms_px", std::to_string(std::sqrt(ss / err.size())));
  EXPECT_LT(std::sqrt(ss / err.size()), 0.15);
}

TEST_P(Dataset_, OcclusionIntervalsMatchTheVisibilityColumn) {
  const auto j = ReadJsonFile(dir() / "synth.json");
  const TimeSeries px = Read(dir() / "truth_px.csv");
  const auto& vis = px.Column("trochanter_visible");
  const auto& intervals = j["occlusion_intervals"]["trochanter"];
  ASSERT_GE(intervals.size(), 4u);  // two arm crossings per stride, ~4 strides
  const int fps = j["fps"];
  for (const auto& iv : intervals) {
    const int a = iv[0], b = iv[1];
    EXPECT_LE(b - a + 1, fps == 50 ? 6 : 3) << "occlusion [" << a << ", " << b << "] too long for the tracker";
    for (int f = a; f <= b; ++f) EXPECT_EQ(vis[f], 0.0) << f;
    if (a > 0) EXPECT_EQ(vis[a - 1], 1.0);
  }
  for (const char* other : {"shoulder", "condyle", "malleolus", "heel", "metatarsal"}) {
    EXPECT_TRUE(j["occlusion_intervals"][other].empty()) << other;
  }
}

TEST_P(Dataset_, AnglesReproduceWintersTableA4) {
  const TimeSeries a = Read(dir() / "truth_angles.csv");
  const auto [klo, khi] = std::minmax_element(a.Column("knee_flexion_deg").begin(), a.Column("knee_flexion_deg").end());
  const auto [hlo, hhi] = std::minmax_element(a.Column("hip_flexion_deg").begin(), a.Column("hip_flexion_deg").end());
  // Winter A.4 over the trial: knee -3.0 .. 67.3 deg, hip -6.2 .. 24.1 deg. Our knee uses the
  // femoral condyle -> malleolus line for the leg (A.4: fibula head), and frames are sampled at
  // 25-50 Hz, so allow 5 deg on the knee and 3 deg on the hip.
  EXPECT_NEAR(*khi, 67.3, 5.0);
  EXPECT_NEAR(*klo, -3.0, 5.0);
  EXPECT_NEAR(*hhi, 24.1, 3.0);
  EXPECT_NEAR(*hlo, -6.2, 3.0);
  // Consistency: knee = thigh - leg in every row.
  for (std::size_t r = 0; r < a.rows(); ++r) {
    EXPECT_NEAR(a.Column("knee_flexion_deg")[r], a.Column("thigh_angle_deg")[r] - a.Column("leg_angle_deg")[r], 1e-9);
  }
}

TEST_P(Dataset_, SegmentLengthsVaryLikeSkinMarkersAroundWintersMedians) {
  const LandmarkTable m = ReadLandmarkCsv(dir() / "truth_m.csv");
  auto length = [&](Landmark a, Landmark b) {
    std::vector<double> v;
    for (std::size_t r = 0; r < m.rows(); ++r) {
      v.push_back(std::hypot(m.x[LandmarkIndex(a)][r] - m.x[LandmarkIndex(b)][r],
                             m.y[LandmarkIndex(a)][r] - m.y[LandmarkIndex(b)][r]));
    }
    return v;
  };
  const auto thigh = length(Landmark::kTrochanter, Landmark::kCondyle);
  const auto leg = length(Landmark::kCondyle, Landmark::kMalleolus);
  const auto trunk = length(Landmark::kTrochanter, Landmark::kShoulder);
  EXPECT_NEAR(Median(thigh), 0.314, 0.005);
  EXPECT_NEAR(Median(leg), 0.421, 0.005);
  for (const auto* v : {&thigh, &leg}) {
    const auto [lo, hi] = std::minmax_element(v->begin(), v->end());
    EXPECT_GT(*hi - *lo, 0.004);
    EXPECT_LT(*hi - *lo, 0.04);
  }
  for (double t : trunk) EXPECT_NEAR(t, 0.48, 1e-9);
}

TEST_P(Dataset_, ForcesAreOneNearFootStanceOfWinter) {
  const auto j = ReadJsonFile(dir() / "synth.json");
  const TimeSeries f = Read(dir() / "forces.csv");
  const auto& t = f.time_s();
  const auto& fy = f.Column("fy_N");
  const auto& fx = f.Column("fx_N");
  double peak = 0, first = -1, last = -1, fx_at_min_first_half = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    peak = std::max(peak, fy[i]);
    if (fy[i] > 20.0) {
      if (first < 0) first = t[i];
      last = t[i];
    }
  }
  const double hc = j["force_plate"]["heel_contact_s"], to = j["force_plate"]["toe_off_s"];
  EXPECT_NEAR(peak, 612.1, 1.5);  // Winter A.5: Ry 612.1 N at frame 60 = 1.10 BW
  EXPECT_NEAR(t[1] - t[0], 0.001, 1e-9);
  // Above 20 N from heel contact to just before toe-off (Winter: 44.4 N at frame 69, 1 dt before TOR).
  EXPECT_NEAR(first, hc, 0.006);
  EXPECT_NEAR(last, to, 0.015);
  EXPECT_NEAR(to - hc, 42 * 1.501 / 105, 1e-6);
  // Braking first: in the walking direction fx is negative in early stance.
  const double mirror = j["walking_direction"] == "right_to_left" ? -1.0 : 1.0;
  fx_at_min_first_half = fx[static_cast<std::size_t>(std::lround((hc + 0.1) * 1000))];
  EXPECT_LT(mirror * fx_at_min_first_half, -50.0);
  // The COP is under the near foot: between the heel and metatarsal markers' x at mid-stance.
  const TimeSeries m = Read(dir() / "truth_m.csv");
  const std::size_t mid_frame = static_cast<std::size_t>(std::lround(0.5 * (hc + to) * j["fps"].get<double>()));
  const double heel = m.Column("heel_x_m")[mid_frame], met = m.Column("metatarsal_x_m")[mid_frame];
  const double cop = f.Column("cop_x_m")[static_cast<std::size_t>(std::lround(mid_frame / j["fps"].get<double>() * 1000))];
  EXPECT_GT(cop, std::min(heel, met) - 0.02);
  EXPECT_LT(cop, std::max(heel, met) + 0.02);
}

TEST_P(Dataset_, CalibrationViewsRecoverTheCamera) {
  const CameraModel cam = ReadCameraYaml(dir() / "camera_truth.yml");
  const auto j = ReadJsonFile(dir() / "synth.json");
  const double s = j["calibration"]["views"]["square_m"];
  std::vector<cv::Point3f> board;
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 9; ++c) board.emplace_back(float(c * s), float(r * s), 0.f);
  std::vector<std::vector<cv::Point3f>> obj;
  std::vector<std::vector<cv::Point2f>> img_pts;
  for (int i = 1; i <= 15; ++i) {
    const cv::Mat grey = cv::imread((dir() / "calib" / "views" / Cat("view_", i < 10 ? "0" : "", i, ".png")).string(),
                                    cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(grey.empty());
    std::vector<cv::Point2f> corners;
    ASSERT_TRUE(cv::findChessboardCornersSB(grey, cv::Size(9, 6), corners, cv::CALIB_CB_ACCURACY)) << "view " << i;
    obj.push_back(board);
    img_pts.push_back(corners);
  }
  cv::Mat k, d;
  std::vector<cv::Mat> rv, tv;
  const double rms = cv::calibrateCamera(obj, img_pts, cv::Size(cam.width, cam.height), k, d, rv, tv);
  RecordProperty("calibration_rms_px", std::to_string(rms));
  EXPECT_LT(rms, 0.2);
  // Issue 3's bars: fx within 0.3 %, k1 within 0.005.
  EXPECT_NEAR(k.at<double>(0, 0), cam.camera_matrix(0, 0), 0.003 * cam.camera_matrix(0, 0));
  EXPECT_NEAR(k.at<double>(1, 1), cam.camera_matrix(1, 1), 0.003 * cam.camera_matrix(1, 1));
  EXPECT_NEAR(d.at<double>(0), cam.distortion(0), 0.005);
}

TEST_P(Dataset_, PlaneImageShowsTheBoardWherePlaneYmlSays) {
  const CameraModel cam = ReadCameraYaml(dir() / "camera_truth.yml");
  const YAML::Node plane = YAML::LoadFile((dir() / "calib" / "plane.yml").string());
  ASSERT_EQ(plane["board"].as<std::string>(), "9x6");
  const double s = plane["square_m"].as<double>();
  const double x0 = plane["origin_m"][0].as<double>(), y0 = plane["origin_m"][1].as<double>();
  EXPECT_GE(s, 0.10);
  std::vector<cv::Point3d> lab;  // rows along +x, columns along -y, from the top-left inner corner
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 9; ++c) lab.emplace_back(x0 + c * s, y0 - r * s, 0.0);
  const auto truth = cam.Project(lab);
  const cv::Mat grey = cv::imread((dir() / "calib" / "plane.png").string(), cv::IMREAD_GRAYSCALE);
  std::vector<cv::Point2f> found;
  ASSERT_TRUE(cv::findChessboardCornersSB(grey, cv::Size(9, 6), found, cv::CALIB_CB_ACCURACY));
  // The top-left inner corner as seen in the image is the one nearest the image's top-left.
  std::size_t tl = 0;
  for (std::size_t i = 0; i < found.size(); ++i)
    if (found[i].x + found[i].y < found[tl].x + found[tl].y) tl = i;
  EXPECT_LT(cv::norm(cv::Point2d(found[tl]) - truth[0]), 0.2);
  double worst = 0;
  for (const auto& p : found) {
    double best = 1e9;
    for (const auto& q : truth) best = std::min(best, cv::norm(cv::Point2d(p) - q));
    worst = std::max(worst, best);
  }
  EXPECT_LT(worst, 0.2);
}

INSTANTIATE_TEST_SUITE_P(Fixtures, Dataset_, ::testing::Values("synth_default", "synth_rtl_50fps"));

TEST(DatasetRtl, WalksTowardMinusXInTheLab) {
  const LandmarkTable m = ReadLandmarkCsv(Dataset("synth_rtl_50fps") / "truth_m.csv");
  const int tr = LandmarkIndex(Landmark::kTrochanter);
  EXPECT_LT(m.x[tr].back() - m.x[tr].front(), -5.0);  // ~1.43 m/s for 4 s
  const LandmarkTable d = ReadLandmarkCsv(Dataset("synth_default") / "truth_m.csv");
  EXPECT_GT(d.x[tr].back() - d.x[tr].front(), 5.0);
}

TEST(DatasetDefault, ClipIsSmall) {
  EXPECT_LE(fs::file_size(Dataset("synth_default") / "clip.mp4"), 2u * 1024 * 1024);
}

}  // namespace
}  // namespace sagitta::synth
