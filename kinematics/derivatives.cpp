#include "kinematics/derivatives.h"

#include <cmath>
#include <limits>
#include <span>

#include "core/error.h"
#include "core/finite_runs.h"

namespace sagitta {

std::string DerivativeMethodName(DerivativeMethod m) {
  switch (m) {
    case DerivativeMethod::kSpline:
      return "spline";
    case DerivativeMethod::kCentralDifference:
      return "central_difference";
  }
  SAGITTA_CHECK(false, "unknown DerivativeMethod");
  return {};
}

DerivativeMethod ParseDerivativeMethod(const std::string& name, const std::string& field) {
  if (name == "spline") return DerivativeMethod::kSpline;
  if (name == "central_difference") return DerivativeMethod::kCentralDifference;
  throw InputError(field + ": unknown derivative method '" + name +
                   "' (expected spline or central_difference)");
}

Derivatives ComputeDerivatives(const std::vector<double>& x, const std::vector<double>& t,
                               DerivativeMethod method, SplineBoundary boundary) {
  if (x.size() != t.size()) {
    throw InputError("derivatives: " + std::to_string(x.size()) + " samples but " +
                     std::to_string(t.size()) + " times");
  }
  for (std::size_t i = 1; i < t.size(); ++i) {
    if (!(t[i] > t[i - 1])) {
      throw InputError("derivatives: time not strictly increasing at sample " + std::to_string(i) +
                       " (" + std::to_string(t[i]) + " s)");
    }
  }
  if (boundary == SplineBoundary::kClamped) {
    throw InputError("derivatives: spline boundary 'clamped' needs end slopes; use not_a_knot or natural");
  }
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  Derivatives d{x, std::vector<double>(x.size(), kNaN), std::vector<double>(x.size(), kNaN)};
  for (const IndexRange& r : FiniteRuns(x)) {
    if (r.size() < 2) continue;
    const CubicSpline s(std::span<const double>(t).subspan(r.begin, r.size()),
                        std::span<const double>(x).subspan(r.begin, r.size()), {boundary, 0.0, 0.0});
    for (std::size_t k = r.begin; k < r.end; ++k) {
      const bool interior = k > r.begin && k + 1 < r.end;
      if (method == DerivativeMethod::kCentralDifference && interior) {
        const double hm = t[k] - t[k - 1], hp = t[k + 1] - t[k];
        // Three-point derivative of the parabola through the samples (exact for quadratics on any
        // spacing; (x+ - x-) / 2h on a uniform grid).
        d.v[k] = (hm * hm * x[k + 1] - hp * hp * x[k - 1] + (hp * hp - hm * hm) * x[k]) /
                 (hm * hp * (hm + hp));
        d.a[k] = 2.0 * ((x[k + 1] - x[k]) / hp - (x[k] - x[k - 1]) / hm) / (hm + hp);
      } else {
        d.v[k] = s.FirstDerivative(t[k]);
        d.a[k] = s.SecondDerivative(t[k]);
      }
    }
  }
  return d;
}

}  // namespace sagitta
