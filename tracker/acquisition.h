// Acquisition of the walker: full-frame detections of consecutive frames are collected in a
// sliding window until six moving markers can be labelled (docs/tracker.md, "Acquisition").
// Named steps, each its own method:
//   1. Add            - a frame's whole-image blobs enter the window; the oldest leave it once the
//                       window is longer than AcquisitionThresholds::window_s (the subject may
//                       enter after any lead-in: the whole clip is searched, not its start);
//   2. UpdateStatics  - blobs at the same place in (nearly) every frame of a static window are
//                       background (lamps, stickers, a reflective strip) and ignored;
//   3. DecideDirection- the walking direction from frame-to-frame displacements of moving blobs;
//   4. FindLabelFrame - the first frame (and its successor, consistently) where as many of the
//                       moving blobs as landmarks on the body (six, or a --landmarks subset),
//                       the highest-contrast subset that fits, are in body order.
// Pixel coordinates are in the distorted image (docs/conventions.md).
#pragma once

#include <array>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/landmarks.h"
#include "tracker/blob_detector.h"
#include "tracker/tracker.h"

namespace sagitta {

struct FrameDetections {
  long long frame = 0;
  double time_s = 0.0;
  bool missed_before = false;  // an output sample before this one had no source frame
  std::vector<Blob> blobs;
};

struct AcquisitionThresholds {
  // Static background: within static_radius_px in >= static_fraction of the frames of a window
  // of >= static_window_s (a heel or toe marker rests < 0.4 s per stance).
  double static_window_s = 0.6;
  double static_radius_px = 1.5;
  double static_fraction = 0.9;
  // A moving blob counts when its contrast is at least this fraction of the strongest moving
  // blob's in its frame (markers differ by up to ~3:1 in contrast: shade, blur, size).
  double min_relative_contrast = 0.25;
  // Frames kept for labelling and for tracking backwards from the labelling frame, s.
  double window_s = 2.0;
  // Walking direction: at least this many mutual-nearest-neighbour matches between consecutive
  // frames, mean |dx| at least min_direction_px per frame; matches within
  // max(min_match_reach_px, match_reach_fraction x image width).
  int min_direction_matches = 20;
  double min_direction_px = 0.3;
  double min_match_reach_px = 20.0;
  double match_reach_fraction = 0.06;
  // Labelling: the max_label_candidates highest-contrast moving blobs are tried (room for the
  // six landmarks, three extra markers and a few highlights), every subset of as many as
  // landmarks on the body (six by default). Body order (image y down): each of shoulder,
  // trochanter, condyle, malleolus at least
  // min_step_fraction of their vertical span below the previous one; both foot markers >= 1 px
  // below the malleolus and within foot_reach (x leg length) of it; thigh / leg and
  // trunk (shoulder-trochanter) / thigh within the ratio ranges; heel and toe at least
  // min_foot_dx (x thigh + leg) apart in x. With a marker subset each rule applies when its
  // landmarks are present (the vertical order to those of shoulder..malleolus present).
  int max_label_candidates = 12;
  double min_step_fraction = 0.08;
  double foot_reach = 0.6;
  double min_thigh_to_leg = 0.6, max_thigh_to_leg = 1.6;
  double min_trunk_to_thigh = 0.3, max_trunk_to_thigh = 1.6;
  double min_foot_dx = 0.02;
  // Upright gait seen from the side (rules of posture and proportion, not of this clip): each
  // segment of the upper chain leans from the vertical by at most its max_*_lean_deg (trunk lean
  // in walking and running stays within ~20 deg, thigh flexion / extension within ~60 deg, the
  // shank's incline within ~70 deg at toe-off and in swing); the heel-metatarsal distance (the
  // foot, ~0.35-0.45 of the shank in adults and children) within [min_foot_to_leg,
  // max_foot_to_leg] of the leg's length. Without them any six blobs in vertical order pass
  // when their spacing is proportioned, e.g. three highlights across the view plus a foot.
  // Joint angles within the range of gait too (Schwartz et al. 2008, typically developing
  // children at five walking speeds, mean +- 3 SD over the cycle: knee flexion -24 .. 87 deg,
  // ankle dorsiflexion -49 .. 31 deg): the knee (thigh against shank, flexion positive: the ankle
  // swung back) within +-max_knee_flexion_deg, the ankle (the heel-metatarsal line against the
  // shank's perpendicular) within +-max_ankle_deg (31 + 3 SD widened by 20 deg for the markers'
  // offset from the foot's axis, and to the larger side). Symmetric because the walking
  // direction at labelling may still be wrong (DecideDirection, overridden later by the labelled
  // body's own motion): in the other direction a flexion reads as the same hyperextension.
  double max_knee_flexion_deg = 90.0;
  double max_ankle_deg = 70.0;
  double max_trunk_lean_deg = 45.0;
  double max_thigh_lean_deg = 75.0;
  double max_leg_lean_deg = 80.0;
  double min_foot_to_leg = 0.15, max_foot_to_leg = 0.8;
  // The six discs' areas within this factor of their median (one marker size; streaks apart).
  double max_area_spread = 4.0;
  // Extra markers on the body (pelvis, thigh and shank clusters) are as bright as the landmarks'
  // and can fit the body order in their place. Of the subsets that fit, those whose total
  // contrast is short of the strongest's by at most contrast_tie_fraction of its mean marker
  // contrast are equally strong (one marker exchanged for another as bright; not for a dim
  // highlight); of them those whose upper chain (shoulder .. malleolus) spans within
  // span_tie_fraction of the tallest in y (mid-thigh and mid-shank markers fit as a half-size
  // body, ASIS to mid-shank in the four joint-centre set: >= 19 % shorter); of them, when more
  // than one is left (an ASIS marker fits in the trochanter's place, ~7 % taller), the most
  // rigid over the frames within rigidity_window_s either side: each labelled marker followed
  // by the tracker (LegTracker over the window's detections), and per body-model segment the
  // median relative residual of its length about a straight line in time (lengths drift slowly
  // with the walker's place in the view; a non-rigid pair oscillates with the gait cycle),
  // between markers tracked with confidence >= rigidity_min_confidence, summed (the thigh
  // trochanter-condyle is rigid, ASIS-condyle changes with hip flexion); then the shortest
  // body-model segments.
  double contrast_tie_fraction = 0.3;
  double span_tie_fraction = 0.15;
  double rigidity_window_s = 0.6;
  double rigidity_wait_s = 0.6;
  double rigidity_min_confidence = 0.6;
  // Confirmation of every labelling (one candidate or several): followed over the frames within
  // rigidity_window_s, in the better direction (a walker entering the view is followed forwards,
  // one leaving it backwards) at least min_followed_fraction of the labelled marker-frames are
  // tracked with rigidity_min_confidence, and the summed non-rigidity (above) is at most
  // max_non_rigidity.
  double min_followed_fraction = 0.25;
  double max_non_rigidity = 0.5;
  // When no preferred candidate is confirmed, this many of the other fits (strongest first) are
  // followed too.
  int max_unpreferred_tried = 8;
  // The walking direction is the labelled body's own when its trunk markers were followed in at
  // least this many samples and move at least min_direction_px per frame (else the moving blobs'
  // mean shift, DecideDirection, stands).
  int min_body_direction_samples = 6;
};

// A candidate labelling followed by the tracker over the frames around its frame.
struct LabelFollowUp {
  double followed_fraction = 0.0;  // confidently tracked marker-frames / all, better direction
  double non_rigidity = 0.0;       // summed median relative residual of the segment lengths
  // The labelled trunk's own horizontal velocity (image x, px/s; the mean slope of x(t) of the
  // two highest upper-chain markers while confidently followed), and its sample count.
  double body_vx_px_s = 0.0;
  int body_vx_samples = 0;
};

// The blobs of `b` (exactly LandmarkCount(set) of them) in body order: entry i the index into
// `b` of landmark i (shoulder, trochanter, condyle, malleolus, heel, metatarsal), -1 for a
// landmark not in `set`; nothing when `b` does not fit the body model.
std::optional<std::array<int, kNumLandmarks>> LabelSet(const std::vector<Blob>& b,
                                                       const LandmarkSet& set, bool right_to_left,
                                                       const AcquisitionThresholds& th);

// The subsets of the highest-contrast candidates that fit, equally strong and tall (see
// AcquisitionThresholds::contrast_tie_fraction), shortest body-model segments first.
// `others` (optional): the fits not among those, strongest first.
std::vector<std::array<int, kNumLandmarks>> LabelCandidates(const std::vector<Blob>& b,
                                                            const LandmarkSet& set, bool right_to_left,
                                                            const AcquisitionThresholds& th,
                                                            std::vector<std::array<int, kNumLandmarks>>* others = nullptr);

// The best-fitting subset of the highest-contrast candidates (extra blobs on the body, glints
// and a second person's markers are left out; the first of LabelCandidates), or nothing.
std::optional<std::array<int, kNumLandmarks>> LabelBody(const std::vector<Blob>& b,
                                                        const LandmarkSet& set, bool right_to_left,
                                                        const AcquisitionThresholds& th);

std::vector<cv::Point2d> FindStaticBlobs(const std::deque<FrameDetections>& frames, size_t first,
                                         double radius, double fraction);
bool IsStatic(const cv::Point2d& p, const std::vector<cv::Point2d>& statics, double radius);

class Acquisition {
 public:
  Acquisition(const AcquisitionThresholds& th, cv::Size image,
              std::vector<cv::Point2d> known_statics = {},
              const LandmarkSet& landmarks = kAllLandmarkSet, const TrackOptions* track = nullptr);

