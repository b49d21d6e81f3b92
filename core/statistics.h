// Small order statistics shared by the stages.
#pragma once

#include <algorithm>
#include <vector>

#include "core/error.h"

namespace sagitta {

// The element of rank n / 2 (the upper median for an even count), by partial sort of the copy.
// `v` must not be empty.
inline double UpperMedian(std::vector<double> v) {
  SAGITTA_CHECK(!v.empty(), "median of no value");
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

}  // namespace sagitta
