#include "tracker/tracker.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <map>
#include <memory>
#include <numeric>
#include <optional>

#include "core/error.h"
#include "core/landmark_table.h"
#include "tracker/acquisition.h"
#include "tracker/both_ways.h"
#include "tracker/change_gate.h"
#include "tracker/confidence.h"
#include "tracker/leg_tracker.h"
#include "tracker/trunk_swing.h"

namespace sagitta {
namespace {

constexpr int kS = 0, kT = 1, kC = 2, kM = 3, kH = 4, kMT = 5;

double Dist(const cv::Point2d& a, const cv::Point2d& b) { return std::hypot(a.x - b.x, a.y - b.y); }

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

void FillGaps(std::vector<TrackedFrame>* frames, int max_gap, const LandmarkSet& set) {
  const int n = static_cast<int>(frames->size());
  auto tracked = [&](int k, int l) {
    return k >= 0 && k < n && (*frames)[k].points[l].status == MarkerStatus::kTracked;
  };
  for (int l = 0; l < kNumLandmarks; ++l) {
    if (!set[l]) continue;  // not on the body: never filled, never flagged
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
        // Frames without the subject (before, between and after the passes) are not flagged.
        if (f.pass >= 0 && set[l]) f.flags.push_back(Cat("lost:", LandmarkName(kAllLandmarks[l])));
      }
}

struct UserLabels {
  long long frame = -1;
  std::array<cv::Point2d, kNumLandmarks> p;
};

UserLabels ReadUserLabels(const std::filesystem::path& path, const LandmarkSet& set) {
  const LandmarkTable t = ReadLandmarkCsv(path);
  if (t.unit != "px") throw InputError(Cat(path.string(), ": labels must be in px, not ", t.unit));
  if (t.rows() != 1)
    throw InputError(Cat(path.string(), ": labels file must have exactly 1 row, has ", t.rows()));
  UserLabels u;
  u.frame = t.frame[0];
  for (Landmark l : kAllLandmarks) {
    const int i = LandmarkIndex(l);
    if (!set[i]) continue;
    if (!t.Present(l) || !std::isfinite(t.x[i][0]) || !std::isfinite(t.y[i][0]))
      throw InputError(Cat(path.string(), ": column '", LandmarkColumnX(l, "px"),
                           "': every landmark tracked (", LandmarkSetText(set), ") needs a position"));
    u.p[i] = {t.x[i][0], t.y[i][0]};
  }
  return u;
}

}  // namespace

int LandmarkCount(const LandmarkSet& set) {
  return static_cast<int>(std::count(set.begin(), set.end(), true));
}

std::string LandmarkSetText(const LandmarkSet& set) {
  std::string out;
  for (int l = 0; l < kNumLandmarks; ++l)
    if (set[l]) out += Cat(out.empty() ? "" : ",", LandmarkName(kAllLandmarks[l]));
  return out;
}

std::string LandmarkSetProblem(const LandmarkSet& set) {
  const int n = LandmarkCount(set);
  if (n < 3) return Cat("at least 3 landmarks are needed to label them in body order, got ", n);
  if (set[kS] + set[kT] + set[kC] + set[kM] < 2)
    return "needs at least two of shoulder, trochanter, condyle, malleolus (their vertical order labels the body)";
  // Connected through body-model segments (from the first present landmark).
  std::array<bool, kNumLandmarks> reached{};
  reached[std::find(set.begin(), set.end(), true) - set.begin()] = true;
  for (bool grew = true; grew;) {
    grew = false;
    for (const auto& seg : kSegments)
      if (set[seg[0]] && set[seg[1]] && reached[seg[0]] != reached[seg[1]]) {
        reached[seg[0]] = reached[seg[1]] = true;
        grew = true;
      }
  }
  LandmarkSet apart{}, with{};
  for (int l = 0; l < kNumLandmarks; ++l) {
    with[l] = set[l] && reached[l];
    apart[l] = set[l] && !reached[l];
  }
  if (LandmarkCount(apart) > 0)
    return Cat("not connected by body-model segments (", LandmarkSetText(with), " apart from ",
               LandmarkSetText(apart), "; segments: shoulder-trochanter, trochanter-condyle, "
               "condyle-malleolus, malleolus-heel, malleolus-metatarsal, heel-metatarsal)");
  return "";
}

LandmarkSet ParseLandmarkSet(const std::string& text, const std::string& option, bool check_labelling) {
  LandmarkSet set{};
  size_t from = 0;
  while (from <= text.size()) {
    size_t to = text.find(',', from);
    if (to == std::string::npos) to = text.size();
    std::string name = text.substr(from, to - from);
    name.erase(0, name.find_first_not_of(" \t"));
    name.erase(name.find_last_not_of(" \t") + 1);
    const std::optional<Landmark> l = ParseLandmark(name);
    if (!l)
      throw InputError(Cat("option ", option, " = ", text, ": unknown landmark '", name,
                           "' (landmarks: shoulder, trochanter, condyle, malleolus, heel, metatarsal)"));
    if (set[LandmarkIndex(*l)])
      throw InputError(Cat("option ", option, " = ", text, ": landmark '", name, "' given twice"));
    set[LandmarkIndex(*l)] = true;
    from = to + 1;
  }
  if (check_labelling) {
    const std::string why = LandmarkSetProblem(set);
    if (!why.empty()) throw InputError(Cat("option ", option, " = ", text, ": cannot be labelled: ", why));
  }
  return set;
}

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
  const std::string set_problem = LandmarkSetProblem(landmarks);
  SAGITTA_CHECK_OPTION(set_problem.empty(), "landmarks", LandmarkSetText(landmarks),
                       Cat("a set the body-order rules can label (", set_problem, ")"));
  SAGITTA_CHECK_OPTION(max_gap_frames >= 0 && max_gap_frames <= 1000, "max_gap", max_gap_frames,
                       "in 0..1000 frames");
  SAGITTA_CHECK_OPTION(label_radius_px > 0, "label_radius_px", label_radius_px, "> 0");
  SAGITTA_CHECK_OPTION(static_window_s > 0, "static_window_s", static_window_s, "> 0");
  SAGITTA_CHECK_OPTION(static_radius_px > 0, "static_radius_px", static_radius_px, "> 0");
  SAGITTA_CHECK_OPTION(static_fraction > 0 && static_fraction <= 1, "static_fraction",
                       static_fraction, "in (0, 1]");
  SAGITTA_CHECK_OPTION(acquire_window_s >= static_window_s, "acquire_window_s", acquire_window_s,
                       ">= static_window_s");
  SAGITTA_CHECK_OPTION(pass_end_s > 0, "pass_end_s", pass_end_s, "> 0");
  SAGITTA_CHECK_OPTION(noise_snr > 0, "noise_snr", noise_snr, "> 0");
  SAGITTA_CHECK_OPTION(min_level_floor > 0 && min_level_floor < 255, "min_level_floor",
                       min_level_floor, "in (0, 255)");
  SAGITTA_CHECK_OPTION(marker_level_fraction > 0 && marker_level_fraction < 1,
                       "marker_level_fraction", marker_level_fraction, "in (0, 1)");
  SAGITTA_CHECK_OPTION(min_level_keep > 0 && min_level_keep <= 1, "min_level_keep",
                       min_level_keep, "in (0, 1]");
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

const char* TrackVerdictName(TrackVerdict v) {
  switch (v) {
    case TrackVerdict::kOk: return "ok";
    case TrackVerdict::kReview: return "review";
    case TrackVerdict::kFailed: return "failed";
  }
  return "failed";
}

namespace {

// A marker look searched during acquisition (auto: white and coloured side by side).
struct Cue {
  MarkerKind kind;
  BlobDetector detector;
  double level = 0.0;  // top-hat level of whole-frame searches before labelling
  double noise = 0.0;
  std::unique_ptr<Acquisition> acq;
  size_t max_moving = 0, max_any = 0;  // over the whole clip
  std::vector<Blob> last_search;  // the last whole-frame search's blobs (the change gate reuses them)
};

AcquisitionThresholds ThresholdsFrom(const TrackOptions& opt) {
  AcquisitionThresholds th;
  th.static_window_s = opt.static_window_s;
  th.static_radius_px = opt.static_radius_px;
  th.static_fraction = opt.static_fraction;
  th.window_s = opt.acquire_window_s;
  return th;
}

// Verdict bars (per clip, over the frames of its passes).
constexpr double kFailedTrackedFraction = 0.5;   // a landmark tracked in fewer: failed
constexpr double kReviewTrackedFraction = 0.9;   // fewer: review
constexpr double kReviewFlagFraction = 0.02;     // body-model rejections / near swaps per frame
constexpr double kReviewMeanConfidence = 0.6;
// A pass with half the markers or more tracked over less than this (s; a slow stride takes ~1.2 s, a
// run's ~0.7 s): review.
constexpr double kReviewPassS = 0.8;
// Frames outside every pass with six or more moving blobs, for longer than this (s): review.
constexpr double kReviewUnlabelledMovingS = 0.5;
// The box whose blobs a tracked frame keeps for the check both ways (beyond the forward windows'
// own): the forward search windows and the markers, grown by this fraction of its larger side
// (room for the second tracking's windows where it follows other blobs than the forward one).
constexpr double kBothWaysBoxMargin = 0.25;
// A pass whose two trackings disagree on more than this fraction of the marker-frames they
// compare: review (the disagreeing ones are not `tracked` either way).
constexpr double kReviewBothWaysFraction = 0.01;
// White markers whose peaks reach this are saturated: retro-reflective (or overexposed).
constexpr double kSaturatedPeak = 250.0;

void Judge(TrackResult* res) {
  res->verdict = TrackVerdict::kOk;
  res->verdict_reasons.clear();
  auto worsen = [&](TrackVerdict v, std::string why) {
    if (static_cast<int>(v) > static_cast<int>(res->verdict)) res->verdict = v;
    res->verdict_reasons.push_back(std::move(why));
  };
  long long in_pass = 0, rejects = 0, swaps = 0;
  for (const TrackedFrame& f : res->frames) {
    if (f.pass < 0) continue;
    ++in_pass;
    for (const std::string& r : f.flags) {
      rejects += r.rfind("body_model_reject:", 0) == 0;
      swaps += r.rfind("near_swap:", 0) == 0;
    }
  }
  if (in_pass == 0) {
    worsen(TrackVerdict::kFailed, "no frame with the subject tracked");
    return;
  }
  // Per landmark: tracked (or filled) over the frames between its first and last tracked frame
  // of each pass (a marker entering the view late or leaving early is not missing).
  for (int l = 0; l < kNumLandmarks; ++l) {
    if (!res->landmarks[l]) continue;
    const std::string name(LandmarkName(kAllLandmarks[l]));
    long long span = 0, seen = 0;
    double csum = 0;
    for (size_t p = 0; p < res->passes.size(); ++p) {
      long long first = -1, last = -1;
      for (size_t k = 0; k < res->frames.size(); ++k)
        if (res->frames[k].pass == static_cast<int>(p) &&
            res->frames[k].points[l].status == MarkerStatus::kTracked) {
          if (first < 0) first = static_cast<long long>(k);
          last = static_cast<long long>(k);
        }
      for (long long k = first; first >= 0 && k <= last; ++k) {
        const TrackedPoint& q = res->frames[k].points[l];
        ++span;
        seen += q.status != MarkerStatus::kLost;
        csum += q.confidence;
      }
    }
    const double frac = span ? static_cast<double>(seen) / span : 0.0;
    const std::string what = Cat(name, " tracked or filled in ", std::lround(100 * frac),
                                 " % of the frames between its first and last sighting");
    if (frac < kFailedTrackedFraction)
      worsen(TrackVerdict::kFailed, what);
    else if (frac < kReviewTrackedFraction)
      worsen(TrackVerdict::kReview, what);
    const double score = res->mean_tracking_score[l] = span ? csum / span : 0.0;
    if (span && score < kReviewMeanConfidence)
      worsen(TrackVerdict::kReview,
             Cat(name, " mean tracking score ", std::lround(100 * score) / 100.0, " (before calibration)"));
  }
  // A pass tracked over less than a gait cycle cannot be a walk across the view: markers found
  // and lost again (too small, too dim, too blurred for the detector), or a false labelling.
  for (size_t p = 0; p < res->passes.size(); ++p) {
    double first = std::numeric_limits<double>::infinity(), last = -first;
    for (const TrackedFrame& f : res->frames) {
      if (f.pass != static_cast<int>(p)) continue;
      int tracked = 0;
      for (const TrackedPoint& q : f.points) tracked += q.status == MarkerStatus::kTracked;
      if (tracked < LandmarkCount(res->landmarks) / 2) continue;
      first = std::min(first, f.time_s);
      last = std::max(last, f.time_s);
    }
    const double span = last > first ? last - first : 0.0;
    if (span < kReviewPassS)
      worsen(TrackVerdict::kReview, Cat("pass ", p + 1, " has half the markers or more tracked over ",
                                        std::lround(100 * span) / 100.0, " s only (less than a gait cycle)"));
  }
  // The check both ways (tracker/both_ways.h): where the two trackings disagree neither is
  // trusted; more than a few such marker-frames say a labelling or a stretch of tracking was wrong.
  for (size_t p = 0; p < res->passes.size(); ++p) {
    const BothWaysCheck& bw = res->passes[p].both_ways;
    if (!bw.checked) {
      // No second labelling: nothing independent confirms this pass's labels (TrackWarnings
      // says the same), so the clip is not `ok` on the tracker's word alone.
      worsen(TrackVerdict::kReview, Cat("pass ", p + 1, " not tracked both ways (", bw.note,
                                        "): its positions rest on one labelling"));
      continue;
    }
    if (bw.compared == 0) continue;
    const long long apart = bw.DisagreedTotal();
    if (apart <= kReviewBothWaysFraction * static_cast<double>(bw.compared)) continue;
    std::string which;
    for (int l = 0; l < kNumLandmarks; ++l)
      if (bw.disagreed[l] > 0) which += Cat(which.empty() ? "" : ", ", LandmarkName(kAllLandmarks[l]), " ", bw.disagreed[l]);
    worsen(TrackVerdict::kReview, Cat("pass ", p + 1, ": tracked again from a second labelling, ", apart, " of ",
                                      bw.compared, " marker-frames disagree by more than ",
                                      BothWaysOptions{}.max_disagreement_px, " px (", which,
                                      "): not tracked there"));
  }
  for (size_t p = 0; p < res->passes.size(); ++p) {
    const TrunkSwingCheck& ts = res->passes[p].trunk_swing;
    if (!ts.implausible) continue;
    worsen(TrackVerdict::kFailed,
           Cat("pass ", p + 1, ": the line labelled trunk (shoulder to trochanter) swings ",
               std::lround(ts.trunk_swing_deg), " deg over ", ts.samples, " frames (over Winter's walking stride his trunk line ranges "
               "16 deg, his thigh 38): the upper chain's labels are shifted along the body, and its markers are not "
               "tracked in this pass"));
  }
  // As many moving marker-like blobs as landmarks (or more) in frames no pass covers, for longer than the bar: the
  // subject was probably in view but not labelled there (acquisition late or a pass missed).
  if (res->unlabelled_frames_with_six_moving > 0 && res->rate_hz > 0 &&
      res->unlabelled_frames_with_six_moving / res->rate_hz > kReviewUnlabelledMovingS)
    worsen(TrackVerdict::kReview,
           Cat(res->unlabelled_frames_with_six_moving, " frames (",
               std::lround(10 * res->unlabelled_frames_with_six_moving / res->rate_hz) / 10.0,
               " s) outside every pass show ", LandmarkCount(res->landmarks),
               " or more moving marker-like blobs: the subject may be in view there, untracked"));
  if (rejects > kReviewFlagFraction * in_pass)
    worsen(TrackVerdict::kReview, Cat(rejects, " body-model rejections in ", in_pass, " frames"));
  if (swaps > kReviewFlagFraction * in_pass)
    worsen(TrackVerdict::kReview, Cat(swaps, " near swaps in ", in_pass, " frames"));
}

}  // namespace

namespace {

// No labelling anywhere in the clip (TrackVideoOnce): the message, and the most moving
// marker-like blobs seen in one frame.
class NotLabelled : public ProcessingError {
 public:
  NotLabelled(const std::string& what, size_t max_moving) : ProcessingError(what), max_moving(max_moving) {}
  size_t max_moving;
};

// One run of the tracker over a clip (TrackVideo calls it once, or twice with and without the
// shoulder): the clip's state, and the named steps of its frame loop. Each decoded frame is
// either an acquisition step (whole-frame detections in the sliding window until a labelling
// starts a pass) or a tracking step (search windows around the predictions); a pass starts at a
// labelling (backward and forward through the acquisition window) and ends when every marker has
// been lost for pass_end_s (then the check both ways); at the clip's end the passes are
// summarised.
class ClipTracking {
 public:
  ClipTracking(const std::filesystem::path& video, const TrackOptions& opt);
  TrackResult Run();