  // Step 1. Frames that leave the window (older than window_s, never labelled) go to `evicted`.
  void Add(FrameDetections f, std::vector<FrameDetections>* evicted);
  // Steps 2-4 on the current window; true once labelled. `clip_ended`: no frame will follow
  // (an ambiguous labelling is decided on the frames there are instead of waiting for more).
  bool TryLabel(bool clip_ended = false);
  // Steps 2 and 3 only (a user-labelled clip, or a clip too short for the static window).
  void UpdateStatics(bool force);
  bool DecideDirection();

  bool labelled() const { return label_k_ >= 0; }
  int label_index() const { return label_k_; }
  // The labelled blobs in landmark order (valid once labelled(); default blobs for landmarks
  // not on the body).
  std::array<Blob, kNumLandmarks> LabelledBlobs() const;
  std::deque<FrameDetections>& frames() { return buf_; }
  const std::vector<cv::Point2d>& statics() const { return statics_; }
  bool have_direction() const { return have_direction_; }
  // Several labellings fit a frame and the frames to tell them apart have not come yet.
  bool waiting() const { return waiting_; }
  bool right_to_left() const { return rtl_; }
  const std::string& direction_evidence() const { return evidence_; }
  size_t max_moving() const { return max_moving_; }
  size_t max_any() const { return max_any_; }
  double span_s() const { return buf_.empty() ? 0.0 : buf_.back().time_s - buf_.front().time_s; }

