// The numbers on `sagitta synth` clips (testdata fixtures: several seeds, both
// directions, 25 and 50 fps, 720p and 1080p), against the renderer's truth_px.csv:
//   visible markers: RMS <= 0.3 px, max <= 1.5 px; 0 label swaps; >= 99.5 % of visible
//   marker-frames `tracked`; a hidden marker (visible = 0) never `tracked`; trochanter gaps
//   (arm swing) of <= 6 frames filled with RMS <= 2 px and flagged `filled`.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>

#include <gtest/gtest.h>

#include "core/csv.h"
#include "tracker/track_score.h"
#include "tracker/tracker.h"

namespace sagitta {
namespace {
namespace fs = std::filesystem;

struct Case {
  const char* fixture;
  bool native;
};

std::ostream& operator<<(std::ostream& os, const Case& c) {
  return os << c.fixture << (c.native ? "/native" : "/25Hz");
}

class SynthClip : public ::testing::TestWithParam<Case> {};

TEST_P(SynthClip, MeetsTheTrackingBars) {
  const fs::path dir = fs::path(SAGITTA_BINARY_DIR) / "testdata" / GetParam().fixture;
  const TimeSeries truth = ReadTimeSeriesCsv(dir / "truth_px.csv");
  std::map<long long, size_t> row;
  for (size_t r = 0; r < truth.rows(); ++r) row[truth.frame()[r]] = r;
  TrackOptions opt;
  opt.sampling.native = GetParam().native;
  const TrackResult res = TrackVideo(dir / "clip.mp4", opt);

  // Trochanter gaps can be filled only between its first and last tracked frames.
  long long first_t = -1, last_t = -1;
  for (const TrackedFrame& f : res.frames)
    if (f.points[LandmarkIndex(Landmark::kTrochanter)].status == MarkerStatus::kTracked) {
      if (first_t < 0) first_t = f.frame;
      last_t = f.frame;
    }
  // Trochanter arm-swing gaps while the body is in view must be filled (the gaps are <= 6).
  int gap_frames_unfilled = 0;
  for (const TrackedFrame& f : res.frames) {
    const size_t r = row.at(f.frame);
    EXPECT_NEAR(f.time_s, truth.time_s()[r], 1e-6) << "frame " << f.frame;
    const std::string n(LandmarkName(Landmark::kTrochanter));
    if (truth.Column(n + "_visible")[r] > 0.5) continue;
    const cv::Point2d t(truth.Column(n + "_x_px")[r], truth.Column(n + "_y_px")[r]);
    const bool in_image = t.x > 10 && t.y > 10 && t.x < res.video_info.width - 10 && t.y < res.video_info.height - 10;
    if (!in_image || f.frame <= first_t || f.frame >= last_t ||
        f.points[LandmarkIndex(Landmark::kShoulder)].status != MarkerStatus::kTracked) {
      continue;
    }
    if (f.points[LandmarkIndex(Landmark::kTrochanter)].status != MarkerStatus::kFilled) ++gap_frames_unfilled;
  }
  // Positions, swaps, hidden-but-tracked, the filled frames' error: the one scoring helper
  // (tracker/track_score.h).
  const TrackScore score = ScoreTrack(TrackTable(res), truth);
  const LandmarkTrackScore& troch = score.per_landmark[LandmarkIndex(Landmark::kTrochanter)];
  const int filled = troch.filled;
  const double fill_rms = troch.rms_filled_px;
  std::printf("[ figures  ] %s %s: frames %zu, RMS %.3f px, max %.3f px, tracked %d/%d = %.2f %%, "
              "hidden tracked %d, swaps %d, wrong-but-tracked %d, trochanter filled %d (RMS %.2f px), unfilled %d\n",
              GetParam().fixture, GetParam().native ? "native" : "25 Hz", res.frames.size(), score.rms_px,
              score.max_px, score.tracked, score.visible, 100 * score.tracked_fraction, score.hidden_tracked,
              score.swapped, score.wrong_tracked, filled, fill_rms, gap_frames_unfilled);
  EXPECT_EQ(score.frames_scored, static_cast<int>(res.frames.size()));
  EXPECT_LE(score.rms_px, 0.3);
  EXPECT_LE(score.max_px, 1.5);
  EXPECT_EQ(score.swapped, 0);
  EXPECT_EQ(score.wrong_tracked, 0);
  EXPECT_GE(score.tracked_fraction, 0.995);
  EXPECT_EQ(score.hidden_tracked, 0);
  EXPECT_GT(filled, 0);
  EXPECT_EQ(gap_frames_unfilled, 0);
  EXPECT_LE(fill_rms, 2.0);
  const bool rtl = std::string(GetParam().fixture).find("rtl") != std::string::npos;
  EXPECT_EQ(res.right_to_left, rtl);
}

// Built once per fixture (SAGITTA_TRACKER_FIXTURE); the 50 fps clip also at its native rate
// (SAGITTA_TRACKER_NATIVE_CASE: on the 25 fps clips native is the 25 Hz case).
#if SAGITTA_TRACKER_NATIVE_CASE
INSTANTIATE_TEST_SUITE_P(Fixture, SynthClip,
                         ::testing::Values(Case{SAGITTA_TRACKER_FIXTURE, false},
                                           Case{SAGITTA_TRACKER_FIXTURE, true}));
#else
INSTANTIATE_TEST_SUITE_P(Fixture, SynthClip, ::testing::Values(Case{SAGITTA_TRACKER_FIXTURE, false}));
#endif

}  // namespace
}  // namespace sagitta
