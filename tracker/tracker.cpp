#include "tracker/tracker.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <optional>

#include "core/error.h"
#include "core/landmark_table.h"
#include "tracker/hungarian.h"
#include "tracker/marker_filter.h"

namespace sagitta {
namespace {

constexpr int kS = 0, kT = 1, kC = 2, kM = 3, kH = 4, kMT = 5;
// Body-model segments between landmarks (their lengths are nearly constant).
constexpr std::array<std::array<int, 2>, 6> kSegments = {
    {{kS, kT}, {kT, kC}, {kC, kM}, {kM, kH}, {kM, kMT}, {kH, kMT}}};
// Process-noise scale per landmark: the trunk markers accelerate far less than the foot.
constexpr std::array<double, kNumLandmarks> kAccelScale = {0.3, 0.3, 0.6, 1.0, 1.0, 1.0};
constexpr double kLegLengthM = 0.85;  // trochanter -> condyle -> malleolus of an adult, m
constexpr double kMeasurementSigmaPx = 0.3;
constexpr double kUnassignedCost = 1e6;

double Dist(const cv::Point2d& a, const cv::Point2d& b) { return std::hypot(a.x - b.x, a.y - b.y); }

struct FrameDetections {
  long long frame = 0;
  double time_s = 0.0;
  bool missed_before = false;  // an output sample before this one had no source frame
  std::vector<Blob> blobs;
};

// ---------------------------------------------------------------------------------------------
// Static background: a blob present at (nearly) the same place in almost every frame.
std::vector<cv::Point2d> FindStaticBlobs(const std::vector<FrameDetections>& buf, double radius,
                                         double fraction) {
  std::vector<cv::Point2d> out;
  if (buf.size() < 3) return out;
  const double need = fraction * static_cast<double>(buf.size());
  for (const FrameDetections& f : buf) {
    for (const Blob& b : f.blobs) {
      bool known = false;
      for (const cv::Point2d& s : out) known |= Dist(s, b.center) < 2 * radius;
      if (known) continue;
      int hits = 0;
      for (const FrameDetections& g : buf) {
        for (const Blob& c : g.blobs) {
          if (Dist(c.center, b.center) <= radius) { ++hits; break; }
        }
      }
      if (hits >= need) out.push_back(b.center);
    }
  }
  return out;
}

bool IsStatic(const cv::Point2d& p, const std::vector<cv::Point2d>& statics, double radius) {
  for (const cv::Point2d& s : statics)
    if (Dist(s, p) <= 2 * radius) return true;
  return false;
}

std::vector<Blob> Moving(const std::vector<Blob>& blobs, const std::vector<cv::Point2d>& statics,
                         double radius) {
  std::vector<Blob> out;
  for (const Blob& b : blobs)
    if (!IsStatic(b.center, statics, radius)) out.push_back(b);
  return out;
}

// ---------------------------------------------------------------------------------------------
// Automatic labelling of six moving blobs: shoulder on top, then trochanter, condyle, malleolus;
// of the two lowest, the posterior one (against the walking direction) is the heel.
std::optional<std::array<int, kNumLandmarks>> LabelSix(const std::vector<Blob>& b,
                                                       bool right_to_left) {
  if (b.size() != kNumLandmarks) return std::nullopt;
  std::array<int, kNumLandmarks> idx;
  std::iota(idx.begin(), idx.end(), 0);
  std::sort(idx.begin(), idx.end(), [&](int i, int j) { return b[i].center.y < b[j].center.y; });
  auto P = [&](int k) { return b[idx[k]].center; };
  const double span = P(3).y - P(0).y;
  if (span <= 0) return std::nullopt;
  // Clear vertical order of the four upper markers.
  for (int k = 0; k < 3; ++k)
    if (P(k + 1).y - P(k).y < 0.08 * span) return std::nullopt;
  // The malleolus above both foot markers.
  if (P(4).y - P(3).y < 1.0) return std::nullopt;
  const double thigh = Dist(P(1), P(2)), leg = Dist(P(2), P(3));
  if (thigh < 0.6 * leg || thigh > 1.6 * leg) return std::nullopt;
  const double hat = Dist(P(0), P(1));
  if (hat < 0.3 * thigh || hat > 1.6 * thigh) return std::nullopt;
  for (int k = 4; k < 6; ++k)
    if (Dist(P(k), P(3)) > 0.6 * leg) return std::nullopt;
  if (std::abs(P(4).x - P(5).x) < 0.02 * (thigh + leg)) return std::nullopt;
  std::array<int, kNumLandmarks> out;
  for (int k = 0; k < 4; ++k) out[k] = idx[k];
  const bool first_is_posterior = right_to_left ? P(4).x > P(5).x : P(4).x < P(5).x;
  out[kH] = first_is_posterior ? idx[4] : idx[5];
  out[kMT] = first_is_posterior ? idx[5] : idx[4];
  return out;
}

// ---------------------------------------------------------------------------------------------
struct StepResult {
  std::array<TrackedPoint, kNumLandmarks> points;
  std::vector<std::string> flags;
};

// Tracks the six labelled markers through a sequence of candidate sets (time increasing; the
// backward pass feeds negated times).
class LegTracker {
 public:
  LegTracker(const TrackOptions& opt, const std::array<Blob, kNumLandmarks>& start, double t,
             const std::array<cv::Point2d, kNumLandmarks>& velocity,
             const std::vector<cv::Point2d>& statics)
      : opt_(opt), statics_(statics) {
    for (size_t s = 0; s < kSegments.size(); ++s)
      ref_len_[s] = Dist(start[kSegments[s][0]].center, start[kSegments[s][1]].center);
    const double leg_px = ref_len_[1] + ref_len_[2];
    px_per_m_ = leg_px / kLegLengthM;
    for (int i = 0; i < kNumLandmarks; ++i) {
      const double a = opt.accel_mps2 * kAccelScale[i] * px_per_m_;
      // White-acceleration density so that one 25 Hz step adds a position spread of ~a dt^2.
      const double q = a * a * 0.04;
      filter_[i].Init(start[i].center, t, q, kMeasurementSigmaPx, 0.5 * px_per_m_);
      filter_[i].SetVelocity(velocity[i]);
      ref_area_[i] = start[i].area_px;
      ref_edge_[i] = start[i].edge_radius_px;
      ref_contrast_[i] = start[i].contrast;
      lost_run_[i] = 0;
    }
  }

