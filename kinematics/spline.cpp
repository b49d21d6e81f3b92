#include "kinematics/spline.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Sparse>
#include <Eigen/SparseLU>

#include "core/error.h"

namespace sagitta {

const char* SplineBoundaryName(SplineBoundary b) {
  switch (b) {
    case SplineBoundary::kNotAKnot:
      return "not_a_knot";
    case SplineBoundary::kNatural:
      return "natural";
    case SplineBoundary::kClamped:
      return "clamped";
  }
  SAGITTA_CHECK(false, "unknown SplineBoundary");
  return "";
}

// Second-derivative (moment) formulation: on [t_i, t_i+1] with A = (t_i+1 - t)/h, B = 1 - A,
//   y = A y_i + B y_i+1 + ((A^3 - A) M_i + (B^3 - B) M_i+1) h^2 / 6.
// C1 continuity at the interior knots gives a tridiagonal system in M; the not-a-knot rows add one
// entry each. Solved with Eigen's sparse LU (O(n)); Eigen's unsupported Splines module fits
// B-splines with knot averaging and no choice of natural / not-a-knot / clamped ends, so the
// formulation is written out here (docs/kinematics.md).
CubicSpline::CubicSpline(std::span<const double> t, std::span<const double> y, const Options& options)
    : t_(t.begin(), t.end()), y_(y.begin(), y.end()) {
  const std::size_t n = t_.size();
  if (n != y_.size() || n < 2) {
    throw InputError(Cat("spline: need at least 2 samples with matching t and y (got ", n, " and ",
                         y_.size(), ")"));
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(t_[i]) || !std::isfinite(y_[i])) {
      throw InputError(Cat("spline: sample ", i, " is not finite (t=", t_[i], ", y=", y_[i], ")"));
    }
    if (i > 0 && !(t_[i] > t_[i - 1])) {
      throw InputError(Cat("spline: t must be strictly increasing (t[", i - 1, "]=", t_[i - 1],
                           ", t[", i, "]=", t_[i], ")"));
    }
  }
  m_.assign(n, 0.0);
  SplineBoundary bc = options.boundary;
  if (n == 2 && bc != SplineBoundary::kClamped) return;  // the straight line
  if (n == 3 && bc == SplineBoundary::kNotAKnot) {
    // One parabola through the three points: constant second derivative.
    const double d0 = (y_[1] - y_[0]) / (t_[1] - t_[0]);
    const double d1 = (y_[2] - y_[1]) / (t_[2] - t_[1]);
    m_.assign(3, 2.0 * (d1 - d0) / (t_[2] - t_[0]));
    return;
  }
  std::vector<double> h(n - 1);
  for (std::size_t i = 0; i + 1 < n; ++i) h[i] = t_[i + 1] - t_[i];
  auto slope = [&](std::size_t i) { return (y_[i + 1] - y_[i]) / h[i]; };

  const int N = static_cast<int>(n);
  std::vector<Eigen::Triplet<double>> tr;
  tr.reserve(3 * n + 2);
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(N);
  for (int i = 1; i + 1 < N; ++i) {
    tr.emplace_back(i, i - 1, h[i - 1]);
    tr.emplace_back(i, i, 2.0 * (h[i - 1] + h[i]));
    tr.emplace_back(i, i + 1, h[i]);
    rhs(i) = 6.0 * (slope(i) - slope(i - 1));
  }
  switch (bc) {
    case SplineBoundary::kNatural:
      tr.emplace_back(0, 0, 1.0);
      tr.emplace_back(N - 1, N - 1, 1.0);
      break;
    case SplineBoundary::kClamped:
      tr.emplace_back(0, 0, 2.0 * h[0]);
      tr.emplace_back(0, 1, h[0]);
      rhs(0) = 6.0 * (slope(0) - options.start_slope);
      tr.emplace_back(N - 1, N - 2, h[N - 2]);
      tr.emplace_back(N - 1, N - 1, 2.0 * h[N - 2]);
      rhs(N - 1) = 6.0 * (options.end_slope - slope(N - 2));
      break;
    case SplineBoundary::kNotAKnot:
      tr.emplace_back(0, 0, h[1]);
      tr.emplace_back(0, 1, -(h[0] + h[1]));
      tr.emplace_back(0, 2, h[0]);
      tr.emplace_back(N - 1, N - 3, h[N - 2]);
      tr.emplace_back(N - 1, N - 2, -(h[N - 3] + h[N - 2]));
      tr.emplace_back(N - 1, N - 1, h[N - 3]);
      break;
  }
  Eigen::SparseMatrix<double> a(N, N);
  a.setFromTriplets(tr.begin(), tr.end());
  Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;
  lu.compute(a);
  SAGITTA_CHECK(lu.info() == Eigen::Success, "spline system is singular");
  const Eigen::VectorXd m = lu.solve(rhs);
  for (int i = 0; i < N; ++i) m_[i] = m(i);
}

std::size_t CubicSpline::Piece(double t) const {
  SAGITTA_CHECK(!t_.empty(), "empty spline");
  const auto it = std::upper_bound(t_.begin(), t_.end(), t);
  std::size_t i = it == t_.begin() ? 0 : static_cast<std::size_t>(it - t_.begin()) - 1;
  return std::min(i, t_.size() - 2);
}

double CubicSpline::Value(double t) const {
  const std::size_t i = Piece(t);
  const double h = t_[i + 1] - t_[i];
  const double a = (t_[i + 1] - t) / h, b = 1.0 - a;
  return a * y_[i] + b * y_[i + 1] + ((a * a * a - a) * m_[i] + (b * b * b - b) * m_[i + 1]) * h * h / 6.0;
}

double CubicSpline::FirstDerivative(double t) const {
  const std::size_t i = Piece(t);
  const double h = t_[i + 1] - t_[i];
  const double a = (t_[i + 1] - t) / h, b = 1.0 - a;
  return (y_[i + 1] - y_[i]) / h - (3.0 * a * a - 1.0) / 6.0 * h * m_[i] +
         (3.0 * b * b - 1.0) / 6.0 * h * m_[i + 1];
}

double CubicSpline::SecondDerivative(double t) const {
  const std::size_t i = Piece(t);
  const double h = t_[i + 1] - t_[i];
  const double a = (t_[i + 1] - t) / h, b = 1.0 - a;
  return a * m_[i] + b * m_[i + 1];
}

std::vector<double> CubicSpline::ResampleTimes(double rate_hz) const {
  if (!(rate_hz > 0.0) || !std::isfinite(rate_hz)) {
    throw InputError(Cat("spline: resampling rate ", rate_hz, " Hz must be finite and > 0"));
  }
  std::vector<double> out;
  const double span = t_max() - t_min();
  const auto count = static_cast<std::size_t>(std::floor(span * rate_hz + 1e-9)) + 1;
  out.reserve(count);
  for (std::size_t k = 0; k < count; ++k) out.push_back(t_min() + static_cast<double>(k) / rate_hz);
  return out;
}

std::vector<double> CubicSpline::Resample(double rate_hz) const {
  std::vector<double> ts = ResampleTimes(rate_hz);
  for (double& v : ts) v = Value(v);
  return ts;
}

}  // namespace sagitta
