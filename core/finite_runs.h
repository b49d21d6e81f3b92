// Maximal runs of consecutive finite samples in a series with NaN gaps: the unit that filters and
// splines work on, so that nothing is ever computed across a gap.
#pragma once

#include <cmath>
#include <cstddef>
#include <span>
#include <vector>

namespace sagitta {

struct IndexRange {
  std::size_t begin = 0;  // first index of the run
  std::size_t end = 0;    // one past the last
  std::size_t size() const { return end - begin; }
};

// The runs in order; an all-NaN series has none.
inline std::vector<IndexRange> FiniteRuns(std::span<const double> x) {
  std::vector<IndexRange> runs;
  std::size_t i = 0;
  while (i < x.size()) {
    if (!std::isfinite(x[i])) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j < x.size() && std::isfinite(x[j])) ++j;
    runs.push_back({i, j});
    i = j;
  }
  return runs;
}

}  // namespace sagitta
