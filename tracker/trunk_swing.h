// How far the trunk line swings over a pass: a check of the upper chain's labels against how
// people walk (docs/tracker.md, "Trunk swing"). The segment from the shoulder marker to the
// trochanter marker is the trunk (HAT). Over Winter's stride (Appendix A, Table A.3: the HAT
// line from the trochanter to the rib-cage marker) its angle ranges 15.9 deg between the 10 %
// and 90 % quantiles, the thigh's 37.9 deg, the leg's 68.8 deg. A "trunk" that swings like a
// thigh is a labelling shifted along the chain (the shoulder's label on the trochanter's marker,
// found when the shoulder's marker does not stand out and another blob takes its place in the
// vertical order): its positions are wrong however well the tracking then follows them.
#pragma once

#include <vector>

#include "core/landmarks.h"
#include "tracker/tracker.h"

namespace sagitta {

struct TrunkSwingOptions {
  // The robust range of the trunk line's angle: between these quantiles of its samples.
  double low_quantile = 0.1, high_quantile = 0.9;
  // Judged only on this many frames with both ends tracked, spanning this long (s): a shorter
  // stretch may see a thigh over too little of its swing to tell it from a trunk.
  int min_samples = 10;
  double min_span_s = 0.5;
  // Above this range (deg) the line is not a trunk: about halfway between a walking trunk
  // line's (Winter: 15.9 deg) and a thigh's (37.9 deg over the whole stride; less over part).
  double max_trunk_swing_deg = 30.0;
};

// The trunk line's swing over the frames of `pass` in `frames` (TrackedFrame::pass). Not judged
// without the shoulder and the trochanter in `set`.
TrunkSwingCheck MeasureTrunkSwing(const std::vector<TrackedFrame>& frames, int pass, const LandmarkSet& set,
                                  const TrunkSwingOptions& opt = {});

// MeasureTrunkSwing, and when the trunk line is implausible the pass's tracked shoulder,
// trochanter and condyle points become lost (confidence 0) with the flag
// "trunk_swing:<landmark>": the upper chain is labelled in vertical order, so a shifted label
// there leaves none of its markers trustworthy. The foot's markers (labelled from the foot's
// own geometry below the malleolus) and the malleolus are kept.
TrunkSwingCheck RejectImplausibleChain(std::vector<TrackedFrame>* frames, int pass, const LandmarkSet& set,
                                       const TrunkSwingOptions& opt = {});

}  // namespace sagitta
