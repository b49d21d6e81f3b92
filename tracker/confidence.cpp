#include "tracker/confidence.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "core/error.h"

namespace sagitta {
namespace {

// Knots {raw, P(within 1 px)}, raw every 0.1. Fitted 22 Dec 2026 (bench/confidence_calibration
// fit) on the 8,655 tracked marker-frames of sweep seeds 1-30 (docs/tracker_sweep.md: lead-in
// <= 2 s, 4 s of walk, <= 1080p); checked on seeds 31-60 (6,503 marker-frames). (The tool
// now pools equal scores before the fit, so its result no longer depends on the order of the
// marker-frames; refitted so, the knots move by at most 0.014, at raw 0.1.) The top is
// nearly flat: above raw 0.7 the tracker's own measure no longer tells marker-frames apart.
constexpr std::array<std::array<double, 2>, 11> kKnots = {{{0.0, 0.000},
                                                           {0.1, 0.284},
                                                           {0.2, 0.501},
                                                           {0.3, 0.571},
                                                           {0.4, 0.643},
                                                           {0.5, 0.827},
                                                           {0.6, 0.883},
                                                           {0.7, 0.918},
                                                           {0.8, 0.924},
                                                           {0.9, 0.924},
                                                           {1.0, 0.926}}};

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