  const std::array<double, 6>& reference_lengths() const { return ref_len_; }

  // Predicts all markers to time t; returns the search windows (merged when overlapping).
  std::vector<cv::Rect> Predict(double t, cv::Size image) {
    image_ = image;
    std::vector<cv::Rect> rects;
    for (int i = 0; i < kNumLandmarks; ++i) {
      pred_[i] = filter_[i].Predict(t);
      const cv::Matx22d S = filter_[i].InnovationCovariance();
      const double tr = S(0, 0) + S(1, 1), det = S(0, 0) * S(1, 1) - S(0, 1) * S(1, 0);
      const double lmax = tr / 2 + std::sqrt(std::max(0.0, tr * tr / 4 - det));
      const double r_marker = std::sqrt(ref_area_[i] / CV_PI);
      const double r = std::clamp(std::sqrt(opt_.gate_chi2 * lmax) + 4 * r_marker + 4, 16.0,
                                  opt_.max_window_fraction * std::max(image.width, image.height));
      cv::Rect rc(cvFloor(pred_[i].x - r), cvFloor(pred_[i].y - r), cvCeil(2 * r) + 1,
                  cvCeil(2 * r) + 1);
      rc &= cv::Rect(0, 0, image.width, image.height);
      if (rc.area() > 0) rects.push_back(rc);
    }
    // Merge overlapping windows so a blob is never cut between two of them.
    bool merged = true;
    while (merged) {
      merged = false;
      for (size_t a = 0; a < rects.size() && !merged; ++a)
        for (size_t b = a + 1; b < rects.size() && !merged; ++b)
          if ((rects[a] & rects[b]).area() > 0) {
            rects[a] |= rects[b];
            rects.erase(rects.begin() + static_cast<long>(b));
            merged = true;
          }
    }
    return rects;
  }

  // A marker lost for a few frames is searched for in the whole frame.
  bool NeedsFullFrame() const {
    for (int i = 0; i < kNumLandmarks; ++i)
      if (lost_run_[i] >= 2) return true;
    return false;
  }

  StepResult Update(const std::vector<Blob>& all_candidates) {
    std::vector<const Blob*> cand;  // into all_candidates (no copies of boundaries, patches)
    for (const Blob& b : all_candidates) {
      if (b.touches_roi_border || IsStatic(b.center, statics_, opt_.static_radius_px)) continue;
      cand.push_back(&b);
    }
    const int n = kNumLandmarks, m = static_cast<int>(cand.size());
    // Costs: squared Mahalanobis distance inside the gate; each marker has a dummy column
    // ("not seen") at the gate value.
    std::vector<double> d2(static_cast<size_t>(n) * std::max(m, 1), kUnassignedCost);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < m; ++j) {
        const double v = filter_[i].Mahalanobis2(cand[j]->center);
        if (v <= opt_.gate_chi2) d2[i * m + j] = v;
      }
    std::vector<char> forbidden(d2.size(), 0);
    std::array<int, kNumLandmarks> assign{};
    std::vector<std::string> flags;
    std::array<bool, kNumLandmarks> rejected{};
    for (int round = 0; round < 8; ++round) {
      const int cols = m + n;
      std::vector<double> cost(static_cast<size_t>(n) * cols, kUnassignedCost);
      for (int i = 0; i < n; ++i) {
        for (int j = 0; j < m; ++j)
          if (!forbidden[i * m + j]) cost[i * cols + j] = d2[i * m + j];
        cost[i * cols + m + i] = opt_.gate_chi2;
      }
      const std::vector<int> a = SolveAssignment(cost, n, cols);
      for (int i = 0; i < n; ++i) {
        const int j = a[i];
        assign[i] = (j >= 0 && j < m && cost[i * cols + j] <= opt_.gate_chi2) ? j : -1;
      }
      // Body model: reject the worse-fitting end of the most violated segment, forbid that
      // pairing and assign again.
      int worst_i = -1;
      double worst = 1.0;
      for (size_t s = 0; s < kSegments.size(); ++s) {
        const int a0 = kSegments[s][0], a1 = kSegments[s][1];
        if (assign[a0] < 0 || assign[a1] < 0) continue;
        const double len = Dist(cand[assign[a0]]->center, cand[assign[a1]]->center);
        const double dev =
            std::abs(len - ref_len_[s]) / (opt_.length_tolerance * ref_len_[s] + 3.0);
        if (dev > worst) {
          worst = dev;
          worst_i = d2[a0 * m + assign[a0]] > d2[a1 * m + assign[a1]] ? a0 : a1;
        }
      }
      // Joint order down the leg (image y grows downwards).
      for (int i = kS; i < kM; ++i) {
        if (assign[i] < 0 || assign[i + 1] < 0) continue;
        if (cand[assign[i]]->center.y >= cand[assign[i + 1]]->center.y) {
          const int w = d2[i * m + assign[i]] > d2[(i + 1) * m + assign[i + 1]] ? i : i + 1;
          if (worst_i < 0) worst_i = w;
        }
      }
      if (worst_i < 0) break;
      forbidden[worst_i * m + assign[worst_i]] = 1;
      rejected[worst_i] = true;
    }
    // A marker that was lost is re-acquired only next to a body-model neighbour seen in this
    // frame (the segment between them passed the length check above): a lone blob near a stale
    // prediction is not trusted.
    {
      std::array<bool, kNumLandmarks> anchored{};
      for (int i = 0; i < n; ++i) anchored[i] = assign[i] >= 0 && lost_run_[i] == 0;
      bool changed = true;
      while (changed) {
        changed = false;
        for (int i = 0; i < n; ++i) {
          if (anchored[i] || assign[i] < 0) continue;
          for (const auto& seg : kSegments) {
            const int other = seg[0] == i ? seg[1] : seg[1] == i ? seg[0] : -1;
            if (other >= 0 && anchored[other]) {
              anchored[i] = true;
              changed = true;
              break;
            }
          }
        }
      }
      for (int i = 0; i < n; ++i)
        if (assign[i] >= 0 && !anchored[i]) assign[i] = -1;
    }