 private:
  // Decodes the next output frame into bgr_; false at the clip's end.
  bool Next(FrameDetections* f);
  // The blobs of `f` not at one of `acq_statics`.
  size_t MovingBlobs(const FrameDetections& f, const std::vector<cv::Point2d>& acq_statics) const;
  // A frame no pass covers; `moving`: the most moving blobs any marker look found in it.
  void NoSubject(const FrameDetections& f, size_t moving);
  // Acquisitions for the looks still open (every look until the first pass, then the chosen one).
  void NewAcquisitions();
  // A pass starts at buf[label_k] of cue c's window: backward over the frames before it (time
  // negated), forward over the rest of the window.
  void StartPass(size_t c, const std::array<Blob, kNumLandmarks>& start, int label_k, bool rtl,
                 const std::string& evidence, bool from_user);
  // The first pass decides the clip's marker look and what is reported about it.
  void ChooseCue(size_t c, const std::array<Blob, kNumLandmarks>& start, int label_k, bool rtl,
                 const std::string& evidence, bool from_user);
  // The pass has ended: tracked again from a second labelling near its end (CheckBothWays);
  // positions the two trackings disagree on are not `tracked`.
  void FinishPass();
  // The user's labels: the blobs nearest to them in their frame (of the first cue that has all).
  bool TryUserLabels(bool at_end);
  // Whole-frame detections of frame f for every open look; a labelling starts a pass.
  void AcquisitionStep(const FrameDetections& f);
  // The markers followed into frame f; the pass ends when all have been lost for pass_end_s.
  void TrackingStep(FrameDetections& f);
  // For the check both ways: the tracking step's own blobs, and the rest of the body's box.
  FrameDetections KeptDetections(const FrameDetections& f, const std::vector<SearchWindow>& windows,
                                 const StepResult& r, bool whole, double kept_level);
  // The clip ended during acquisition: a clip shorter than the static window is judged on all
  // of it; then whatever is left in the window has no subject.
  void EndDuringAcquisition();
  // No pass anywhere: why, as the error thrown.
  [[noreturn]] void ThrowNotLabelled() const;
  // Pass extents, gap filling, the verdict, calibrated confidence, per-landmark summaries.
  void Summarise();

