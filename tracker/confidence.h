// The tracker's reported confidence of a tracked marker-frame as a probability: the fraction of
// such marker-frames within 1 px of the true marker (issue 10 item 5). LegTracker's confidence
// (appearance, fit to the prediction, cover: tracker/leg_tracker.cpp) orders marker-frames well
// but is not a probability; this monotone piecewise-linear map, fitted by isotonic regression on
// tracked sweep scenes (bench/confidence_calibration.cpp fit), makes it one. The fit and its
// check on other scenes: docs/tracker_sweep.md, "Confidence".
#pragma once

namespace sagitta {

// `raw` in [0, 1] (LegTracker's confidence) -> P(within 1 px), non-decreasing in raw.
double CalibratedConfidence(double raw);

}  // namespace sagitta
