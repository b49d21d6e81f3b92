// Scoring a tracker's output against synthetic ground truth (issue 10 item 7): one helper for
// the synth tests, the sweep harness and the pipeline's truth comparison.
//
// Inputs are the file contracts (docs/formats.md): the tracker's landmarks_px.csv (frame, time_s,
// <landmark>_x_px, _y_px, _status, ...) and synth's truth_px.csv (frame, time_s, <landmark>_x_px,
// _y_px, _visible, optional _streak_px). Rows are matched by `frame` (the decoded video frame
// index); only frames present in both are scored, so a tracker that samples at 25 Hz from a
// 50 fps clip is scored on its own frames. Distances are in the distorted image, px.
//
// Definitions (docs/tracker_sweep.md):
//   visible marker-frame   truth <landmark>_visible = 1
//   tracked                status "tracked" (filled and lost are not)
//   tracked_fraction       tracked visible marker-frames / visible marker-frames
//   rms_px, max_px         over tracked visible marker-frames; split into unblurred (truth
//                          streak < streak_px) and streak marker-frames when truth has _streak_px
//   wrong_tracked          marker-frames reported tracked (visible or not) more than wrong_px
//                          from their own truth
//   swapped                tracked marker-frames nearer another landmark's truth than their own
//                          (a label swap); swap_events counts the runs of such frames
//   hidden_tracked         tracked marker-frames whose marker is hidden (visible = 0)
//   filled, rms_filled_px  marker-frames reported `filled` (a gap bridged by interpolation,
//                          visible or hidden) and their distance from truth
//   fully_in_view_s        time of the first scored frame with all landmarks visible
//   acquired_s             time of the first scored frame at or after fully_in_view_s in which
//                          every visible landmark is tracked within wrong_px of its truth
//   acquisition_delay_s    acquired_s - fully_in_view_s (infinity if never acquired)
#pragma once

#include <array>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "core/landmarks.h"
#include "core/time_series.h"

namespace sagitta {

struct TrackScoreOptions {
  double wrong_px = 3.0;   // a tracked position farther than this from truth is wrong
  double streak_px = 2.0;  // a marker-frame whose exposure streak is at least this long is a streak
  void Check() const;
};

struct LandmarkTrackScore {
  int visible = 0, tracked = 0;  // visible marker-frames, of them tracked
  int wrong_tracked = 0, swapped = 0, hidden_tracked = 0;
  double rms_px = 0.0, max_px = 0.0;
  int filled = 0;
  double rms_filled_px = 0.0, max_filled_px = 0.0;
};

struct TrackScore {
  int frames_scored = 0;       // frames present in both files
  int frames_truth = 0, frames_tracked = 0;
  int visible = 0, tracked = 0;  // summed over landmarks present in the tracked file
  double tracked_fraction = 0.0;
  double rms_px = 0.0, max_px = 0.0;  // 0 when nothing was tracked
  int unblurred = 0, streaks = 0;     // tracked visible marker-frames of each kind
  double rms_unblurred_px = 0.0, rms_streak_px = 0.0;
  double max_streak_len_px = 0.0;     // longest truth streak among the scored marker-frames
  int wrong_tracked = 0, swapped = 0, swap_events = 0, hidden_tracked = 0;
  int filled = 0;  // summed over landmarks; RMS and max over all of them
  double rms_filled_px = 0.0, max_filled_px = 0.0;
  double fully_in_view_s = std::numeric_limits<double>::infinity();
  double acquired_s = std::numeric_limits<double>::infinity();
  double acquisition_delay_s = std::numeric_limits<double>::infinity();
  std::array<LandmarkTrackScore, kNumLandmarks> per_landmark{};
  std::vector<std::string> missing_landmarks;  // in truth but not in the tracked file
};

// Scores `tracked` (landmarks_px.csv content) against `truth` (truth_px.csv content). Throws
// InputError naming the column when a required column is missing or the files share no frame.
TrackScore ScoreTrack(const TimeSeries& tracked, const TimeSeries& truth, const TrackScoreOptions& options = {});
// The same from files.
TrackScore ScoreTrackFiles(const std::filesystem::path& landmarks_px, const std::filesystem::path& truth_px,
                           const TrackScoreOptions& options = {});

// How far each landmark's marker stands out in the video, independently of any tracker (the
// sweep's "scenes the tracker cannot handle", docs/tracker_sweep.md): per landmark, the median
// over up to `samples` frames (evenly spread over those where truth says it is visible and not
// covered) of the brightest pixel within max(1, r / 2) of its true centre less the median of 16
// pixels on a circle of max(3, 3 r) px around it (r = marker_radius_px), in the image the look is
// seen in: min(R, G, B) for white and retro-reflective markers (white clothing is bright in
// all three), max - min for coloured ones. Grey levels; NaN for a landmark never visible and
// uncovered (or without truth columns). `truth` as for ScoreTrack, with optional
// <landmark>_covered. InputError when the clip cannot be read.
std::array<double, kNumLandmarks> MarkerContrastInVideo(const std::filesystem::path& clip, const TimeSeries& truth,
                                                        bool coloured, double marker_radius_px, int samples = 16);

// The issue-10 bars (docs/tracker_sweep.md): 0 swaps, 0 wrong-but-tracked, >= 98 % tracked,
// RMS <= 0.3 px unblurred / <= 0.5 px streaks, acquisition within 1 s of fully in view.
struct TrackBars {
  double min_tracked_fraction = 0.98;
  double max_rms_unblurred_px = 0.3;
  double max_rms_streak_px = 0.5;
  double max_acquisition_delay_s = 1.0;
};
// The bars `score` misses, as short reasons ("swaps 3", "tracked 91.2 % < 98 %", ...); empty = pass.
std::vector<std::string> FailedBars(const TrackScore& score, const TrackBars& bars = {});

}  // namespace sagitta
