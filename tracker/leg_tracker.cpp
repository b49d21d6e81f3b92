#include "tracker/leg_tracker.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "tracker/acquisition.h"
#include "tracker/hungarian.h"
#include "tracker/occluded_disc.h"

namespace sagitta {
namespace {

// Landmark indices, as in acquisition.cpp and tracker.cpp (shoulder, malleolus, heel, metatarsal).
constexpr int kS = 0, kM = 3, kH = 4, kMT = 5;
// Process-noise scale per landmark: the trunk markers accelerate far less than the foot.
constexpr std::array<double, kNumLandmarks> kAccelScale = {0.3, 0.3, 0.6, 1.0, 1.0, 1.0};
constexpr double kLegLengthM = 0.85;  // trochanter -> condyle -> malleolus of an adult, m
constexpr double kMeasurementSigmaPx = 0.3;
constexpr double kUnassignedCost = 1e6;
// The assignment is re-solved at most this often per frame after body-model rejections.
constexpr int kMaxAssignRounds = 8;
// Segment lengths: this many px of slack on top of the relative tolerance.
constexpr double kLengthSlackPx = 3.0;
// Search windows: at least this radius, px, plus this many marker radii beyond the gate.
constexpr double kMinWindowRadiusPx = 16.0;
constexpr double kWindowMarkerRadii = 4.0;
// A marker lost for this many frames triggers whole-frame searches (every reacquire_every).
constexpr int kLostFramesForFullSearch = 2;
// A partly covered blob is lopsided when its centroid is this fraction of the edge radius off
// the centre of its enclosing circle (a motion-blurred disc stays symmetric).
constexpr double kLopsidedFraction = 0.1;
// An occlusion fit covering most of the disc while this much more than (1 - max_covered) of
// the marker's area shows is the model failing on an uncovered blob.
constexpr double kImplausibleAreaMargin = 0.25;
// A motion-blur streak is the marker smeared along its path: at least this many of the marker's
// diameters long (the detector accepts streaks from 2.5 widths). A sliver left by an arm or the
// image edge can be as elongated but is at most about one diameter long: it is a covered disc.
constexpr double kStreakMinDiameters = 1.5;
// Confidence terms: circularity reaching kGoodCircularity (streaks: fill reaching kGoodFill)
// scores 1; contrast at kContrastRefFraction of the marker's usual contrast scores 1.
constexpr double kGoodCircularity = 0.9;
constexpr double kGoodFill = 0.95;
constexpr double kContrastRefFraction = 0.7;
// Appearance and segment lengths follow the marker slowly, from confident measurements only.
constexpr double kAppearanceRate = 0.05;
constexpr double kLengthRate = 0.02;
constexpr double kLearnMinConfidence = 0.6;
// Appearance gate (LooksLike): at most this many times the marker's reference area (a disc;
// blur of a fast marker grows it ~2x before it counts as a streak), a streak at most this many
// times the marker's diameter wide (+ slack, px).
constexpr double kMaxAreaRatio = 3.0;
constexpr double kMaxWidthOfDiameter = 1.6;
constexpr double kWidthSlackPx = 2.0;
// ... and at least this fraction of the contrast expected of it (while lost: kLostContrastRatio).
constexpr double kMinContrastRatio = 0.5;
constexpr double kLostContrastRatio = 0.25;
// Exchanging two markers' blobs costing less than this more (Mahalanobis^2) is a near swap.
constexpr double kNearSwapMargin = 4.0;
// A motion streak lies along the marker's path: once the marker is predicted to move at least
// kStreakCheckMinTravelPx over the frame step, a streak whose long axis is more than
// kStreakMaxAngleDeg off the predicted direction of motion is not this marker (a strip of
// bright wall between the hand and the body, elongated across the motion).
constexpr double kStreakCheckMinTravelPx = 3.0;
constexpr double kStreakMaxAngleDeg = 35.0;
// Extra markers (decoys) on the thigh, shank and pelvis: the condyle's process noise. A
// marker-like blob that no landmark or decoy claims, inside the tracked markers' BodyBox, while
// every landmark is tracked, becomes a decoy (an extra marker hidden at labelling); at most
// kMaxDecoys.
constexpr double kDecoyAccelScale = 0.6;
constexpr size_t kMaxDecoys = 8;
// ... and only when at least kDecoyMinSeparationRadii marker radii from every landmark (not a
// piece of a landmark's blob, not a highlight next to it). A decoy's assignment cost carries
// kDecoyCostPenalty (Mahalanobis^2) more: a landmark on its own prediction keeps its blob.
constexpr double kDecoyMinSeparationRadii = 6.0;
constexpr double kDecoyCostPenalty = 4.0;

double Dist(const cv::Point2d& a, const cv::Point2d& b) { return std::hypot(a.x - b.x, a.y - b.y); }

}  // namespace

int FootTriangleSense(const cv::Point2d& malleolus, const cv::Point2d& heel, const cv::Point2d& metatarsal) {
  const cv::Point2d a = heel - malleolus, b = metatarsal - malleolus;
  const double cross = a.x * b.y - a.y * b.x, norms = std::hypot(a.x, a.y) * std::hypot(b.x, b.y);
  if (!(norms > 0) || std::abs(cross) < kFootTriangleMinSine * norms) return 0;
  return cross > 0 ? 1 : -1;
}

LegTracker::LegTracker(const TrackOptions& opt, const std::array<Blob, kNumLandmarks>& start,
                       double t, const std::array<cv::Point2d, kNumLandmarks>& velocity,
                       const std::vector<cv::Point2d>& statics, double min_level,
                       const std::vector<Blob>& extras, const std::vector<cv::Point2d>& extra_velocity)
    : opt_(opt), set_(opt.landmarks), statics_(statics), min_level_(min_level), t_(t) {
  for (size_t s = 0; s < kSegments.size(); ++s)
    ref_len_[s] = SegmentPresent(s) ? Dist(start[kSegments[s][0]].center, start[kSegments[s][1]].center) : 0.0;
  if (set_[kM] && set_[kH] && set_[kMT])
    foot_sense_ = FootTriangleSense(start[kM].center, start[kH].center, start[kMT].center);
  // Thigh + leg; one of them twice when the other is not on the body (a labellable subset has
  // at least one: LandmarkSetProblem).
  const double leg_px = SegmentPresent(1) && SegmentPresent(2) ? ref_len_[1] + ref_len_[2]
                                                               : 2 * std::max(ref_len_[1], ref_len_[2]);
  px_per_m_ = leg_px / kLegLengthM;
  for (int i = 0; i < kNumLandmarks; ++i) {
    if (!set_[i]) continue;
    const double a = opt.accel_mps2 * kAccelScale[i] * px_per_m_;
    // White-acceleration density so that one 25 Hz step adds a position spread of ~a dt^2.
    const double q = a * a * 0.04;
    filter_[i].Init(start[i].center, t, q, kMeasurementSigmaPx, 0.5 * px_per_m_);
    filter_[i].SetVelocity(velocity[i]);
    ref_area_[i] = start[i].area_px;
    ref_edge_[i] = start[i].edge_radius_px;
    ref_contrast_[i] = start[i].contrast;
    streak_len_[i] = start[i].length_px;
    lost_run_[i] = 0;
    last_seen_t_[i] = t;
  }
  for (size_t e = 0; e < extras.size(); ++e) {
    // Not a second blob of a landmark's own marker (a split or duplicated detection).
    bool apart = true;
    for (int i = 0; i < kNumLandmarks; ++i)
      apart = apart && (!set_[i] || Dist(start[i].center, extras[e].center) >=
                                        kDecoyMinSeparationRadii * std::sqrt(ref_area_[i] / CV_PI));
    if (!apart) continue;
    const double a = opt.accel_mps2 * kDecoyAccelScale * px_per_m_;
    Decoy d;
    d.area = extras[e].area_px;
    d.contrast = extras[e].contrast;
    d.filter.Init(extras[e].center, t, a * a * 0.04, kMeasurementSigmaPx, 0.5 * px_per_m_);
    if (e < extra_velocity.size()) d.filter.SetVelocity(extra_velocity[e]);
    d.last_seen_t = t;
    decoys_.push_back(d);
  }
}

std::vector<SearchWindow> LegTracker::Predict(double t, cv::Size image) {
  image_ = image;
  dt_ = t - t_;
  t_ = t;
  std::vector<SearchWindow> wins;
  auto add_window = [&](const MarkerFilter& f, const cv::Point2d& p, double area, double streak, double level) {
    const cv::Matx22d S = f.InnovationCovariance();
    const double tr = S(0, 0) + S(1, 1), det = S(0, 0) * S(1, 1) - S(0, 1) * S(1, 0);
    const double lmax = tr / 2 + std::sqrt(std::max(0.0, tr * tr / 4 - det));
    const double r_marker = std::sqrt(area / CV_PI);
    // Room for the whole blob (a streak reaches half its length from its centre).
    const double r = std::clamp(std::sqrt(opt_.gate_chi2 * lmax) + kWindowMarkerRadii * r_marker + 0.5 * streak + 4,
                                kMinWindowRadiusPx, opt_.max_window_fraction * std::max(image.width, image.height));
    cv::Rect rc(cvFloor(p.x - r), cvFloor(p.y - r), cvCeil(2 * r) + 1, cvCeil(2 * r) + 1);
    rc &= cv::Rect(0, 0, image.width, image.height);
    if (rc.area() > 0) wins.push_back({rc, level});
  };
  double level_all = 1e9, area_sum = 0;
  for (int i = 0; i < kNumLandmarks; ++i) {
    if (!set_[i]) continue;
    pred_[i] = filter_[i].Predict(t);
    const double level = std::max(min_level_, opt_.marker_level_fraction * ref_contrast_[i]);
    add_window(filter_[i], pred_[i], ref_area_[i], streak_len_[i], level);
    level_all = std::min(level_all, level);
    area_sum += ref_area_[i];
  }
  // Decoys are searched too (a small window each, at the lowest marker level), so that they
  // stay followed while their landmark neighbour is; one unseen for pass_end_s is dropped.
  std::erase_if(decoys_, [&](const Decoy& d) { return std::abs(t - d.last_seen_t) > opt_.pass_end_s; });
  const double area_mean = area_sum / std::max(1, static_cast<int>(std::count(set_.begin(), set_.end(), true)));
  for (Decoy& d : decoys_) add_window(d.filter, d.filter.Predict(t), area_mean, 0.0, level_all);
  // Merge overlapping windows so a blob is never cut between two of them.
  bool merged = true;
  while (merged) {
    merged = false;
    for (size_t a = 0; a < wins.size() && !merged; ++a)
      for (size_t b = a + 1; b < wins.size() && !merged; ++b)
        if ((wins[a].rect & wins[b].rect).area() > 0) {
          wins[a].rect |= wins[b].rect;
          wins[a].level = std::min(wins[a].level, wins[b].level);
          wins.erase(wins.begin() + static_cast<long>(b));
          merged = true;
        }
  }
  return wins;
}

bool LegTracker::NeedsFullFrame() const {
  for (int i = 0; i < kNumLandmarks; ++i)
    if (set_[i] && lost_run_[i] >= kLostFramesForFullSearch) return true;
  return false;
}

double LegTracker::FullFrameLevel() const {
  double level = 1e9;
  for (int i = 0; i < kNumLandmarks; ++i)
    if (set_[i]) level = std::min(level, std::max(min_level_, opt_.marker_level_fraction * ref_contrast_[i]));
  return level;
}

bool LegTracker::AllLostFor(double seconds) const {
  for (int i = 0; i < kNumLandmarks; ++i)
    if (set_[i] && (lost_run_[i] == 0 || t_ - last_seen_t_[i] < seconds)) return false;
  return true;
}

bool LegTracker::LooksLike(int i, const Blob& b) const {
  return LooksLikeMarker(b, ref_area_[i], ref_contrast_[i], filter_[i].velocity(),
                         lost_run_[i] >= kLostFramesForFullSearch);
}

bool LegTracker::LooksLikeMarker(const Blob& b, double ref_area, double ref_contrast, const cv::Point2d& v,
                                 bool lost) const {
  // Appearance gate: a blob far larger than the marker (a hand, a highlight on skin or clothes)
  // or far wider (a streak is as wide as the marker, however long) is not this marker. Smaller
  // ones may be a partly covered marker (Measure decides).
  const double r_ref = std::sqrt(ref_area / CV_PI);
  if (b.streak && b.width_px > kMaxWidthOfDiameter * 2 * r_ref + kWidthSlackPx) return false;
  if (b.streak && b.boundary.size() >= 5) {
    if (std::hypot(v.x, v.y) * std::abs(dt_) >= kStreakCheckMinTravelPx) {
      const cv::Moments mo = cv::moments(b.boundary);
      const double axis = 0.5 * std::atan2(2 * mo.mu11, mo.mu20 - mo.mu02);
      // Angle between two undirected lines, 0..90 deg.
      double d = std::abs(std::remainder(axis - std::atan2(v.y, v.x), CV_PI)) * 180.0 / CV_PI;
      if (d > kStreakMaxAngleDeg) return false;
    }
  }
  if (!b.streak && b.area_px > kMaxAreaRatio * ref_area) return false;
  // Contrast: a disc blurred along a path of length L - 2r keeps ~2r / (L - 2r) of its contrast
  // (a pixel is covered for that part of the exposure); anything far dimmer than expected is a
  // highlight or a fold, not the marker. Relaxed while the marker is lost (a sudden shade).
  const double expected =
      ref_contrast * std::min(1.0, 2 * r_ref / std::max(b.length_px - 2 * r_ref, 1e-9));
  return b.contrast >= (lost ? kLostContrastRatio : kMinContrastRatio) * expected;
}

std::vector<const Blob*> LegTracker::Candidates(const std::vector<Blob>& all) const {
  std::vector<const Blob*> cand;  // into `all` (no copies of boundaries, patches)
  for (const Blob& b : all) {
    if (b.touches_roi_border || IsStatic(b.center, statics_, opt_.static_radius_px)) continue;
    cand.push_back(&b);
  }
  return cand;
}

int LegTracker::WorstBodyModelViolation(const std::vector<const Blob*>& cand,
                                        const std::vector<double>& d2,
                                        const std::array<int, kNumLandmarks>& assign) const {
  const int m = static_cast<int>(cand.size());
  int worst_i = -1;
  double worst = 1.0;
  for (size_t s = 0; s < kSegments.size(); ++s) {
    const int a0 = kSegments[s][0], a1 = kSegments[s][1];
    if (!SegmentPresent(s) || assign[a0] < 0 || assign[a1] < 0) continue;
    const double len = Dist(cand[assign[a0]]->center, cand[assign[a1]]->center);
    const double dev =
        std::abs(len - ref_len_[s]) / (opt_.length_tolerance * ref_len_[s] + kLengthSlackPx);
    if (dev > worst) {
      worst = dev;
      worst_i = d2[a0 * m + assign[a0]] > d2[a1 * m + assign[a1]] ? a0 : a1;
    }
  }
  // Joint order down the leg (image y grows downwards), between consecutive markers of the
  // shoulder..malleolus chain on the body (a labellable subset's chain has no hole).
  for (int i = kS; i < kM; ++i) {
    if (assign[i] < 0 || assign[i + 1] < 0) continue;
    if (cand[assign[i]]->center.y >= cand[assign[i + 1]]->center.y) {
      const int w = d2[i * m + assign[i]] > d2[(i + 1) * m + assign[i + 1]] ? i : i + 1;
      if (worst_i < 0) worst_i = w;
    }
  }
  // The foot triangle keeps its sense (FootTriangleSense): a reversed one has two of its markers
  // exchanged; the one of the three farthest from its prediction gives up its blob. (This can end
  // in a rotation of all three, which keeps the sense: sweep scene 104; losing all three instead
  // was worse on the sweep, docs/tracker_sweep.md.)
  if (worst_i < 0 && foot_sense_ != 0 && assign[kM] >= 0 && assign[kH] >= 0 && assign[kMT] >= 0 &&
      FootTriangleSense(cand[assign[kM]]->center, cand[assign[kH]]->center, cand[assign[kMT]]->center) ==
          -foot_sense_) {
    worst_i = kM;
    for (int i : {kH, kMT})
      if (d2[i * m + assign[i]] > d2[worst_i * m + assign[worst_i]]) worst_i = i;
  }
  return worst_i;
}

LegTracker::Assignment LegTracker::Assign(const std::vector<const Blob*>& cand,
                                          const std::vector<double>& d2) const {
  const int n = kNumLandmarks + static_cast<int>(decoys_.size()), m = static_cast<int>(cand.size());
  std::vector<char> forbidden(d2.size(), 0);
  Assignment out;
  out.decoy_blob.assign(decoys_.size(), -1);
  for (int round = 0; round < kMaxAssignRounds; ++round) {
    // Costs: squared Mahalanobis distance inside the gate; each marker (and decoy) has a dummy
    // column ("not seen") at the gate value.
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
      const int blob = (j >= 0 && j < m && cost[i * cols + j] <= opt_.gate_chi2) ? j : -1;
      if (i < kNumLandmarks) out.blob[i] = blob;
      else out.decoy_blob[i - kNumLandmarks] = blob;
    }
    // Body model: forbid the worse-fitting end of the most violated segment, assign again.
    const int worst_i = WorstBodyModelViolation(cand, d2, out.blob);
    if (worst_i < 0) break;
    forbidden[worst_i * m + out.blob[worst_i]] = 1;
    out.body_model_rejected[worst_i] = true;
  }
  return out;
}