    StepResult out;
    for (int i = 0; i < n; ++i) {
      TrackedPoint& tp = out.points[i];
      const int j = assign[i];
      if (j < 0 || cand[j]->area_px < opt_.min_area_ratio * ref_area_[i]) {
        ++lost_run_[i];
        if (j >= 0)
          out.flags.push_back(Cat("partly_hidden:", LandmarkName(kAllLandmarks[i]), "(area ",
                                  std::lround(100 * cand[j]->area_px / ref_area_[i]), "%)"));
        else if (rejected[i]) out.flags.push_back(Cat("body_model_reject:", LandmarkName(kAllLandmarks[i])));
        continue;
      }
      const Blob& b = *cand[j];
      const double r_area = b.area_px / ref_area_[i];
      cv::Point2d centre = b.center;
      // A marker cut by the image edge is partly outside it.
      const double edge = b.radius_px + 1.5;
      const bool edge_cut = b.center.x < edge || b.center.y < edge ||
                            b.center.x > image_.width - 1 - edge ||
                            b.center.y > image_.height - 1 - edge;
      // A partly covered disc is lopsided: its centroid leaves the centre of its enclosing
      // circle (a motion-blurred disc stays symmetric and keeps its centroid).
      cv::Point2f mc;
      float mr = 0;
      if (!b.boundary.empty()) cv::minEnclosingCircle(b.boundary, mc, mr);
      const bool lopsided = !b.boundary.empty() &&
                            cv::norm(cv::Point2d(mc.x, mc.y) - b.center) > 0.1 * ref_edge_[i];
      double covered = 0.0;
      if (r_area < opt_.min_fit_area_ratio || (r_area < opt_.partial_area_ratio && lopsided) ||
          edge_cut) {
        // Partly covered (arm, other leg, image edge): the centroid of what is left is biased
        // toward the uncovered side; the model of the known disc behind a straight edge is not,
        // and it says how much of the marker is hidden.
        const OccludedDiscFit fit =
            FitOccludedDisc(b, ref_edge_[i], cv::Rect(0, 0, image_.width, image_.height));
        // A disc mostly behind an edge cannot show most of the marker's area: such a fit is
        // the model failing on an unoccluded blob (motion blur, compression), not an occluder,
        // and the blob's centroid is kept.
        const bool implausible = fit.ok && fit.outside == 0.0 &&
                                 r_area > 1.0 - opt_.max_covered_fraction + 0.25 &&
                                 fit.covered > opt_.max_covered_fraction;
        if (!implausible && (!fit.ok || fit.covered > opt_.max_covered_fraction ||
                             fit.outside > opt_.max_outside_fraction)) {
          ++lost_run_[i];
          out.flags.push_back(Cat("partly_hidden:", LandmarkName(kAllLandmarks[i]), "(area ",
                                  std::lround(100 * r_area), "%, covered ",
                                  std::lround(100 * fit.covered), "%)"));
          continue;
        }
        if (!implausible) {
          centre = fit.center;
          covered = fit.covered;
        }
        out.flags.push_back(Cat(implausible ? "occlusion_fit_rejected:" : "partly_hidden_fit:",
                                LandmarkName(kAllLandmarks[i]), "(area ", std::lround(100 * r_area),
                                "%, covered ", std::lround(100 * fit.covered), "%)"));
      }
      filter_[i].Correct(centre);
      lost_run_[i] = 0;
      tp.p = centre;
      tp.status = MarkerStatus::kTracked;
      const double c_gate = std::exp(-0.5 * d2[i * m + j] / opt_.gate_chi2);
      const double c_area = std::min(r_area, 1.0 / r_area);
      const double c_shape = std::clamp((b.circularity - opt_.detector.min_circularity) /
                                            (0.9 - opt_.detector.min_circularity), 0.0, 1.0);
      const double c_contrast = std::min(1.0, b.contrast / (0.7 * ref_contrast_[i]));
      tp.confidence = std::clamp(std::sqrt(c_gate) * std::sqrt(c_area) * std::sqrt(c_shape) *
                                     c_contrast * (1.0 - covered), 0.0, 1.0);
      // Slowly follow the marker's appearance (blur changes with speed).
      if (tp.confidence > 0.6 && r_area > opt_.partial_area_ratio &&
          r_area < 1.0 / opt_.partial_area_ratio) {
        ref_area_[i] = 0.95 * ref_area_[i] + 0.05 * b.area_px;
        ref_edge_[i] = 0.95 * ref_edge_[i] + 0.05 * b.edge_radius_px;
        ref_contrast_[i] = 0.95 * ref_contrast_[i] + 0.05 * b.contrast;
      }
      if (tp.confidence < opt_.low_confidence)
        out.flags.push_back(Cat("low_confidence:", LandmarkName(kAllLandmarks[i])));
    }
    // Near swaps: exchanging two markers' blobs would cost almost nothing more.
    for (int i = 0; i < n; ++i)
      for (int k = i + 1; k < n; ++k) {
        const int ji = assign[i], jk = assign[k];
        if (ji < 0 || jk < 0) continue;
        const double now = d2[i * m + ji] + d2[k * m + jk];
        const double swapped = d2[i * m + jk] + d2[k * m + ji];
        if (swapped < 2 * opt_.gate_chi2 && swapped - now < 4.0)
          out.flags.push_back(Cat("near_swap:", LandmarkName(kAllLandmarks[i]), "/",
                                  LandmarkName(kAllLandmarks[k])));
      }
    // Reference lengths follow the skin-marker variation slowly.
    for (size_t s = 0; s < kSegments.size(); ++s) {
      const auto& p0 = out.points[kSegments[s][0]];
      const auto& p1 = out.points[kSegments[s][1]];
      if (p0.status == MarkerStatus::kTracked && p1.status == MarkerStatus::kTracked &&
          p0.confidence > 0.6 && p1.confidence > 0.6)
        ref_len_[s] = 0.98 * ref_len_[s] + 0.02 * Dist(p0.p, p1.p);
    }
    return out;
  }

