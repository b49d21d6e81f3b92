// Tracking of the six labelled markers from frame to frame (docs/tracker.md, "Tracking"): one
// constant-velocity Kalman filter per marker, a gated global assignment checked against the
// body model, the occluded-disc model for partly covered markers, confidence, and each
// marker's recent appearance (area, edge radius, contrast, streak length) that sets its own
// search window and detection level.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/landmarks.h"
#include "tracker/blob_detector.h"
#include "tracker/marker_filter.h"
#include "tracker/tracker.h"

namespace sagitta {

struct StepResult {
  std::array<TrackedPoint, kNumLandmarks> points;
  std::vector<std::string> flags;
};

// A search window and the top-hat level to detect in it (the lowest of its markers' levels).
struct SearchWindow {
  cv::Rect rect;
  double level = 0.0;
};

// Body-model segments between landmarks (their lengths are nearly constant): shoulder-trochanter,
// trochanter-condyle, condyle-malleolus, malleolus-heel, malleolus-metatarsal, heel-metatarsal.
inline constexpr std::array<std::array<int, 2>, 6> kSegments = {
    {{0, 1}, {1, 2}, {2, 3}, {3, 4}, {3, 5}, {4, 5}}};

// Where extra markers on the body can be (a pelvis marker above the trochanter, a thigh or shank
// cluster between joints; not another person's markers across the view): the box of the
// landmarks' positions `p` (those in `set`) grown on every side by kBodyBoxMargin of its larger
// side. The labelling's extras and the tracker's decoys both use it.
inline constexpr double kBodyBoxMargin = 0.1;
cv::Rect2d BodyBox(const std::array<cv::Point2d, kNumLandmarks>& p, const LandmarkSet& set);

// At labelling (TrackVideo's passes, CheckBothWays), blobs of "about the marker's size" are
// within this factor of its area, either way.
inline constexpr double kLabelAreaSpread = 3.0;
// Extra markers on the body in a labelling frame's `blobs`: moving (not within static_radius_px
// of `statics`), not one of the labelled `start` blobs (those of `set`), of about the markers'
// mean size, not cut by the searched region's border, inside the labelled markers' BodyBox.
std::vector<Blob> ExtraMarkersAt(const std::vector<Blob>& blobs, const std::array<Blob, kNumLandmarks>& start,
                                 const LandmarkSet& set, const std::vector<cv::Point2d>& statics,
                                 double static_radius_px);
// Initial velocities (px/s) of a labelling frame's markers (at time `t`): each labelled blob of
// `set` in `start`, and each of `extras`, towards the nearest blob of about its size in a
// neighbouring frame (`nb`, at time `nb_t`); zero without one (`nb` null).
struct StartVelocities {
  std::array<cv::Point2d, kNumLandmarks> landmarks{};  // zero for landmarks not in the set
  std::vector<cv::Point2d> extras;                     // one per extra marker
  // The same motion with time negated (a LegTracker run backwards): every velocity reversed.
  StartVelocities TimeReversed() const {
    StartVelocities r = *this;
    for (cv::Point2d& v : r.landmarks) v = -v;
    for (cv::Point2d& v : r.extras) v = -v;
    return r;
  }
};
StartVelocities VelocitiesToNeighbour(const std::array<Blob, kNumLandmarks>& start, const LandmarkSet& set,
                                      const std::vector<Blob>& extras, double t, const std::vector<Blob>* nb,
                                      double nb_t);

// The sense of the foot triangle malleolus -> heel -> metatarsal: +1 or -1 (the sign of its
// signed area in the image), 0 when it is too flat to tell (the sine of its angle at the
// malleolus below kFootTriangleMinSine). The three markers ride one rigid body seen from the
// side, so the sense is the same in every frame of a pass, and exchanging any two of them
// reverses it.
inline constexpr double kFootTriangleMinSine = 0.26;  // 15 deg
int FootTriangleSense(const cv::Point2d& malleolus, const cv::Point2d& heel, const cv::Point2d& metatarsal);

// Tracks the labelled markers (the six, or the subset in TrackOptions::landmarks: absent
// landmarks are never searched, assigned or reported, and body-model checks apply to the
// segments with both ends present) through a sequence of candidate sets (time increasing; the
// backward pass feeds negated times).
class LegTracker {
 public:
  // `min_level`: the lowest detection level (grey levels over the local background) a marker's
  // window gets, whatever its contrast (from the clip's noise).
  // `extras`: moving marker-like blobs on the body at labelling that are not landmarks (pelvis,
  // thigh or shank cluster markers), with their velocities: each is followed as a decoy, a row
  // of the assignment without a body model, so a blob that is an extra marker is explained by
  // it and not taken by a landmark that lost its own (reported as unlabelled, never output).
  LegTracker(const TrackOptions& opt, const std::array<Blob, kNumLandmarks>& start, double t,
             const std::array<cv::Point2d, kNumLandmarks>& velocity,
             const std::vector<cv::Point2d>& statics, double min_level,
             const std::vector<Blob>& extras = {}, const std::vector<cv::Point2d>& extra_velocity = {});
  // Extra markers followed now (decoys alive).
  int unlabelled_followed() const { return static_cast<int>(decoys_.size()); }

