#include "tracker/confidence.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "core/error.h"

namespace sagitta {
namespace {

// Knots {raw, P(within 1 px)}, raw every 0.1. First fitted 22 Dec 2026 (bench/confidence_calibration
// fit) on the 8,655 tracked marker-frames of sweep seeds 1-30 (docs/tracker_sweep.md: lead-in
// <= 2 s, 4 s of walk, <= 1080p), checked on seeds 31-60. Refitted the same day after the check
// both ways (tracker/both_ways.h) had removed most wrongly labelled marker-frames, which the
// first map had to price in: the fit of P(within 1 px) on the first map's reported confidence
// (8,762 tracked marker-frames of seeds 1-30 tracked with the check), composed with that map at
// the knots; checked on seeds 31-60 and 61-120 (docs/tracker_sweep.md, "Confidence"). Below raw
// 0.3 it rests on a few dozen marker-frames. The top is flat: above raw 0.7 the tracker's own
// measure no longer tells marker-frames apart.
constexpr std::array<std::array<double, 2>, 11> kKnots = {{{0.0, 0.000},
                                                           {0.1, 0.565},
                                                           {0.2, 0.738},
                                                           {0.3, 0.754},
                                                           {0.4, 0.766},
                                                           {0.5, 0.914},
                                                           {0.6, 0.960},
                                                           {0.7, 0.974},
                                                           {0.8, 0.974},
                                                           {0.9, 0.974},
                                                           {1.0, 0.974}}};

}  // namespace

double CalibratedConfidence(double raw) {
  SAGITTA_CHECK(std::isfinite(raw), "confidence is not finite");
  const double c = std::clamp(raw, 0.0, 1.0);
  for (size_t k = 1; k < kKnots.size(); ++k) {
    if (c <= kKnots[k][0]) {
      const double t = (c - kKnots[k - 1][0]) / (kKnots[k][0] - kKnots[k - 1][0]);
      return kKnots[k - 1][1] + t * (kKnots[k][1] - kKnots[k - 1][1]);
    }
  }
  return kKnots.back()[1];
}

}  // namespace sagitta
