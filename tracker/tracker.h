// `sagitta track`: the six near-side landmarks of a side-view gait clip, detected, labelled and
// tracked automatically, with per-frame status and confidence (docs/tracker.md).
//
// Pipeline: frames chosen by timestamp (video_frames.h) -> marker blobs (blob_detector.h) ->
// static background blobs rejected (they do not move with the body) -> labelling in the first
// frames where all six are visible (or from a user's one-frame CSV) -> per-marker constant-
// velocity Kalman prediction and a gated global (Hungarian) assignment each frame, checked
// against the body model (near-constant segment lengths, joint order down the leg) -> gaps up to
// max_gap_frames filled by a cubic fit and flagged `filled`; longer gaps stay `lost` (missing).
// Pixel coordinates are in the distorted image (docs/conventions.md).
#pragma once

#include <array>
#include <limits>
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/landmarks.h"
#include "core/progress.h"
#include "core/time_series.h"
#include "tracker/blob_detector.h"
#include "tracker/camera_motion.h"
#include "tracker/video_frames.h"

namespace sagitta {

// The landmarks on the body (a marker subset, `--landmarks`): entry i says whether landmark i
// (core/landmarks.h order) carries a marker. Absent landmarks are never searched, labelled or
// written (docs/tracker.md, "Marker subsets").
using LandmarkSet = std::array<bool, kNumLandmarks>;
inline constexpr LandmarkSet kAllLandmarkSet = {true, true, true, true, true, true};
int LandmarkCount(const LandmarkSet& set);
// "trochanter,condyle,malleolus,metatarsal" (body order).
std::string LandmarkSetText(const LandmarkSet& set);
// Why the body-order rules cannot label `set` (empty when they can): at least 3 landmarks, at
// least two of shoulder / trochanter / condyle / malleolus (the vertical order and the scale),
// and the landmarks connected by body-model segments (kSegments: a lost marker is re-acquired
// only next to a neighbour).
std::string LandmarkSetProblem(const LandmarkSet& set);
// Parses a comma-separated list of landmark names (any order, written back in body order).
// InputError "option <option> = <text>: ..." for an unknown or repeated name or a set that
// cannot be labelled (LandmarkSetProblem); `check_labelling` false: any non-empty set (synth).
LandmarkSet ParseLandmarkSet(const std::string& text, const std::string& option = "--landmarks",
                             bool check_labelling = true);

struct TrackOptions {
  FrameSamplingOptions sampling;  // 25 Hz by default, or native
  // The landmarks carrying a marker (default all six); see LandmarkSet.
  LandmarkSet landmarks = kAllLandmarkSet;
  // Marker look: kAuto by default (white and coloured cues both searched during acquisition;
  // the one labelled first wins) with threshold 0 = adaptive levels (top-hat over the local
  // background, levels from the clip's noise, then from each marker's own contrast). kWhite
  // with threshold 200 is the former default's fixed level (docs/tracker.md).
  BlobDetectorOptions detector{.marker = MarkerKind::kAuto, .threshold = 0.0};
  // Adaptive detection levels (grey levels of top-hat: marker-ness above the local background).
  // Before labelling: noise_snr x the clip's noise sigma (BlobDetector::EstimateNoise on the
  // first frame), at least min_level_floor. Each marker then gets marker_level_fraction of its
  // own recent contrast (peak - background; the refinement level is half of it), never below
  // the first level x min_level_keep (a marker dimming in shade, a blurred foot stays found
  // while noise and texture stay out).
  double noise_snr = 8.0;
  double min_level_floor = 20.0;
  double marker_level_fraction = 0.4;
  double min_level_keep = 0.6;
  // Optional landmark CSV (docs/formats.md contract, unit px) with ONE row: approximate positions
  // of all the landmarks of `landmarks` (all six by default) in the frame given by its `frame` column. Overrides automatic labelling.
  std::filesystem::path labels_csv;
  // A user label takes the nearest blob within this distance, px.
  double label_radius_px = 30.0;
  // Gaps of up to this many consecutive output frames are filled (status `filled`); longer gaps
  // stay missing (status `lost`).
  int max_gap_frames = 6;
  // Static-background test: a blob that stays within static_radius_px in at least
  // static_fraction of the frames of the first >= static_window_s seconds is background.
  double static_window_s = 0.6;
  double static_radius_px = 1.5;
  double static_fraction = 0.9;
  // Acquisition searches the whole clip with a sliding window of this many seconds (frames
  // before it that were never labelled are reported without a subject); a pass ends when every
  // marker has been unseen for pass_end_s, and acquisition starts again (several passes).
  double acquire_window_s = 2.0;
  double pass_end_s = 0.5;
  // Acquisition's change gate (tracker/change_gate.h): a frame whose 4 x 4 block means differ
  // from the last searched frame's by no more than noise is not searched again (the previous
  // search's blobs stand for it), but a frame is searched at least every gate_interval_s.
  // false: every acquisition frame searched in full.
  bool acquisition_change_gate = true;
  double gate_interval_s = 0.5;
  // Segment lengths may deviate from their reference by this fraction (+ 3 px) before an
  // assignment is rejected (skin markers move over the bone by a few percent).
  double length_tolerance = 0.15;
  // A blob smaller than this fraction of the marker's reference area is a (mostly) hidden
  // marker: too little of it shows to fit its centre, so it is not reported `tracked`.
  double min_area_ratio = 0.2;
  // A blob below min_fit_area_ratio of the reference area, or below partial_area_ratio and
  // lopsided, or cut by the image edge, is a partly covered marker: its centre and covered
  // fraction come from the occluded-disc model (FitOccludedDisc) with the marker's tracked edge
  // radius. It is reported `tracked` (lower confidence, flag partly_hidden_fit) only while the
  // fitted occluder edge covers at most max_covered_fraction of the disc and the image border
  // at most max_outside_fraction; else `lost` (flag partly_hidden). The fitted edge lies ~0.1 of
  // the disc inside the geometric edge (the video's blur and half-resolution chroma darken the
  // marker next to a limb), so 0.55 stands for ~0.45 geometrically covered: short of half, the
  // renderer's visibility limit, with a margin. The part outside the image is geometric but
  // rests on the fitted centre (~0.4 px off for a 3 px radius marker: +-0.1 of the disc), hence
  // 0.35 there. (`covered` includes the part outside.)
  double min_fit_area_ratio = 0.55;
  double partial_area_ratio = 0.85;
  double max_covered_fraction = 0.55;
  double max_outside_fraction = 0.35;
  // While a marker has been lost for >= 2 frames (hidden, or out of the view), the whole frame
  // is searched once every reacquire_every output frames; in between only the windows around
  // the predictions, at most max_window_fraction of the image's larger side in radius.
  int reacquire_every = 4;
  double max_window_fraction = 0.15;
  // Kalman process noise: white acceleration of this size at the foot, m/s^2, converted to px
  // with the leg length seen at labelling (~0.85 m); shoulder and trochanter use 0.3 of it.
  double accel_mps2 = 40.0;
  // Gate on the squared Mahalanobis distance of a candidate from a prediction (2 dof).
  double gate_chi2 = 16.0;
  // Tracked positions below this confidence are flagged for review.
  double low_confidence = 0.5;
  // When > 0, the video must have this size (from a calibration file), else InputError.
  cv::Size expected_image_size{0, 0};
  // Frame progress of TrackVideo (task "track") and WriteOverlays (task "overlays"), item
  // "frames": done = frames read, total = the container's duration at the output rate (an
  // estimate: done may pass it on a clip whose container under-states its length). Not an
  // option of the result: it never changes what is written.
  ProgressCallback progress;
  void Check() const;
};

enum class MarkerStatus { kTracked, kFilled, kLost };
const char* MarkerStatusName(MarkerStatus s);

struct TrackedPoint {
  cv::Point2d p{std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
  MarkerStatus status = MarkerStatus::kLost;
  // 0..1. Tracked: the probability of being within 1 px of the marker (calibrated on the sweep,
  // tracker/confidence.h); filled: falls with the gap's length (<= 0.45); lost: 0.
  double confidence = 0.0;
};

struct TrackedFrame {
  int pass = -1;        // index into TrackResult::passes, -1 = no subject tracked in this frame
  long long frame = 0;  // index of the decoded video frame (0-based)
  double time_s = 0.0;  // its timestamp, s from the first decoded frame
  std::array<TrackedPoint, kNumLandmarks> points;
  std::vector<std::string> flags;  // reasons for review, e.g. "filled:trochanter"
};

struct LandmarkSummary {
  double tracked_fraction = 0.0, filled_fraction = 0.0, lost_fraction = 0.0;
  double mean_confidence = 0.0;  // over tracked and filled frames
};

// A pass tracked both ways (tracker/both_ways.h): the marker-frames whose forward position was
// compared with the second tracking, and those found apart (then not `tracked`).
struct BothWaysCheck {
  bool checked = false;
  std::string note;             // how the pass was checked, or why it could not be
  long long label_frame = -1;   // the check's own labelling frame
  bool right_to_left = false;   // the check's walking direction
  long long compared = 0;       // tracked both ways
  std::array<long long, kNumLandmarks> disagreed{};  // of those, further apart than the bar
  // Apart too, but kept: the forward tracking connects both labellings, the second does not.
  std::array<long long, kNumLandmarks> kept_forward{};
  long long DisagreedTotal() const;
};

// The trunk line's swing over a pass (tracker/trunk_swing.h): a "trunk" (shoulder to
// trochanter) that swings like a thigh is a labelling shifted along the chain; the pass's
// upper-chain markers are then not `tracked`.
struct TrunkSwingCheck {
  bool judged = false;
  int samples = 0;               // frames with the shoulder and the trochanter both tracked
  double span_s = 0.0;           // from the first to the last of them
  double trunk_swing_deg = 0.0;  // range of the line's angle from the image vertical (quantiles)
  bool implausible = false;      // judged and above TrunkSwingOptions::max_trunk_swing_deg
};

// One walk through the view: from its first to its last tracked frame.
struct TrackPass {
  long long first_frame = -1, last_frame = -1, label_frame = -1;
  double first_time_s = 0.0, last_time_s = 0.0;
  bool right_to_left = false;
  std::string direction_evidence;
  bool labels_from_user = false;
  // Moving marker-like blobs on the body in the labelling frame that are not landmarks (extra
  // markers: pelvis, thigh or shank clusters): followed as unlabelled, never output.
  int unlabelled_markers = 0;
  BothWaysCheck both_ways;
  TrunkSwingCheck trunk_swing;
};

enum class TrackVerdict { kOk, kReview, kFailed };
const char* TrackVerdictName(TrackVerdict v);

struct TrackResult {
  std::filesystem::path video;
  LandmarkSet landmarks = kAllLandmarkSet;  // the landmarks tracked (TrackOptions::landmarks)
  // Asked for but never found with the others, so tracked without (TrackVideo: the shoulder
  // when its marker does not stand out from the shirt); not in `landmarks`.
  LandmarkSet landmarks_not_found{};
  VideoInfo video_info;
  FrameTimingStats timing;
  double rate_hz = 0.0;
  bool native_rate = false;
  bool right_to_left = false;
  std::string direction_evidence;  // how the direction was decided
  long long label_frame = -1;      // frame where the labels were assigned
  bool labels_from_user = false;
  std::vector<cv::Point2d> static_blobs;  // rejected background blobs, px
  // Reference lengths (px) of shoulder-trochanter, trochanter-condyle, condyle-malleolus,
  // malleolus-heel, malleolus-metatarsal, heel-metatarsal at labelling (0 for a segment with an
  // end not in `landmarks`).
  std::array<double, 6> segment_length_px{};
  double mean_marker_radius_px = 0.0;
  long long full_frame_detections = 0;  // frames searched in full (acquisition + re-acquisition)
  // Acquisition frames the change gate found unchanged (the previous search's blobs reused).
  long long unchanged_acquisition_frames = 0;
  // Frames outside every pass (never labelled) in which as many moving (not static) marker-like
  // blobs as landmarks tracked (six by default) or more were found: the subject may have been in view untracked (verdict review).
  long long unlabelled_frames_with_six_moving = 0;
  // The background's image shift over the clip (tracker/camera_motion.h): a camera that moved
  // (a pan following the walker) is tracked in image coordinates, but no fixed calibration maps
  // its pixels to metres (CheckFixedCamera).
  CameraMotionSummary camera;
  std::vector<TrackedFrame> frames;
  // Over the frames of the passes (zero for landmarks not in `landmarks`).
  std::array<LandmarkSummary, kNumLandmarks> summary;
  std::vector<TrackPass> passes;
  // Marker look used (white or color) and why (auto: what each look found).
  MarkerKind marker = MarkerKind::kWhite;
  bool retro_reflective = false;  // white markers at the sensor's saturation
  std::string marker_reason;
  double noise_sigma = 0.0;       // of the marker-ness image, grey levels
  double detection_level = 0.0;   // the acquisition's top-hat level (0: fixed threshold)
  TrackVerdict verdict = TrackVerdict::kOk;
  std::vector<std::string> verdict_reasons;
  // Per landmark: the tracker's own mean score (before the confidence calibration) over the
  // frames between its first and last sighting, as the verdict judges it (0 when not tracked).
  std::array<double, kNumLandmarks> mean_tracking_score{};
};

// The five landmarks tracked without the shoulder (TrackVideo's second run) are labelled one
// marker up from the six: their trochanter lies on the six's shoulder marker (within the six's
// mean marker radius) in more frames than on the six's trochanter, in at least 5 frames, while
// the six's shoulder-to-trochanter line swung like a trunk in some pass (TrunkSwingCheck judged
// and plausible). Frames are matched by their decoded frame index. Sweep scene 116: such a five
// had 35 wrong-but-tracked marker-frames where the six had 5.
bool FiveLabelledOnTheSixsShoulder(const TrackResult& six, const TrackResult& five);

// Tracks `video`. InputError for an unreadable file or bad option / labels file; ProcessingError
// when the clip has no markers, fewer than six moving markers, or cannot be labelled anywhere.
// With the six landmarks asked for automatically (no --landmarks, no --labels), the clip is
// tracked again without the shoulder (a second decoding pass) when the six cannot be labelled but
// five moving markers are seen, or when they are labelled but the shoulder, trochanter or condyle
// is not followed with confidence (mean tracking score below the verdict's review level). That
// second try is a guess at what went wrong, so its result stands only when its own tracking
// needs no review (verdict not failed, every landmark's mean tracking score at least the review
// level) and it is not the six one marker up (FiveLabelledOnTheSixsShoulder): then
// `landmarks_not_found` says so and the verdict is at least review with
// kShoulderNotFound first among its reasons; else the six's ProcessingError or result.
inline constexpr const char* kShoulderNotFound =
    "the shoulder marker was not found or not followed with the other five: tracked without it "
    "(a marker on a shirt of its own shade does not stand out)";
TrackResult TrackVideo(const std::filesystem::path& video, const TrackOptions& options);

// Writes DIR/landmarks_px.csv and DIR/track.json (atomically).
void WriteTrackOutputs(const std::filesystem::path& dir, const TrackResult& result,
                       const TrackOptions& options);

struct OverlayOptions {
  int every_n = 1;           // an overlay image every N-th output frame (0 = none)
  bool video = true;         // DIR/overlay.mp4 with every output frame
  bool contact_sheet = true; // DIR/flagged_NN.png with the frames flagged for review
  int trail_frames = 12;     // length of each marker's trail
  int jpeg_quality = 90;
  void Check() const;
};

// The warnings of a result in plain words (video timing, a camera that moved): track.json's
// `warnings`, printed by the commands.
std::vector<std::string> TrackWarnings(const TrackResult& result);
// InputError naming the clip when its camera moved: `what` (e.g. "a metric calibration") needs
// a fixed camera.
void CheckFixedCamera(const TrackResult& result, const std::string& what);
// The same for pixel landmarks written by `sagitta track`: InputError naming the track.json beside
// `landmarks_px` when it says the camera moved (nothing to check when there is none, or it is
// unreadable: the landmarks file is the input).
void CheckFixedCameraOfTrackFile(const std::filesystem::path& landmarks_px, const std::string& what);

// The landmarks_px.csv table of a result (frame, time_s, <landmark>_x_px / _y_px per landmark of
// result.landmarks, then <landmark>_status / _confidence): what WriteTrackOutputs writes and ScoreTrack reads.
TimeSeries TrackTable(const TrackResult& result);

// Second decoding pass drawing labels, crosses, trails and the stick figure, coloured by status
// (green tracked, yellow filled, red low confidence / lost) into DIR (created):
// frame_<frame>_t<time>s.jpg, overlay.mp4 (H.264 through the ffmpeg executable, see
// core/video_encoder.h), flagged_<NN>.png. Atomic writes.
void WriteOverlays(const TrackResult& result, const TrackOptions& options,
                   const OverlayOptions& overlay, const std::filesystem::path& dir);

}  // namespace sagitta