 private:
  const TrackOptions& opt_;
  const std::vector<cv::Point2d>& statics_;
  std::array<MarkerFilter, kNumLandmarks> filter_;
  std::array<cv::Point2d, kNumLandmarks> pred_;
  std::array<double, 6> ref_len_{};
  std::array<double, kNumLandmarks> ref_area_{}, ref_contrast_{}, ref_edge_{};
  std::array<int, kNumLandmarks> lost_run_{};
  double px_per_m_ = 1.0;
  cv::Size image_;
};

// ---------------------------------------------------------------------------------------------
// Gap filling (model-based where possible): runs of lost frames, bounded by tracked frames on
// both sides and no longer than max_gap, are filled from 2 tracked samples on each side. For
// each body-model neighbour tracked through the gap and on those anchors (the trochanter: the
// shoulder and the condyle), the vector from the neighbour is interpolated as its angle and its
// length, each a cubic in time: the segments are nearly rigid and rotate smoothly, and the
// body's forward speed changes and vertical bob, shared by both markers, need no
// interpolation. The estimates from all such neighbours are averaged (the trunk's and the
// thigh's rotations err independently); without one, the position itself is interpolated.
constexpr std::array<std::array<int, 3>, kNumLandmarks> kFillReference = {
    {{kT, -1, -1}, {kS, kC, -1}, {kT, kM, -1}, {kH, kMT, kC}, {kM, kMT, -1}, {kM, kH, -1}}};

void FillGaps(std::vector<TrackedFrame>* frames, int max_gap) {
  const int n = static_cast<int>(frames->size());
  auto tracked = [&](int k, int l) {
    return k >= 0 && k < n && (*frames)[k].points[l].status == MarkerStatus::kTracked;
  };
  for (int l = 0; l < kNumLandmarks; ++l) {
    int k = 0;
    while (k < n) {
      if ((*frames)[k].points[l].status != MarkerStatus::kLost) { ++k; continue; }
      int e = k;
      while (e < n && (*frames)[e].points[l].status == MarkerStatus::kLost) ++e;
      const int len = e - k;
      std::vector<int> anchors;
      for (int a = k - 1; a >= k - 2 && tracked(a, l); --a) anchors.push_back(a);
      const size_t before = anchors.size();
      for (int a = e; a <= e + 1 && tracked(a, l); ++a) anchors.push_back(a);
      const size_t after = anchors.size() - before;
      if (len > max_gap || before < 1 || after < 1) { k = e; continue; }
      // Candidate references: the body-model neighbours tracked on every anchor and through
      // the gap.
      std::vector<int> refs;
      refs.reserve(4);
      for (int r : kFillReference[l]) {
        if (r < 0) continue;
        bool ok = true;
        for (int a : anchors) ok &= tracked(a, r);
        for (int g = k; g < e; ++g) ok &= tracked(g, r);
        if (ok) refs.push_back(r);
      }
      const int degree = std::min<int>(3, static_cast<int>(anchors.size()) - 1);
      const double tc = 0.5 * ((*frames)[k - 1].time_s + (*frames)[e].time_s);
      // Cubics in time of the angle and the length of the vector from the reference (a segment
      // of nearly constant length rotating smoothly), or of the position without one.
      auto predict = [&](int ref) {
        auto ref_p = [&](int g) { return ref >= 0 ? (*frames)[g].points[ref].p : cv::Point2d(0, 0); };
        std::vector<cv::Point2d> outp;
        cv::Mat A(static_cast<int>(anchors.size()), degree + 1, CV_64F);
        cv::Mat bx(A.rows, 1, CV_64F), by(A.rows, 1, CV_64F);
        double ang0 = 0;
        for (int r = 0; r < A.rows; ++r) {
          const TrackedFrame& f = (*frames)[anchors[r]];
          const double dt = f.time_s - tc;
          for (int c = 0; c <= degree; ++c) A.at<double>(r, c) = std::pow(dt, c);
          const cv::Point2d v = f.points[l].p - ref_p(anchors[r]);
          if (ref >= 0) {
            double ang = std::atan2(v.y, v.x);
            if (r == 0) ang0 = ang;
            ang = ang0 + std::remainder(ang - ang0, 2 * CV_PI);
            bx.at<double>(r) = ang;
            by.at<double>(r) = std::hypot(v.x, v.y);
          } else {
            bx.at<double>(r) = v.x;
            by.at<double>(r) = v.y;
          }
        }
        cv::Mat cx, cy;
        if (!cv::solve(A, bx, cx, cv::DECOMP_SVD) || !cv::solve(A, by, cy, cv::DECOMP_SVD)) return outp;
        for (int g = k; g < e; ++g) {
          const double dt = (*frames)[g].time_s - tc;
          double x = 0, y = 0;
          for (int c = 0; c <= degree; ++c) {
            x += cx.at<double>(c) * std::pow(dt, c);
            y += cy.at<double>(c) * std::pow(dt, c);
          }
          const cv::Point2d v = ref >= 0 ? cv::Point2d(y * std::cos(x), y * std::sin(x)) : cv::Point2d(x, y);
          outp.push_back(ref_p(g) + v);
        }
        return outp;
      };
      if (refs.empty()) refs.push_back(-1);
      std::vector<cv::Point2d> est(static_cast<size_t>(len), cv::Point2d(0, 0));
      int used = 0;
      for (int r : refs) {
        const std::vector<cv::Point2d> pr = predict(r);
        if (pr.size() != est.size()) continue;
        for (size_t i = 0; i < est.size(); ++i) est[i] += pr[i];
        ++used;
      }
      if (used > 0) {
        std::string from;
        for (int r : refs)
          if (r >= 0) from += (from.empty() ? "" : "+") + std::string(LandmarkName(kAllLandmarks[r]));
        for (int g = k; g < e; ++g) {
          TrackedFrame& f = (*frames)[g];
          f.points[l].p = est[g - k] * (1.0 / used);
          f.points[l].status = MarkerStatus::kFilled;
          // Filled positions are estimates: confidence falls with the gap length.
          f.points[l].confidence = 0.45 * (1.0 - static_cast<double>(len - 1) / (max_gap + 1));
          f.flags.push_back(Cat("filled:", LandmarkName(kAllLandmarks[l]),
                                from.empty() ? "" : Cat("(from ", from, ")")));
        }
      }
      k = e;
    }
  }
  for (TrackedFrame& f : *frames)
    for (int l = 0; l < kNumLandmarks; ++l)
      if (f.points[l].status == MarkerStatus::kLost) {
        f.points[l].p = {std::numeric_limits<double>::quiet_NaN(),
                         std::numeric_limits<double>::quiet_NaN()};
        f.points[l].confidence = 0.0;
        f.flags.push_back(Cat("lost:", LandmarkName(kAllLandmarks[l])));
      }
}

struct UserLabels {
  long long frame = -1;
  std::array<cv::Point2d, kNumLandmarks> p;
};

UserLabels ReadUserLabels(const std::filesystem::path& path) {
  const LandmarkTable t = ReadLandmarkCsv(path);
  if (t.unit != "px") throw InputError(Cat(path.string(), ": labels must be in px, not ", t.unit));
  if (t.rows() != 1)
    throw InputError(Cat(path.string(), ": labels file must have exactly 1 row, has ", t.rows()));
  UserLabels u;
  u.frame = t.frame[0];
  for (Landmark l : kAllLandmarks) {
    const int i = LandmarkIndex(l);
    if (!t.Present(l) || !std::isfinite(t.x[i][0]) || !std::isfinite(t.y[i][0]))
      throw InputError(Cat(path.string(), ": column '", LandmarkColumnX(l, "px"),
                           "': every landmark needs a position"));
    u.p[i] = {t.x[i][0], t.y[i][0]};
  }
  return u;
}

}  // namespace

