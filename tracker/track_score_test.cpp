// ScoreTrack on hand-made truth and tracker tables whose errors are known exactly: RMS, max,
// tracked fraction, wrong-but-tracked, swaps, hidden-but-tracked, the unblurred / streak split
// and the acquisition delay; and FailedBars' verdicts.
#include "tracker/track_score.h"

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "core/error.h"

namespace sagitta {
namespace {

constexpr int kFrames = 10;  // 10 frames at 10 Hz

// Truth: landmark i at x = 100 i + frame, y = 50, all visible from frame 2 on (frames 0, 1: the
// metatarsal is hidden), streaks 0 px except the heel (5 px).
TimeSeries Truth() {
  std::vector<double> t;
  std::vector<long long> f;
  for (int k = 0; k < kFrames; ++k) t.push_back(0.1 * k), f.push_back(k);
  TimeSeries ts(t, f);
  for (Landmark l : kAllLandmarks) {
    const int i = LandmarkIndex(l);
    std::vector<double> x, y, vis, streak;
    for (int k = 0; k < kFrames; ++k) {
      x.push_back(100.0 * i + k);
      y.push_back(50.0);
      vis.push_back(l == Landmark::kMetatarsal && k < 2 ? 0.0 : 1.0);
      streak.push_back(l == Landmark::kHeel ? 5.0 : 0.0);
    }
    const std::string n(LandmarkName(l));
    ts.AddColumn(LandmarkColumnX(l, "px"), x);
    ts.AddColumn(LandmarkColumnY(l, "px"), y);
    ts.AddColumn(n + "_visible", vis);
    ts.AddColumn(n + "_streak_px", streak);
  }
  return ts;
}

struct Edit {
  Landmark l;
  int frame;
  double dx, dy;
  const char* status;
};

// The tracker output: truth + 0.1 px in x everywhere (all tracked), then the edits.
TimeSeries Tracked(const std::vector<Edit>& edits, int first_frame = 0) {
  std::vector<double> t;
  std::vector<long long> f;
  for (int k = first_frame; k < kFrames; ++k) t.push_back(0.1 * k), f.push_back(k);
  TimeSeries ts(t, f);
  for (Landmark l : kAllLandmarks) {
    const int i = LandmarkIndex(l);
    std::vector<double> x, y;
    std::vector<std::string> st;
    for (int k = first_frame; k < kFrames; ++k) {
      double dx = 0.1, dy = 0.0;
      std::string s = "tracked";
      for (const Edit& e : edits) {
        if (e.l == l && e.frame == k) dx = e.dx, dy = e.dy, s = e.status;
      }
      x.push_back(s == "lost" ? std::nan("") : 100.0 * i + k + dx);
      y.push_back(s == "lost" ? std::nan("") : 50.0 + dy);
      st.push_back(s);
    }
    ts.AddColumn(LandmarkColumnX(l, "px"), x);
    ts.AddColumn(LandmarkColumnY(l, "px"), y);
    ts.AddTextColumn(std::string(LandmarkName(l)) + "_status", st);
  }
  return ts;
}

TEST(TrackScore, PerfectButOffsetTrackIsScoredExactly) {
  const TrackScore s = ScoreTrack(Tracked({}), Truth());
  EXPECT_EQ(s.frames_scored, kFrames);
  EXPECT_EQ(s.visible, 6 * kFrames - 2);
  EXPECT_EQ(s.tracked, s.visible);
  EXPECT_DOUBLE_EQ(s.tracked_fraction, 1.0);
  EXPECT_NEAR(s.rms_px, 0.1, 1e-12);
  EXPECT_NEAR(s.max_px, 0.1, 1e-12);
  EXPECT_EQ(s.streaks, kFrames);  // the heel
  EXPECT_EQ(s.unblurred, s.tracked - kFrames);
  EXPECT_EQ(s.hidden_tracked, 2);  // the metatarsal reported tracked while hidden (0.1 px off)
  EXPECT_EQ(s.wrong_tracked, 0);
  EXPECT_EQ(s.swapped, 0);
  EXPECT_NEAR(s.fully_in_view_s, 0.2, 1e-12);
  EXPECT_NEAR(s.acquired_s, 0.2, 1e-12);
  EXPECT_NEAR(s.acquisition_delay_s, 0.0, 1e-12);
  EXPECT_TRUE(FailedBars(s).empty());
}

TEST(TrackScore, CountsWrongSwapsLostAndSplitsStreaks) {
  using L = Landmark;
  const std::vector<Edit> edits = {
      {L::kCondyle, 3, 4.0, 0.0, "tracked"},      // 4 px off: wrong but tracked (and nearer no one)
      {L::kCondyle, 4, 0.0, 0.0, "lost"},         // lost: not tracked, not wrong
      {L::kHeel, 5, 0.0, 3.0, "filled"},          // filled: not tracked
      {L::kShoulder, 6, 100.0, 0.0, "tracked"},   // on the trochanter's truth: a swap (and wrong)
      {L::kTrochanter, 6, -100.0, 0.0, "tracked"},  // ... and back: the other half of the swap
      {L::kShoulder, 7, 100.0, 0.0, "tracked"},   // still swapped: same event
      {L::kTrochanter, 7, -100.0, 0.0, "tracked"},
      {L::kHeel, 8, 0.6, 0.8, "tracked"},         // streak marker 1 px off
  };
  const TrackScore s = ScoreTrack(Tracked(edits), Truth());
  EXPECT_EQ(s.visible, 58);
  EXPECT_EQ(s.tracked, 56);
  EXPECT_NEAR(s.tracked_fraction, 56.0 / 58.0, 1e-12);
  EXPECT_EQ(s.wrong_tracked, 1 + 4);
  EXPECT_EQ(s.swapped, 4);
  EXPECT_EQ(s.swap_events, 2);  // one run of frames per swapped landmark
  EXPECT_NEAR(s.max_px, 100.0, 1e-9);
  EXPECT_EQ(s.per_landmark[LandmarkIndex(L::kCondyle)].tracked, kFrames - 1);
  EXPECT_NEAR(s.per_landmark[LandmarkIndex(L::kCondyle)].max_px, 4.0, 1e-9);
  // Streaks: heel frames tracked 8 (0.1 px) + frame 8 (1 px); frame 5 filled.
  EXPECT_EQ(s.streaks, kFrames - 1);
  EXPECT_NEAR(s.rms_streak_px, std::sqrt((8 * 0.01 + 1.0) / 9.0), 1e-12);
  // The filled heel of frame 5: 3 px from its truth (an edit replaces the 0.1 px base offset).
  EXPECT_EQ(s.filled, 1);
  EXPECT_EQ(s.per_landmark[LandmarkIndex(L::kHeel)].filled, 1);
  EXPECT_NEAR(s.rms_filled_px, 3.0, 1e-12);
  EXPECT_NEAR(s.max_filled_px, 3.0, 1e-12);
  // Acquired at frame 2 (all visible, all within 3 px).
  EXPECT_NEAR(s.acquired_s, 0.2, 1e-12);
  const auto failed = FailedBars(s);
  ASSERT_EQ(failed.size(), 4u) << ::testing::PrintToString(failed);  // swaps, wrong, tracked %, RMS
  EXPECT_EQ(failed[0].rfind("swaps 2", 0), 0u) << failed[0];
}

TEST(TrackScore, AcquisitionDelayIsFromFullyInViewToAllVisibleTracked) {
  using L = Landmark;
  std::vector<Edit> edits;
  for (int k = 0; k < 6; ++k) edits.push_back({L::kMalleolus, k, 0.0, 0.0, "lost"});
  const TrackScore s = ScoreTrack(Tracked(edits), Truth());
  EXPECT_NEAR(s.fully_in_view_s, 0.2, 1e-12);
  EXPECT_NEAR(s.acquired_s, 0.6, 1e-12);
  EXPECT_NEAR(s.acquisition_delay_s, 0.4, 1e-12);
  EXPECT_TRUE(FailedBars(s, {0.5, 0.3, 0.5, 1.0}).empty());
  ASSERT_EQ(FailedBars(s, {0.5, 0.3, 0.5, 0.3}).size(), 1u);
  // Never tracked: never acquired.
  std::vector<Edit> never;
  for (int k = 0; k < kFrames; ++k) never.push_back({L::kMalleolus, k, 0.0, 0.0, "lost"});
  const TrackScore n = ScoreTrack(Tracked(never), Truth());
  EXPECT_FALSE(std::isfinite(n.acquisition_delay_s));
}

TEST(TrackScore, ScoresOnlyCommonFramesAndRejectsDisjointOnes) {
  const TrackScore s = ScoreTrack(Tracked({}, 5), Truth());
  EXPECT_EQ(s.frames_scored, 5);
  EXPECT_EQ(s.visible, 30);
  EXPECT_NEAR(s.fully_in_view_s, 0.5, 1e-12);
  std::vector<double> t = {5.0};
  std::vector<long long> f = {50};
  TimeSeries other(t, f);
  EXPECT_THROW(ScoreTrack(other, Truth()), InputError);
}

// MarkerContrastInVideo on a clip drawn with known contrasts (grey background 100; markers of
// radius 4 px): +100, +5 and -20 grey levels in all channels, a saturated red disc (min channel
// -60, chroma +180), and two markers drawn only in the frames where truth says they are hidden or
// covered (those frames must not be sampled: contrast 0).
TEST(MarkerContrast, MeasuresEachMarkerAgainstItsSurroundingsOnlyWhereVisible) {
  const std::filesystem::path dir = std::filesystem::path(::testing::TempDir()) / "marker_contrast";
  std::filesystem::create_directories(dir);
  const std::filesystem::path clip = dir / "clip.mp4";
  const int n = 12;
  const cv::Size size(320, 240);
  {
    cv::VideoWriter vw(clip.string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), 25, size);
    ASSERT_TRUE(vw.isOpened());
    vw.set(cv::VIDEOWRITER_PROP_QUALITY, 100);
    for (int k = 0; k < n; ++k) {
      cv::Mat3b img(size, cv::Vec3b(100, 100, 100));
      cv::circle(img, {40, 60}, 4, cv::Scalar(200, 200, 200), cv::FILLED);   // shoulder +100
      cv::circle(img, {90, 60}, 4, cv::Scalar(105, 105, 105), cv::FILLED);   // trochanter +5
      cv::circle(img, {140, 60}, 4, cv::Scalar(80, 80, 80), cv::FILLED);     // condyle -20
      cv::circle(img, {190, 60}, 4, cv::Scalar(40, 40, 220), cv::FILLED);    // malleolus red (BGR)
      if (k < 4) cv::circle(img, {240, 60}, 4, cv::Scalar(250, 250, 250), cv::FILLED);  // heel: only while hidden
      if (k >= 8) cv::circle(img, {290, 60}, 4, cv::Scalar(250, 250, 250), cv::FILLED); // metatarsal: only while covered
      vw.write(img);
    }
  }
  std::vector<double> t;
  std::vector<long long> f;
  for (int k = 0; k < n; ++k) t.push_back(k / 25.0), f.push_back(k);
  TimeSeries truth(t, f);
  for (Landmark l : kAllLandmarks) {
    const int i = LandmarkIndex(l);
    const std::string name(LandmarkName(l));
    std::vector<double> x(n, 40.0 + 50 * i), y(n, 60.0), vis(n, 1.0), cov(n, 0.0);
    for (int k = 0; k < n; ++k) {
      if (l == Landmark::kHeel && k < 4) vis[k] = 0.0;
      if (l == Landmark::kMetatarsal && k >= 8) cov[k] = 0.6;
    }
    truth.AddColumn(LandmarkColumnX(l, "px"), x);
    truth.AddColumn(LandmarkColumnY(l, "px"), y);
    truth.AddColumn(name + "_visible", vis);
    truth.AddColumn(name + "_covered", cov);
  }
  const auto white = MarkerContrastInVideo(clip, truth, /*coloured=*/false, 4.0);
  EXPECT_NEAR(white[LandmarkIndex(Landmark::kShoulder)], 100, 6);
  EXPECT_NEAR(white[LandmarkIndex(Landmark::kTrochanter)], 5, 4);
  // (The codec's ringing at a dark disc's edge lifts the brightest pixel by up to ~10.)
  EXPECT_NEAR(white[LandmarkIndex(Landmark::kCondyle)], -20, 10);
  // (MPEG-4's half-resolution chroma blurs a colour's edge: the brightest min(R, G, B) near the
  // centre is ~10 above the disc's own 40.)
  EXPECT_NEAR(white[LandmarkIndex(Landmark::kMalleolus)], -60, 12);
  EXPECT_NEAR(white[LandmarkIndex(Landmark::kHeel)], 0, 4);
  EXPECT_NEAR(white[LandmarkIndex(Landmark::kMetatarsal)], 0, 4);
  const auto colour = MarkerContrastInVideo(clip, truth, /*coloured=*/true, 4.0);
  EXPECT_NEAR(colour[LandmarkIndex(Landmark::kMalleolus)], 180, 12);
  EXPECT_NEAR(colour[LandmarkIndex(Landmark::kShoulder)], 0, 4);
  EXPECT_THROW(MarkerContrastInVideo(dir / "none.mp4", truth, false, 4.0), InputError);
}

}  // namespace
}  // namespace sagitta
