#include "core/finite_runs.h"

#include <cmath>

#include <gtest/gtest.h>

namespace sagitta {
namespace {

TEST(FiniteRuns, SplitsAtNaNGaps) {
  const double n = std::nan("");
  const std::vector<double> x = {n, 1, 2, n, n, 3, 4, 5, n, 6};
  const std::vector<IndexRange> r = FiniteRuns(x);
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r[0].begin, 1u);
  EXPECT_EQ(r[0].end, 3u);
  EXPECT_EQ(r[1].begin, 5u);
  EXPECT_EQ(r[1].size(), 3u);
  EXPECT_EQ(r[2].begin, 9u);
  EXPECT_EQ(r[2].end, 10u);
  EXPECT_TRUE(FiniteRuns(std::vector<double>{n, n}).empty());
  EXPECT_EQ(FiniteRuns(std::vector<double>{1, INFINITY, 2}).size(), 2u);
}

}  // namespace
}  // namespace sagitta
