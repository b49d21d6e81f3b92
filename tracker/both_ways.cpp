#include "tracker/both_ways.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/error.h"
#include "tracker/leg_tracker.h"

namespace sagitta {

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
  BothWaysCheck out;
  if (frames.empty()) {
    out.note = "no frames";
    return out;
  }
  const LandmarkSet& set = opt.landmarks;
  double t_label = frames.front().time_s;
  for (const FrameDetections& f : frames)
    if (f.frame == forward_label_frame) t_label = f.time_s;
  // The check's labelling: acquisition (the forward pass's own rules) on the pass played
  // backwards (time negated), so that it labels the LAST frame it can, but not within
  // min_separation_s of the forward labelling. Played backwards the walker walks the other way:
  // the acquisition's direction is reversed and, with it, which foot marker is the heel.
  const double t_end = frames.back().time_s;
  const double from = t_label + bw.min_separation_s;
  if (t_end - from < 0) {
    out.note = Cat("not checked: the pass ends ", std::lround(100 * (t_end - t_label)) / 100.0,
                   " s after its labelling, too soon for a second, independent one");
    return out;
  }
  Acquisition acq(th, image, statics, set, &opt);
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
    out.note = Cat("not checked: no second labelling in the ", std::lround(10 * (t_end - from)) / 10.0,
                   " s from ", bw.min_separation_s, " s after the forward labelling to the pass's end (not all "
                   "markers visible in one frame in body order)");
    return out;
  }
  const long long label_frame = acq.frames()[acq.label_index()].frame;
  size_t kb = 0;
  while (kb < frames.size() && frames[kb].frame != label_frame) ++kb;
  SAGITTA_CHECK(kb < frames.size(), "both ways: labelling frame ", label_frame, " not in the pass");
  out.checked = true;
  out.label_frame = label_frame;
  out.right_to_left = !acq.right_to_left();

  std::array<Blob, kNumLandmarks> start = acq.LabelledBlobs();
  if (set[LandmarkIndex(Landmark::kHeel)] && set[LandmarkIndex(Landmark::kMetatarsal)])
    std::swap(start[LandmarkIndex(Landmark::kHeel)], start[LandmarkIndex(Landmark::kMetatarsal)]);
  const std::vector<Blob> extras = ExtraMarkersAt(frames[kb].blobs, start, set, statics, opt.static_radius_px);
  const size_t nb = kb + 1 < frames.size() ? kb + 1 : (kb > 0 ? kb - 1 : kb);  // == kb: no neighbour
  auto velocity_of = [&](const Blob& s) {
    return nb == kb ? cv::Point2d(0, 0)
                    : VelocityToNeighbour(s, frames[kb].time_s, &frames[nb].blobs, frames[nb].time_s);
  };
  std::array<cv::Point2d, kNumLandmarks> vel{};
  std::vector<cv::Point2d> extra_vel(extras.size());
  for (int i = 0; i < kNumLandmarks; ++i) {
    if (!set[i]) continue;
    // Where the forward tracking has this marker on the same blob here and in the neighbouring
    // frame, its motion between the two is the velocity (only the start of the second tracking's
    // filter: its labels and positions stay its own); else the nearest blob of the marker's size
    // in the neighbouring frame (as at the forward labelling; a fast foot marker's nearest blob
    // can be its neighbour's).
    const TrackedPoint& here = tracked[kb]->points[i];
    const TrackedPoint& there = tracked[nb]->points[i];
    if (nb != kb && here.status == MarkerStatus::kTracked && there.status == MarkerStatus::kTracked &&
        std::hypot(here.p.x - start[i].center.x, here.p.y - start[i].center.y) <= bw.max_disagreement_px)
      vel[i] = (there.p - here.p) * (1.0 / (frames[nb].time_s - frames[kb].time_s));
    else
      vel[i] = velocity_of(start[i]);
  }
  for (size_t e = 0; e < extras.size(); ++e) extra_vel[e] = velocity_of(extras[e]);

  // The second tracking of every frame (lost where it did not follow).
  std::vector<std::array<TrackedPoint, kNumLandmarks>> second(frames.size());
  for (int i = 0; i < kNumLandmarks; ++i)
    if (set[i]) second[kb][i] = TrackedPoint{start[i].center, MarkerStatus::kTracked, 1.0};
  for (int dir : {-1, 1}) {
    std::array<cv::Point2d, kNumLandmarks> v = vel;
    for (cv::Point2d& q : v) q *= dir;
    std::vector<cv::Point2d> ev = extra_vel;
    for (cv::Point2d& q : ev) q *= dir;
    LegTracker leg(opt, start, dir * frames[kb].time_s, v, statics, min_level, extras, ev);
    for (long long k = static_cast<long long>(kb) + dir; k >= 0 && k < static_cast<long long>(frames.size());
         k += dir) {
      leg.Predict(dir * frames[k].time_s, image);
      second[static_cast<size_t>(k)] = leg.Update(frames[k].blobs).points;
    }
  }
  // Which one to trust where they disagree: per marker, the forward tracking is kept when it
  // connects BOTH labellings (it has the marker on the second labelling's blob in that frame)
  // while the second tracking does not reach back to the forward labelling (it is elsewhere,
  // or lost, in that frame): then the second tracking went astray on its way (far from its
  // labelling: a walker entering the view, blobs merging), not the forward one. Else neither is
  // trusted: two labellings that differ (one of them wrong), a swap in the forward tracking (it
  // misses the second labelling), or a swap and back in either (both connect both).
  size_t kf = 0;
  while (kf < frames.size() && frames[kf].frame != forward_label_frame) ++kf;
  auto agree = [&](const TrackedPoint& a, const TrackedPoint& b) {
    return a.status == MarkerStatus::kTracked && b.status == MarkerStatus::kTracked &&
           std::hypot(a.p.x - b.p.x, a.p.y - b.p.y) <= bw.max_disagreement_px;
  };
  // Only before the second tracking's agreement nearest the forward labelling (its last one on
  // its way back): a disagreement with agreement on both sides is a swap and back in one of them.
  std::array<size_t, kNumLandmarks> keep_before{};
  for (int i = 0; i < kNumLandmarks; ++i) {
    if (!set[i] || kf >= kb || !agree(tracked[kb]->points[i], second[kb][i]) ||
        agree(tracked[kf]->points[i], second[kf][i]))
      continue;
    size_t q = kb;
    for (size_t k = kb; k-- > kf;)
      if (agree(tracked[k]->points[i], second[k][i])) q = k;
    keep_before[i] = q;
  }
  for (size_t k = 0; k < frames.size(); ++k) {
    TrackedFrame& f = *tracked[k];
    SAGITTA_CHECK(f.frame == frames[k].frame, "both ways: frame ", f.frame, " against ", frames[k].frame);
    const std::array<TrackedPoint, kNumLandmarks>& check = second[k];
    std::array<bool, kNumLandmarks> apart{};
    bool any = false;
    for (int i = 0; i < kNumLandmarks; ++i) {
      const TrackedPoint& p = f.points[i];
      if (!set[i] || p.status != MarkerStatus::kTracked || check[i].status != MarkerStatus::kTracked) continue;
      ++out.compared;
      apart[i] = std::hypot(p.p.x - check[i].p.x, p.p.y - check[i].p.y) > bw.max_disagreement_px;
      any |= apart[i];
    }
    if (!any) continue;
    for (int i = 0; i < kNumLandmarks; ++i) {
      if (!apart[i]) continue;
      if (k < keep_before[i]) {
        ++out.kept_forward[i];
        continue;
      }
      ++out.disagreed[i];
      TrackedPoint& p = f.points[i];
      p.status = MarkerStatus::kLost;
      p.confidence = 0.0;
      f.flags.push_back(Cat("both_ways:", LandmarkName(kAllLandmarks[i])));
    }
  }
  const long long apart = out.DisagreedTotal();
  out.note = Cat("labelled again in frame ", label_frame, " (", std::lround(100 * (frames[kb].time_s - t_label)) / 100.0,
                 " s after the forward labelling) and tracked from there both ways: ", apart, " of ", out.compared,
                 " marker-frames more than ", bw.max_disagreement_px, " px from the forward tracking (not tracked)");
  if (const long long kept = std::accumulate(out.kept_forward.begin(), out.kept_forward.end(), 0LL); kept > 0)
    out.note += Cat("; ", kept, " more apart kept as tracked forwards: the forward tracking has those markers on "
                    "the second labelling, the second tracking misses the forward one");
  if (out.right_to_left != forward_right_to_left)
    out.note += "; that labelling saw the other walking direction";
  return out;
}

}  // namespace sagitta