const char* MarkerStatusName(MarkerStatus s) {
  switch (s) {
    case MarkerStatus::kTracked: return "tracked";
    case MarkerStatus::kFilled: return "filled";
    case MarkerStatus::kLost: return "lost";
  }
  return "lost";
}

void TrackOptions::Check() const {
  sampling.Check();
  detector.Check();
  SAGITTA_CHECK_OPTION(max_gap_frames >= 0 && max_gap_frames <= 1000, "max_gap", max_gap_frames,
                       "in 0..1000 frames");
  SAGITTA_CHECK_OPTION(label_radius_px > 0, "label_radius_px", label_radius_px, "> 0");
  SAGITTA_CHECK_OPTION(static_window_s > 0, "static_window_s", static_window_s, "> 0");
  SAGITTA_CHECK_OPTION(static_radius_px > 0, "static_radius_px", static_radius_px, "> 0");
  SAGITTA_CHECK_OPTION(static_fraction > 0 && static_fraction <= 1, "static_fraction",
                       static_fraction, "in (0, 1]");
  SAGITTA_CHECK_OPTION(max_acquire_s >= static_window_s, "max_acquire_s", max_acquire_s,
                       ">= static_window_s");
  SAGITTA_CHECK_OPTION(length_tolerance > 0 && length_tolerance < 1, "length_tolerance",
                       length_tolerance, "in (0, 1)");
  SAGITTA_CHECK_OPTION(min_area_ratio >= 0 && min_area_ratio < 1, "min_area_ratio",
                       min_area_ratio, "in [0, 1)");
  SAGITTA_CHECK_OPTION(min_fit_area_ratio >= min_area_ratio && min_fit_area_ratio <= 1,
                       "min_fit_area_ratio", min_fit_area_ratio, "in [min_area_ratio, 1]");
  SAGITTA_CHECK_OPTION(partial_area_ratio >= min_area_ratio && partial_area_ratio <= 1,
                       "partial_area_ratio", partial_area_ratio, "in [min_area_ratio, 1]");
  SAGITTA_CHECK_OPTION(max_covered_fraction >= 0 && max_covered_fraction < 1,
                       "max_covered_fraction", max_covered_fraction, "in [0, 1)");
  SAGITTA_CHECK_OPTION(max_outside_fraction >= 0 && max_outside_fraction <= 0.5,
                       "max_outside_fraction", max_outside_fraction, "in [0, 0.5]");
  SAGITTA_CHECK_OPTION(reacquire_every >= 1, "reacquire_every", reacquire_every, ">= 1 frame");
  SAGITTA_CHECK_OPTION(max_window_fraction > 0 && max_window_fraction <= 1, "max_window_fraction",
                       max_window_fraction, "in (0, 1]");
  SAGITTA_CHECK_OPTION(accel_mps2 > 0, "accel_mps2", accel_mps2, "> 0");
  SAGITTA_CHECK_OPTION(gate_chi2 > 0, "gate_chi2", gate_chi2, "> 0");
  SAGITTA_CHECK_OPTION(low_confidence >= 0 && low_confidence <= 1, "low_confidence",
                       low_confidence, "in [0, 1]");
}

