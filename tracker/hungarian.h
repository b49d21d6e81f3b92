// Minimum-cost assignment (Hungarian / Kuhn-Munkres, O(n^2 m)). OpenCV 4.6 has no public one.
#pragma once

#include <vector>

namespace sagitta {

// `cost` is rows x cols, row-major, finite. Returns, for each row, the column assigned to it, so
// that each column is used at most once and the total cost is minimal; when rows > cols the rows
// left without a column get -1. Gating is the caller's: give forbidden pairs a cost larger than
// the cost of leaving the row unassigned (a "dummy" column per row).
std::vector<int> SolveAssignment(const std::vector<double>& cost, int rows, int cols);

}  // namespace sagitta
