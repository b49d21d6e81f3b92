// Calibration of the tracker's confidence (issue 10 item 5; docs/tracker_sweep.md "Confidence").
// Reads tracked sweep scenes (each argument a track directory holding landmarks_px.csv, its
// scene's truth_px.csv one level up) and pairs each `tracked` marker-frame's confidence with
// whether it lies within 1 px of truth.
//   confidence_calibration fit TRACK_DIR...    isotonic (pool-adjacent-violators) fit of
//                                              P(within 1 px) on the confidence, printed as the
//                                              knots of a piecewise-linear map
//   confidence_calibration check TRACK_DIR...  reported confidence in bins of 0.1 against the
//                                              observed fraction within 1 px
//   confidence_calibration check-mapped DIR... the same after CalibratedConfidence (tracks
//                                              written before the map was applied)
// The map in tracker/confidence.cpp was fitted on one set of scenes and checked on another.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "core/csv.h"
#include "core/landmarks.h"
#include "tracker/confidence.h"

namespace fs = std::filesystem;

namespace {

struct Sample {
  double confidence;
  bool within_1px;
};

std::vector<Sample> Collect(const std::vector<std::string>& dirs) {
  sagitta::CsvReadOptions read;
  read.require_frame = true;
  std::vector<Sample> out;
  for (const std::string& d : dirs) {
    const fs::path track = fs::path(d) / "landmarks_px.csv", truth = fs::path(d).parent_path() / "truth_px.csv";
    if (!fs::exists(track) || !fs::exists(truth)) continue;
    const sagitta::TimeSeries k = sagitta::ReadTimeSeriesCsv(track, read), t = sagitta::ReadTimeSeriesCsv(truth, read);
    std::map<long long, std::size_t> truth_row;
    for (std::size_t r = 0; r < t.rows(); ++r) truth_row[t.frame()[r]] = r;
    for (const sagitta::Landmark l : sagitta::kAllLandmarks) {
      const std::string n(sagitta::LandmarkName(l));
      if (!k.Has(n + "_status")) continue;
      const auto& status = k.TextColumn(n + "_status");
      const auto &x = k.Column(n + "_x_px"), &y = k.Column(n + "_y_px"), &c = k.Column(n + "_confidence");
      const auto &tx = t.Column(n + "_x_px"), &ty = t.Column(n + "_y_px");
      for (std::size_t r = 0; r < k.rows(); ++r) {
        const auto it = truth_row.find(k.frame()[r]);
        if (it == truth_row.end() || status[r] != "tracked") continue;
        out.push_back({c[r], std::hypot(x[r] - tx[it->second], y[r] - ty[it->second]) <= 1.0});
      }
    }
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "confidence_calibration fit|check TRACK_DIR...\n");
    return 2;
  }
  const std::string mode = argv[1];
  std::vector<Sample> s = Collect(std::vector<std::string>(argv + 2, argv + argc));
  std::printf("%zu tracked marker-frames\n", s.size());
  if (s.empty()) return 1;
  if (mode == "fit") {
    std::sort(s.begin(), s.end(), [](const Sample& a, const Sample& b) { return a.confidence < b.confidence; });
    // Pool adjacent violators: blocks of (sum, count) with non-decreasing means.
    struct Block { double sum, n, lo, hi; };
    std::vector<Block> b;
    for (const Sample& x : s) {
      // Equal confidences are one block from the start (the fit must not depend on their order).
      if (!b.empty() && b.back().hi == x.confidence) {
        b.back().sum += x.within_1px ? 1.0 : 0.0;
        b.back().n += 1;
      } else {
        b.push_back({x.within_1px ? 1.0 : 0.0, 1.0, x.confidence, x.confidence});
      }
      while (b.size() > 1 && b[b.size() - 2].sum / b[b.size() - 2].n >= b.back().sum / b.back().n) {
        Block& p = b[b.size() - 2];
        p.sum += b.back().sum;
        p.n += b.back().n;
        p.hi = b.back().hi;
        b.pop_back();
      }
    }
    // Knots every 0.1 of confidence: the fit's mean over the samples within 0.05 of the knot
    // (the fit is a step function; this smooths it to a piecewise-linear map), monotone.
    std::printf("knots (confidence -> P(within 1 px)):\n");
    double prev = 0.0;
    for (int k = 0; k <= 10; ++k) {
      const double c = k / 10.0;
      double sum = 0, n = 0;
      size_t j = 0;
      for (const Block& x : b) {
        // The samples of this block in [c - 0.05, c + 0.05]: the block's mean for each.
        for (; j < s.size() && s[j].confidence <= x.hi; ++j)
          if (std::abs(s[j].confidence - c) <= 0.05 + 1e-12) { sum += x.sum / x.n; n += 1; }
      }
      const double v = n > 0 ? std::max(prev, sum / n) : prev;
      std::printf("  {%.1f, %.3f},  // %d samples\n", c, v, static_cast<int>(n));
      prev = v;
    }
    return 0;
  }
  if (mode == "check-mapped")
    for (Sample& x : s) x.confidence = sagitta::CalibratedConfidence(x.confidence);
  if (mode == "check" || mode == "check-mapped") {
    double worst = 0, ece = 0;
    std::printf("| reported confidence | marker-frames | mean reported | within 1 px |\n|---|---|---|---|\n");
    for (int k = 0; k < 10; ++k) {
      double n = 0, sum = 0, hit = 0;
      for (const Sample& x : s)
        if (std::min(9, static_cast<int>(x.confidence * 10)) == k) { n += 1; sum += x.confidence; hit += x.within_1px; }
      if (n == 0) continue;
      std::printf("| %.1f-%.1f | %d | %.3f | %.3f |\n", k / 10.0, (k + 1) / 10.0, static_cast<int>(n), sum / n, hit / n);
      ece += std::abs(sum - hit) / static_cast<double>(s.size());
      if (n >= 50) worst = std::max(worst, std::abs(sum / n - hit / n));
    }
    std::printf("expected calibration error %.3f; worst bin gap (bins of >= 50) %.3f\n", ece, worst);
    return 0;
  }
  std::fprintf(stderr, "confidence_calibration: unknown mode %s\n", mode.c_str());
  return 2;
}