 private:
  std::vector<Blob> Moving(const std::vector<Blob>& blobs) const;
  // A frame's chosen labelling: `label` indexes its moving blobs; `vx_px_s` the labelled body's
  // own velocity in x (0 when not measured). When its sign contradicts the walking direction
  // decided from all moving blobs (a passer walking the other way can outweigh the walker),
  // heel and metatarsal are exchanged in `label` and `flipped` is set.
  struct Labelling {
    std::array<int, kNumLandmarks> label;
    double vx_px_s = 0.0;
    bool flipped = false;
  };
  // The labelling of frame k's moving blobs `mk` (LabelCandidates; the most rigid of several,
  // confirmed). *wait: fewer than rigidity_wait_s of frames after k yet.
  std::optional<Labelling> ChooseLabels(size_t k, const std::vector<Blob>& mk, bool* wait) const;
  // The labelled blobs followed over the frames within rigidity_window_s of frame k.
  // `both`: follow both ways (to rank candidates by rigidity); else forwards, and backwards only
  // when forwards does not confirm the labelling (a walker leaving the view).
  LabelFollowUp FollowLabels(size_t k, const std::vector<Blob>& mk, const std::array<int, kNumLandmarks>& label,
                             bool both = true) const;
  void FindLabelFrame();

  AcquisitionThresholds th_;
  cv::Size image_;
  LandmarkSet set_;
  const TrackOptions* track_ = nullptr;  // for the rigidity test's tracker (defaults if null)
  std::deque<FrameDetections> buf_;
  std::vector<cv::Point2d> statics_;
  size_t static_from_ = 0;  // first frame of the next static window (index into buf_)
  bool statics_done_ = false;
  bool have_direction_ = false, rtl_ = false;
  std::string evidence_;
  size_t label_checked_ = 0;  // frames [0, label_checked_) already rejected
  int label_k_ = -1;
  bool clip_ended_ = false;
  bool waiting_ = false;
  std::array<int, kNumLandmarks> label_idx_{};
  size_t max_moving_ = 0, max_any_ = 0;
};

}  // namespace sagitta
