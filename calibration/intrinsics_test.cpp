#include "calibration/intrinsics.h"

#include <filesystem>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "core/error.h"

namespace sagitta {
namespace {
namespace fs = std::filesystem;

const fs::path kSampleDir = fs::path(SAGITTA_TESTDATA_DIR) / "opencv_calib_left";

// OpenCV's own result for these 13 views (left_intrinsics.yml, its calibration sample with
// -w=9 -h=6 -s=0.025 -a=1, i.e. CALIB_FIX_ASPECT_RATIO).
constexpr double kRefRms = 0.3926;
constexpr double kRefFx = 535.9157, kRefFy = 535.9157, kRefCx = 342.2832, kRefCy = 235.5708;

IntrinsicsOptions SampleOptions() {
  IntrinsicsOptions o;
  o.board = ParseBoardSpec("9x6", 0.025);
  o.fix_aspect = true;
  return o;
}

void ExpectNearReference(const CameraModel& m, double rel) {
  EXPECT_NEAR(m.camera_matrix(0, 0), kRefFx, rel * kRefFx);
  EXPECT_NEAR(m.camera_matrix(1, 1), kRefFy, rel * kRefFy);
  EXPECT_NEAR(m.camera_matrix(0, 2), kRefCx, rel * kRefCx);
  EXPECT_NEAR(m.camera_matrix(1, 2), kRefCy, rel * kRefCy);
}

TEST(Intrinsics, OpenCvSampleWithTheSampleSettingsReproducesItsResult) {
  IntrinsicsOptions o = SampleOptions();
  // The sample's detector settings: findChessboardCorners + cornerSubPix with -ws=11, all
  // views kept (it has no outlier rejection).
  o.detect.detector = CornerDetector::kClassic;
  o.detect.subpix_half_window_px = 11;
  o.drop_outliers = false;
  const IntrinsicsResult r = CalibrateIntrinsics(CollectFolderViews(kSampleDir, o), kSampleDir.string(), o);
  ASSERT_EQ(r.views.size(), 13u);
  int used = 0;
  for (const ViewRecord& v : r.views) used += v.status == ViewStatus::kUsed;
  EXPECT_EQ(used, 13);
  EXPECT_NEAR(r.rms_px, kRefRms, 0.02);
  ExpectNearReference(r.model, 0.005);
  EXPECT_EQ(r.model.camera_matrix(0, 0), r.model.camera_matrix(1, 1)) << "fixed aspect ratio 1";
  ASSERT_EQ(r.model.distortion.size(), 5u);
  EXPECT_EQ(r.model.image_width, 640);
  EXPECT_EQ(r.model.image_height, 480);
}

TEST(Intrinsics, OpenCvSampleWithDefaultsAgreesWithReference) {
  // Our defaults (automatic subpixel window, outlier rejection) must agree with OpenCV's
  // calibration of the same camera within 3 standard deviations of the estimate (from
  // cv::calibrateCamera). The sample's fixed 11 px window overlaps the neighbouring corners on
  // the steep view left02 (corners 21.7 px apart), which is why that view's error is 1.2 px
  // there; with the window kept inside a square every view fits to < 0.5 px.
  IntrinsicsOptions o = SampleOptions();
  const IntrinsicsResult r = CalibrateIntrinsics(CollectFolderViews(kSampleDir, o), kSampleDir.string(), o);
  ASSERT_GE(r.std_dev.size(), 4u);
  const double sigma_f = r.std_dev[1];  // fx is tied to fy (fixed aspect ratio)
  EXPECT_NEAR(r.model.camera_matrix(0, 0), kRefFx, 3 * sigma_f);
  EXPECT_NEAR(r.model.camera_matrix(1, 1), kRefFy, 3 * sigma_f);
  EXPECT_NEAR(r.model.camera_matrix(0, 2), kRefCx, 3 * r.std_dev[2]);
  EXPECT_NEAR(r.model.camera_matrix(1, 2), kRefCy, 3 * r.std_dev[3]);
  EXPECT_LT(sigma_f, 0.005 * kRefFx) << "the estimate itself is better than 0.5%";
  EXPECT_LT(r.rms_px, kRefRms);
  for (const ViewRecord& v : r.views) {
    EXPECT_EQ(v.status, ViewStatus::kUsed) << v.name;
    EXPECT_LT(v.rms_px, 0.5) << v.name;
  }
  EXPECT_GT(r.coverage, 0.2);
  EXPECT_LT(r.coverage, 1.0);
}

TEST(Intrinsics, RationalModelHasEightCoefficients) {
  IntrinsicsOptions o = SampleOptions();
  o.model = DistortionModel::kRational;
  const IntrinsicsResult r = CalibrateIntrinsics(CollectFolderViews(kSampleDir, o), kSampleDir.string(), o);
  EXPECT_EQ(r.model.distortion.size(), 8u);
  ExpectNearReference(r.model, 0.01);
}

TEST(Intrinsics, WrongBoardSizeIsAnInputErrorNamingTheBoard) {
  IntrinsicsOptions o = SampleOptions();
  o.board = ParseBoardSpec("8x6", 0.025);
  try {
    CalibrateIntrinsics(CollectFolderViews(kSampleDir, o), kSampleDir.string(), o);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("8x6"), std::string::npos) << e.what();
  }
}

TEST(Intrinsics, PoorCoverageIsRefused) {
  IntrinsicsOptions o = SampleOptions();
  o.min_coverage = 0.95;
  EXPECT_THROW(CalibrateIntrinsics(CollectFolderViews(kSampleDir, o), kSampleDir.string(), o), ProcessingError);
}

TEST(Intrinsics, TooFewUsableViewsIsRefused) {
  IntrinsicsOptions o = SampleOptions();
  std::vector<ViewRecord> views = CollectFolderViews(kSampleDir, o);
  for (size_t i = 4; i < views.size(); ++i) views[i].status = ViewStatus::kNoBoard, views[i].detection.found = false;
  EXPECT_THROW(CalibrateIntrinsics(views, "x", o), ProcessingError);
  views.resize(1);
  EXPECT_THROW(CalibrateIntrinsics(views, "x", o), InputError);
}

fs::path TempDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("sagitta_intrinsics_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// A video of the 13 sample views, each held for 4 frames (as a slow hand-held sweep would):
// sampling must keep one frame per distinct view and calibrate like the folder does.
TEST(Intrinsics, VideoKeepsDistinctViewsAndMatchesFolder) {
  const fs::path dir = TempDir("video");
  const fs::path video = dir / "sweep.avi";
  {
    cv::VideoWriter w(video.string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10, {640, 480});
    ASSERT_TRUE(w.isOpened());
    for (const char* f : {"left01", "left02", "left03", "left04", "left05", "left06", "left07", "left08", "left09",
                          "left11", "left12", "left13", "left14"}) {
      cv::Mat img = cv::imread((kSampleDir / (std::string(f) + ".jpg")).string(), cv::IMREAD_COLOR);
      for (int k = 0; k < 4; ++k) w << img;
    }
  }
  IntrinsicsOptions o = SampleOptions();
  const std::vector<ViewRecord> views = CollectVideoViews(video, o);
  int used = 0, duplicate = 0;
  for (const ViewRecord& v : views) {
    used += v.status == ViewStatus::kUsed;
    duplicate += v.status == ViewStatus::kDuplicate;
  }
  EXPECT_EQ(views.size(), 52u) << "52 frames < 120 candidates: every frame examined";
  // 13 distinct images, but left14 (frames 48-51) is within 29 px (3.6% of the diagonal) of
  // left11 at every corner: a near-duplicate pose under the 5% rule.
  EXPECT_EQ(used, 12);
  EXPECT_EQ(duplicate, 40);
  for (const int frame : {0, 4, 8, 44}) EXPECT_EQ(views[frame].status, ViewStatus::kUsed) << frame;
  for (const int frame : {1, 2, 3, 5, 48, 49, 50, 51}) EXPECT_EQ(views[frame].status, ViewStatus::kDuplicate) << frame;
  EXPECT_EQ(views[48].name, "frame_000048");
  const IntrinsicsResult r = CalibrateIntrinsics(views, video.string(), o);
  const IntrinsicsResult f = CalibrateIntrinsics(CollectFolderViews(kSampleDir, o), kSampleDir.string(), o);
  // MJPEG re-compression moves corners by hundredths of a pixel: the results agree to well
  // within one standard deviation of the estimate.
  EXPECT_NEAR(r.model.camera_matrix(0, 0), f.model.camera_matrix(0, 0), f.std_dev[1]);
  EXPECT_NEAR(r.model.camera_matrix(0, 2), f.model.camera_matrix(0, 2), f.std_dev[2]);
  EXPECT_NEAR(r.model.camera_matrix(1, 2), f.model.camera_matrix(1, 2), f.std_dev[3]);

  // At most --max-views views, spread over the clip.
  o.max_views = 6;
  int kept = 0;
  for (const ViewRecord& v : CollectVideoViews(video, o)) kept += v.status == ViewStatus::kUsed;
  EXPECT_EQ(kept, 6);
}

TEST(Intrinsics, BlurredViewsAreSkipped) {
  const fs::path dir = TempDir("blur");
  for (const char* f : {"left01", "left03", "left04", "left05", "left06", "left07", "left08"}) {
    fs::copy_file(kSampleDir / (std::string(f) + ".jpg"), dir / (std::string(f) + ".jpg"));
  }
  cv::Mat img = cv::imread((kSampleDir / "left12.jpg").string(), cv::IMREAD_GRAYSCALE), blurred;
  cv::GaussianBlur(img, blurred, {0, 0}, 2.5);  // edge 10-90% width ~ 2.56 sigma * ... > 5 px
  cv::imwrite((dir / "left12_blurred.png").string(), blurred);
  IntrinsicsOptions o = SampleOptions();
  const std::vector<ViewRecord> views = CollectFolderViews(dir, o);
  ASSERT_EQ(views.size(), 8u);
  const ViewRecord& b = views.back();
  ASSERT_EQ(b.name, "left12_blurred.png");
  ASSERT_TRUE(b.detection.found) << "still detectable, but too blurred to trust";
  EXPECT_GT(b.detection.edge_width_px, o.max_edge_width_px);
  EXPECT_EQ(b.status, ViewStatus::kBlurred);
  for (size_t i = 0; i + 1 < views.size(); ++i) EXPECT_EQ(views[i].status, ViewStatus::kUsed) << views[i].name;
  const IntrinsicsResult r = CalibrateIntrinsics(views, dir.string(), o);
  ASSERT_FALSE(r.messages.empty());
  EXPECT_NE(r.messages[0].find("left12_blurred.png"), std::string::npos) << r.messages[0];
}

TEST(Intrinsics, BoardCoverageOfKnownQuads) {
  const BoardSpec b = ParseBoardSpec("2x2", 0.1);
  // One board covering the left half of a 400x200 image exactly.
  const std::vector<std::vector<cv::Point2f>> c = {{{0, 0}, {200, 0}, {0, 200}, {200, 200}}};
  EXPECT_NEAR(BoardCoverage(c, b, {400, 200}), 0.5, 0.015);  // rasterised at 1/4 scale
}

}  // namespace
}  // namespace sagitta