  // Of kSegments; 0 for a segment with an end not on the body.
  const std::array<double, 6>& reference_lengths() const { return ref_len_; }

  // Predicts all markers to time t; returns the search windows (merged when overlapping).
  std::vector<SearchWindow> Predict(double t, cv::Size image);
  // A marker lost for a few frames is searched for in the whole frame.
  bool NeedsFullFrame() const;
  // The level for a whole-frame search (the lowest marker level).
  double FullFrameLevel() const;
  // Every marker unseen for at least `seconds` (the subject has left the view).
  bool AllLostFor(double seconds) const;

  StepResult Update(const std::vector<Blob>& all_candidates);

 private:
  struct Assignment {
    std::array<int, kNumLandmarks> blob{};  // index into the candidates, -1 = not seen
    std::array<bool, kNumLandmarks> body_model_rejected{};
    std::vector<int> decoy_blob;            // per decoy, -1 = not seen
  };
  // An extra (unlabelled) marker on the body, followed so that its blob is not mistaken for a
  // landmark's.
  struct Decoy {
    MarkerFilter filter;
    double last_seen_t = 0.0;
    double area = 0.0, contrast = 0.0;  // at labelling
  };
  std::vector<const Blob*> Candidates(const std::vector<Blob>& all) const;
  // Appearance gate: can blob b be marker i (size, streak width)?
  bool LooksLike(int i, const Blob& b) const;
  // The same for a marker of this reference area, contrast and velocity (px/s; a streak must lie
  // along it), relaxed while lost.
  bool LooksLikeMarker(const Blob& b, double ref_area, double ref_contrast, const cv::Point2d& velocity,
                       bool lost) const;
  // Gated Hungarian assignment (rows: the landmarks, then the decoys; `d2` in that order),
  // re-solved while the body model rejects a pairing.
  Assignment Assign(const std::vector<const Blob*>& cand, const std::vector<double>& d2) const;
  // The worst body-model violation of an assignment: the marker to forbid its blob, or -1.
  int WorstBodyModelViolation(const std::vector<const Blob*>& cand, const std::vector<double>& d2,
                              const std::array<int, kNumLandmarks>& assign) const;
  // A marker that was lost is re-acquired only next to a body-model neighbour seen in this frame.
  void RequireAnchors(std::array<int, kNumLandmarks>* assign) const;
  // Measures marker i on blob b (occluded-disc model when partly covered); false = lost.
  bool Measure(int i, const Blob& b, cv::Point2d* centre, double* covered, StepResult* out) const;
  double Confidence(int i, const Blob& b, double d2, double covered) const;
  void LearnAppearance(int i, const Blob& b, double confidence);
  void FlagNearSwaps(const std::array<int, kNumLandmarks>& assign, const std::vector<double>& d2,
                     int m, StepResult* out) const;
  void FollowLengths(const StepResult& out);
  // New decoys: marker-like blobs on the body no landmark or decoy claims, while every landmark
  // is tracked (an extra marker hidden at labelling).
  void SpawnDecoys(const std::vector<const Blob*>& cand, const std::vector<double>& d2, const Assignment& as,
                   const StepResult& out);

  // Segment s of kSegments has both ends on the body.
  bool SegmentPresent(size_t s) const { return set_[kSegments[s][0]] && set_[kSegments[s][1]]; }

  const TrackOptions& opt_;
  const LandmarkSet set_;
  const std::vector<cv::Point2d>& statics_;
  double min_level_;
  std::array<MarkerFilter, kNumLandmarks> filter_;
  std::vector<Decoy> decoys_;
  std::array<cv::Point2d, kNumLandmarks> pred_;
  std::array<double, 6> ref_len_{};
  int foot_sense_ = 0;  // FootTriangleSense at labelling (0: not known, not checked)
  std::array<double, kNumLandmarks> ref_area_{}, ref_contrast_{}, ref_edge_{}, streak_len_{};
  std::array<int, kNumLandmarks> lost_run_{};
  std::array<double, kNumLandmarks> last_seen_t_{};
  double t_ = 0.0;
  double dt_ = 0.0;  // of the last Predict
  double px_per_m_ = 1.0;
  cv::Size image_;
};

}  // namespace sagitta
