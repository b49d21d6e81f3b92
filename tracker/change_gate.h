// Acquisition's change gate: whether a frame differs from the last frame that was searched in
// full, so that the search can be skipped while the view is unchanged (an empty corridor before
// the subject enters, after they leave: on long clips most frames).
//
// The frame is averaged over 4 x 4 pixel blocks (cv::resize INTER_AREA), converted to grey, and compared
// block by block with the same average of the last searched frame. The frame counts as changed
// when any block differs by more than the level of a block difference that noise alone cannot
// reach: max(kMinLevel, kNoiseSigmas x sqrt(2) x sigma / 4) grey levels (sigma = the image
// noise, a block mean has sigma / 4, a difference of two sqrt 2 times that). A marker of 2 x 2 px
// and 40 grey levels of contrast entering a block moves its mean by 10. The gate also opens at
// least every max_interval_s (a bound on what a miss could delay).
//
// Not a detector: the caller reuses the last search's blobs for a frame the gate keeps closed
// (the same scene gives the same blobs up to noise).
#pragma once

#include <opencv2/core.hpp>

namespace sagitta {

struct ChangeGateOptions {
  double noise_sigma = 2.0;     // grey levels, of the full-resolution image
  double max_interval_s = 0.5;  // the gate opens at least this often
  void Check() const;
};

class ChangeGate {
 public:
  static constexpr int kBlock = 4;
  static constexpr double kNoiseSigmas = 5.0;
  static constexpr double kMinLevel = 8.0;

  explicit ChangeGate(const ChangeGateOptions& options);

  // True when `bgr` (CV_8UC3) must be searched: the first frame, a change of image size, a
  // block above the level, or max_interval_s since the last search. A frame for which this
  // returns true becomes the new reference.
  bool NeedsSearch(const cv::Mat& bgr, double time_s);

  // Grey levels a block's mean must change by to open the gate.
  double level() const { return level_; }
  long long skipped() const { return skipped_; }

 private:
  ChangeGateOptions options_;
  double level_ = 0.0;
  cv::Mat grey_, small_, reference_, diff_;
  double reference_time_s_ = 0.0;
  bool have_reference_ = false;
  long long skipped_ = 0;
};

}  // namespace sagitta
