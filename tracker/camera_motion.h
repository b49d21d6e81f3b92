// Camera motion over a clip (a handheld phone turning to follow the walker): the image shift of
// the background between each frame and a keyframe, from corners of a small grey copy of the
// keyframe (goodFeaturesToTrack on a 4 x 4 grid of cells) followed into the frame (pyramidal
// Lucas-Kanade); the largest group of corners whose displacements agree is the background, its
// median displacement the frame's shift (the walker and corners it covered form smaller groups).
// Phase correlation was tried first and rejected: it locks onto the walker, the strongest
// moving structure (tracker/camera_motion_test.cpp would fail with it).
#pragma once

#include <vector>

#include <opencv2/core.hpp>

namespace sagitta {

// How the shift is measured, in words (track.json `camera.method`).
inline constexpr const char* kCameraMotionMethod =
    "corners of a keyframe (320 px wide grey frames, every 0.2 s) followed by Lucas-Kanade; the "
    "largest group moving together is the background";

struct CameraMotionOptions {
  int work_width_px = 320;     // frames are reduced to this width (bilinear), then grey
  int max_corners = 96;        // corners followed from each keyframe (a 4 x 4 grid's cells)
  // At most one measurement per this interval of clip time, s: a pan is slow next to the frame
  // rate, and each measurement costs ~0.7 ms (1080p) of the tracker's per-frame budget.
  double interval_s = 0.2;
  // The camera moved when the background's shift from the first frame exceeds this, px (full
  // resolution): a tripod's vibration and compression noise stay well below it.
  double moved_px = 3.0;
  // A new keyframe when the shift from the current one exceeds this fraction of the work width
  // (the overlap shrinks) or fewer than min_followed of its corners were followed.
  double rekey_fraction = 0.15;
  double min_followed = 0.5;
};

struct CameraMotionSummary {
  bool moved = false;
  double max_shift_px = 0.0;      // largest |shift| from the first frame, px (full resolution)
  cv::Point2d final_shift_px;     // the last measured frame's shift from the first, px
  double first_time_s = 0.0, last_time_s = 0.0;  // clip times of the first and last measured frames
  long long frames = 0;           // frames measured (at most one per interval_s)
};

class CameraMotion {
 public:
  explicit CameraMotion(const CameraMotionOptions& options = {});
  // The next frame (CV_8UC3, the clip's size) at clip time t (s, increasing): measured when
  // interval_s has passed since the last measured frame.
  void Add(const cv::Mat& bgr, double t);
  CameraMotionSummary Summary() const;
  cv::Point2d shift_px() const { return total_; }  // the latest frame's shift from the first

 private:
  CameraMotionOptions options_;
  double scale_ = 1.0;     // full-resolution px per work px
  void SetKey(cv::Point2d shift_from_first);
  cv::Mat key_, grey_;
  std::vector<cv::Point2f> key_corners_;
  cv::Point2d key_shift_;  // the keyframe's shift from the first frame, work px
  cv::Point2d total_;      // full-resolution px
  double max_shift_ = 0.0;
  long long frames_ = 0;
  double first_t_ = 0.0, last_t_ = 0.0;
};

}  // namespace sagitta
