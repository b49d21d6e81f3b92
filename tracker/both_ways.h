// Forward/backward consistency of a pass (docs/tracker.md, "Both ways"): the pass is labelled a
// second time, independently, near its end, and followed from there backwards (and forwards to
// the pass's end) over the detections the forward tracking kept; a marker-frame the two
// trackings place more than max_disagreement_px apart is not `tracked` (unless the forward
// tracking connects both labellings and the second one does not: docs/tracker.md). A wrong
// labelling, or a swap onto another blob, is tracked consistently with high confidence in one
// direction, but the other direction starts from other evidence (another frame, another pose)
// and rarely makes the same mistake on the same frames.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/landmarks.h"
#include "tracker/acquisition.h"
#include "tracker/tracker.h"

namespace sagitta {

struct BothWaysOptions {
  // The bar for a `tracked` position (px from the marker): two trackings on the same
  // blobs agree to a fraction of a pixel.
  double max_disagreement_px = 3.0;
  // The check's labelling lies at least this long after the forward labelling (closer, it
  // would see the same pose: the same evidence), s.
  double min_separation_s = 0.5;
};


// `frames`: the pass's detections in time order (whole-frame during acquisition, the body's box
// while tracking); `tracked[k]`: the forward result of frames[k] (non-null, same frame). Tracked
// points of `tracked` that disagree (and are not kept, BothWaysCheck::kept_forward) become lost
// (confidence 0) with the flag
// "both_ways:<landmark>". `statics`, `min_level`: as the forward pass's LegTracker got them.
BothWaysCheck CheckBothWays(const std::vector<FrameDetections>& frames,
                            const std::vector<TrackedFrame*>& tracked, long long forward_label_frame,
                            bool forward_right_to_left, const std::vector<cv::Point2d>& statics,
                            double min_level, const AcquisitionThresholds& th, const TrackOptions& opt,
                            cv::Size image, const BothWaysOptions& bw = {});

}  // namespace sagitta
