#include "tracker/hungarian.h"

#include <algorithm>
#include <numeric>
#include <random>

#include <gtest/gtest.h>

namespace sagitta {
namespace {

// Brute force over all injective maps of the smaller side: a second, obviously correct method.
double BruteForce(const std::vector<double>& c, int rows, int cols) {
  double best = 1e300;
  if (rows <= cols) {
    std::vector<int> perm(cols);
    std::iota(perm.begin(), perm.end(), 0);
    do {
      double s = 0;
      for (int r = 0; r < rows; ++r) s += c[r * cols + perm[r]];
      best = std::min(best, s);
    } while (std::next_permutation(perm.begin(), perm.end()));
  } else {
    std::vector<int> perm(rows);
    std::iota(perm.begin(), perm.end(), 0);
    do {
      double s = 0;
      for (int k = 0; k < cols; ++k) s += c[perm[k] * cols + k];
      best = std::min(best, s);
    } while (std::next_permutation(perm.begin(), perm.end()));
  }
  return best;
}

TEST(Hungarian, MatchesBruteForceOnRandomMatrices) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0, 100);
  for (int trial = 0; trial < 300; ++trial) {
    const int rows = 1 + trial % 6, cols = 1 + (trial / 6) % 7;
    std::vector<double> c(rows * cols);
    for (double& v : c) v = trial % 3 == 0 ? std::floor(u(rng) / 20) : u(rng);  // ties too
    const std::vector<int> a = SolveAssignment(c, rows, cols);
    ASSERT_EQ(static_cast<int>(a.size()), rows);
    std::vector<int> used(cols, 0);
    double s = 0;
    int assigned = 0;
    for (int r = 0; r < rows; ++r) {
      if (a[r] < 0) continue;
      ASSERT_LT(a[r], cols);
      ASSERT_EQ(used[a[r]]++, 0) << "column used twice";
      s += c[r * cols + a[r]];
      ++assigned;
    }
    EXPECT_EQ(assigned, std::min(rows, cols));
    EXPECT_NEAR(s, BruteForce(c, rows, cols), 1e-9) << rows << "x" << cols;
  }
}

TEST(Hungarian, EmptyInputs) {
  EXPECT_TRUE(SolveAssignment({}, 0, 3).empty());
  EXPECT_EQ(SolveAssignment({}, 2, 0), (std::vector<int>{-1, -1}));
}

}  // namespace
}  // namespace sagitta
