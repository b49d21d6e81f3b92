// The calibration map of the reported confidence (tracker/confidence.h): monotone, within [0, 1],
// the fitted knots reproduced, and out-of-range scores clamped. Whether the map is calibrated is
// measured on sweep scenes it was not fitted on (bench/confidence_calibration, docs/tracker_sweep.md).
#include "tracker/confidence.h"

#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>


namespace sagitta {
namespace {

TEST(CalibratedConfidence, IsMonotoneWithinTheUnitInterval) {
  double prev = -1;
  for (int k = 0; k <= 1000; ++k) {
    const double c = CalibratedConfidence(k / 1000.0);
    EXPECT_GE(c, prev) << k;
    EXPECT_GE(c, 0.0);
    EXPECT_LE(c, 1.0);
    prev = c;
  }
}

TEST(CalibratedConfidence, InterpolatesTheFittedKnotsAndClamps) {
  // Knots of the fit (tracker/confidence.cpp): raw 0.5 -> 0.914, raw 0.6 -> 0.960.
  EXPECT_NEAR(CalibratedConfidence(0.5), 0.914, 1e-12);
  EXPECT_NEAR(CalibratedConfidence(0.55), 0.5 * (0.914 + 0.960), 1e-12);
  EXPECT_DOUBLE_EQ(CalibratedConfidence(-0.2), CalibratedConfidence(0.0));
  EXPECT_DOUBLE_EQ(CalibratedConfidence(1.7), CalibratedConfidence(1.0));
  EXPECT_THROW(CalibratedConfidence(std::nan("")), std::logic_error);
}

}  // namespace
}  // namespace sagitta
