#include "tracker/trunk_swing.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/error.h"

namespace sagitta {
namespace {

constexpr int kS = LandmarkIndex(Landmark::kShoulder);
constexpr int kT = LandmarkIndex(Landmark::kTrochanter);
constexpr int kC = LandmarkIndex(Landmark::kCondyle);

// Linear interpolation between the order statistics around rank q (n - 1). `v` not empty.
double Quantile(std::vector<double> v, double q) {
  SAGITTA_CHECK(!v.empty() && q >= 0 && q <= 1, "quantile of no value or outside [0, 1]");
  std::sort(v.begin(), v.end());
  const double r = q * static_cast<double>(v.size() - 1);
  const size_t i = static_cast<size_t>(std::floor(r));
  const size_t j = std::min(i + 1, v.size() - 1);
  return v[i] + (v[j] - v[i]) * (r - static_cast<double>(i));
}

}  // namespace

TrunkSwingCheck MeasureTrunkSwing(const std::vector<TrackedFrame>& frames, int pass, const LandmarkSet& set,
                                  const TrunkSwingOptions& opt) {
  SAGITTA_CHECK(opt.low_quantile < opt.high_quantile && opt.min_samples >= 2, "trunk swing options out of order");
  TrunkSwingCheck out;
  if (!set[kS] || !set[kT]) return out;
  std::vector<double> deg;
  double first = 0, last = 0;
  for (const TrackedFrame& f : frames) {
    if (f.pass != pass) continue;
    const TrackedPoint& s = f.points[kS];
    const TrackedPoint& t = f.points[kT];
    if (s.status != MarkerStatus::kTracked || t.status != MarkerStatus::kTracked) continue;
    // From the image vertical (y down), trochanter below the shoulder: within (-90, 90) deg for
    // any upright trunk, so the angle does not wrap.
    const cv::Point2d d = t.p - s.p;
    deg.push_back(std::atan2(d.x, d.y) * 180.0 / std::numbers::pi);
    if (deg.size() == 1) first = f.time_s;
    last = f.time_s;
  }
  out.samples = static_cast<int>(deg.size());
  out.span_s = last - first;
  if (out.samples < opt.min_samples || out.span_s < opt.min_span_s) return out;
  out.judged = true;
  out.trunk_swing_deg = Quantile(deg, opt.high_quantile) - Quantile(deg, opt.low_quantile);
  out.implausible = out.trunk_swing_deg > opt.max_trunk_swing_deg;
  return out;
}

TrunkSwingCheck RejectImplausibleChain(std::vector<TrackedFrame>* frames, int pass, const LandmarkSet& set,
                                       const TrunkSwingOptions& opt) {
  const TrunkSwingCheck cs = MeasureTrunkSwing(*frames, pass, set, opt);
  if (!cs.implausible) return cs;
  for (TrackedFrame& f : *frames) {
    if (f.pass != pass) continue;
    for (const int l : {kS, kT, kC}) {
      TrackedPoint& q = f.points[l];
      if (!set[l] || q.status != MarkerStatus::kTracked) continue;
      q.status = MarkerStatus::kLost;
      q.confidence = 0.0;
      f.flags.push_back(Cat("trunk_swing:", LandmarkName(kAllLandmarks[l])));
    }
  }
  return cs;
}

}  // namespace sagitta