TrackResult TrackVideo(const std::filesystem::path& video, const TrackOptions& opt) {
  opt.Check();
  std::optional<UserLabels> user;
  if (!opt.labels_csv.empty()) user = ReadUserLabels(opt.labels_csv);

  FrameSampler sampler(video, opt.sampling);
  TrackResult res;
  res.video = video;
  res.video_info = sampler.info();
  res.native_rate = opt.sampling.native;
  const cv::Size image(res.video_info.width, res.video_info.height);
  if (opt.expected_image_size.width > 0 && image != opt.expected_image_size) {
    throw InputError(Cat(video.string(), ": frame size ", image.width, "x", image.height,
                         " differs from the calibration's ", opt.expected_image_size.width, "x",
                         opt.expected_image_size.height));
  }
  BlobDetector detector(opt.detector);
  cv::Mat bgr;  // the one frame buffer, reused
  long long index = 0;
  double t = 0.0;
  long long missed_seen = 0;
  auto next = [&](FrameDetections* f) {
    if (!sampler.Next(bgr, &index, &t)) return false;
    f->frame = index;
    f->time_s = t;
    f->missed_before = sampler.stats().missed_targets > missed_seen;
    missed_seen = sampler.stats().missed_targets;
    return true;
  };
  const cv::Rect full(0, 0, image.width, image.height);

  // --- Acquisition: full-frame detections of the first frames (points only; frames are not kept).
  std::vector<FrameDetections> buf;
  std::vector<cv::Point2d> statics;
  bool statics_done = false;
  int label_k = -1;
  std::array<int, kNumLandmarks> label_idx{};
  size_t max_moving = 0, max_any = 0;
  bool ended = false;
  auto direction_from = [&](size_t upto, bool* rtl, std::string* evidence) {
    // The body translates across the image: the mean x displacement of the moving blobs
    // between consecutive frames (mutual nearest neighbours). Per-blob displacements, not the
    // mean position: markers entering or leaving the view would move a mean position the
    // wrong way.
    const double reach = std::max(20.0, 0.06 * image.width);
    double sum_dx = 0;
    int matches = 0;
    // Centres only: this runs on the whole buffer once per acquired frame.
    auto centres = [&](size_t k) {
      std::vector<cv::Point2d> c;
      for (const Blob& b : buf[k].blobs)
        if (!IsStatic(b.center, statics, opt.static_radius_px)) c.push_back(b.center);
      return c;
    };
    auto nearest = [&](const cv::Point2d& p, const std::vector<cv::Point2d>& in) {
      int best = -1;
      double bd = reach;
      for (int j = 0; j < static_cast<int>(in.size()); ++j) {
        const double d = Dist(in[j], p);
        if (d < bd) { bd = d; best = j; }
      }
      return best;
    };
    std::vector<cv::Point2d> prev = upto > 0 ? centres(0) : std::vector<cv::Point2d>{};
    for (size_t k = 1; k < upto; ++k) {
      std::vector<cv::Point2d> cur = centres(k);
      for (size_t i = 0; i < cur.size(); ++i) {
        const int j = nearest(cur[i], prev);
        if (j < 0 || nearest(prev[j], cur) != static_cast<int>(i)) continue;  // mutual
        sum_dx += cur[i].x - prev[j].x;
        ++matches;
      }
      prev = std::move(cur);
    }
    if (matches < 20) return false;
    const double mean = sum_dx / matches;
    if (std::abs(mean) < 0.3) return false;
    *rtl = mean < 0;
    *evidence = Cat("moving markers shift ", std::lround(10 * mean) / 10.0,
                    " px per frame in x on average (", matches, " frame-to-frame matches over ",
                    std::lround(1000 * (buf[upto - 1].time_s - buf[0].time_s)), " ms)");
    return true;
  };
  bool rtl = false;
  bool have_direction = false;
  std::string evidence;
  size_t label_checked = 0;  // frames [0, label_checked) already rejected
  auto try_label = [&]() {
    // The first frame (with its successor) that the labelling rules accept.
    for (size_t k = label_checked; k + 1 < buf.size() && label_k < 0; ++k, label_checked = k) {
      const std::vector<Blob> mk = Moving(buf[k].blobs, statics, opt.static_radius_px);
      const std::vector<Blob> mn = Moving(buf[k + 1].blobs, statics, opt.static_radius_px);
      const auto a = LabelSix(mk, rtl), b = LabelSix(mn, rtl);
      if (!a || !b) continue;
      bool consistent = true;
      for (int i = 0; i < kNumLandmarks; ++i) {
        // Each marker's nearest blob in the next frame carries the same label.
        int best = -1;
        double bd = 1e30;
        for (int j = 0; j < kNumLandmarks; ++j) {
          const double d = Dist(mk[(*a)[i]].center, mn[(*b)[j]].center);
          if (d < bd) { bd = d; best = j; }
        }
        consistent &= best == i;
      }
      if (consistent) {
        label_k = static_cast<int>(k);
        label_idx = *a;
      }
    }
  };
  while (true) {
    FrameDetections f;
    if (!next(&f)) { ended = true; break; }
    detector.Detect(bgr, full, &f.blobs);
    ++res.full_frame_detections;
    max_any = std::max(max_any, f.blobs.size());
    buf.push_back(std::move(f));
    const double span = buf.back().time_s - buf.front().time_s;
    if (user) {
      if (buf.back().frame >= user->frame && span >= opt.static_window_s) break;
      continue;
    }
    if (!statics_done && span >= opt.static_window_s) {
      statics = FindStaticBlobs(buf, opt.static_radius_px, opt.static_fraction);
      statics_done = true;
    }
    if (statics_done && !have_direction) have_direction = direction_from(buf.size(), &rtl, &evidence);
    if (statics_done && have_direction) {
      try_label();
      if (label_k >= 0) break;
    }
    if (span >= opt.max_acquire_s) break;
  }
  if (buf.empty()) throw InputError(Cat(video.string(), ": no decodable video frame"));
  if (!statics_done) {
    // A clip shorter than the static window: judge on all of it.
    statics = FindStaticBlobs(buf, opt.static_radius_px, opt.static_fraction);
    statics_done = true;
    if (!user && buf.size() >= 2) {
      have_direction = direction_from(buf.size(), &rtl, &evidence);
      if (have_direction) try_label();
    }
  }
  for (const FrameDetections& f : buf)
    max_moving = std::max(max_moving, Moving(f.blobs, statics, opt.static_radius_px).size());
  res.static_blobs = statics;
  const double acq_s = buf.back().time_s - buf.front().time_s;

  std::array<Blob, kNumLandmarks> start;
  if (user) {
    auto it = std::find_if(buf.begin(), buf.end(), [&](const FrameDetections& f) { return f.frame == user->frame; });
    if (it == buf.end())
      throw InputError(Cat(opt.labels_csv.string(), ": frame ", user->frame,
                           " is not one of the output frames of ", video.string()));
    label_k = static_cast<int>(it - buf.begin());
    for (int i = 0; i < kNumLandmarks; ++i) {
      double bd = opt.label_radius_px;
      int best = -1;
      for (int j = 0; j < static_cast<int>(it->blobs.size()); ++j) {
        const double d = Dist(it->blobs[j].center, user->p[i]);
        if (d < bd) { bd = d; best = j; }
      }
      if (best < 0)
        throw InputError(Cat(opt.labels_csv.string(), ": ", LandmarkName(kAllLandmarks[i]), " at (",
                             user->p[i].x, ", ", user->p[i].y, ") in frame ", user->frame,
                             ": no marker blob within ", opt.label_radius_px, " px"));
      start[i] = it->blobs[best];
    }
    res.labels_from_user = true;
    have_direction = direction_from(buf.size(), &rtl, &evidence);
    if (!have_direction) {
      // Not translating (e.g. a treadmill): the toe marker is anterior of the heel.
      rtl = start[kMT].center.x < start[kH].center.x;
      evidence = "labelled heel -> metatarsal direction";
    }
  } else if (label_k < 0) {
    if (max_any == 0)
      throw ProcessingError(Cat(video.string(), ": no markers found in the first ",
                                std::lround(acq_s * 1000), " ms (no blob brighter than ",
                                opt.detector.threshold, ")"));
    if (max_moving < kNumLandmarks)
      throw ProcessingError(Cat(video.string(), ": found at most ", max_moving,
                                " moving markers in the first ", std::lround(acq_s * 1000),
                                " ms, need all 6 (shoulder, trochanter, condyle, malleolus, heel, "
                                "metatarsal) visible in one frame"));
    throw ProcessingError(Cat(video.string(), ": could not label the six markers in the first ",
                              std::lround(acq_s * 1000),
                              " ms (no frame with exactly six moving markers in the expected "
                              "body order); give approximate positions with --labels"));
  } else {
    for (int i = 0; i < kNumLandmarks; ++i)
      start[i] = Moving(buf[label_k].blobs, statics, opt.static_radius_px)[label_idx[i]];
  }
  res.right_to_left = rtl;
  res.direction_evidence = evidence;
  res.label_frame = buf[label_k].frame;

  // Initial velocities from the neighbouring frame's nearest blobs (when there is one).
  std::array<cv::Point2d, kNumLandmarks> vel{};
  const int nb = label_k + 1 < static_cast<int>(buf.size()) ? label_k + 1 : label_k - 1;
  if (nb >= 0 && nb != label_k) {
    const double dt = buf[nb].time_s - buf[label_k].time_s;
    for (int i = 0; i < kNumLandmarks; ++i) {
      double bd = 1e30;
      cv::Point2d q = start[i].center;
      for (const Blob& b : buf[nb].blobs) {
        const double d = Dist(b.center, start[i].center);
        if (d < bd) { bd = d; q = b.center; }
      }
      vel[i] = (q - start[i].center) * (1.0 / dt);
    }
  }
  auto start_frame = [&]() {
    TrackedFrame tf;
    tf.frame = buf[label_k].frame;
    tf.time_s = buf[label_k].time_s;
    for (int i = 0; i < kNumLandmarks; ++i) {
      tf.points[i].p = start[i].center;
      tf.points[i].status = MarkerStatus::kTracked;
      tf.points[i].confidence = 1.0;
    }
    tf.flags.push_back(res.labels_from_user ? "labelled_by_user" : "labelled");
    return tf;
  };

  // --- Backward over the buffered frames before the labelling frame (time negated).
  std::vector<TrackedFrame> before;
  {
    std::array<cv::Point2d, kNumLandmarks> vneg;
    for (int i = 0; i < kNumLandmarks; ++i) vneg[i] = -vel[i];
    LegTracker back(opt, start, -buf[label_k].time_s, vneg, statics);
    for (int k = label_k - 1; k >= 0; --k) {
      back.Predict(-buf[k].time_s, image);
      StepResult r = back.Update(buf[k].blobs);
      TrackedFrame tf;
      tf.frame = buf[k].frame;
      tf.time_s = buf[k].time_s;
      tf.points = r.points;
      tf.flags = std::move(r.flags);
      if (buf[k + 1].missed_before) tf.flags.push_back("missing_source_frame_after");
      before.push_back(std::move(tf));
    }
  }
  std::reverse(before.begin(), before.end());
  res.frames = std::move(before);
  res.frames.push_back(start_frame());

  // --- Forward: the rest of the buffer, then the live frames with windowed detection.
  LegTracker fwd(opt, start, buf[label_k].time_s, vel, statics);
  res.segment_length_px = fwd.reference_lengths();
  double r_sum = 0;
  for (const Blob& b : start) r_sum += b.radius_px;
  res.mean_marker_radius_px = r_sum / kNumLandmarks;
  auto push = [&](const FrameDetections& f, StepResult&& r) {
    TrackedFrame tf;
    tf.frame = f.frame;
    tf.time_s = f.time_s;
    tf.points = r.points;
    tf.flags = std::move(r.flags);
    if (f.missed_before) tf.flags.push_back("missing_source_frame_before");
    res.frames.push_back(std::move(tf));
  };
  for (size_t k = label_k + 1; k < buf.size(); ++k) {
    fwd.Predict(buf[k].time_s, image);
    push(buf[k], fwd.Update(buf[k].blobs));
  }
  buf.clear();
  buf.shrink_to_fit();
  if (!ended) {
    FrameDetections f;
    int since_full = opt.reacquire_every;  // frames since the last full-frame search
    while (next(&f)) {
      f.blobs.clear();
      const std::vector<cv::Rect> windows = fwd.Predict(f.time_s, image);
      // Re-acquisition in the whole frame only every reacquire_every frames: a marker that has
      // left the view would otherwise cost a full-frame search on every remaining frame.
      ++since_full;
      if (fwd.NeedsFullFrame() && since_full >= opt.reacquire_every) {
        since_full = 0;
        detector.Detect(bgr, full, &f.blobs);
        ++res.full_frame_detections;
      } else {
        for (const cv::Rect& w : windows) detector.Detect(bgr, w, &f.blobs);
      }
      push(f, fwd.Update(f.blobs));
    }
  }
  res.timing = sampler.stats();
  res.rate_hz = sampler.output_rate_hz();

  FillGaps(&res.frames, opt.max_gap_frames);
  const double nf = static_cast<double>(res.frames.size());
  for (int l = 0; l < kNumLandmarks; ++l) {
    LandmarkSummary& s = res.summary[l];
    double csum = 0;
    int cn = 0;
    for (const TrackedFrame& f : res.frames) {
      const TrackedPoint& p = f.points[l];
      if (p.status == MarkerStatus::kTracked) s.tracked_fraction += 1;
      if (p.status == MarkerStatus::kFilled) s.filled_fraction += 1;
      if (p.status == MarkerStatus::kLost) s.lost_fraction += 1;
      if (p.status != MarkerStatus::kLost) { csum += p.confidence; ++cn; }
    }
    s.tracked_fraction /= nf;
    s.filled_fraction /= nf;
    s.lost_fraction /= nf;
    s.mean_confidence = cn ? csum / cn : 0.0;
  }
  return res;
}

}  // namespace sagitta
