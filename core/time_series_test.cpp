// InterpolateLinear against hand-computed values: on a sample, between samples, at the ends,
// outside the range and next to a missing sample.
#include "core/time_series.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

namespace sagitta {
namespace {

TEST(InterpolateLinear, BetweenOnAndOutsideTheSamples) {
  const std::vector<double> t = {0.0, 0.5, 1.0, 2.0};
  const std::vector<double> v = {1.0, 2.0, NAN, 6.0};
  EXPECT_DOUBLE_EQ(InterpolateLinear(t, v, 0.0), 1.0);   // the first sample
  EXPECT_DOUBLE_EQ(InterpolateLinear(t, v, 0.25), 1.5);  // halfway
  EXPECT_DOUBLE_EQ(InterpolateLinear(t, v, 0.5), 2.0);   // on a sample
  EXPECT_DOUBLE_EQ(InterpolateLinear(t, v, 2.0), 6.0);   // the last sample
  EXPECT_TRUE(std::isnan(InterpolateLinear(t, v, 0.75)));  // a neighbour is missing
  EXPECT_TRUE(std::isnan(InterpolateLinear(t, v, 1.5)));
  EXPECT_TRUE(std::isnan(InterpolateLinear(t, v, -0.1)));  // outside
  EXPECT_TRUE(std::isnan(InterpolateLinear(t, v, 2.1)));
  EXPECT_TRUE(std::isnan(InterpolateLinear({}, {}, 0.0)));
}

}  // namespace
}  // namespace sagitta