  const std::filesystem::path video_;
  const TrackOptions& opt_;
  const LandmarkSet& set_;
  const int n_set_;
  std::optional<UserLabels> user_;
  FrameSampler sampler_;
  TrackResult res_;
  cv::Size image_;
  cv::Rect full_;
  AcquisitionThresholds th_;
  std::vector<Cue> cues_;
  cv::Mat bgr_;  // the one frame buffer, reused
  long long missed_seen_ = 0;
  FrameProgress progress_;
  CameraMotion camera_;

  int chosen_ = -1;  // the cue decided on at the first pass
  // The current pass's detections (tracker/both_ways.h: checked when the pass ends): the
  // acquisition window's whole-frame blobs, then per tracked frame the blobs of the body's box.
  std::vector<FrameDetections> pass_frames_;
  double pass_min_level_ = 0.0;
  std::unique_ptr<LegTracker> leg_;
  std::vector<cv::Point2d> statics_;  // of the current pass (LegTracker keeps a reference)
  std::vector<cv::Point2d> known_statics_;
  double acq_span_s_ = 0.0;  // clip time searched by acquisition
  int pass_ = -1;
  std::optional<ChangeGate> gate_;
  double last_acq_t_ = std::numeric_limits<double>::quiet_NaN();  // the previous acquisition frame
  int since_full_ = 0;
  std::vector<FrameDetections> evicted_;
};

ClipTracking::ClipTracking(const std::filesystem::path& video, const TrackOptions& opt)
    : video_(video),
      opt_(opt),
      set_(opt.landmarks),
      n_set_(LandmarkCount(opt.landmarks)),
      user_(opt.labels_csv.empty() ? std::nullopt : std::optional<UserLabels>(ReadUserLabels(opt.labels_csv, opt.landmarks))),
      sampler_(video, opt.sampling),
      progress_(opt.progress, "track", sampler_) {
  res_.video = video_;
  res_.landmarks = set_;
  res_.video_info = sampler_.info();
  res_.native_rate = opt_.sampling.native;
  image_ = cv::Size(res_.video_info.width, res_.video_info.height);
  if (opt_.expected_image_size.width > 0 && image_ != opt_.expected_image_size) {
    throw InputError(Cat(video_.string(), ": frame size ", image_.width, "x", image_.height,
                         " differs from the calibration's ", opt_.expected_image_size.width, "x",
                         opt_.expected_image_size.height));
  }
  full_ = cv::Rect(0, 0, image_.width, image_.height);
  th_ = ThresholdsFrom(opt_);
  for (MarkerKind kind : opt_.detector.marker == MarkerKind::kAuto
                             ? std::vector<MarkerKind>{MarkerKind::kWhite, MarkerKind::kColor}
                             : std::vector<MarkerKind>{opt_.detector.marker}) {
    BlobDetectorOptions d = opt_.detector;
    d.marker = kind;
    if (kind == MarkerKind::kColor && opt_.detector.marker == MarkerKind::kAuto)
      d.color_cue = ColorCue::kChroma;
    cues_.push_back(Cue{kind, BlobDetector(d), 0.0, 0.0, nullptr, 0, 0, {}});
  }
  since_full_ = opt_.reacquire_every;
  NewAcquisitions();
}

// The frame a tracking step's result `r` reports, in pass `pass`.
TrackedFrame TrackedFrameOf(int pass, const FrameDetections& f, StepResult&& r) {
  TrackedFrame tf;
  tf.pass = pass;
  tf.frame = f.frame;
  tf.time_s = f.time_s;
  tf.points = r.points;
  tf.flags = std::move(r.flags);
  return tf;
}

bool ClipTracking::Next(FrameDetections* f) {
  long long index = 0;
  double t = 0.0;
  if (!sampler_.Next(bgr_, &index, &t)) return false;
  progress_.Frame();
  camera_.Add(bgr_, t);
  f->frame = index;
  f->time_s = t;
  f->missed_before = sampler_.stats().missed_targets > missed_seen_;
  missed_seen_ = sampler_.stats().missed_targets;
  return true;
}

size_t ClipTracking::MovingBlobs(const FrameDetections& f, const std::vector<cv::Point2d>& acq_statics) const {
  size_t moving = 0;
  for (const Blob& b : f.blobs) moving += !IsStatic(b.center, acq_statics, opt_.static_radius_px);
  return moving;
}

void ClipTracking::NoSubject(const FrameDetections& f, size_t moving) {
  res_.unlabelled_frames_with_six_moving += moving >= static_cast<size_t>(n_set_);
  TrackedFrame tf;
  tf.frame = f.frame;
  tf.time_s = f.time_s;
  if (f.missed_before) tf.flags.push_back("missing_source_frame_before");
  res_.frames.push_back(std::move(tf));
}

void ClipTracking::NewAcquisitions() {
  for (size_t c = 0; c < cues_.size(); ++c)
    if (chosen_ < 0 || static_cast<int>(c) == chosen_)
      cues_[c].acq = std::make_unique<Acquisition>(th_, image_, known_statics_, set_, &opt_);
    else
      cues_[c].acq.reset();
}

void ClipTracking::ChooseCue(size_t c, const std::array<Blob, kNumLandmarks>& start, int label_k, bool rtl,
                             const std::string& evidence, bool from_user) {
  const std::deque<FrameDetections>& buf = cues_[c].acq->frames();
  chosen_ = static_cast<int>(c);
  res_.marker = cues_[c].kind;
  res_.noise_sigma = cues_[c].noise;
  res_.detection_level = cues_[c].detector.adaptive() ? cues_[c].level : 0.0;
  double peak = 0;
  for (int i = 0; i < kNumLandmarks; ++i)
    if (set_[i]) peak += start[i].peak / n_set_;
  res_.retro_reflective = cues_[c].kind == MarkerKind::kWhite && peak >= kSaturatedPeak;
  std::string why;
  if (opt_.detector.marker == MarkerKind::kAuto) {
    why = Cat("auto: ", MarkerKindName(cues_[c].kind), " markers labelled in frame ", buf[label_k].frame);
    for (const Cue& o : cues_)
      if (&o != &cues_[c])
        why += Cat("; ", MarkerKindName(o.kind), " cue: at most ", o.max_moving, " moving blobs, not labelled");
  } else {
    why = Cat("given: --marker ", MarkerKindName(cues_[c].kind));
  }
  why += Cat("; mean peak ", std::lround(peak), res_.retro_reflective ? " (saturated: retro-reflective)" : "");
  res_.marker_reason = why;
  res_.right_to_left = rtl;
  res_.direction_evidence = evidence;
  res_.label_frame = buf[label_k].frame;
  res_.labels_from_user = from_user;
  res_.static_blobs = cues_[c].acq->statics();
  double r_sum = 0;
  for (int i = 0; i < kNumLandmarks; ++i)
    if (set_[i]) r_sum += start[i].radius_px;
  res_.mean_marker_radius_px = r_sum / n_set_;
}

void ClipTracking::StartPass(size_t c, const std::array<Blob, kNumLandmarks>& start, int label_k, bool rtl,
                             const std::string& evidence, bool from_user) {
  std::deque<FrameDetections>& buf = cues_[c].acq->frames();
  if (chosen_ < 0) ChooseCue(c, start, label_k, rtl, evidence, from_user);
  for (size_t o = 0; o < cues_.size(); ++o)
    if (o != c) cues_[o].acq.reset();
  ++pass_;
  TrackPass tp;
  tp.label_frame = buf[label_k].frame;
  tp.right_to_left = rtl;
  tp.direction_evidence = evidence;
  tp.labels_from_user = from_user;
  res_.passes.push_back(tp);
  statics_ = cues_[c].acq->statics();
  known_statics_ = statics_;
  const double min_level = cues_[c].detector.adaptive() ? opt_.min_level_keep * cues_[c].level : 0.0;
  if (cues_[c].detector.adaptive()) {
    // The window was searched at the acquisition's level, low enough for any marker; the
    // markers' own contrasts now set the level (as for the frames to come): weaker blobs
    // (texture, folds, highlights) are dropped before tracking through the window.
    double level = 1e9;
    for (int i = 0; i < kNumLandmarks; ++i)
      if (set_[i]) level = std::min(level, std::max(min_level, opt_.marker_level_fraction * start[i].contrast));
    for (FrameDetections& fd : buf)
      std::erase_if(fd.blobs, [&](const Blob& b) { return b.contrast < kAcceptedContrastOfLevel * level; });
  }

  // Extra markers on the body (tracker/leg_tracker.h), and initial velocities from the
  // neighbouring frame's nearest blobs (when there is one).
  const std::vector<Blob> extras = ExtraMarkersAt(buf[label_k].blobs, start, set_, statics_, opt_.static_radius_px);
  const int nb = label_k + 1 < static_cast<int>(buf.size()) ? label_k + 1 : label_k - 1;
  const bool has_nb = nb >= 0 && nb != label_k;
  const StartVelocities sv = VelocitiesToNeighbour(start, set_, extras, buf[label_k].time_s,
                                                   has_nb ? &buf[nb].blobs : nullptr, has_nb ? buf[nb].time_s : 0.0);
  pass_frames_.assign(buf.begin(), buf.end());
  pass_min_level_ = min_level;
  std::vector<TrackedFrame> before;
  {
    const StartVelocities rev = sv.TimeReversed();
    LegTracker back(opt_, start, -buf[label_k].time_s, rev.landmarks, statics_, min_level, extras, rev.extras);
    for (int k = label_k - 1; k >= 0; --k) {
      back.Predict(-buf[k].time_s, image_);
      TrackedFrame tf = TrackedFrameOf(pass_, buf[k], back.Update(buf[k].blobs));
      if (buf[k + 1].missed_before) tf.flags.push_back("missing_source_frame_after");
      before.push_back(std::move(tf));
    }
  }
  std::reverse(before.begin(), before.end());
  for (TrackedFrame& f : before) res_.frames.push_back(std::move(f));
  TrackedFrame tf;
  tf.pass = pass_;
  tf.frame = buf[label_k].frame;
  tf.time_s = buf[label_k].time_s;
  for (int i = 0; i < kNumLandmarks; ++i) {
    if (!set_[i]) continue;
    tf.points[i].p = start[i].center;
    tf.points[i].status = MarkerStatus::kTracked;
    tf.points[i].confidence = 1.0;
  }
  tf.flags.push_back(from_user ? "labelled_by_user" : "labelled");
  res_.frames.push_back(std::move(tf));
  leg_ = std::make_unique<LegTracker>(opt_, start, buf[label_k].time_s, sv.landmarks, statics_, min_level, extras,
                                      sv.extras);
  res_.passes.back().unlabelled_markers = leg_->unlabelled_followed();
  if (pass_ == 0) res_.segment_length_px = leg_->reference_lengths();
  for (size_t k = label_k + 1; k < buf.size(); ++k) {
    leg_->Predict(buf[k].time_s, image_);
    TrackedFrame f = TrackedFrameOf(pass_, buf[k], leg_->Update(buf[k].blobs));
    if (buf[k].missed_before) f.flags.push_back("missing_source_frame_before");
    res_.frames.push_back(std::move(f));
  }
  cues_[c].acq.reset();
}

void ClipTracking::FinishPass() {
  std::vector<TrackedFrame*> mine;
  for (TrackedFrame& fr : res_.frames)
    if (fr.pass == pass_) mine.push_back(&fr);
  TrackPass& tp = res_.passes.back();
  tp.both_ways = CheckBothWays(pass_frames_, mine, tp.label_frame, tp.right_to_left, statics_, pass_min_level_, th_,
                               opt_, image_);
  pass_frames_.clear();
}

bool ClipTracking::TryUserLabels(bool at_end) {
  for (size_t c = 0; c < cues_.size(); ++c) {
    Acquisition& acq = *cues_[c].acq;
    std::deque<FrameDetections>& buf = acq.frames();
    if (buf.empty()) return false;
    if (!at_end && (buf.back().frame < user_->frame || acq.span_s() < opt_.static_window_s)) return false;
    auto it = std::find_if(buf.begin(), buf.end(), [&](const FrameDetections& f) { return f.frame == user_->frame; });
    if (it == buf.end()) {
      if (c + 1 < cues_.size()) continue;
      throw InputError(Cat(opt_.labels_csv.string(), ": frame ", user_->frame, " is not one of the output frames of ",
                           video_.string(), " (or more than ", opt_.acquire_window_s,
                           " s before the end of the clip's first window)"));
    }
    std::array<Blob, kNumLandmarks> start;
    bool all = true;
    for (int i = 0; i < kNumLandmarks && all; ++i) {
      if (!set_[i]) continue;
      double bd = opt_.label_radius_px;
      int best = -1;
      for (int j = 0; j < static_cast<int>(it->blobs.size()); ++j) {
        const double d = Dist(it->blobs[j].center, user_->p[i]);
        if (d < bd) { bd = d; best = j; }
      }
      if (best < 0) {
        if (c + 1 < cues_.size()) { all = false; break; }
        throw InputError(Cat(opt_.labels_csv.string(), ": ", LandmarkName(kAllLandmarks[i]), " at (", user_->p[i].x,
                             ", ", user_->p[i].y, ") in frame ", user_->frame, ": no marker blob within ",
                             opt_.label_radius_px, " px"));
      }
      start[i] = it->blobs[best];
    }
    if (!all) continue;
    acq.UpdateStatics(true);
    bool rtl = false;
    std::string evidence;
    if (acq.DecideDirection()) {
      rtl = acq.right_to_left();
      evidence = acq.direction_evidence();
    } else {
      // Not translating (e.g. a treadmill): the toe marker is anterior of the heel (of the
      // malleolus when the heel carries no marker; the malleolus anterior of the heel when the
      // toe carries none). Without foot markers it is not decidable: left to right, said so.
      if (set_[kMT] && set_[kH]) {
        rtl = start[kMT].center.x < start[kH].center.x;
        evidence = "labelled heel -> metatarsal direction";
      } else if (set_[kMT] && set_[kM]) {
        rtl = start[kMT].center.x < start[kM].center.x;
        evidence = "labelled malleolus -> metatarsal direction";
      } else if (set_[kH] && set_[kM]) {
        rtl = start[kM].center.x < start[kH].center.x;
        evidence = "labelled heel -> malleolus direction";
      } else {
        evidence = "not decidable from the labels (no foot marker, not translating): left_to_right assumed";
      }
    }
    StartPass(c, start, static_cast<int>(it - buf.begin()), rtl, evidence, true);
    user_.reset();
    return true;
  }
  return false;
}

void ClipTracking::AcquisitionStep(const FrameDetections& f) {
  if (std::isfinite(last_acq_t_)) acq_span_s_ += f.time_s - last_acq_t_;
  last_acq_t_ = f.time_s;
  // The frames leaving the acquisition windows (the same for every look: the windows move
  // together), with the most moving blobs any look found in each.
  std::vector<FrameDetections> left;
  std::vector<size_t> left_moving;
  bool primary = true;
  const bool search = !gate_ || gate_->NeedsSearch(bgr_, f.time_s);
  for (Cue& c : cues_) {
    if (!c.acq) continue;
    FrameDetections fc;
    fc.frame = f.frame;
    fc.time_s = f.time_s;
    fc.missed_before = f.missed_before;
    if (search) {
      c.detector.Detect(bgr_, full_, &fc.blobs, c.level, /*split_large=*/true);
      c.last_search = fc.blobs;
    } else {
      fc.blobs = c.last_search;  // the view is unchanged: the same blobs
    }
    evicted_.clear();
    c.acq->Add(std::move(fc), &evicted_);
    c.max_any = std::max(c.max_any, c.acq->max_any());
    c.max_moving = std::max(c.max_moving, c.acq->max_moving());
    const std::vector<FrameDetections>& mine = primary ? left : evicted_;
    if (primary) {
      left = std::move(evicted_);
      left_moving.assign(left.size(), 0);
    }
    for (size_t k = 0; k < mine.size() && k < left.size(); ++k)
      left_moving[k] = std::max(left_moving[k], MovingBlobs(mine[k], c.acq->statics()));
    primary = false;
  }
  for (size_t k = 0; k < left.size(); ++k) NoSubject(left[k], left_moving[k]);
  ++(search ? res_.full_frame_detections : res_.unchanged_acquisition_frames);
  if (user_) {
    TryUserLabels(false);
    return;
  }
  for (size_t c = 0; c < cues_.size(); ++c) {
    if (!cues_[c].acq) continue;
    if (!cues_[c].acq->TryLabel()) {
      // A look waiting to tell equally good labellings apart holds the later looks back
      // (else a weaker look's labelling would win meanwhile).
      if (cues_[c].acq->waiting()) break;
      continue;
    }
    Acquisition& acq = *cues_[c].acq;
    StartPass(c, acq.LabelledBlobs(), acq.label_index(), acq.right_to_left(), acq.direction_evidence(), false);
    break;
  }
}

FrameDetections ClipTracking::KeptDetections(const FrameDetections& f, const std::vector<SearchWindow>& windows,
                                             const StepResult& r, bool whole, double kept_level) {
  // The forward's own blobs (inside its windows, at each marker's own level, or the whole
  // frame), and the rest of the body's box (the windows and the markers, grown by
  // kBothWaysBoxMargin of its larger side) at the lowest marker level.
  FrameDetections kept{f.frame, f.time_s, f.missed_before, f.blobs};
  cv::Rect2d box;
  bool any = false;
  auto grow = [&](const cv::Rect2d& b) { box = any ? (box | b) : b; any = true; };
  for (const SearchWindow& w : windows) grow(cv::Rect2d(w.rect));
  for (int i = 0; i < kNumLandmarks; ++i)
    if (set_[i] && std::isfinite(r.points[i].p.x)) grow(cv::Rect2d(r.points[i].p, cv::Size2d(1, 1)));
  if (whole || !any) return kept;
  const double m = kBothWaysBoxMargin * std::max(box.width, box.height);
  const cv::Rect grown(cv::Point(static_cast<int>(std::floor(box.x - m)), static_cast<int>(std::floor(box.y - m))),
                       cv::Point(static_cast<int>(std::ceil(box.br().x + m)), static_cast<int>(std::ceil(box.br().y + m))));
  std::vector<Blob> around;
  if (const cv::Rect roi = grown & full_; roi.area() > 0) cues_[chosen_].detector.Detect(bgr_, roi, &around, kept_level);
  for (Blob& b : around) {
    bool inside = false;
    for (const SearchWindow& w : windows) inside |= cv::Rect2d(w.rect).contains(b.center);
    if (!inside) kept.blobs.push_back(std::move(b));
  }
  return kept;
}

void ClipTracking::TrackingStep(FrameDetections& f) {
  // Windows around the predictions; the whole frame every reacquire_every frames while a marker
  // is lost (a marker that has left the view would otherwise cost a whole-frame search on every
  // remaining frame).
  last_acq_t_ = std::numeric_limits<double>::quiet_NaN();  // a pass is not acquisition time
  f.blobs.clear();
  BlobDetector& det = cues_[chosen_].detector;
  const std::vector<SearchWindow> windows = leg_->Predict(f.time_s, image_);
  ++since_full_;
  const double kept_level = leg_->FullFrameLevel();
  bool whole = false;
  if (leg_->NeedsFullFrame() && since_full_ >= opt_.reacquire_every) {
    since_full_ = 0;
    det.Detect(bgr_, full_, &f.blobs, kept_level);
    ++res_.full_frame_detections;
    whole = true;
  } else {
    for (const SearchWindow& w : windows) det.Detect(bgr_, w.rect, &f.blobs, w.level);
  }
  StepResult r = leg_->Update(f.blobs);
  pass_frames_.push_back(KeptDetections(f, windows, r, whole, kept_level));
  TrackedFrame tf = TrackedFrameOf(pass_, f, std::move(r));
  if (f.missed_before) tf.flags.push_back("missing_source_frame_before");
  res_.frames.push_back(std::move(tf));
  if (leg_->AllLostFor(opt_.pass_end_s)) {
    // The subject has left the view: acquisition again (a later pass).
    FinishPass();
    leg_.reset();
    NewAcquisitions();
  }
}

void ClipTracking::EndDuringAcquisition() {
  if (user_) TryUserLabels(true);
  for (size_t c = 0; c < cues_.size() && !leg_; ++c) {
    if (!cues_[c].acq) continue;
    Acquisition& acq = *cues_[c].acq;
    acq.UpdateStatics(true);
    if (acq.TryLabel(/*clip_ended=*/true))
      StartPass(c, acq.LabelledBlobs(), acq.label_index(), acq.right_to_left(), acq.direction_evidence(), false);
    cues_[c].max_moving = std::max(cues_[c].max_moving, acq.max_moving());
  }
  if (!leg_ && chosen_ >= 0 && cues_[chosen_].acq)
    for (const FrameDetections& e : cues_[chosen_].acq->frames()) NoSubject(e, MovingBlobs(e, cues_[chosen_].acq->statics()));
}

void ClipTracking::ThrowNotLabelled() const {
  const double searched = res_.frames.empty() ? 0.0 : res_.frames.back().time_s - res_.frames.front().time_s;
  size_t max_any = 0, max_moving = 0;
  for (const Cue& c : cues_) {
    max_any = std::max(max_any, c.max_any);
    max_moving = std::max(max_moving, c.max_moving);
  }
  std::string looks;
  for (const Cue& c : cues_) looks += Cat(looks.empty() ? "" : " or ", MarkerKindName(c.kind));
  const long long ms = std::lround(std::max(searched, acq_span_s_) * 1000);
  if (max_any == 0 || max_moving == 0)
    throw NotLabelled(Cat(video_.string(), ": no markers found in the whole clip (", ms, " ms searched: no moving ",
                          looks, " blob standing out from its background",
                          max_any > 0 ? "; only static ones, e.g. lamps" : "", ")"),
                      max_moving);
  if (max_moving < static_cast<size_t>(n_set_))
    throw NotLabelled(Cat(video_.string(), ": found at most ", max_moving, " moving markers anywhere in the clip (", ms,
                          " ms searched, ", looks, "), need all ", n_set_, " (", LandmarkSetText(set_),
                          ") visible in one frame; a marker on clothing of its own shade (white "
                          "on a white or light grey garment, a colour on a shirt of that "
                          "colour) does not stand out"),
                      max_moving);
  throw NotLabelled(Cat(video_.string(), ": could not label the ", n_set_, " markers (", LandmarkSetText(set_),
                        ") anywhere in the clip (", ms, " ms searched: no frame with ", n_set_,
                        " moving markers in the expected "
                        "body order; a marker on clothing of its own shade does not stand "
                        "out); give approximate positions with --labels"),
                    max_moving);
}

void ClipTracking::Summarise() {
  // A trunk line that swings like a thigh (tracker/trunk_swing.h): the pass's upper chain is
  // labelled shifted, and its markers are not `tracked`.
  for (size_t p = 0; p < res_.passes.size(); ++p)
    res_.passes[p].trunk_swing = RejectImplausibleChain(&res_.frames, static_cast<int>(p), set_);
  // A pass runs from its first to its last tracked frame; the lost frames around it (the
  // subject leaving, pass_end_s) have no subject.
  for (size_t p = 0; p < res_.passes.size(); ++p) {
    TrackPass& tp = res_.passes[p];
    for (TrackedFrame& fr : res_.frames) {
      if (fr.pass != static_cast<int>(p)) continue;
      bool any = false;
      for (const TrackedPoint& q : fr.points) any |= q.status == MarkerStatus::kTracked;
      if (!any) continue;
      if (tp.first_frame < 0) { tp.first_frame = fr.frame; tp.first_time_s = fr.time_s; }
      tp.last_frame = fr.frame;
      tp.last_time_s = fr.time_s;
    }
    for (TrackedFrame& fr : res_.frames)
      if (fr.pass == static_cast<int>(p) && (fr.frame < tp.first_frame || fr.frame > tp.last_frame)) fr.pass = -1;
  }

  FillGaps(&res_.frames, opt_.max_gap_frames, set_);
  Judge(&res_);
  // Reported confidence of a tracked marker-frame: the probability that it is within 1 px
  // (tracker/confidence.h). The verdict above is on the tracker's own scores; filled frames keep
  // theirs (gap-length based) and lost ones 0.
  for (TrackedFrame& fr : res_.frames)
    for (TrackedPoint& p : fr.points)
      if (p.status == MarkerStatus::kTracked) p.confidence = CalibratedConfidence(p.confidence);
  double nf = 0;
  for (const TrackedFrame& fr : res_.frames) nf += fr.pass >= 0;
  for (int l = 0; l < kNumLandmarks; ++l) {
    if (!set_[l]) continue;
    LandmarkSummary& s = res_.summary[l];
    double csum = 0;
    int cn = 0;
    for (const TrackedFrame& fr : res_.frames) {
      if (fr.pass < 0) continue;
      const TrackedPoint& p = fr.points[l];
      if (p.status == MarkerStatus::kTracked) s.tracked_fraction += 1;
      if (p.status == MarkerStatus::kFilled) s.filled_fraction += 1;
      if (p.status == MarkerStatus::kLost) s.lost_fraction += 1;
      if (p.status != MarkerStatus::kLost) { csum += p.confidence; ++cn; }
    }
    s.tracked_fraction /= std::max(nf, 1.0);
    s.filled_fraction /= std::max(nf, 1.0);
    s.lost_fraction /= std::max(nf, 1.0);
    s.mean_confidence = cn ? csum / cn : 0.0;
  }
}

TrackResult ClipTracking::Run() {
  bool first_frame = true;
  FrameDetections f;
  while (Next(&f)) {
    if (first_frame) {
      for (Cue& c : cues_) {
        c.noise = c.detector.EstimateNoise(bgr_);
        c.level = std::max(opt_.min_level_floor, opt_.noise_snr * c.noise);
      }
      // The gate compares grey block means: the first look's noise (min(B, G, R) or chroma) is a
      // bound on the grey noise's scale, not its value; the level is at least kMinLevel.
      if (opt_.acquisition_change_gate && !cues_.empty())
        gate_.emplace(ChangeGateOptions{.noise_sigma = cues_[0].noise, .max_interval_s = opt_.gate_interval_s});
      first_frame = false;
    }
    if (leg_) {
      TrackingStep(f);
    } else {
      AcquisitionStep(f);
    }
  }
  if (res_.frames.empty() && (cues_.empty() || !cues_[0].acq || cues_[0].acq->frames().empty()))
    throw InputError(Cat(video_.string(), ": no decodable video frame"));
  if (!leg_) EndDuringAcquisition();
  if (leg_) FinishPass();
  if (res_.passes.empty()) ThrowNotLabelled();
  res_.timing = sampler_.stats();
  res_.rate_hz = sampler_.output_rate_hz();
  res_.camera = camera_.Summary();
  Summarise();
  return std::move(res_);
}

TrackResult TrackVideoOnce(const std::filesystem::path& video, const TrackOptions& opt) {
  return ClipTracking(video, opt).Run();
}

}  // namespace

namespace {

// The clip tracked again without the shoulder (TrackVideo); nothing when those five cannot be
// labelled either, or are not tracked with confidence themselves (verdict failed, or a
// landmark's mean tracking score below the verdict's review level: likely a wrong labelling).
std::optional<TrackResult> TrackWithoutShoulder(const std::filesystem::path& video, const TrackOptions& opt,
                                                std::string* why_not) {
  TrackOptions five = opt;
  five.landmarks[LandmarkIndex(Landmark::kShoulder)] = false;
  TrackResult res;
  try {
    res = TrackVideoOnce(video, five);
  } catch (const NotLabelled&) {
    *why_not = "nor the five without the shoulder";
    return std::nullopt;
  }
  bool trusted = res.verdict != TrackVerdict::kFailed;
  for (int l = 0; l < kNumLandmarks; ++l)
    trusted &= !res.landmarks[l] || res.mean_tracking_score[l] >= kReviewMeanConfidence;
  if (!trusted) {
    *why_not = "the five without the shoulder were labelled but not tracked with confidence (likely a wrong labelling)";
    return std::nullopt;
  }
  res.landmarks_not_found[LandmarkIndex(Landmark::kShoulder)] = true;
  res.verdict = std::max(res.verdict, TrackVerdict::kReview);
  res.verdict_reasons.insert(res.verdict_reasons.begin(), kShoulderNotFound);
  return res;
}

}  // namespace

bool FiveLabelledOnTheSixsShoulder(const TrackResult& six, const TrackResult& five) {
  constexpr long long kMinShiftFrames = 5;
  bool trunk_like = false;
  for (const TrackPass& p : six.passes) trunk_like |= p.trunk_swing.judged && !p.trunk_swing.implausible;
  if (!trunk_like) return false;
  const double r = std::max(six.mean_marker_radius_px, 1.0);
  std::map<long long, const TrackedFrame*> by_frame;
  for (const TrackedFrame& f : six.frames) by_frame[f.frame] = &f;
  long long on_shoulder = 0, on_trochanter = 0;
  for (const TrackedFrame& f : five.frames) {
    const TrackedPoint& t5 = f.points[kT];
    const auto it = by_frame.find(f.frame);
    if (t5.status != MarkerStatus::kTracked || it == by_frame.end()) continue;
    const TrackedPoint& s6 = it->second->points[kS];
    const TrackedPoint& t6 = it->second->points[kT];
    on_shoulder += s6.status == MarkerStatus::kTracked && Dist(t5.p, s6.p) <= r;
    on_trochanter += t6.status == MarkerStatus::kTracked && Dist(t5.p, t6.p) <= r;
  }
  return on_shoulder >= kMinShiftFrames && on_shoulder > on_trochanter;
}

TrackResult TrackVideo(const std::filesystem::path& video, const TrackOptions& opt) {
  opt.Check();
  // The shoulder is the only landmark on the upper garment: on a shirt of its own shade it does
  // not stand out while the five on trousers and shoes do. With all six asked for automatically
  // (not a set the user chose, no labels), the clip is tracked again without it when the six
  // cannot be labelled but five moving blobs were seen, or when they were labelled but the
  // shoulder, trochanter or condyle was not followed with confidence (mean tracking score below
  // the review level: a highlight taken for the shoulder, or the chain labelled one marker up;
  // a doubtful foot marker is not what a missing shoulder causes). The five are kept only when
  // they are all followed with confidence (evidence that the six were labelled wrong) and are
  // not labelled one marker up from a six whose trunk moved like a trunk
  // (FiveLabelledOnTheSixsShoulder).
  const bool automatic_six = opt.landmarks == kAllLandmarkSet && opt.labels_csv.empty();
  TrackResult six;
  try {
    six = TrackVideoOnce(video, opt);
  } catch (const NotLabelled& e) {
    if (!automatic_six || e.max_moving + 1 < static_cast<size_t>(kNumLandmarks)) throw ProcessingError(e.what());
    std::string why_not;
    if (auto five = TrackWithoutShoulder(video, opt, &why_not)) return *std::move(five);
    throw ProcessingError(Cat(e.what(), "; ", why_not));
  }
  bool upper_doubtful = false;
  for (Landmark l : {Landmark::kShoulder, Landmark::kTrochanter, Landmark::kCondyle})
    upper_doubtful |= six.mean_tracking_score[LandmarkIndex(l)] < kReviewMeanConfidence;
  if (!automatic_six || !upper_doubtful) return six;
  std::string why_not;
  auto five = TrackWithoutShoulder(video, opt, &why_not);
  if (!five || FiveLabelledOnTheSixsShoulder(six, *five)) return six;
  return *std::move(five);
}

}  // namespace sagitta