void LegTracker::RequireAnchors(std::array<int, kNumLandmarks>* assign) const {
  // The segment to the neighbour passed the length check in Assign: a lone blob near a stale
  // prediction is not trusted.
  std::array<bool, kNumLandmarks> anchored{};
  for (int i = 0; i < kNumLandmarks; ++i) anchored[i] = (*assign)[i] >= 0 && lost_run_[i] == 0;
  for (bool changed = true; changed;) {
    changed = false;
    for (int i = 0; i < kNumLandmarks; ++i) {
      if (anchored[i] || (*assign)[i] < 0) continue;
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
  for (int i = 0; i < kNumLandmarks; ++i)
    if ((*assign)[i] >= 0 && !anchored[i]) (*assign)[i] = -1;
}

bool LegTracker::Measure(int i, const Blob& b, cv::Point2d* centre, double* covered,
                         StepResult* out) const {
  const std::string name(LandmarkName(kAllLandmarks[i]));
  const double r_area = b.area_px / ref_area_[i];
  *centre = b.center;
  *covered = 0.0;
  // A marker cut by the image edge is partly outside it.
  const double edge = (b.streak ? 0.5 * b.length_px : b.radius_px) + 1.5;
  const bool edge_cut = b.center.x < edge || b.center.y < edge ||
                        b.center.x > image_.width - 1 - edge || b.center.y > image_.height - 1 - edge;
  if (b.streak && b.length_px >= kStreakMinDiameters * 2 * ref_edge_[i]) {
    // A blurred marker: its intensity centroid is the exposure-mean position, unless part of
    // the streak lies outside the image (no model of a cut streak: not measured).
    if (!edge_cut) return true;
    out->flags.push_back(Cat("partly_hidden:", name, "(streak cut by the image edge)"));
    return false;
  }
  // A partly covered disc is lopsided: its centroid leaves the centre of its enclosing circle.
  cv::Point2f mc;
  float mr = 0;
  if (!b.boundary.empty()) cv::minEnclosingCircle(b.boundary, mc, mr);
  const bool lopsided = !b.boundary.empty() &&
                        cv::norm(cv::Point2d(mc.x, mc.y) - b.center) > kLopsidedFraction * ref_edge_[i];
  if (!(r_area < opt_.min_fit_area_ratio || (r_area < opt_.partial_area_ratio && lopsided) ||
        edge_cut))
    return true;
  // Partly covered (arm, other leg, image edge): the centroid of what is left is biased toward
  // the uncovered side; the model of the known disc behind a straight edge is not, and it says
  // how much of the marker is hidden.
  const OccludedDiscFit fit = FitOccludedDisc(b, ref_edge_[i], cv::Rect(0, 0, image_.width, image_.height));
  // A disc mostly behind an edge cannot show most of the marker's area: such a fit is the model
  // failing on an unoccluded blob (motion blur, compression); the blob's centroid is kept.
  const bool implausible = fit.ok && fit.outside == 0.0 &&
                           r_area > 1.0 - opt_.max_covered_fraction + kImplausibleAreaMargin &&
                           fit.covered > opt_.max_covered_fraction;
  if (!implausible && (!fit.ok || fit.covered > opt_.max_covered_fraction ||
                       fit.outside > opt_.max_outside_fraction)) {
    out->flags.push_back(Cat("partly_hidden:", name, "(area ", std::lround(100 * r_area),
                             "%, covered ", std::lround(100 * fit.covered), "%)"));
    return false;
  }
  if (!implausible) {
    *centre = fit.center;
    *covered = fit.covered;
  }
  out->flags.push_back(Cat(implausible ? "occlusion_fit_rejected:" : "partly_hidden_fit:", name,
                           "(area ", std::lround(100 * r_area), "%, covered ",
                           std::lround(100 * fit.covered), "%)"));
  return true;
}

double LegTracker::Confidence(int i, const Blob& b, double d2, double covered) const {
  const double r_area = b.area_px / ref_area_[i];
  const double c_gate = std::exp(-0.5 * d2 / opt_.gate_chi2);
  // A streak's area grows with its length; its width is the marker's.
  const double c_area = b.streak ? 1.0 : std::min(r_area, 1.0 / r_area);
  const double min_c = opt_.detector.min_circularity, min_f = opt_.detector.min_streak_fill;
  const double c_shape = b.streak ? std::clamp((b.fill - min_f) / (kGoodFill - min_f), 0.0, 1.0)
                                  : std::clamp((b.circularity - min_c) / (kGoodCircularity - min_c), 0.0, 1.0);
  const double c_contrast = std::min(1.0, b.contrast / (kContrastRefFraction * ref_contrast_[i]));
  return std::clamp(std::sqrt(c_gate) * std::sqrt(c_area) * std::sqrt(c_shape) * c_contrast *
                        (1.0 - covered), 0.0, 1.0);
}

void LegTracker::LearnAppearance(int i, const Blob& b, double confidence) {
  streak_len_[i] = b.length_px;
  if (confidence <= kLearnMinConfidence) return;
  // Contrast follows every confident disc (a marker dimming in shade; a streak's contrast says
  // how fast it moves, not how bright it is); area and edge radius only while the blob is an
  // intact, unblurred disc.
  if (b.streak) return;
  ref_contrast_[i] = (1 - kAppearanceRate) * ref_contrast_[i] + kAppearanceRate * b.contrast;
  const double r_area = b.area_px / ref_area_[i];
  if (r_area <= opt_.partial_area_ratio || r_area >= 1.0 / opt_.partial_area_ratio) return;
  ref_area_[i] = (1 - kAppearanceRate) * ref_area_[i] + kAppearanceRate * b.area_px;
  ref_edge_[i] = (1 - kAppearanceRate) * ref_edge_[i] + kAppearanceRate * b.edge_radius_px;
}

void LegTracker::FlagNearSwaps(const std::array<int, kNumLandmarks>& assign,
                               const std::vector<double>& d2, int m, StepResult* out) const {
  for (int i = 0; i < kNumLandmarks; ++i)
    for (int k = i + 1; k < kNumLandmarks; ++k) {
      const int ji = assign[i], jk = assign[k];
      if (ji < 0 || jk < 0) continue;
      const double now = d2[i * m + ji] + d2[k * m + jk];
      const double swapped = d2[i * m + jk] + d2[k * m + ji];
      if (swapped < 2 * opt_.gate_chi2 && swapped - now < kNearSwapMargin)
        out->flags.push_back(Cat("near_swap:", LandmarkName(kAllLandmarks[i]), "/",
                                 LandmarkName(kAllLandmarks[k])));
    }
}

cv::Rect2d BodyBox(const std::array<cv::Point2d, kNumLandmarks>& p, const LandmarkSet& set) {
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  for (int i = 0; i < kNumLandmarks; ++i) {
    if (!set[i]) continue;
    x0 = std::min(x0, p[i].x), x1 = std::max(x1, p[i].x);
    y0 = std::min(y0, p[i].y), y1 = std::max(y1, p[i].y);
  }
  SAGITTA_CHECK(x0 <= x1, "BodyBox of an empty landmark set");
  const double grow = kBodyBoxMargin * std::max(x1 - x0, y1 - y0);
  return {x0 - grow, y0 - grow, x1 - x0 + 2 * grow, y1 - y0 + 2 * grow};
}

std::vector<Blob> ExtraMarkersAt(const std::vector<Blob>& blobs, const std::array<Blob, kNumLandmarks>& start,
                                 const LandmarkSet& set, const std::vector<cv::Point2d>& statics,
                                 double static_radius_px) {
  double area_sum = 0;
  int n = 0;
  std::array<cv::Point2d, kNumLandmarks> centre{};
  for (int i = 0; i < kNumLandmarks; ++i) {
    if (!set[i]) continue;
    centre[i] = start[i].center;
    area_sum += start[i].area_px;
    ++n;
  }
  std::vector<Blob> extras;
  if (n == 0) return extras;
  const double area = area_sum / n;
  const cv::Rect2d box = BodyBox(centre, set);
  for (const Blob& b : blobs) {
    bool labelled = false;
    for (int i = 0; i < kNumLandmarks; ++i) labelled |= set[i] && Dist(b.center, start[i].center) < 1e-9;
    if (labelled || IsStatic(b.center, statics, static_radius_px) || !box.contains(b.center) ||
        b.area_px > kLabelAreaSpread * area || b.area_px < area / kLabelAreaSpread || b.touches_roi_border)
      continue;
    extras.push_back(b);
  }
  return extras;
}

StartVelocities VelocitiesToNeighbour(const std::array<Blob, kNumLandmarks>& start, const LandmarkSet& set,
                                      const std::vector<Blob>& extras, double t, const std::vector<Blob>* nb,
                                      double nb_t) {
  auto velocity_of = [&](const Blob& s) {
    if (nb == nullptr || nb_t == t) return cv::Point2d(0, 0);
    double bd = 1e30;
    cv::Point2d q = s.center;
    for (const Blob& b : *nb) {
      // Blobs of about the marker's size only (not a hand or a highlight next to it).
      if (b.area_px > kLabelAreaSpread * s.area_px || b.area_px < s.area_px / kLabelAreaSpread) continue;
      const double d = Dist(b.center, s.center);
      if (d < bd) { bd = d; q = b.center; }
    }
    return (q - s.center) * (1.0 / (nb_t - t));
  };
  StartVelocities v;
  for (int i = 0; i < kNumLandmarks; ++i)
    if (set[i]) v.landmarks[i] = velocity_of(start[i]);
  for (const Blob& e : extras) v.extras.push_back(velocity_of(e));
  return v;
}

void LegTracker::SpawnDecoys(const std::vector<const Blob*>& cand, const std::vector<double>& d2,
                             const Assignment& as, const StepResult& out) {
  // Only while every landmark is tracked: an unclaimed marker-like blob on the body then cannot
  // be a landmark coming back into view.
  const int n = kNumLandmarks, m = static_cast<int>(cand.size());
  double area = 0, contrast = 0;
  int count = 0;
  std::array<cv::Point2d, kNumLandmarks> p{};
  for (int i = 0; i < n; ++i) {
    if (!set_[i]) continue;
    if (out.points[i].status != MarkerStatus::kTracked) return;
    p[i] = out.points[i].p;
    area += ref_area_[i];
    contrast += ref_contrast_[i];
    ++count;
  }
  if (count == 0) return;
  area /= count;
  contrast /= count;
  const cv::Rect2d box = BodyBox(p, set_);
  if (m == 0) return;
  SAGITTA_CHECK(d2.size() % static_cast<size_t>(m) == 0 && d2.size() / m >= static_cast<size_t>(n),
                "decoy spawning: cost matrix of ", d2.size(), " for ", m, " candidates");
  const int cost_rows = static_cast<int>(d2.size() / m);
  for (int j = 0; j < m && decoys_.size() < kMaxDecoys; ++j) {
    bool claimed = std::find(as.blob.begin(), as.blob.end(), j) != as.blob.end() ||
                   std::find(as.decoy_blob.begin(), as.decoy_blob.end(), j) != as.decoy_blob.end();
    // In no landmark's gate (a landmark could still take it) and not a decoy's: the rows of d2
    // are the landmarks and the decoys of this frame's assignment (decoys_ grows in this loop).
    for (int i = 0; i < cost_rows && !claimed; ++i) claimed = d2[i * m + j] < kUnassignedCost;
    const Blob& b = *cand[j];
    if (claimed || b.streak || !box.contains(b.center) || b.area_px < opt_.partial_area_ratio * area ||
        !LooksLikeMarker(b, area, contrast, cv::Point2d(0, 0), false))
      continue;
    bool apart = true;
    for (int i = 0; i < n; ++i)
      apart = apart && (!set_[i] || Dist(out.points[i].p, b.center) >=
                                        kDecoyMinSeparationRadii * std::sqrt(ref_area_[i] / CV_PI));
    if (!apart) continue;
    // Moving with the nearest landmark.
    int near = -1;
    double bd = 1e300;
    for (int i = 0; i < n; ++i)
      if (set_[i] && Dist(out.points[i].p, b.center) < bd) { bd = Dist(out.points[i].p, b.center); near = i; }
    const double a = opt_.accel_mps2 * kDecoyAccelScale * px_per_m_;
    Decoy d;
    d.area = b.area_px;
    d.contrast = b.contrast;
    d.filter.Init(b.center, t_, a * a * 0.04, kMeasurementSigmaPx, 0.5 * px_per_m_);
    d.filter.SetVelocity(filter_[near].velocity());
    d.last_seen_t = t_;
    decoys_.push_back(d);
  }
}

void LegTracker::FollowLengths(const StepResult& out) {
  // Reference lengths follow the skin-marker variation slowly.
  for (size_t s = 0; s < kSegments.size(); ++s) {
    if (!SegmentPresent(s)) continue;
    const auto& p0 = out.points[kSegments[s][0]];
    const auto& p1 = out.points[kSegments[s][1]];
    if (p0.status == MarkerStatus::kTracked && p1.status == MarkerStatus::kTracked &&
        p0.confidence > kLearnMinConfidence && p1.confidence > kLearnMinConfidence)
      ref_len_[s] = (1 - kLengthRate) * ref_len_[s] + kLengthRate * Dist(p0.p, p1.p);
  }
}

StepResult LegTracker::Update(const std::vector<Blob>& all_candidates) {
  SAGITTA_CHECK(image_.area() > 0, "LegTracker::Update before Predict (no image size)");
  const std::vector<const Blob*> cand = Candidates(all_candidates);
  const int n = kNumLandmarks, m = static_cast<int>(cand.size());
  const int rows = n + static_cast<int>(decoys_.size());
  std::vector<double> d2(static_cast<size_t>(rows) * std::max(m, 1), kUnassignedCost);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) {
      if (!set_[i] || !LooksLike(i, *cand[j])) continue;
      const double v = filter_[i].Mahalanobis2(cand[j]->center);
      if (v <= opt_.gate_chi2) d2[i * m + j] = v;
    }
  for (int e = 0; e < static_cast<int>(decoys_.size()); ++e)
    for (int j = 0; j < m; ++j) {
      // A decoy is a marker too: not a hand or a highlight (the appearance it had at labelling).
      const Decoy& dc = decoys_[e];
      if (!LooksLikeMarker(*cand[j], dc.area, dc.contrast, dc.filter.velocity(), false)) continue;
      const double v = decoys_[e].filter.Mahalanobis2(cand[j]->center) + kDecoyCostPenalty;
      if (v <= opt_.gate_chi2) d2[(n + e) * m + j] = v;
    }
  Assignment as = Assign(cand, d2);
  RequireAnchors(&as.blob);
  for (size_t e = 0; e < decoys_.size(); ++e) {
    const int j = as.decoy_blob[e];
    if (j < 0) continue;
    decoys_[e].filter.Correct(cand[j]->center);
    decoys_[e].last_seen_t = t_;
  }

  StepResult out;
  for (int i = 0; i < n; ++i) {
    if (!set_[i]) continue;  // not on the body: lost, never counted
    const std::string name(LandmarkName(kAllLandmarks[i]));
    TrackedPoint& tp = out.points[i];
    const int j = as.blob[i];
    cv::Point2d centre;
    double covered = 0;
    bool seen = j >= 0;
    if (j >= 0 && !cand[j]->streak && cand[j]->area_px < opt_.min_area_ratio * ref_area_[i]) {
      out.flags.push_back(Cat("partly_hidden:", name, "(area ",
                              std::lround(100 * cand[j]->area_px / ref_area_[i]), "%)"));
      seen = false;
    } else if (j < 0 && as.body_model_rejected[i]) {
      out.flags.push_back(Cat("body_model_reject:", name));
    }
    if (seen) seen = Measure(i, *cand[j], &centre, &covered, &out);
    if (!seen) {
      ++lost_run_[i];
      continue;
    }
    filter_[i].Correct(centre);
    lost_run_[i] = 0;
    last_seen_t_[i] = t_;
    tp.p = centre;
    tp.status = MarkerStatus::kTracked;
    tp.confidence = Confidence(i, *cand[j], d2[i * m + j], covered);
    LearnAppearance(i, *cand[j], tp.confidence);
    if (tp.confidence < opt_.low_confidence) out.flags.push_back(Cat("low_confidence:", name));
  }
  FlagNearSwaps(as.blob, d2, m, &out);
  SpawnDecoys(cand, d2, as, out);
  FollowLengths(out);
  return out;
}

}  // namespace sagitta
