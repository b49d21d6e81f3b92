#include "tracker/both_ways.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <optional>

#include "core/error.h"
#include "tracker/leg_tracker.h"

namespace sagitta {
namespace {

using Points = std::array<TrackedPoint, kNumLandmarks>;

// The second labelling: frames[k] and its blobs in landmark order, and its walking direction.
struct SecondLabelling {
  size_t k = 0;
  std::array<Blob, kNumLandmarks> start;
  bool right_to_left = false;
};

bool Agree(const TrackedPoint& a, const TrackedPoint& b, double max_px) {
  return a.status == MarkerStatus::kTracked && b.status == MarkerStatus::kTracked &&
         std::hypot(a.p.x - b.p.x, a.p.y - b.p.y) <= max_px;
}

// Step 1. The acquisition (the forward pass's own rules) on the pass played backwards (time
// negated), so that it labels the LAST frame it can, but not within min_separation_s of the
// forward labelling (at t_label). Played backwards the walker walks the other way: the
// acquisition's direction is reversed and, with it, which foot marker is the heel. Nothing, and
// `*why_not`, when no frame can be labelled.
std::optional<SecondLabelling> LabelAgain(const std::vector<FrameDetections>& frames, double t_label,
                                          const std::vector<cv::Point2d>& statics, const AcquisitionThresholds& th,
                                          const TrackOptions& opt, cv::Size image, const BothWaysOptions& bw,
                                          std::string* why_not) {
  const double t_end = frames.back().time_s;
  const double from = t_label + bw.min_separation_s;
  if (t_end - from < 0) {
    *why_not = Cat("not checked: the pass ends ", std::lround(100 * (t_end - t_label)) / 100.0,
                   " s after its labelling, too soon for a second, independent one");
    return std::nullopt;
  }
  Acquisition acq(th, image, statics, opt.landmarks, &opt);
  std::vector<FrameDetections> evicted;
  bool labelled = false;
  for (auto it = frames.rbegin(); it != frames.rend() && it->time_s >= from; ++it) {
    FrameDetections f = *it;
    f.time_s = -f.time_s;
    acq.Add(std::move(f), &evicted);
    if (acq.TryLabel()) { labelled = true; break; }
  }
  if (!labelled) labelled = acq.TryLabel(/*clip_ended=*/true);
  if (!labelled) {
    *why_not = Cat("not checked: no second labelling in the ", std::lround(10 * (t_end - from)) / 10.0,
                   " s from ", bw.min_separation_s, " s after the forward labelling to the pass's end (not all "
                   "markers visible in one frame in body order)");
    return std::nullopt;
  }
  SecondLabelling out;
  const long long label_frame = acq.frames()[acq.label_index()].frame;
  while (out.k < frames.size() && frames[out.k].frame != label_frame) ++out.k;
  SAGITTA_CHECK(out.k < frames.size(), "both ways: labelling frame ", label_frame, " not in the pass");
  out.right_to_left = !acq.right_to_left();
  out.start = acq.LabelledBlobs();
  const LandmarkSet& set = opt.landmarks;
  if (set[LandmarkIndex(Landmark::kHeel)] && set[LandmarkIndex(Landmark::kMetatarsal)])
    std::swap(out.start[LandmarkIndex(Landmark::kHeel)], out.start[LandmarkIndex(Landmark::kMetatarsal)]);
  return out;
}

// Step 2. The second tracking of every frame (lost where it did not follow): a LegTracker from
// the second labelling backwards to the pass's start and forwards to its end.
std::vector<Points> TrackAgain(const std::vector<FrameDetections>& frames, const std::vector<TrackedFrame*>& tracked,
                               const SecondLabelling& l, const std::vector<cv::Point2d>& statics, double min_level,
                               const TrackOptions& opt, cv::Size image, const BothWaysOptions& bw) {
  const LandmarkSet& set = opt.landmarks;
  const size_t kb = l.k;
  const std::vector<Blob> extras = ExtraMarkersAt(frames[kb].blobs, l.start, set, statics, opt.static_radius_px);
  const size_t nb = kb + 1 < frames.size() ? kb + 1 : (kb > 0 ? kb - 1 : kb);  // == kb: no neighbour
  StartVelocities sv = VelocitiesToNeighbour(l.start, set, extras, frames[kb].time_s,
                                             nb != kb ? &frames[nb].blobs : nullptr, frames[nb].time_s);
  for (int i = 0; i < kNumLandmarks; ++i) {
    if (!set[i] || nb == kb) continue;
    // Where the forward tracking has this marker on the same blob here and in the neighbouring
    // frame, its motion between the two is the velocity (only the start of the second tracking's
    // filter: its labels and positions stay its own); else the nearest blob of the marker's size
    // in the neighbouring frame (as at the forward labelling; a fast foot marker's nearest blob
    // can be its neighbour's).
    const TrackedPoint& here = tracked[kb]->points[i];
    const TrackedPoint& there = tracked[nb]->points[i];
    if (here.status == MarkerStatus::kTracked && there.status == MarkerStatus::kTracked &&
        std::hypot(here.p.x - l.start[i].center.x, here.p.y - l.start[i].center.y) <= bw.max_disagreement_px)
      sv.landmarks[i] = (there.p - here.p) * (1.0 / (frames[nb].time_s - frames[kb].time_s));
  }

  std::vector<Points> second(frames.size());
  for (int i = 0; i < kNumLandmarks; ++i)
    if (set[i]) second[kb][i] = TrackedPoint{l.start[i].center, MarkerStatus::kTracked, 1.0};
  for (int dir : {-1, 1}) {
    const StartVelocities v = dir < 0 ? sv.TimeReversed() : sv;
    LegTracker leg(opt, l.start, dir * frames[kb].time_s, v.landmarks, statics, min_level, extras, v.extras);
    for (long long k = static_cast<long long>(kb) + dir; k >= 0 && k < static_cast<long long>(frames.size());
         k += dir) {
      leg.Predict(dir * frames[k].time_s, image);
      second[static_cast<size_t>(k)] = leg.Update(frames[k].blobs).points;
    }
  }
  return second;
}

// Step 3. Which one to trust where they disagree: per marker, the forward tracking is kept when
// it connects BOTH labellings (it has the marker on the second labelling's blob, frame kb) while
// the second tracking does not reach back to the forward labelling (frame kf: it is elsewhere,
// or lost): then the second tracking went astray on its way (far from its labelling: a walker
// entering the view, blobs merging), not the forward one; and only before the second tracking's
// agreement nearest the forward labelling (its last on its way back: a disagreement with
// agreement on both sides is a swap and back in one of them). Else neither is trusted: two
// labellings that differ (one of them wrong), a swap in the forward tracking (it misses the
// second labelling), or a swap and back in either.
void Resolve(const std::vector<TrackedFrame*>& tracked, const std::vector<Points>& second, size_t kb, size_t kf,
             const LandmarkSet& set, const BothWaysOptions& bw, BothWaysCheck* out) {
  const double max_px = bw.max_disagreement_px;
  std::array<size_t, kNumLandmarks> keep_before{};
  for (int i = 0; i < kNumLandmarks; ++i) {
    if (!set[i] || kf >= kb || !Agree(tracked[kb]->points[i], second[kb][i], max_px) ||
        Agree(tracked[kf]->points[i], second[kf][i], max_px))
      continue;
    size_t q = kb;
    for (size_t k = kb; k-- > kf;)
      if (Agree(tracked[k]->points[i], second[k][i], max_px)) q = k;
    keep_before[i] = q;
  }
  for (size_t k = 0; k < tracked.size(); ++k) {
    TrackedFrame& f = *tracked[k];
    for (int i = 0; i < kNumLandmarks; ++i) {
      TrackedPoint& p = f.points[i];
      const TrackedPoint& c = second[k][i];
      if (!set[i] || p.status != MarkerStatus::kTracked || c.status != MarkerStatus::kTracked) continue;
      ++out->compared;
      if (std::hypot(p.p.x - c.p.x, p.p.y - c.p.y) <= max_px) continue;
      if (k < keep_before[i]) {
        ++out->kept_forward[i];
        continue;
      }
      ++out->disagreed[i];
      p.status = MarkerStatus::kLost;
      p.confidence = 0.0;
      f.flags.push_back(Cat("both_ways:", LandmarkName(kAllLandmarks[i])));
    }
  }
}

}  // namespace

long long BothWaysCheck::DisagreedTotal() const {
  return std::accumulate(disagreed.begin(), disagreed.end(), 0LL);
}

BothWaysCheck CheckBothWays(const std::vector<FrameDetections>& frames,
                            const std::vector<TrackedFrame*>& tracked, long long forward_label_frame,
                            bool forward_right_to_left, const std::vector<cv::Point2d>& statics,
                            double min_level, const AcquisitionThresholds& th, const TrackOptions& opt,
                            cv::Size image, const BothWaysOptions& bw) {
  SAGITTA_CHECK(frames.size() == tracked.size(), "both ways: ", frames.size(), " frames, ", tracked.size(),
                " forward results");
  for (size_t k = 0; k < frames.size(); ++k)
    SAGITTA_CHECK(tracked[k] != nullptr && tracked[k]->frame == frames[k].frame, "both ways: forward result ", k,
                  " is not frame ", frames[k].frame);
  BothWaysCheck out;
  if (frames.empty()) {
    out.note = "no frames";
    return out;
  }
  size_t kf = 0;
  while (kf < frames.size() && frames[kf].frame != forward_label_frame) ++kf;
  const double t_label = kf < frames.size() ? frames[kf].time_s : frames.front().time_s;
  const std::optional<SecondLabelling> l = LabelAgain(frames, t_label, statics, th, opt, image, bw, &out.note);
  if (!l) return out;
  out.checked = true;
  out.label_frame = frames[l->k].frame;
  out.right_to_left = l->right_to_left;
  const std::vector<Points> second = TrackAgain(frames, tracked, *l, statics, min_level, opt, image, bw);
  Resolve(tracked, second, l->k, kf, opt.landmarks, bw, &out);
  out.note = Cat("labelled again in frame ", out.label_frame, " (", std::lround(100 * (frames[l->k].time_s - t_label)) / 100.0,
                 " s after the forward labelling) and tracked from there both ways: ", out.DisagreedTotal(), " of ",
                 out.compared, " marker-frames more than ", bw.max_disagreement_px,
                 " px from the forward tracking (not tracked)");
  if (const long long kept = std::accumulate(out.kept_forward.begin(), out.kept_forward.end(), 0LL); kept > 0)
    out.note += Cat("; ", kept, " more apart kept as tracked forwards: the forward tracking has those markers on "
                    "the second labelling, the second tracking misses the forward one");
  if (out.right_to_left != forward_right_to_left)
    out.note += "; that labelling saw the other walking direction";
  return out;
}

}  // namespace sagitta
