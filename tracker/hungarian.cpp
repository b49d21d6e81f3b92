#include "tracker/hungarian.h"

#include <cmath>
#include <limits>

#include "core/error.h"

namespace sagitta {

std::vector<int> SolveAssignment(const std::vector<double>& cost, int rows, int cols) {
  SAGITTA_CHECK(rows >= 0 && cols >= 0 && cost.size() == static_cast<size_t>(rows) * cols,
                "cost has ", cost.size(), " entries for ", rows, "x", cols);
  if (rows == 0) return {};
  if (cols == 0) return std::vector<int>(rows, -1);
  if (rows > cols) {  // solve the transpose: every column gets a row
    std::vector<double> t(cost.size());
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < cols; ++c) t[c * rows + r] = cost[r * cols + c];
    const std::vector<int> col_to_row = SolveAssignment(t, cols, rows);
    std::vector<int> out(rows, -1);
    for (int c = 0; c < cols; ++c) out[col_to_row[c]] = c;
    return out;
  }
  // Potentials method with 1-based arrays (rows n <= cols m).
  const int n = rows, m = cols;
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> u(n + 1, 0.0), v(m + 1, 0.0);
  std::vector<int> p(m + 1, 0), way(m + 1, 0);
  for (int i = 1; i <= n; ++i) {
    p[0] = i;
    int j0 = 0;
    std::vector<double> minv(m + 1, inf);
    std::vector<char> used(m + 1, 0);
    do {
      used[j0] = 1;
      const int i0 = p[j0];
      double delta = inf;
      int j1 = 0;
      for (int j = 1; j <= m; ++j) {
        if (used[j]) continue;
        const double cur = cost[(i0 - 1) * m + (j - 1)] - u[i0] - v[j];
        if (cur < minv[j]) { minv[j] = cur; way[j] = j0; }
        if (minv[j] < delta) { delta = minv[j]; j1 = j; }
      }
      SAGITTA_CHECK(j1 != 0 && std::isfinite(delta), "assignment cost must be finite");
      for (int j = 0; j <= m; ++j) {
        if (used[j]) { u[p[j]] += delta; v[j] -= delta; }
        else minv[j] -= delta;
      }
      j0 = j1;
    } while (p[j0] != 0);
    do {
      const int j1 = way[j0];
      p[j0] = p[j1];
      j0 = j1;
    } while (j0 != 0);
  }
  std::vector<int> out(n, -1);
  for (int j = 1; j <= m; ++j)
    if (p[j] != 0) out[p[j] - 1] = j - 1;
  return out;
}

}  // namespace sagitta
