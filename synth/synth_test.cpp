// End-to-end checks of a rendered dataset (the CTest fixture named by SAGITTA_SYNTH_FIXTURE,
// rendered by `sagitta synth` into <build>/testdata/): the files agree with each other, with the
// camera, with the pixels of the decoded clip, and with Winter's published numbers.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <string>
#include <tuple>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <yaml-cpp/yaml.h>

#include "core/csv.h"
#include "core/error.h"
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
  for (const char* f : {"clip.mp4", "truth_px.csv", "truth_m.csv", "truth_angles.csv", "truth_bone_m.csv",
                        "truth_bone_angles.csv", "forces.csv", "subject.yml",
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
  cv::Mat bgr, img;
  int frame = 0, measured = 0, hidden = 0;
  std::vector<double> err;
  while (cap.read(bgr)) {
    // Luma, as decoded at full resolution (4:2:0 chroma would tint the marker edges).
    cv::cvtColor(bgr, img, cv::COLOR_BGR2GRAY);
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
  std::cout << "[ measured ] decoded-clip centroid error rms " << std::sqrt(ss / err.size()) << " px, max "
            << *std::max_element(err.begin(), err.end()) << " px over " << measured << " marker-frames\n";
  EXPECT_LT(std::sqrt(ss / err.size()), 0.15);
}

TEST_P(Dataset_, OcclusionIntervalsMatchTheVisibilityColumn) {
  const auto j = ReadJsonFile(dir() / "synth.json");
  const TimeSeries px = Read(dir() / "truth_px.csv");
  const auto& vis = px.Column("trochanter_visible");
  const auto& intervals = j["occlusion_intervals"]["trochanter"];
  ASSERT_GE(intervals.size(), 4u);  // two arm crossings per stride, ~4 strides
  const int fps = j["fps"];
  const CameraModel cam = ReadCameraYaml(dir() / "camera_truth.yml");
  std::vector<bool> in_interval(vis.size(), false);
  for (const auto& iv : intervals) {
    const int a = iv[0], b = iv[1];
    EXPECT_LE(b - a + 1, fps == 50 ? 6 : 3) << "occlusion [" << a << ", " << b << "] too long for the tracker";
    for (int f = a; f <= b; ++f) {
      EXPECT_EQ(vis[f], 0.0) << f;
      in_interval[f] = true;
    }
  }
  // Inside the image, every hidden trochanter frame is an arm occlusion listed in synth.json.
  const auto& x = px.Column("trochanter_x_px");
  const auto& y = px.Column("trochanter_y_px");
  for (std::size_t f = 0; f < vis.size(); ++f) {
    const bool inside = x[f] > 10 && y[f] > 10 && x[f] < cam.width - 10 && y[f] < cam.height - 10;
    if (inside && vis[f] == 0.0) {
      EXPECT_TRUE(in_interval[f]) << "frame " << f;
    }
  }
  for (const char* other : {"shoulder", "condyle", "malleolus", "heel", "metatarsal"}) {
    EXPECT_TRUE(j["occlusion_intervals"][other].empty()) << other;
  }
}

class AnglesOf : public ::testing::TestWithParam<std::tuple<std::string, std::string>> {};

// Both the skin-marker angles (truth_angles.csv) and the skeleton's (truth_bone_angles.csv).
TEST_P(AnglesOf, ReproduceWintersTrial) {
  const TimeSeries a = Read(Dataset(std::get<0>(GetParam())) / std::get<1>(GetParam()));
  const auto [klo, khi] = std::minmax_element(a.Column("knee_flexion_deg").begin(), a.Column("knee_flexion_deg").end());
  const auto [hlo, hhi] = std::minmax_element(a.Column("hip_flexion_deg").begin(), a.Column("hip_flexion_deg").end());
  // Second method: the same definitions (conventions.md) applied to Winter's raw Table A.1.
  CsvReadOptions read;
  read.require_frame = true;
  const TimeSeries raw = ReadTimeSeriesCsv(std::string(SAGITTA_TESTDATA_DIR) + "/winter/winter_A1_raw_coordinates_cm.flat.csv", read);
  auto angle = [&](const char* from, const char* to, std::size_t r) {
    const std::string f(from), t(to);
    return std::atan2(raw.Column(t + "_y_cm")[r] - raw.Column(f + "_y_cm")[r],
                      raw.Column(t + "_x_cm")[r] - raw.Column(f + "_x_cm")[r]) * 180.0 / M_PI;
  };
  double raw_knee_max = -1e9, raw_knee_min = 1e9, raw_hip_max = -1e9, raw_hip_min = 1e9, fib_knee_max = -1e9;
  for (std::size_t r = 0; r < raw.rows(); ++r) {
    const double thigh = angle("knee", "hip", r);
    const double knee = thigh - angle("ankle", "knee", r), hip = thigh - angle("hip", "ribcage", r);
    raw_knee_max = std::max(raw_knee_max, knee), raw_knee_min = std::min(raw_knee_min, knee);
    raw_hip_max = std::max(raw_hip_max, hip), raw_hip_min = std::min(raw_hip_min, hip);
    fib_knee_max = std::max(fib_knee_max, thigh - angle("ankle", "fibula", r));
  }
  // Winter's A.4 knee (67.3 deg peak) uses the fibula head for the leg; with that line the raw
  // data reproduce it, and the condyle line used here peaks ~6-7 deg lower (61.2 deg).
  EXPECT_NEAR(fib_knee_max, 67.3, 1.0);
  // Ours vs the raw trial (smooth 8-harmonic stride, sampled at 25-50 Hz): 2.5 deg.
  EXPECT_NEAR(*khi, raw_knee_max, 2.5);
  EXPECT_NEAR(*klo, raw_knee_min, 2.5);
  EXPECT_GT(*khi, 58.0);
  // Hip: A.4 gives -6.2 .. 24.1 deg (same definition: thigh - HAT, HAT along hip -> rib cage).
  EXPECT_NEAR(*hhi, 24.1, 2.0);
  EXPECT_NEAR(*hlo, -6.2, 2.0);
  EXPECT_NEAR(*hhi, raw_hip_max, 2.0);
  EXPECT_NEAR(*hlo, raw_hip_min, 2.0);
  // Consistency of the columns in every row.
  for (std::size_t r = 0; r < a.rows(); ++r) {
    EXPECT_NEAR(a.Column("knee_flexion_deg")[r], a.Column("thigh_angle_deg")[r] - a.Column("leg_angle_deg")[r], 1e-9);
    EXPECT_NEAR(a.Column("hip_flexion_deg")[r], a.Column("thigh_angle_deg")[r] - a.Column("hat_angle_deg")[r], 1e-9);
    EXPECT_NEAR(a.Column("ankle_dorsiflexion_deg")[r],
                a.Column("foot_angle_deg")[r] - a.Column("leg_angle_deg")[r] + 90.0, 1e-9);
  }
}

INSTANTIATE_TEST_SUITE_P(Fixture, AnglesOf,
                         ::testing::Combine(::testing::Values(SAGITTA_SYNTH_FIXTURE),
                                            ::testing::Values("truth_angles.csv", "truth_bone_angles.csv")));

// The skeleton is rigid at Winter's median lengths; the skin markers are the bones plus the
// documented artefact (synth.json skin_artefact): bounded by its peak, present, about zero mean.
TEST_P(Dataset_, BonesAreRigidAndSkinMarkersCarryTheDocumentedArtefact) {
  const LandmarkTable m = ReadLandmarkCsv(dir() / "truth_m.csv");
  const LandmarkTable b = ReadLandmarkCsv(dir() / "truth_bone_m.csv");
  ASSERT_EQ(m.rows(), b.rows());
  auto length = [](const LandmarkTable& t, Landmark p, Landmark q) {
    std::vector<double> v;
    for (std::size_t r = 0; r < t.rows(); ++r) {
      v.push_back(std::hypot(t.x[LandmarkIndex(p)][r] - t.x[LandmarkIndex(q)][r],
                             t.y[LandmarkIndex(p)][r] - t.y[LandmarkIndex(q)][r]));
    }
    return v;
  };
  const auto j = ReadJsonFile(dir() / "synth.json");
  const std::vector<std::tuple<Landmark, Landmark, const char*>> segments = {
      {Landmark::kTrochanter, Landmark::kShoulder, "hat_m"},
      {Landmark::kTrochanter, Landmark::kCondyle, "thigh_m"},
      {Landmark::kCondyle, Landmark::kMalleolus, "leg_m"},
      {Landmark::kMalleolus, Landmark::kHeel, "heel_m"},
      {Landmark::kMalleolus, Landmark::kMetatarsal, "metatarsal_m"},
      {Landmark::kHeel, Landmark::kMetatarsal, nullptr}};
  for (const auto& [p, q, key] : segments) {
    const auto bone = length(b, p, q);
    for (double v : bone) {
      ASSERT_NEAR(v, bone.front(), 1e-9) << LandmarkName(p) << "-" << LandmarkName(q);
    }
    if (key != nullptr) {
      EXPECT_NEAR(bone.front(), j["skeleton"][key].get<double>(), 1e-9) << key;
    }
    // The skin markers' median distances stay within 1 mm of the bone lengths (the artefact is
    // about zero mean).
    const auto skin = length(m, p, q);
    EXPECT_NEAR(Median(skin), bone.front(), 0.001) << LandmarkName(p) << "-" << LandmarkName(q);
  }
  // Winter's medians (testdata/winter README: thigh 0.314 m, leg 0.421 m).
  EXPECT_NEAR(j["skeleton"]["thigh_m"].get<double>(), 0.314, 0.002);
  EXPECT_NEAR(j["skeleton"]["leg_m"].get<double>(), 0.421, 0.002);
  EXPECT_DOUBLE_EQ(j["skeleton"]["hat_m"].get<double>(), 0.48);
  // Artefact = skin - bone: never beyond its documented peak, reaching at least half of it, and
  // its clip mean (4 s, ~4 strides, not a whole number) within a third of the peak.
  for (Landmark l : kAllLandmarks) {
    const auto& a = j["skin_artefact"]["markers"][std::string(LandmarkName(l))];
    const double peak = std::hypot(a["axial_peak_m"].get<double>(), a["normal_peak_m"].get<double>());
    double max_d = 0.0, mx = 0.0, my = 0.0;
    const int i = LandmarkIndex(l);
    for (std::size_t r = 0; r < m.rows(); ++r) {
      const double dx = m.x[i][r] - b.x[i][r], dy = m.y[i][r] - b.y[i][r];
      max_d = std::max(max_d, std::hypot(dx, dy));
      mx += dx / m.rows();
      my += dy / m.rows();
    }
    std::cout << LandmarkName(l) << ": artefact max " << 1e3 * max_d << " mm (peak " << 1e3 * peak
              << "), clip mean " << 1e3 * std::hypot(mx, my) << " mm\n";
    EXPECT_LE(max_d, peak * (1.0 + 1e-5)) << LandmarkName(l);
    EXPECT_GE(max_d, 0.5 * peak) << LandmarkName(l);
    EXPECT_LE(std::hypot(mx, my), peak / 3.0) << LandmarkName(l);
  }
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
  // Winter's Ry ramps 0 -> 87.1 N from frame 27 to HCR (28) and 44.4 -> 0 N from frame 69 to
  // TOR (70); with linear interpolation, fy > 20 N starts 0.77 dt before heel contact and ends
  // 0.45 dt before toe-off.
  const double dt = 1.501 / 105;
  EXPECT_NEAR(first, hc - dt * (1.0 - 20.0 / 87.1), 0.0015);
  EXPECT_NEAR(last, to - dt * 20.0 / 44.4, 0.0015);
  EXPECT_NEAR(to - hc, 42 * dt, 1e-6);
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

INSTANTIATE_TEST_SUITE_P(Fixture, Dataset_, ::testing::Values(SAGITTA_SYNTH_FIXTURE));

TEST_P(Dataset_, WalksInItsDirection) {
  const auto j = ReadJsonFile(dir() / "synth.json");
  const LandmarkTable m = ReadLandmarkCsv(dir() / "truth_m.csv");
  const int tr = LandmarkIndex(Landmark::kTrochanter);
  const double mirror = j["walking_direction"] == "right_to_left" ? -1.0 : 1.0;
  EXPECT_EQ(j["walking_direction"].get<std::string>(),
            std::string(SAGITTA_SYNTH_FIXTURE) == "synth_rtl_50fps" ? "right_to_left" : "left_to_right");
  // ~1.43 m/s for 4 s, toward +x (ltr) or -x (rtl) in the lab.
  EXPECT_NEAR(mirror * (m.x[tr].back() - m.x[tr].front()) / (m.time_s.back() - m.time_s.front()), 1.43, 0.05);
}

#if defined(SAGITTA_SYNTH_DEFAULT_FIXTURE)
// The views depend on the camera (the same for every clip of a size) and the noise seed only:
// checked on the default clip (15 board detections are the slow part).
TEST(DatasetDefault, CalibrationViewsRecoverTheCamera) {
  const fs::path dir = Dataset("synth_default");
  const CameraModel cam = ReadCameraYaml(dir / "camera_truth.yml");
  const auto j = ReadJsonFile(dir / "synth.json");
  const double s = j["calibration"]["views"]["square_m"];
  std::vector<cv::Point3f> board;
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 9; ++c) board.emplace_back(float(c * s), float(r * s), 0.f);
  std::vector<std::vector<cv::Point3f>> obj;
  std::vector<std::vector<cv::Point2f>> img_pts;
  for (int i = 1; i <= 15; ++i) {
    const cv::Mat grey = cv::imread((dir / "calib" / "views" / Cat("view_", i < 10 ? "0" : "", i, ".png")).string(),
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
  std::cout << "[ measured ] calibrateCamera rms " << rms << " px, fx " << k.at<double>(0, 0) << " (truth "
            << cam.camera_matrix(0, 0) << "), k1 " << d.at<double>(0) << " (truth " << cam.distortion(0) << ")\n";
  EXPECT_LT(rms, 0.2);
  // Issue 3's bars: fx within 0.3 %, k1 within 0.005.
  EXPECT_NEAR(k.at<double>(0, 0), cam.camera_matrix(0, 0), 0.003 * cam.camera_matrix(0, 0));
  EXPECT_NEAR(k.at<double>(1, 1), cam.camera_matrix(1, 1), 0.003 * cam.camera_matrix(1, 1));
  EXPECT_NEAR(d.at<double>(0), cam.distortion(0), 0.005);
}

TEST(DatasetDefault, ClipIsSmall) {
  EXPECT_LE(fs::file_size(Dataset("synth_default") / "clip.mp4"), 2u * 1024 * 1024);
}

#endif  // SAGITTA_SYNTH_DEFAULT_FIXTURE

}  // namespace
}  // namespace sagitta::synth
