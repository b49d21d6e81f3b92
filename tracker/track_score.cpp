#include "tracker/track_score.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <numbers>

#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include "core/csv.h"
#include "core/error.h"

namespace sagitta {

void TrackScoreOptions::Check() const {
  SAGITTA_CHECK_OPTION(std::isfinite(wrong_px) && wrong_px > 0.0, "wrong_px", wrong_px, "> 0 px");
  SAGITTA_CHECK_OPTION(std::isfinite(streak_px) && streak_px >= 0.0, "streak_px", streak_px, ">= 0 px");
}

TrackScore ScoreTrack(const TimeSeries& tracked, const TimeSeries& truth, const TrackScoreOptions& options) {
  options.Check();
  if (!tracked.has_frame()) throw InputError("tracked landmarks: column 'frame' missing");
  if (!truth.has_frame()) throw InputError("truth: column 'frame' missing");
  TrackScore s;
  s.frames_truth = static_cast<int>(truth.rows());
  s.frames_tracked = static_cast<int>(tracked.rows());

  // Landmarks scored: those in the tracked file (x, y, status); truth must have them all.
  struct Cols {
    const std::vector<double>*x, *y, *tx, *ty, *vis, *streak;
    const std::vector<std::string>* status;
  };
  std::array<bool, kNumLandmarks> present{};
  std::array<Cols, kNumLandmarks> c{};
  for (Landmark l : kAllLandmarks) {
    const int i = LandmarkIndex(l);
    const std::string n(LandmarkName(l));
    const std::string x = LandmarkColumnX(l, "px"), y = LandmarkColumnY(l, "px");
    if (!tracked.Has(x) || !tracked.Has(y) || !tracked.Has(n + "_status")) {
      if (truth.Has(x)) s.missing_landmarks.push_back(n);
      continue;
    }
    for (const std::string& col : {x, y, n + "_visible"}) {
      if (!truth.Has(col)) throw InputError(Cat("truth: column '", col, "' missing"));
    }
    if (!tracked.IsText(n + "_status")) throw InputError(Cat("tracked landmarks: column '", n, "_status' is not text"));
    present[i] = true;
    c[i] = {&tracked.Column(x), &tracked.Column(y), &truth.Column(x), &truth.Column(y),
            &truth.Column(n + "_visible"), truth.Has(n + "_streak_px") ? &truth.Column(n + "_streak_px") : nullptr,
            &tracked.TextColumn(n + "_status")};
  }
  std::map<long long, std::size_t> truth_row;
  for (std::size_t r = 0; r < truth.rows(); ++r) truth_row[truth.frame()[r]] = r;

  double sum2 = 0.0, sum2_unblurred = 0.0, sum2_streak = 0.0, sum2_fill = 0.0;
  std::array<double, kNumLandmarks> sum2_l{}, sum2_fill_l{};
  std::array<bool, kNumLandmarks> in_swap{};
  for (std::size_t r = 0; r < tracked.rows(); ++r) {
    const auto it = truth_row.find(tracked.frame()[r]);
    if (it == truth_row.end()) continue;
    const std::size_t t = it->second;
    ++s.frames_scored;
    const double time = truth.time_s()[t];
    bool all_visible = true, all_good = true;
    for (int i = 0; i < kNumLandmarks; ++i) {
      if (!present[i]) continue;
      const Cols& k = c[i];
      LandmarkTrackScore& pl = s.per_landmark[i];
      const bool vis = (*k.vis)[t] > 0.5;
      const bool trk = (*k.status)[r] == "tracked";
      const double dx = (*k.x)[r] - (*k.tx)[t], dy = (*k.y)[r] - (*k.ty)[t];
      const double e = std::hypot(dx, dy);  // NaN when the tracker has no position
      all_visible = all_visible && vis;
      if (vis && !(trk && e <= options.wrong_px)) all_good = false;
      bool swapped = false;
      if (trk) {
        if (!(e <= options.wrong_px)) ++pl.wrong_tracked;
        if (!vis) ++pl.hidden_tracked;
        for (int o = 0; o < kNumLandmarks; ++o) {
          if (o == i || !truth.Has(LandmarkColumnX(kAllLandmarks[o], "px"))) continue;
          const double ox = truth.Column(LandmarkColumnX(kAllLandmarks[o], "px"))[t];
          const double oy = truth.Column(LandmarkColumnY(kAllLandmarks[o], "px"))[t];
          if (std::hypot((*k.x)[r] - ox, (*k.y)[r] - oy) < e) swapped = true;
        }
        if (swapped) ++pl.swapped;
      }
      if (swapped && !in_swap[i]) ++s.swap_events;
      in_swap[i] = swapped;
      if ((*k.status)[r] == "filled" && std::isfinite(e)) {
        ++pl.filled;
        sum2_fill_l[i] += e * e;
        pl.max_filled_px = std::max(pl.max_filled_px, e);
      }
      if (!vis) continue;
      ++pl.visible;
      if (!trk || !std::isfinite(e)) continue;
      ++pl.tracked;
      sum2_l[i] += e * e;
      pl.max_px = std::max(pl.max_px, e);
      sum2 += e * e;
      const double streak = k.streak != nullptr ? (*k.streak)[t] : 0.0;
      s.max_streak_len_px = std::max(s.max_streak_len_px, streak);
      if (streak >= options.streak_px) {
        ++s.streaks;
        sum2_streak += e * e;
      } else {
        ++s.unblurred;
        sum2_unblurred += e * e;
      }
    }
    if (all_visible && !std::isfinite(s.fully_in_view_s)) s.fully_in_view_s = time;
    if (std::isfinite(s.fully_in_view_s) && all_good && !std::isfinite(s.acquired_s)) s.acquired_s = time;
  }
  if (s.frames_scored == 0) {
    throw InputError("tracked landmarks and truth: no frame in common (column 'frame')");
  }
  for (int i = 0; i < kNumLandmarks; ++i) {
    LandmarkTrackScore& pl = s.per_landmark[i];
    if (pl.tracked > 0) pl.rms_px = std::sqrt(sum2_l[i] / pl.tracked);
    if (pl.filled > 0) pl.rms_filled_px = std::sqrt(sum2_fill_l[i] / pl.filled);
    s.filled += pl.filled;
    sum2_fill += sum2_fill_l[i];
    s.max_filled_px = std::max(s.max_filled_px, pl.max_filled_px);
    s.visible += pl.visible;
    s.tracked += pl.tracked;
    s.wrong_tracked += pl.wrong_tracked;
    s.swapped += pl.swapped;
    s.hidden_tracked += pl.hidden_tracked;
    s.max_px = std::max(s.max_px, pl.max_px);
  }
  s.tracked_fraction = s.visible > 0 ? static_cast<double>(s.tracked) / s.visible : 0.0;
  if (s.tracked > 0) s.rms_px = std::sqrt(sum2 / s.tracked);
  if (s.filled > 0) s.rms_filled_px = std::sqrt(sum2_fill / s.filled);
  if (s.unblurred > 0) s.rms_unblurred_px = std::sqrt(sum2_unblurred / s.unblurred);
  if (s.streaks > 0) s.rms_streak_px = std::sqrt(sum2_streak / s.streaks);
  if (std::isfinite(s.acquired_s)) s.acquisition_delay_s = s.acquired_s - s.fully_in_view_s;
  return s;
}

TrackScore ScoreTrackFiles(const std::filesystem::path& landmarks_px, const std::filesystem::path& truth_px,
                           const TrackScoreOptions& options) {
  CsvReadOptions read;
  read.require_frame = true;
  return ScoreTrack(ReadTimeSeriesCsv(landmarks_px, read), ReadTimeSeriesCsv(truth_px, read), options);
}

std::array<double, kNumLandmarks> MarkerContrastInVideo(const std::filesystem::path& clip, const TimeSeries& truth,
                                                        bool coloured, double marker_radius_px, int samples) {
  SAGITTA_CHECK(samples > 0 && marker_radius_px > 0, "samples and radius must be positive");
  std::array<double, kNumLandmarks> out;
  out.fill(std::numeric_limits<double>::quiet_NaN());
  if (!truth.has_frame()) throw InputError("truth: column 'frame' missing");
  // Per landmark, the truth rows to sample (visible, uncovered).
  std::array<std::map<long long, std::size_t>, kNumLandmarks> want;
  for (Landmark l : kAllLandmarks) {
    const std::string n(LandmarkName(l));
    const std::string x = LandmarkColumnX(l, "px"), y = LandmarkColumnY(l, "px");
    if (!truth.Has(x) || !truth.Has(y) || !truth.Has(n + "_visible")) continue;
    const auto& vis = truth.Column(n + "_visible");
    const std::vector<double>* cov = truth.Has(n + "_covered") ? &truth.Column(n + "_covered") : nullptr;
    std::vector<std::size_t> rows;
    for (std::size_t r = 0; r < truth.rows(); ++r)
      if (vis[r] > 0.5 && (cov == nullptr || !((*cov)[r] > 0.0))) rows.push_back(r);
    const std::size_t n_take = std::min<std::size_t>(rows.size(), static_cast<std::size_t>(samples));
    for (std::size_t k = 0; k < n_take; ++k) {
      const std::size_t r = rows[(2 * k + 1) * rows.size() / (2 * n_take)];
      want[LandmarkIndex(l)][truth.frame()[r]] = r;
    }
  }
  cv::VideoCapture cap(clip.string(), cv::CAP_FFMPEG);
  if (!cap.isOpened()) throw InputError(Cat(clip.string(), ": cannot open the video"));
  long long last = -1;
  for (const auto& w : want)
    if (!w.empty()) last = std::max(last, w.rbegin()->first);
  std::array<std::vector<double>, kNumLandmarks> c;
  const int inner = static_cast<int>(std::max(1.0, std::round(marker_radius_px / 2)));
  const double ring = std::max(3.0, 3.0 * marker_radius_px);
  cv::Mat bgr;
  for (long long f = 0; f <= last && cap.read(bgr); ++f) {
    auto value = [&](int x, int y) {
      const cv::Vec3b& p = bgr.at<cv::Vec3b>(y, x);
      const int lo = std::min({p[0], p[1], p[2]}), hi = std::max({p[0], p[1], p[2]});
      return static_cast<double>(coloured ? hi - lo : lo);
    };
    for (int i = 0; i < kNumLandmarks; ++i) {
      const auto it = want[i].find(f);
      if (it == want[i].end()) continue;
      const Landmark l = kAllLandmarks[i];
      const double cx = truth.Column(LandmarkColumnX(l, "px"))[it->second];
      const double cy = truth.Column(LandmarkColumnY(l, "px"))[it->second];
      double peak = -1;
      for (int dy = -inner; dy <= inner; ++dy)
        for (int dx = -inner; dx <= inner; ++dx) {
          const int x = static_cast<int>(std::lround(cx)) + dx, y = static_cast<int>(std::lround(cy)) + dy;
          if (x >= 0 && y >= 0 && x < bgr.cols && y < bgr.rows) peak = std::max(peak, value(x, y));
        }
      std::vector<double> around;
      for (int k = 0; k < 16; ++k) {
        const double a = k * 2 * std::numbers::pi / 16;
        const int x = static_cast<int>(std::lround(cx + ring * std::cos(a)));
        const int y = static_cast<int>(std::lround(cy + ring * std::sin(a)));
        if (x >= 0 && y >= 0 && x < bgr.cols && y < bgr.rows) around.push_back(value(x, y));
      }
      if (peak < 0 || around.size() < 8) continue;
      std::nth_element(around.begin(), around.begin() + around.size() / 2, around.end());
      c[i].push_back(peak - around[around.size() / 2]);
    }
  }
  for (int i = 0; i < kNumLandmarks; ++i) {
    if (c[i].empty()) continue;
    std::nth_element(c[i].begin(), c[i].begin() + c[i].size() / 2, c[i].end());
    out[i] = c[i][c[i].size() / 2];
  }
  return out;
}

std::vector<std::string> FailedBars(const TrackScore& s, const TrackBars& bars) {
  std::vector<std::string> out;
  char buf[160];
  if (s.swapped > 0) {
    std::snprintf(buf, sizeof buf, "swaps %d (%d marker-frames)", s.swap_events, s.swapped);
    out.emplace_back(buf);
  }
  if (s.wrong_tracked > 0) {
    std::snprintf(buf, sizeof buf, "wrong-but-tracked %d", s.wrong_tracked);
    out.emplace_back(buf);
  }
  if (s.tracked_fraction < bars.min_tracked_fraction) {
    std::snprintf(buf, sizeof buf, "tracked %.1f %% < %.0f %%", 100.0 * s.tracked_fraction,
                  100.0 * bars.min_tracked_fraction);
    out.emplace_back(buf);
  }
  if (s.unblurred > 0 && s.rms_unblurred_px > bars.max_rms_unblurred_px) {
    std::snprintf(buf, sizeof buf, "RMS %.2f px > %.1f (unblurred)", s.rms_unblurred_px, bars.max_rms_unblurred_px);
    out.emplace_back(buf);
  }
  if (s.streaks > 0 && s.rms_streak_px > bars.max_rms_streak_px) {
    std::snprintf(buf, sizeof buf, "RMS %.2f px > %.1f (streaks)", s.rms_streak_px, bars.max_rms_streak_px);
    out.emplace_back(buf);
  }
  if (!(s.acquisition_delay_s <= bars.max_acquisition_delay_s)) {
    if (std::isfinite(s.acquisition_delay_s)) {
      std::snprintf(buf, sizeof buf, "acquired %.2f s after fully in view", s.acquisition_delay_s);
      out.emplace_back(buf);
    } else {
      out.emplace_back(std::isfinite(s.fully_in_view_s) ? "never acquired" : "never fully in view");
    }
  }
  if (!s.missing_landmarks.empty()) out.emplace_back("landmarks missing");
  return out;
}

}  // namespace sagitta
