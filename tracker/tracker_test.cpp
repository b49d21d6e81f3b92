// End-to-end tracking on small rendered clips whose marker centres are known exactly
// (tracker/test_clip.h). The synthetic walking clips of `sagitta synth` are used in
// tracker_synth_test.cpp.
#include "tracker/tracker.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "core/csv.h"
#include "core/error.h"
#include "tracker/test_clip.h"
#include "tracker/track_score.h"

namespace sagitta {
namespace {
namespace fs = std::filesystem;

// The walker's truth as synth's truth_px.csv would hold it (the trochanter hidden under its
// occluder), for the one scoring helper (tracker/track_score.h).
TimeSeries TruthTable(const std::vector<testclip::WalkerFrame>& truth, double fps) {
  std::vector<double> t;
  std::vector<long long> f;
  for (size_t k = 0; k < truth.size(); ++k) t.push_back(k / fps), f.push_back(static_cast<long long>(k));
  TimeSeries ts(t, f);
  for (Landmark l : kAllLandmarks) {
    const int i = LandmarkIndex(l);
    std::vector<double> x, y, vis;
    for (const testclip::WalkerFrame& w : truth) {
      x.push_back(w.p[i].x);
      y.push_back(w.p[i].y);
      vis.push_back(l == Landmark::kTrochanter && w.trochanter_hidden ? 0.0 : 1.0);
    }
    ts.AddColumn(LandmarkColumnX(l, "px"), x);
    ts.AddColumn(LandmarkColumnY(l, "px"), y);
    ts.AddColumn(std::string(LandmarkName(l)) + "_visible", vis);
  }
  return ts;
}

TrackScore Score(const TrackResult& r, const std::vector<testclip::WalkerFrame>& truth, double fps) {
  for (const TrackedFrame& f : r.frames) EXPECT_NEAR(f.time_s, f.frame / fps, 1e-6);
  return ScoreTrack(TrackTable(r), TruthTable(truth, fps));
}

class TrackerClip : public ::testing::TestWithParam<bool> {};

TEST_P(TrackerClip, TracksRenderedWalkerAgainstTruth) {
  testclip::WalkerOptions o;
  o.right_to_left = GetParam();
  o.hide_from_s = 1.2;
  o.hide_to_s = 1.37;  // 5 frames at 25 fps
  const fs::path clip = fs::path(::testing::TempDir()) / (o.right_to_left ? "walker_rtl.mp4" : "walker_ltr.mp4");
  const auto truth = testclip::WriteWalkerClip(clip, o);
  const TrackResult r = TrackVideo(clip, TrackOptions{});
  ASSERT_EQ(r.frames.size(), truth.size());
  EXPECT_EQ(r.right_to_left, o.right_to_left);
  ASSERT_EQ(r.static_blobs.size(), 1u);  // the static disc (the stripe is not round)
  EXPECT_NEAR(r.static_blobs[0].x, o.size.width * 0.5 + 0.3, 0.5);
  const TrackScore s = Score(r, truth, o.fps);
  EXPECT_EQ(s.swapped, 0);
  EXPECT_EQ(s.hidden_tracked, 0);
  EXPECT_LE(s.rms_px, 0.3);
  EXPECT_LE(s.max_px, 1.5);
  EXPECT_GE(s.tracked_fraction, 0.995);
  EXPECT_EQ(s.filled, 5);  // the 5 hidden trochanter frames, bridged
  EXPECT_EQ(s.per_landmark[LandmarkIndex(Landmark::kTrochanter)].filled, 5);
  EXPECT_LE(s.rms_filled_px, 2.0);
}

INSTANTIATE_TEST_SUITE_P(BothDirections, TrackerClip, ::testing::Values(false, true));

// A gap longer than max_gap_frames stays missing: never a silent invention.
TEST(Tracker, LongGapStaysLost) {
  testclip::WalkerOptions o;
  o.hide_from_s = 1.0;
  o.hide_to_s = 1.45;  // 12 frames
  const fs::path clip = fs::path(::testing::TempDir()) / "walker_longgap.mp4";
  const auto truth = testclip::WriteWalkerClip(clip, o);
  const TrackResult r = TrackVideo(clip, TrackOptions{});
  int lost = 0;
  for (const TrackedFrame& f : r.frames) {
    const TrackedPoint& p = f.points[1];
    if (truth[f.frame].trochanter_hidden) {
      EXPECT_EQ(p.status, MarkerStatus::kLost) << f.frame;
      EXPECT_TRUE(std::isnan(p.p.x));
      ++lost;
    }
  }
  EXPECT_EQ(lost, 12);
  // Re-acquired after the gap.
  const TrackScore s = Score(r, truth, o.fps);
  EXPECT_GE(s.tracked_fraction, 0.995);
}

// A pass that cannot be tracked a second time from another labelling (too short after its own)
// rests on one labelling: the verdict is at best `review`, and says why.
TEST(Tracker, APassNotCheckedBothWaysIsReviewNotOk) {
  testclip::WalkerOptions o;
  o.duration_s = 1.0;
  const fs::path clip = fs::path(::testing::TempDir()) / "walker_short.mp4";
  const auto truth = testclip::WriteWalkerClip(clip, o);
  const TrackResult r = TrackVideo(clip, TrackOptions{});
  ASSERT_EQ(r.passes.size(), 1u);
  EXPECT_FALSE(r.passes[0].both_ways.checked) << r.passes[0].both_ways.note;
  EXPECT_NE(r.verdict, TrackVerdict::kOk);
  bool said = false;
  for (const std::string& why : r.verdict_reasons) said |= why.find("pass 1 not tracked both ways") != std::string::npos;
  EXPECT_TRUE(said);
  // The positions themselves are right: the verdict is about what confirms them.
  const TrackScore s = Score(r, truth, o.fps);
  EXPECT_EQ(s.swapped, 0);
  EXPECT_LE(s.max_px, 1.5);
}

TEST(Tracker, TooFewOrNoMarkersAreProcessingErrors) {
  testclip::WalkerOptions o;
  o.duration_s = 1.6;
  o.markers = 3;
  const fs::path three = fs::path(::testing::TempDir()) / "walker3.mp4";
  testclip::WriteWalkerClip(three, o);
  try {
    TrackVideo(three, TrackOptions{});
    ADD_FAILURE() << "no error";
  } catch (const ProcessingError& e) {
    EXPECT_NE(std::string(e.what()).find("at most 3 moving markers"), std::string::npos) << e.what();
  }
  o.markers = 0;
  o.static_distractor = false;
  o.stripe = false;
  const fs::path none = fs::path(::testing::TempDir()) / "walker0.mp4";
  testclip::WriteWalkerClip(none, o);
  try {
    TrackVideo(none, TrackOptions{});
    ADD_FAILURE() << "no error";
  } catch (const ProcessingError& e) {
    EXPECT_NE(std::string(e.what()).find("no markers found"), std::string::npos) << e.what();
  }
}

// Labels from a user's one-row CSV (deliberately 8 px off) start the tracking in that frame.
// No shoulder marker (on a shirt as bright as itself it does not stand out): the six cannot be
// labelled, so the other five are tracked without it, and the result says so.
TEST(Tracker, WithoutAShoulderMarkerTheOtherFiveAreTrackedAndTheResultSaysSo) {
  testclip::WalkerOptions o;
  o.shoulder = false;
  const fs::path clip = fs::path(::testing::TempDir()) / "walker_no_shoulder.mp4";
  const auto truth = testclip::WriteWalkerClip(clip, o);
  const TrackResult r = TrackVideo(clip, TrackOptions{});
  const int s = LandmarkIndex(Landmark::kShoulder);
  EXPECT_FALSE(r.landmarks[s]);
  EXPECT_TRUE(r.landmarks_not_found[s]);
  EXPECT_EQ(LandmarkCount(r.landmarks), 5);
  EXPECT_NE(r.verdict, TrackVerdict::kOk);
  ASSERT_FALSE(r.verdict_reasons.empty());
  EXPECT_EQ(r.verdict_reasons.front(), kShoulderNotFound);
  EXPECT_EQ(TrackWarnings(r).size(), 1u);
  const TrackScore score = Score(r, truth, o.fps);
  EXPECT_EQ(score.missing_landmarks, std::vector<std::string>{"shoulder"});
  EXPECT_EQ(score.swapped, 0);
  EXPECT_EQ(score.wrong_tracked, 0);
  EXPECT_LE(score.rms_px, 0.3);
  EXPECT_GE(score.tracked_fraction, 0.99);
  // A set the user chose is not changed behind their back: asked for a subset, no second try.
  TrackOptions subset;
  subset.landmarks = ParseLandmarkSet("shoulder,trochanter,condyle,malleolus");
  EXPECT_THROW(TrackVideo(clip, subset), ProcessingError);
}

TEST(Tracker, UserLabelsOverrideAutomaticLabelling) {
  testclip::WalkerOptions o;
  o.duration_s = 2.0;
  const fs::path clip = fs::path(::testing::TempDir()) / "walker_user.mp4";
  const auto truth = testclip::WriteWalkerClip(clip, o);
  const fs::path csv = fs::path(::testing::TempDir()) / "labels.csv";
  {
    std::ofstream out(csv);
    out << "frame,time_s";
    for (Landmark l : kAllLandmarks) out << "," << LandmarkName(l) << "_x_px," << LandmarkName(l) << "_y_px";
    out << "\n30,1.2";
    for (int l = 0; l < kNumLandmarks; ++l) out << "," << truth[30].p[l].x + 6 << "," << truth[30].p[l].y - 5;
    out << "\n";
  }
  TrackOptions opt;
  opt.labels_csv = csv;
  const TrackResult r = TrackVideo(clip, opt);
  EXPECT_TRUE(r.labels_from_user);
  EXPECT_EQ(r.label_frame, 30);
  const TrackScore s = Score(r, truth, o.fps);
  EXPECT_EQ(s.swapped, 0);
  EXPECT_GE(s.tracked_fraction, 0.995);
  // A label far from any marker is an input error naming the landmark.
  {
    std::ofstream out(csv);
    out << "frame,time_s";
    for (Landmark l : kAllLandmarks) out << "," << LandmarkName(l) << "_x_px," << LandmarkName(l) << "_y_px";
    out << "\n30,1.2";
    for (int l = 0; l < kNumLandmarks; ++l) out << "," << (l == 4 ? 5.0 : truth[30].p[l].x) << "," << truth[30].p[l].y;
    out << "\n";
  }
  EXPECT_THROW(TrackVideo(clip, opt), InputError);
}

TEST(Tracker, WritesContractFiles) {
  testclip::WalkerOptions o;
  o.duration_s = 1.6;
  const fs::path clip = fs::path(::testing::TempDir()) / "walker_out.mp4";
  testclip::WriteWalkerClip(clip, o);
  const TrackResult r = TrackVideo(clip, TrackOptions{});
  const fs::path dir = fs::path(::testing::TempDir()) / "track_out";
  WriteTrackOutputs(dir, r, TrackOptions{});
  CsvReadOptions ro;
  ro.require_frame = true;
  const TimeSeries ts = ReadTimeSeriesCsv(dir / "landmarks_px.csv", ro);
  EXPECT_EQ(ts.rows(), r.frames.size());
  for (Landmark l : kAllLandmarks) {
    EXPECT_TRUE(ts.Has(std::string(LandmarkName(l)) + "_x_px"));
    EXPECT_TRUE(ts.IsText(std::string(LandmarkName(l)) + "_status"));
    EXPECT_TRUE(ts.Has(std::string(LandmarkName(l)) + "_confidence"));
  }
  EXPECT_TRUE(fs::exists(dir / "track.json"));
  OverlayOptions ov;
  ov.every_n = 10;
  WriteOverlays(r, TrackOptions{}, ov, dir / "overlays");
  int jpgs = 0;
  for (const auto& e : fs::directory_iterator(dir / "overlays")) jpgs += e.path().extension() == ".jpg";
  EXPECT_EQ(jpgs, (static_cast<int>(r.frames.size()) + 9) / 10);
  EXPECT_TRUE(fs::exists(dir / "overlays" / "frame_000010_t0000.400s.jpg"));
  // The overlay video holds every tracked frame at the tracking rate, in order: its frame 10 is the
  // picture of overlay image 10 (JPEG and H.264 each lose a few grey levels) and the closest to it.
  cv::VideoCapture cap((dir / "overlays" / "overlay.mp4").string(), cv::CAP_FFMPEG);
  ASSERT_TRUE(cap.isOpened());
  EXPECT_NEAR(cap.get(cv::CAP_PROP_FPS), r.rate_hz, 1e-6);
  const cv::Mat jpg = cv::imread((dir / "overlays" / "frame_000010_t0000.400s.jpg").string());
  cv::Mat img;
  size_t frames = 0, closest = 0;
  double closest_diff = 1e9;
  while (cap.read(img)) {
    ASSERT_EQ(jpg.size(), img.size());
    cv::Mat diff;
    cv::absdiff(jpg, img, diff);
    const cv::Scalar m = cv::mean(diff);
    const double d = (m[0] + m[1] + m[2]) / 3;
    if (d < closest_diff) closest_diff = d, closest = frames;
    ++frames;
  }
  EXPECT_EQ(closest, 10u);
  EXPECT_LT(closest_diff, 5.0);
  EXPECT_EQ(frames, r.frames.size());
}

// The second run without the shoulder against the six (FiveLabelledOnTheSixsShoulder): hand-made
// results of 20 frames with the six's shoulder at y = 100 and trochanter at y = 300.
TrackResult SixWithATrunk(bool trunk_judged) {
  TrackResult six;
  six.mean_marker_radius_px = 4.0;
  TrackPass p;
  p.trunk_swing.judged = trunk_judged;
  p.trunk_swing.trunk_swing_deg = 16.0;
  six.passes.push_back(p);
  for (int k = 0; k < 20; ++k) {
    TrackedFrame f;
    f.pass = 0;
    f.frame = 100 + k;
    f.points[LandmarkIndex(Landmark::kShoulder)] = {cv::Point2d(200 + k, 100), MarkerStatus::kTracked, 0.9};
    f.points[LandmarkIndex(Landmark::kTrochanter)] = {cv::Point2d(200 + k, 300), MarkerStatus::kTracked, 0.9};
    six.frames.push_back(f);
  }
  return six;
}

// A five whose trochanter is at height y (+ 1 px) in `frames` frames from frame 100.
TrackResult FiveWithTrochanterAt(double y, int frames) {
  TrackResult five;
  for (int k = 0; k < frames; ++k) {
    TrackedFrame f;
    f.pass = 0;
    f.frame = 100 + k;
    f.points[LandmarkIndex(Landmark::kTrochanter)] = {cv::Point2d(200 + k, y + 1), MarkerStatus::kTracked, 0.9};
    five.frames.push_back(f);
  }
  return five;
}

TEST(Tracker, AFiveLabelledOnTheSixsShoulderIsTold) {
  // On the six's shoulder: one marker up.
  EXPECT_TRUE(FiveLabelledOnTheSixsShoulder(SixWithATrunk(true), FiveWithTrochanterAt(100, 20)));
  // On the six's trochanter: the same labelling.
  EXPECT_FALSE(FiveLabelledOnTheSixsShoulder(SixWithATrunk(true), FiveWithTrochanterAt(300, 20)));
  // Elsewhere (neither): no evidence of a shift.
  EXPECT_FALSE(FiveLabelledOnTheSixsShoulder(SixWithATrunk(true), FiveWithTrochanterAt(200, 20)));
  // Too few frames in common.
  EXPECT_FALSE(FiveLabelledOnTheSixsShoulder(SixWithATrunk(true), FiveWithTrochanterAt(100, 4)));
  EXPECT_TRUE(FiveLabelledOnTheSixsShoulder(SixWithATrunk(true), FiveWithTrochanterAt(100, 5)));
  // The six's trunk line not judged (or swinging like a thigh): the six's shoulder is not shown
  // to be a shoulder, so the five is not refused on it.
  EXPECT_FALSE(FiveLabelledOnTheSixsShoulder(SixWithATrunk(false), FiveWithTrochanterAt(100, 20)));
  TrackResult thigh_like = SixWithATrunk(true);
  thigh_like.passes[0].trunk_swing.implausible = true;
  EXPECT_FALSE(FiveLabelledOnTheSixsShoulder(thigh_like, FiveWithTrochanterAt(100, 20)));
}

}  // namespace
}  // namespace sagitta
