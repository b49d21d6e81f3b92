#include "tracker/acquisition.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

#include "core/error.h"
#include "core/statistics.h"
#include "tracker/leg_tracker.h"

namespace sagitta {
namespace {

constexpr int kS = 0, kT = 1, kC = 2, kM = 3, kH = 4, kMT = 5;

double Dist(const cv::Point2d& a, const cv::Point2d& b) { return std::hypot(a.x - b.x, a.y - b.y); }

// Least-squares line y = intercept + slope x through points (x, y); no slope (nullopt) when
// the x values do not spread.
struct Line {
  double slope, intercept;
};
std::optional<Line> FitLine(const std::vector<cv::Point2d>& pts) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (const cv::Point2d& q : pts) sx += q.x, sy += q.y, sxx += q.x * q.x, sxy += q.x * q.y;
  const double n = static_cast<double>(pts.size()), den = n * sxx - sx * sx;
  if (!(std::abs(den) > 1e-12)) return std::nullopt;
  const double slope = (n * sxy - sx * sy) / den;
  return Line{slope, (sy - slope * sx) / n};
}

}  // namespace

std::vector<cv::Point2d> FindStaticBlobs(const std::deque<FrameDetections>& buf, size_t first,
                                         double radius, double fraction) {
  std::vector<cv::Point2d> out;
  if (buf.size() < first + 3) return out;
  const double need = fraction * static_cast<double>(buf.size() - first);
  for (size_t k = first; k < buf.size(); ++k) {
    for (const Blob& b : buf[k].blobs) {
      bool known = false;
      for (const cv::Point2d& s : out) known |= Dist(s, b.center) < 2 * radius;
      if (known) continue;
      int hits = 0;
      for (size_t g = first; g < buf.size(); ++g) {
        for (const Blob& c : buf[g].blobs) {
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

std::optional<std::array<int, kNumLandmarks>> LabelSet(const std::vector<Blob>& b,
                                                       const LandmarkSet& set, bool right_to_left,
                                                       const AcquisitionThresholds& th) {
  const int n = LandmarkCount(set);
  if (static_cast<int>(b.size()) != n || n == 0) return std::nullopt;
  // The landmarks present: the upper chain (of shoulder, trochanter, condyle, malleolus) top to
  // bottom, then the foot markers (a labellable set has at least two of the upper chain, and
  // foot markers only with the condyle and malleolus: LandmarkSetProblem).
  std::vector<int> upper, foot;
  for (int l = 0; l < kNumLandmarks; ++l)
    if (set[l]) (l <= kM ? upper : foot).push_back(l);
  if (upper.size() < 2) return std::nullopt;
  std::vector<int> idx(b.size());
  std::iota(idx.begin(), idx.end(), 0);
  std::sort(idx.begin(), idx.end(), [&](int i, int j) { return b[i].center.y < b[j].center.y; });
  std::array<int, kNumLandmarks> out;
  out.fill(-1);
  for (size_t k = 0; k < upper.size(); ++k) out[upper[k]] = idx[k];
  auto P = [&](int l) { return b[out[l]].center; };
  const int nu = static_cast<int>(upper.size());
  const double span = b[idx[nu - 1]].center.y - b[idx[0]].center.y;
  if (span <= 0) return std::nullopt;
  // Clear vertical order of the upper markers.
  for (int k = 0; k + 1 < nu; ++k)
    if (b[idx[k + 1]].center.y - b[idx[k]].center.y < th.min_step_fraction * span) return std::nullopt;
  // The lowest upper marker (the malleolus when there are foot markers) above both foot markers.
  if (!foot.empty() && b[idx[nu]].center.y - b[idx[nu - 1]].center.y < 1.0) return std::nullopt;
  const double thigh = set[kT] && set[kC] ? Dist(P(kT), P(kC)) : 0.0;
  const double leg = set[kC] && set[kM] ? Dist(P(kC), P(kM)) : 0.0;
  if (set[kT] && set[kC] && set[kM] &&
      (thigh < th.min_thigh_to_leg * leg || thigh > th.max_thigh_to_leg * leg))
    return std::nullopt;
  if (set[kS] && set[kT] && set[kC]) {
    const double hat = Dist(P(kS), P(kT));
    if (hat < th.min_trunk_to_thigh * thigh || hat > th.max_trunk_to_thigh * thigh) return std::nullopt;
  }
  // Posture: the segments of the upper chain present lean from the vertical within bounds.
  auto leans_within = [&](int top, int bottom, double max_deg) {
    if (!set[top] || !set[bottom]) return true;
    const cv::Point2d d = P(bottom) - P(top);  // y down: d.y > 0 by the vertical order
    return std::abs(d.x) <= std::tan(max_deg * std::numbers::pi / 180.0) * d.y;
  };
  if (!leans_within(kS, kT, th.max_trunk_lean_deg) || !leans_within(kT, kC, th.max_thigh_lean_deg) ||
      !leans_within(kC, kM, th.max_leg_lean_deg))
    return std::nullopt;
  // Segment angles from the vertical (y down), positive when the distal end is ahead (in the
  // walking direction); the knee's flexion is the thigh's minus the shank's.
  const double ahead = right_to_left ? -1.0 : 1.0;
  auto angle_deg = [&](int top, int bottom) {
    const cv::Point2d d = P(bottom) - P(top);
    return std::atan2(ahead * d.x, d.y) * 180.0 / std::numbers::pi;
  };
  const bool have_knee = set[kT] && set[kC] && set[kM];
  const double shank_deg = set[kC] && set[kM] ? angle_deg(kC, kM) : 0.0;
  if (have_knee) {
    const double knee = angle_deg(kT, kC) - shank_deg;
    if (std::abs(knee) > th.max_knee_flexion_deg) return std::nullopt;
  }
  for (size_t k = 0; k < foot.size(); ++k)
    if (!set[kM] || leg <= 0 || Dist(b[idx[nu + k]].center, P(kM)) > th.foot_reach * leg) return std::nullopt;
  // Six markers of one kind: the discs (not streaks) within max_area_spread of their median area.
  std::vector<double> areas;
  for (const Blob& x : b)
    if (!x.streak) areas.push_back(x.area_px);
  if (!areas.empty()) {
    const double med = UpperMedian(areas);
    for (const Blob& x : b)
      if (!x.streak && (x.area_px > th.max_area_spread * med || x.area_px < med / th.max_area_spread))
        return std::nullopt;
  }
  if (foot.size() == 2) {
    const cv::Point2d f0 = b[idx[nu]].center, f1 = b[idx[nu + 1]].center;
    if (std::abs(f0.x - f1.x) < th.min_foot_dx * (thigh + leg)) return std::nullopt;
    // Proportion: the foot's length against the leg's (a far-away set of blobs with a real
    // foot under it has a leg many times too long).
    const double foot_len = Dist(f0, f1);
    if (foot_len < th.min_foot_to_leg * leg || foot_len > th.max_foot_to_leg * leg) return std::nullopt;
    // Of the two foot markers the posterior one (against the walking direction) is the heel.
    const bool first_is_posterior = right_to_left ? f0.x > f1.x : f0.x < f1.x;
    out[kH] = first_is_posterior ? idx[nu] : idx[nu + 1];
    out[kMT] = first_is_posterior ? idx[nu + 1] : idx[nu];
    if (set[kC]) {
      // The foot's angle above the horizontal (toe up positive) less the shank's from the vertical.
      const cv::Point2d w = b[out[kMT]].center - b[out[kH]].center;
      const double ankle = std::atan2(-w.y, ahead * w.x) * 180.0 / std::numbers::pi - shank_deg;
      if (std::abs(ankle) > th.max_ankle_deg) return std::nullopt;
    }
  } else if (foot.size() == 1) {
    out[foot[0]] = idx[nu];
  }
  return out;
}

std::optional<std::array<int, kNumLandmarks>> LabelBody(const std::vector<Blob>& b,
                                                        const LandmarkSet& set, bool right_to_left,
                                                        const AcquisitionThresholds& th) {
  const auto c = LabelCandidates(b, set, right_to_left, th);
  if (c.empty()) return std::nullopt;
  return c.front();
}

std::vector<std::array<int, kNumLandmarks>> LabelCandidates(const std::vector<Blob>& b,
                                                            const LandmarkSet& set, bool right_to_left,
                                                            const AcquisitionThresholds& th,
                                                            std::vector<std::array<int, kNumLandmarks>>* others) {
  if (others != nullptr) others->clear();
  const int need = LandmarkCount(set);
  if (need == 0 || static_cast<int>(b.size()) < need) return {};
  if (static_cast<int>(b.size()) == need) {
    if (const auto l = LabelSet(b, set, right_to_left, th)) return {*l};
    return {};
  }
  std::vector<int> order(b.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int i, int j) { return b[i].contrast > b[j].contrast; });
  order.resize(std::min<size_t>(order.size(), static_cast<size_t>(th.max_label_candidates)));
  const int n = static_cast<int>(order.size());
  if (n < need) return {};
  // Every subset of `need` (at most C(12, 6) = 924) that fits, with its total contrast and the
  // total length of its body-model segments.
  struct Fit {
    std::array<int, kNumLandmarks> label;
    double contrast, span, length;
  };
  std::vector<Fit> fits;
  std::vector<int> pick(need);
  std::iota(pick.begin(), pick.end(), 0);
  std::vector<Blob> sub(need);
  while (true) {
    double score = 0;
    for (int k = 0; k < need; ++k) {
      sub[k] = b[order[pick[k]]];
      score += sub[k].contrast;
    }
    if (const auto l = LabelSet(sub, set, right_to_left, th)) {
      Fit f{};
      f.label.fill(-1);
      for (int k = 0; k < kNumLandmarks; ++k)
        if ((*l)[k] >= 0) f.label[k] = order[pick[(*l)[k]]];
      f.contrast = score;
      // The vertical extent of the upper chain (shoulder .. malleolus present): the body's
      // height without the foot (a toe marker is barely below the ankle).
      double top = 1e300, bottom = -1e300;
      for (int k = 0; k <= kM; ++k)
        if (f.label[k] >= 0) {
          top = std::min(top, b[f.label[k]].center.y);
          bottom = std::max(bottom, b[f.label[k]].center.y);
        }
      f.span = bottom - top;
      for (const auto& s : kSegments)
        if (set[s[0]] && set[s[1]]) f.length += Dist(b[f.label[s[0]]].center, b[f.label[s[1]]].center);
      fits.push_back(f);
    }
    int k = need - 1;
    while (k >= 0 && pick[k] == n - need + k) --k;
    if (k < 0) break;
    ++pick[k];
    for (int j = k + 1; j < need; ++j) pick[j] = pick[j - 1] + 1;
  }
  // The strongest subsets (within contrast_tie_fraction of the best total contrast), of them the
  // tallest (within span_tie_fraction), shortest segments first (the first found of equal ones).
  if (fits.empty()) return {};
  double best_contrast = 0, best_span = 0;
  for (const Fit& f : fits) best_contrast = std::max(best_contrast, f.contrast);
  auto strong = [&](const Fit& f) { return f.contrast >= best_contrast * (1 - th.contrast_tie_fraction / need); };
  for (const Fit& f : fits)
    if (strong(f)) best_span = std::max(best_span, f.span);
  std::vector<const Fit*> kept;
  for (const Fit& f : fits)
    if (strong(f) && f.span >= (1 - th.span_tie_fraction) * best_span) kept.push_back(&f);
  std::stable_sort(kept.begin(), kept.end(), [](const Fit* x, const Fit* y) { return x->length < y->length; });
  std::vector<std::array<int, kNumLandmarks>> out;
  for (const Fit* f : kept) out.push_back(f->label);
  if (others != nullptr) {
    // The rest, strongest first (for a caller that rejects the preferred ones).
    std::vector<const Fit*> rest;
    for (const Fit& f : fits)
      if (std::find(kept.begin(), kept.end(), &f) == kept.end()) rest.push_back(&f);
    std::stable_sort(rest.begin(), rest.end(), [](const Fit* x, const Fit* y) { return x->contrast > y->contrast; });
    for (const Fit* f : rest) others->push_back(f->label);
  }
  return out;
}

Acquisition::Acquisition(const AcquisitionThresholds& th, cv::Size image,
                         std::vector<cv::Point2d> known_statics, const LandmarkSet& landmarks,
                         const TrackOptions* track)
    : th_(th), image_(image), set_(landmarks), track_(track), statics_(std::move(known_statics)) {}

std::vector<Blob> Acquisition::Moving(const std::vector<Blob>& blobs) const {
  // Not static, and standing out among the frame's moving blobs: at least min_relative_contrast
  // of the strongest (texture and folds of clothing reach the detection level, markers far
  // exceed it; the level learned from the clip).
  double strongest = 0;
  for (const Blob& b : blobs)
    if (!IsStatic(b.center, statics_, th_.static_radius_px)) strongest = std::max(strongest, b.contrast);
  std::vector<Blob> out;
  for (const Blob& b : blobs)
    if (!IsStatic(b.center, statics_, th_.static_radius_px) &&
        b.contrast >= th_.min_relative_contrast * strongest)
      out.push_back(b);
  return out;
}

void Acquisition::Add(FrameDetections f, std::vector<FrameDetections>* evicted) {
  max_any_ = std::max(max_any_, f.blobs.size());
  buf_.push_back(std::move(f));
  if (statics_done_) max_moving_ = std::max(max_moving_, Moving(buf_.back().blobs).size());
  while (label_k_ < 0 && buf_.size() > 2 && buf_.back().time_s - buf_.front().time_s > th_.window_s) {
    evicted->push_back(std::move(buf_.front()));
    buf_.pop_front();
    static_from_ = static_from_ > 0 ? static_from_ - 1 : 0;
    label_checked_ = label_checked_ > 0 ? label_checked_ - 1 : 0;
  }
}

void Acquisition::UpdateStatics(bool force) {
  if (buf_.size() <= static_from_) return;
  const double span = buf_.back().time_s - buf_[static_from_].time_s;
  if (span < th_.static_window_s && !(force && !statics_done_)) return;
  for (const cv::Point2d& p :
       FindStaticBlobs(buf_, static_from_, th_.static_radius_px, th_.static_fraction))
    if (!IsStatic(p, statics_, th_.static_radius_px)) statics_.push_back(p);
  static_from_ = buf_.size();
  if (!statics_done_) {
    statics_done_ = true;
    for (const FrameDetections& f : buf_) max_moving_ = std::max(max_moving_, Moving(f.blobs).size());
  }
  label_checked_ = 0;  // new statics change what is moving
}

bool Acquisition::DecideDirection() {
  // The body translates across the image: the mean x displacement of the moving blobs between
  // consecutive frames (mutual nearest neighbours). Per-blob displacements, not the mean
  // position: markers entering or leaving the view would move a mean position the wrong way.
  const double reach = std::max(th_.min_match_reach_px, th_.match_reach_fraction * image_.width);
  double sum_dx = 0;
  int matches = 0;
  auto centres = [&](size_t k) {
    std::vector<cv::Point2d> c;
    for (const Blob& b : Moving(buf_[k].blobs)) c.push_back(b.center);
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
  if (buf_.size() < 2) return false;
  std::vector<cv::Point2d> prev = centres(0);
  for (size_t k = 1; k < buf_.size(); ++k) {
    std::vector<cv::Point2d> cur = centres(k);
    for (size_t i = 0; i < cur.size(); ++i) {
      const int j = nearest(cur[i], prev);
      if (j < 0 || nearest(prev[j], cur) != static_cast<int>(i)) continue;  // mutual
      sum_dx += cur[i].x - prev[j].x;
      ++matches;
    }
    prev = std::move(cur);
  }
  if (matches < th_.min_direction_matches) return false;
  const double mean = sum_dx / matches;
  if (std::abs(mean) < th_.min_direction_px) return false;
  rtl_ = mean < 0;
  evidence_ = Cat("moving markers shift ", std::lround(10 * mean) / 10.0,
                  " px per frame in x on average (", matches, " frame-to-frame matches over ",
                  std::lround(1000 * span_s()), " ms)");
  have_direction_ = true;
  return true;
}

LabelFollowUp Acquisition::FollowLabels(size_t k, const std::vector<Blob>& mk,
                                        const std::array<int, kNumLandmarks>& label, bool both) const {
  std::array<std::vector<cv::Point2d>, kSegments.size()> len;  // (time, length)
  std::array<int, 2> followed{0, 0}, frames{0, 0};  // per direction: confident marker-frames, frames
  // The trunk: the two highest upper-chain markers on the body, (time, x) while followed.
  std::vector<int> trunk;
  for (int i = 0; i <= kM && trunk.size() < 2; ++i)
    if (set_[i]) trunk.push_back(i);
  std::array<std::vector<cv::Point2d>, 2> trunk_x;
  for (size_t j = 0; j < trunk.size(); ++j) trunk_x[j].emplace_back(0.0, mk[label[trunk[j]]].center.x);
  double t_now = buf_[k].time_s;
  auto record = [&](const std::array<cv::Point2d, kNumLandmarks>& p, const std::array<bool, kNumLandmarks>& alive) {
    for (size_t s = 0; s < kSegments.size(); ++s)
      if (alive[kSegments[s][0]] && alive[kSegments[s][1]])
        len[s].emplace_back(t_now - buf_[k].time_s, Dist(p[kSegments[s][0]], p[kSegments[s][1]]));
  };
  std::array<cv::Point2d, kNumLandmarks> p0{};
  std::array<bool, kNumLandmarks> alive0{};
  for (int i = 0; i < kNumLandmarks; ++i)
    if (set_[i]) { p0[i] = mk[label[i]].center; alive0[i] = true; }
  record(p0, alive0);
  // Each labelled marker followed by the tracker itself (LegTracker over the window's
  // detections, backwards with negated time), lengths recorded between confidently tracked
  // markers (a partly covered marker's centre is less certain).
  TrackOptions o = track_ != nullptr ? *track_ : TrackOptions{};
  o.landmarks = set_;
  o.progress = nullptr;
  std::array<Blob, kNumLandmarks> start;
  for (int i = 0; i < kNumLandmarks; ++i)
    if (set_[i]) start[i] = mk[label[i]];
  const int n_set = LandmarkCount(set_);
  for (int dir : {1, -1}) {
    if (!both && dir < 0 && frames[1] > 0 &&
        followed[1] >= th_.min_followed_fraction * static_cast<double>(frames[1] * n_set))
      break;  // confirmed forwards
    LegTracker leg(o, start, dir * buf_[k].time_s, {}, statics_, 0.0);
    for (long long kk = static_cast<long long>(k) + dir;
         kk >= 0 && kk < static_cast<long long>(buf_.size()) &&
         std::abs(buf_[kk].time_s - buf_[k].time_s) <= th_.rigidity_window_s;
         kk += dir) {
      leg.Predict(dir * buf_[kk].time_s, image_);
      const StepResult r = leg.Update(buf_[kk].blobs);
      t_now = buf_[kk].time_s;
      std::array<cv::Point2d, kNumLandmarks> p{};
      std::array<bool, kNumLandmarks> seen{};
      for (int i = 0; i < kNumLandmarks; ++i) {
        p[i] = r.points[i].p;
        seen[i] = set_[i] && r.points[i].status == MarkerStatus::kTracked &&
                  r.points[i].confidence >= th_.rigidity_min_confidence;
      }
      record(p, seen);
      for (size_t j = 0; j < trunk.size(); ++j)
        if (seen[trunk[j]]) trunk_x[j].emplace_back(t_now - buf_[k].time_s, p[trunk[j]].x);
      const int d = dir > 0 ? 1 : 0;
      ++frames[d];
      for (int i = 0; i < kNumLandmarks; ++i) followed[d] += seen[i];
    }
  }
  // Per segment: the median relative residual of its length about a straight line in time (an
  // image length drifts slowly with the walker's place in the view: perspective, lens
  // distortion; a non-rigid pair oscillates with the gait cycle).
  LabelFollowUp out;
  double slope_sum = 0;
  int slopes = 0;
  for (const std::vector<cv::Point2d>& xs : trunk_x) {
    if (xs.size() < 3) continue;
    const std::optional<Line> line = FitLine(xs);
    if (!line) continue;
    slope_sum += line->slope;
    ++slopes;
    out.body_vx_samples += static_cast<int>(xs.size());
  }
  if (slopes > 0) out.body_vx_px_s = slope_sum / slopes;
  for (int d = 0; d < 2; ++d)
    if (frames[d] > 0)
      out.followed_fraction = std::max(out.followed_fraction, followed[d] / static_cast<double>(frames[d] * n_set));
  double& sum = out.non_rigidity;
  for (const std::vector<cv::Point2d>& l : len) {
    if (l.size() < 3) continue;
    double mean = 0;
    for (const cv::Point2d& q : l) mean += q.y;
    mean /= static_cast<double>(l.size());
    if (mean < 1.0) continue;
    const Line line = FitLine(l).value_or(Line{0.0, mean});
    std::vector<double> dev;
    for (const cv::Point2d& q : l) dev.push_back(std::abs(q.y - (line.intercept + line.slope * q.x)) / mean);
    sum += UpperMedian(dev);
  }
  return out;
}

std::optional<Acquisition::Labelling> Acquisition::ChooseLabels(size_t k, const std::vector<Blob>& mk,
                                                                bool* wait) const {
  std::vector<std::array<int, kNumLandmarks>> rest;
  const auto c = LabelCandidates(mk, set_, rtl_, th_, &rest);
  if (c.empty()) return std::nullopt;
  // Following the labels needs the frames after k too: wait for them (unless the clip has ended).
  if (!clip_ended_ && buf_.back().time_s - buf_[k].time_s < th_.rigidity_wait_s) {
    *wait = true;
    return std::nullopt;
  }
  // The most rigid candidate, and it must be confirmed: six blobs that fit the body in one frame
  // by chance (texture, a passer's highlights) are not found again as a rigid body.
  size_t best = 0;
  LabelFollowUp best_f;
  best_f.non_rigidity = 1e300;
  for (size_t i = 0; i < c.size(); ++i)
    if (const LabelFollowUp f = FollowLabels(k, mk, c[i], c.size() > 1); f.non_rigidity < best_f.non_rigidity) {
      best_f = f;
      best = i;
    }
  auto confirmed = [&](const LabelFollowUp& f) {
    return f.followed_fraction >= th_.min_followed_fraction && f.non_rigidity <= th_.max_non_rigidity;
  };
  // The labelled body's own direction: heel and metatarsal exchanged when it contradicts rtl_.
  const double frame_s = k + 1 < buf_.size() ? buf_[k + 1].time_s - buf_[k].time_s
                                             : (k > 0 ? buf_[k].time_s - buf_[k - 1].time_s : 0.04);
  auto directed = [&](const std::array<int, kNumLandmarks>& label, const LabelFollowUp& f) {
    Labelling l{label};
    if (f.body_vx_samples >= th_.min_body_direction_samples &&
        std::abs(f.body_vx_px_s) * frame_s >= th_.min_direction_px) {
      l.vx_px_s = f.body_vx_px_s;
      if ((f.body_vx_px_s < 0) != rtl_) {
        l.flipped = true;
        if (set_[kH] && set_[kMT]) std::swap(l.label[kH], l.label[kMT]);
      }
    }
    return l;
  };
  if (confirmed(best_f)) return directed(c[best], best_f);
  // The preferred ones are not confirmed: the next fits, strongest first, the first confirmed.
  for (size_t i = 0; i < rest.size() && i < static_cast<size_t>(th_.max_unpreferred_tried); ++i)
    if (const LabelFollowUp f = FollowLabels(k, mk, rest[i], false); confirmed(f)) return directed(rest[i], f);
  return std::nullopt;
}

void Acquisition::FindLabelFrame() {
  waiting_ = false;
  // Frame k + 1's labelling is frame k's of the next step (each costs the candidates' follow-ups).
  std::optional<Labelling> next;
  bool have_next = false;
  for (size_t k = label_checked_; k + 1 < buf_.size() && label_k_ < 0; ++k, label_checked_ = k) {
    const std::vector<Blob> mk = Moving(buf_[k].blobs), mn = Moving(buf_[k + 1].blobs);
    bool wait = false;
    const std::optional<Labelling> a = have_next ? next : ChooseLabels(k, mk, &wait);
    const std::optional<Labelling> b = wait ? std::nullopt : ChooseLabels(k + 1, mn, &wait);
    next = b;
    have_next = !wait;
    waiting_ = wait;
    if (wait) break;  // frame k again once more frames have come
    if (!a || !b) continue;
    bool consistent = true;
    for (int i = 0; i < kNumLandmarks; ++i) {
      if (!set_[i]) continue;
      // Each marker's nearest labelled blob in the next frame carries the same label.
      int best = -1;
      double bd = 1e30;
      for (int j = 0; j < kNumLandmarks; ++j) {
        if (!set_[j]) continue;
        const double d = Dist(mk[a->label[i]].center, mn[b->label[j]].center);
        if (d < bd) { bd = d; best = j; }
      }
      consistent &= best == i;
    }
    if (consistent) {
      label_k_ = static_cast<int>(k);
      label_idx_ = a->label;
      const double px_per_frame = std::lround(10 * a->vx_px_s * (buf_[k + 1].time_s - buf_[k].time_s)) / 10.0;
      if (a->flipped) {
        rtl_ = !rtl_;
        evidence_ = Cat("the labelled trunk markers move ", px_per_frame,
                        " px per frame in x (the mean shift of all moving markers, ", evidence_,
                        ", says the other way: another person crossing)");
      } else if (a->vx_px_s != 0) {
        evidence_ += Cat("; the labelled trunk markers move ", px_per_frame, " px per frame");
      }
    }
  }
}

bool Acquisition::TryLabel(bool clip_ended) {
  if (label_k_ >= 0) return true;
  clip_ended_ = clip_ended;
  // While a candidate labelling waits for the frames that confirm it, those frames add no
  // statics: the walker's stance foot rests there (a slow walker's toe marker up to ~0.6 s) and
  // would be taken for background under the labels being confirmed.
  if (!waiting_) UpdateStatics(false);
  waiting_ = false;
  if (!statics_done_) return false;
  // The direction is re-decided on the current window until the labels are set (a walker who
  // turned round, or one whose first frames only held a few markers).
  DecideDirection();
  if (!have_direction_) return false;
  FindLabelFrame();
  return label_k_ >= 0;
}

std::array<Blob, kNumLandmarks> Acquisition::LabelledBlobs() const {
  SAGITTA_CHECK(label_k_ >= 0, "not labelled");
  const std::vector<Blob> mk = Moving(buf_[label_k_].blobs);
  std::array<Blob, kNumLandmarks> out;
  for (int i = 0; i < kNumLandmarks; ++i)
    if (set_[i]) out[i] = mk[label_idx_[i]];
  return out;
}

}  // namespace sagitta
