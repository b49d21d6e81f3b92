#include "tracker/blob_detector.h"

#include <algorithm>
#include <array>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace sagitta {
namespace {
// Pixels kept around a blob's refinement window in Blob::patch: room for the covered part of
// the disc and the occluder next to it.
constexpr int kPatchExtra = 4;
// Whole-image screen: tile size (px) and the margin (px) added round the kept tiles, more than
// a refinement window reaches beyond a marker's binary blob.
constexpr int kTile = 8;
constexpr int kScreenMargin = 16;
// Regions at least this large (px^2) are screened; smaller ones are searched directly.
constexpr int kScreenMinArea = 96 * 96;
// A blob at least this many times longer than wide is a motion-blur streak (a disc covered up to
// half is under 2:1).
constexpr double kStreakElongation = 2.5;
}  // namespace

const char* MarkerKindName(MarkerKind k) {
  switch (k) {
    case MarkerKind::kAuto: return "auto";
    case MarkerKind::kWhite: return "white";
    case MarkerKind::kColor: return "color";
  }
  return "auto";
}

void BlobDetectorOptions::Check() const {
  SAGITTA_CHECK_OPTION(threshold == 0.0 || (threshold > 0.0 && threshold < 255.0), "threshold",
                       threshold, "0 (adaptive) or in (0, 255)");
  SAGITTA_CHECK_OPTION(background_px == 0 || (background_px >= 3 && background_px % 2 == 1),
                       "background_px", background_px, "0 (from the image) or odd >= 3");
  SAGITTA_CHECK_OPTION(default_level > 0.0 && default_level < 255.0, "default_level",
                       default_level, "in (0, 255)");
  SAGITTA_CHECK_OPTION(min_streak_fill > 0.0 && min_streak_fill <= 1.0, "min_streak_fill",
                       min_streak_fill, "in (0, 1]");
  SAGITTA_CHECK_OPTION(min_streak_width_px > 0.0, "min_streak_width_px", min_streak_width_px, "> 0");
  SAGITTA_CHECK_OPTION(max_streak_length_px > 0.0, "max_streak_length_px", max_streak_length_px,
                       "> 0");
  SAGITTA_CHECK_OPTION(min_area_px >= 1.0, "min_area_px", min_area_px, ">= 1");
  SAGITTA_CHECK_OPTION(max_area_px > min_area_px, "max_area_px", max_area_px, "> min_area_px");
  SAGITTA_CHECK_OPTION(min_circularity >= 0.0 && min_circularity < 1.0, "min_circularity",
                       min_circularity, "in [0, 1)");
  SAGITTA_CHECK_OPTION(min_contrast > 0.0 && min_contrast < 255.0, "min_contrast", min_contrast,
                       "in (0, 255)");
  if (marker == MarkerKind::kColor) {
    SAGITTA_CHECK_OPTION(hsv_low[0] <= 180 && hsv_high[0] <= 180, "hsv hue",
                         Cat(int(hsv_low[0]), "..", int(hsv_high[0])), "in 0..180");
    SAGITTA_CHECK_OPTION(hsv_low[1] <= hsv_high[1] && hsv_low[2] <= hsv_high[2], "hsv S,V range",
                         Cat(int(hsv_low[1]), ",", int(hsv_low[2]), "..", int(hsv_high[1]), ",",
                             int(hsv_high[2])),
                         "low <= high");
  }
}

BlobDetector::BlobDetector(const BlobDetectorOptions& options) : options_(options) {
  options_.Check();
  SAGITTA_CHECK(options_.marker != MarkerKind::kAuto, "a detector is for white or colour markers");
  adaptive_ = options_.marker == MarkerKind::kWhite ? options_.threshold == 0.0
                                                     : options_.color_cue == ColorCue::kChroma;
}

int BlobDetector::OpeningSide(cv::Size image) const {
  if (options_.background_px > 0) return options_.background_px;
  const int k = static_cast<int>(std::lround(0.015 * std::max(image.width, image.height)));
  return std::max(11, k | 1);
}

double BlobDetector::EstimateNoise(const cv::Mat& bgr) {
  SAGITTA_CHECK(bgr.type() == CV_8UC3, "expected a BGR image");
  std::vector<int> d;
  d.reserve(static_cast<size_t>(bgr.rows / 4 + 1) * bgr.cols);
  const bool chroma = options_.marker == MarkerKind::kColor;
  for (int y = 0; y < bgr.rows; y += 4) {
    const uchar* p = bgr.ptr<uchar>(y);
    int prev = -1;
    for (int x = 0; x < bgr.cols; ++x, p += 3) {
      const int lo = std::min(p[0], std::min(p[1], p[2]));
      const int v = chroma ? std::max(p[0], std::max(p[1], p[2])) - lo : lo;
      if (prev >= 0) d.push_back(std::abs(v - prev));
      prev = v;
    }
  }
  if (d.empty()) return 0.0;
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  // |difference| of two N(0, s^2): median 0.6745 sqrt(2) s.
  return d[d.size() / 2] / (0.6745 * std::sqrt(2.0));
}

bool BlobDetector::Accept(Blob* blob, double min_contrast) const {
  if (blob->area_px < options_.min_area_px || blob->area_px > options_.max_area_px) return false;
  if (blob->contrast < min_contrast) return false;
  // A streak: elongated (a half-covered disc is under 2:1), filled, marker-wide, not too long.
  blob->streak = blob->length_px >= kStreakElongation * blob->width_px &&
                 blob->fill >= options_.min_streak_fill &&
                 blob->width_px >= options_.min_streak_width_px &&
                 blob->length_px <= options_.max_streak_length_px;
  return blob->streak || blob->circularity >= options_.min_circularity;
}

void BlobDetector::ToIntensity(const cv::Mat& bgr, cv::Rect roi, cv::Mat* dst) {
  const cv::Mat src = bgr(roi);
  // (OpenCV's channel split and per-element min / max are vectorised; a per-pixel loop over the
  // interleaved channels was 8 % of a whole tracking run.)
  if (options_.marker == MarkerKind::kColor && options_.color_cue == ColorCue::kChroma) {
    // Coloured markers: chroma max - min of B, G, R (grey walls, white and black clothes ~0).
    cv::split(src, channels_);
    cv::max(channels_[0], channels_[1], chroma_max_);
    cv::max(chroma_max_, channels_[2], chroma_max_);
    cv::min(channels_[0], channels_[1], *dst);
    cv::min(*dst, channels_[2], *dst);
    cv::subtract(chroma_max_, *dst, *dst);
    return;
  }
  if (options_.marker == MarkerKind::kWhite) {
    // White markers are bright in every channel; skin, clothes and most walls have at least one
    // dark channel, so the minimum over B, G, R separates them far better than luminance.
    cv::split(src, channels_);
    cv::min(channels_[0], channels_[1], *dst);
    cv::min(*dst, channels_[2], *dst);
    return;
  }
  cv::cvtColor(src, hsv_, cv::COLOR_BGR2HSV);
  const cv::Vec3b lo = options_.hsv_low, hi = options_.hsv_high;
  if (lo[0] <= hi[0]) {
    cv::inRange(hsv_, cv::Scalar(lo[0], lo[1], lo[2]), cv::Scalar(hi[0], hi[1], hi[2]), mask_);
  } else {  // hue range wrapping round 180 (red)
    cv::Mat a, b;
    cv::inRange(hsv_, cv::Scalar(lo[0], lo[1], lo[2]), cv::Scalar(180, hi[1], hi[2]), a);
    cv::inRange(hsv_, cv::Scalar(0, lo[1], lo[2]), cv::Scalar(hi[0], hi[1], hi[2]), b);
    cv::bitwise_or(a, b, mask_);
  }
  // Marker-ness: the V channel where the colour is in range, 0 elsewhere.
  dst->create(src.size(), CV_8UC1);
  dst->setTo(0);
  cv::Mat v;
  cv::extractChannel(hsv_, v, 2);
  v.copyTo(*dst, mask_);
}

void BlobDetector::Detect(const cv::Mat& bgr, cv::Rect roi, std::vector<Blob>* out,
                          double level, bool split_large) {
  SAGITTA_CHECK(bgr.type() == CV_8UC3, "expected a BGR image");
  const cv::Rect image(0, 0, bgr.cols, bgr.rows);
  roi &= image;
  if (roi.width < 3 || roi.height < 3) return;
  if (adaptive_) {
    if (level <= 0.0) level = options_.default_level;
    if (roi.area() < kScreenMinArea) {
      DetectAdaptiveIn(bgr, roi, roi, level, split_large, out);
      return;
    }
    // Screen on 8 x 8 tiles of `roi`: a pixel's top-hat (marker-ness minus the opening, the
    // largest minimum over a K x K square containing it) is at most its tile's maximum minus
    // the minimum over the tiles within reach of a square centred on it. Tiles below `level`
    // by that bound hold no candidate; the others (+ a margin wider than the opening and a
    // refinement window) are searched exactly.
    const int K = OpeningSide(bgr.size());
    const int tiles_x = (roi.width + kTile - 1) / kTile, tiles_y = (roi.height + kTile - 1) / kTile;
    tiles_.create(tiles_y, tiles_x, CV_8UC1);
    screen_.create(tiles_y, tiles_x, CV_8UC1);
    // Marker-ness of the region (vectorised), then per tile band of kTile rows the row-wise
    // maximum and minimum (vectorised), then per tile the maximum / minimum of its kTile columns.
    ToIntensity(bgr, roi, &intensity_);
    for (int ty = 0; ty < tiles_y; ++ty) {
      const int y0 = ty * kTile, rows = std::min(kTile, roi.height - y0);
      // Plain loops over the rows (the compiler vectorises them; a library call per row cost
      // more than the arithmetic).
      band_max_.create(1, roi.width, CV_8UC1);
      band_min_.create(1, roi.width, CV_8UC1);
      uchar* bmax = band_max_.ptr<uchar>(0);
      uchar* bmin = band_min_.ptr<uchar>(0);
      std::copy_n(intensity_.ptr<uchar>(y0), roi.width, bmax);
      std::copy_n(intensity_.ptr<uchar>(y0), roi.width, bmin);
      for (int k = 1; k < rows; ++k) {
        const uchar* row = intensity_.ptr<uchar>(y0 + k);
        for (int x = 0; x < roi.width; ++x) {
          bmax[x] = std::max(bmax[x], row[x]);
          bmin[x] = std::min(bmin[x], row[x]);
        }
      }
      uchar* tmax = tiles_.ptr<uchar>(ty);
      uchar* tmin = screen_.ptr<uchar>(ty);
      for (int tx = 0; tx < tiles_x; ++tx) {
        const int x0 = tx * kTile, n = std::min(kTile, roi.width - x0);
        uchar hi = 0, lo = 255;
        for (int k = 0; k < n; ++k) {
          hi = std::max(hi, bmax[x0 + k]);
          lo = std::min(lo, bmin[x0 + k]);
        }
        tmax[tx] = hi;
        tmin[tx] = lo;
      }
    }
    const int reach = (K / 2 + kTile - 1) / kTile;
    cv::erode(screen_, opened_, cv::getStructuringElement(cv::MORPH_RECT,
                                                          cv::Size(2 * reach + 1, 2 * reach + 1)));
    cv::subtract(tiles_, opened_, tophat_);
    cv::threshold(tophat_, binary_, level - 0.5, 255, cv::THRESH_BINARY);
    contours_.clear();
    cv::findContours(binary_, contours_, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
    const int margin = std::max(kScreenMargin, K + kPatchExtra + 4);
    std::vector<cv::Rect> regions;
    for (const auto& c : contours_) {
      const cv::Rect tr = cv::boundingRect(c);
      const cv::Rect r = cv::Rect(roi.x + tr.x * kTile - margin, roi.y + tr.y * kTile - margin,
                                  tr.width * kTile + 2 * margin, tr.height * kTile + 2 * margin) &
                         roi;
      if (r.area() > 0) regions.push_back(r);
    }
    for (bool merged = true; merged;) {
      merged = false;
      for (size_t a = 0; a < regions.size() && !merged; ++a)
        for (size_t b = a + 1; b < regions.size() && !merged; ++b)
          if ((regions[a] & regions[b]).area() > 0) {
            regions[a] |= regions[b];
            regions.erase(regions.begin() + static_cast<long>(b));
            merged = true;
          }
    }
    for (const cv::Rect& r : regions) DetectAdaptiveIn(bgr, r, roi, level, split_large, out);
    return;
  }
  // White markers in a large region (the whole image during acquisition and re-acquisition,
  // merged search windows): screen first, then detect only where the screen keeps. A 3-channel
  // threshold of a whole frame costs half as much as decoding it, tracing contours over the
  // nearly empty result as much again; the screen is one pass of byte-wise maxima over the
  // interleaved image ("any channel > T") on 8 x 8 pixel tiles of the image grid, then the exact
  // test ("every channel > T" for some pixel) on the few tiles that pass. Every above-threshold
  // component lies in its tiles, so the regions (its tiles + kScreenMargin, within `roi`) give
  // the same binary blobs, contours and refinement windows as `roi` itself.
  const int x0 = roi.x / kTile * kTile, y0 = roi.y / kTile * kTile;
  const int x1 = (roi.br().x + kTile - 1) / kTile * kTile;
  const int y1 = (roi.br().y + kTile - 1) / kTile * kTile;
  if (options_.marker == MarkerKind::kWhite && bgr.isContinuous() &&
      roi.area() >= kScreenMinArea && x1 <= bgr.cols && y1 <= bgr.rows) {
    const cv::Mat flat = bgr.reshape(1, bgr.rows);
    const int bands = (y1 - y0) / kTile, tiles_x = (x1 - x0) / kTile;
    tiles_.create(bands, tiles_x, CV_8UC1);
    const uchar t = cv::saturate_cast<uchar>(std::floor(options_.threshold));
    const int row_bytes = 3 * (x1 - x0);
    screen_.create(1, row_bytes, CV_8UC1);
    uchar* m = screen_.ptr<uchar>(0);
    for (int band = 0; band < bands; ++band) {
      // Plain loops (the compiler vectorises them): per-row library calls would cost more
      // than the arithmetic.
      const int y = y0 + band * kTile;
      std::copy_n(flat.ptr<uchar>(y) + 3 * x0, row_bytes, m);
      for (int r = 1; r < kTile; ++r) {
        const uchar* row = flat.ptr<uchar>(y + r) + 3 * x0;
        for (int x = 0; x < row_bytes; ++x) m[x] = std::max(m[x], row[x]);
      }
      uchar* out_row = tiles_.ptr<uchar>(band);
      for (int tx = 0; tx < tiles_x; ++tx) {
        const uchar* q = m + 3 * kTile * tx;
        uchar peak = 0;
        for (int k = 0; k < 3 * kTile; ++k) peak = std::max(peak, q[k]);
        // Any byte above T: check the exact criterion (one pixel with every channel above T)
        // on this tile only; coloured clothing bright in one channel drops out here.
        bool hit = false;
        for (int r = 0; r < kTile && peak > t && !hit; ++r) {
          const uchar* p = flat.ptr<uchar>(y + r) + 3 * (x0 + kTile * tx);
          for (int k = 0; k < kTile && !hit; ++k, p += 3) hit = std::min(p[0], std::min(p[1], p[2])) > t;
        }
        out_row[tx] = hit ? 255 : 0;
      }
    }
    contours_.clear();
    cv::findContours(tiles_, contours_, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
    std::vector<cv::Rect> regions;
    for (const auto& c : contours_) {
      const cv::Rect tr = cv::boundingRect(c);
      const cv::Rect r = cv::Rect(x0 + tr.x * kTile - kScreenMargin, y0 + tr.y * kTile - kScreenMargin,
                                  tr.width * kTile + 2 * kScreenMargin,
                                  tr.height * kTile + 2 * kScreenMargin) & roi;
      if (r.area() > 0) regions.push_back(r);
    }
    for (bool merged = true; merged;) {  // overlapping regions would cut a blob in two
      merged = false;
      for (size_t a = 0; a < regions.size() && !merged; ++a)
        for (size_t b = a + 1; b < regions.size() && !merged; ++b)
          if ((regions[a] & regions[b]).area() > 0) {
            regions[a] |= regions[b];
            regions.erase(regions.begin() + static_cast<long>(b));
            merged = true;
          }
    }
    for (const cv::Rect& r : regions) DetectIn(bgr, r, roi, out);
    return;
  }
  DetectIn(bgr, roi, roi, out);
}

namespace {
// Binary blobs that cannot be a marker, skipped before refinement (keeps whole-image searches
// cheap): thin lines (the bright edge of a floor line, in pieces: under 3 px wide and more than
// 3 times longer) and anything longer than a streak can be.
bool ImplausibleBinaryBlob(const cv::Rect& bb, const BlobDetectorOptions& o) {
  const double bb_area = static_cast<double>(bb.area());
  // A loose lower bound: the binary blob of a small, dim or partly covered marker can be 3
  // pixels at the detection level while its area at the refinement level is fine.
  if (bb_area < std::min(3.0, o.min_area_px) || bb_area > 4.0 * o.max_area_px) return true;
  const int lo = std::min(bb.width, bb.height), hi = std::max(bb.width, bb.height);
  if (lo < 3 && hi > 3 * lo + 2) return true;
  return hi > o.max_streak_length_px + 8;
}

// A blob whose box (`box`, in `roi` coordinates) reaches an edge of `roi` that is an edge of the
// searched region `outer` inside the image may extend beyond what was searched (the image border
// itself cuts the marker, which the tracker measures).
bool TouchesSearchedBorder(const cv::Rect& box, const cv::Rect& roi, const cv::Rect& outer, cv::Size image) {
  return (box.x <= 0 && roi.x == outer.x && outer.x > 0) || (box.y <= 0 && roi.y == outer.y && outer.y > 0) ||
         (box.br().x >= roi.width && roi.br().x == outer.br().x && outer.br().x < image.width) ||
         (box.br().y >= roi.height && roi.br().y == outer.br().y && outer.br().y < image.height);
}

// Larger than any marker or streak (not a thin line or a speck): a region where a marker's
// top-hat may have merged with something wide and less bright next to it (a hand, a light
// sleeve) at a low detection level.
bool TooLargeBinaryBlob(const cv::Rect& bb, const BlobDetectorOptions& o) {
  const int hi = std::max(bb.width, bb.height);
  return static_cast<double>(bb.area()) > 4.0 * o.max_area_px || hi > o.max_streak_length_px + 8;
}

// Splitting a too-large region: when its top-hat peak is at least kSplitPeakOverMean times the
// region's mean top-hat (a marker far brighter than the hand it merged with; not a uniformly
// bright stripe, lamp or shirt, whose peak is its level, give or take noise), it is searched
// again at kSplitLevelFactor times the level and at least kSplitPeakFraction of the peak, at most
// kMaxSplitDepth times.
constexpr double kSplitPeakOverMean = 2.0;
constexpr double kSplitLevelFactor = 2.0;
constexpr double kSplitPeakFraction = 0.5;
constexpr int kMaxSplitDepth = 3;
}  // namespace

void BlobDetector::DetectAdaptiveIn(const cv::Mat& bgr, cv::Rect roi, cv::Rect outer,
                                    double level, bool split_large, std::vector<Blob>* out) {
  ToIntensity(bgr, roi, &intensity_);
  const int K = OpeningSide(bgr.size());
  cv::morphologyEx(intensity_, opened_, cv::MORPH_OPEN,
                   cv::getStructuringElement(cv::MORPH_RECT, cv::Size(K, K)));
  cv::subtract(intensity_, opened_, tophat_);
  cv::threshold(tophat_, binary_, level - 0.5, 255, cv::THRESH_BINARY);
  contours_.clear();
  cv::findContours(binary_, contours_, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  // Boxes (ROI coordinates) of the binary blobs to refine: those of marker size, and the
  // marker-size parts of too-large ones found at higher levels.
  std::vector<cv::Rect> boxes;
  std::vector<std::pair<cv::Rect, double>> large;  // region, the level it was found at
  for (const auto& c : contours_) {
    const cv::Rect bb = cv::boundingRect(c);
    if (TooLargeBinaryBlob(bb, options_)) {
      if (split_large) large.emplace_back(bb, level);
    } else if (!ImplausibleBinaryBlob(bb, options_)) {
      boxes.push_back(bb);
    }
  }
  const size_t split_from = boxes.size();  // boxes[split_from..] come from splitting too-large regions
  for (int depth = 0; depth < kMaxSplitDepth && !large.empty(); ++depth) {
    std::vector<std::pair<cv::Rect, double>> next;
    for (const auto& [region, at] : large) {
      cv::Mat sub;
      cv::threshold(tophat_(region), sub, at - 0.5, 255, cv::THRESH_BINARY);
      double peak = 0;
      cv::minMaxLoc(tophat_(region), nullptr, &peak, nullptr, nullptr, sub);
      const double mean = cv::mean(tophat_(region), sub)[0];
      const double higher = std::max(kSplitLevelFactor * at, kSplitPeakFraction * peak);
      if (peak < kSplitPeakOverMean * mean || peak < higher) continue;
      cv::threshold(tophat_(region), sub, higher - 0.5, 255, cv::THRESH_BINARY);
      std::vector<std::vector<cv::Point>> sc;
      cv::findContours(sub, sc, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
      for (const auto& c : sc) {
        const cv::Rect bb = cv::boundingRect(c) + region.tl();
        if (TooLargeBinaryBlob(bb, options_)) next.emplace_back(bb, higher);
        else if (!ImplausibleBinaryBlob(bb, options_)) boxes.push_back(bb);
      }
    }
    large = std::move(next);
  }
  // Overlapping boxes (a split region's parts, two merged markers' parts) can refine to the
  // same blob: it is kept once.
  const size_t first = out->size();
  for (size_t bi = 0; bi < boxes.size(); ++bi) {
    const cv::Rect& bb = boxes[bi];
    // A part split off a larger region is kept only as a disc: an elongated part of a hand's or
    // sleeve's highlight looks like a motion streak, and a marker merged with a hand is not a
    // long streak.
    const bool split_part = bi >= split_from;
    std::vector<cv::Rect> parts;
    auto add = [&](const cv::Rect& box, std::vector<cv::Rect>* more) {
      Blob blob;
      if (!Refine(intensity_, roi.tl(), box, &blob, &opened_, more, kAcceptedContrastOfLevel * level)) return;
      if (!Accept(&blob, kAcceptedContrastOfLevel * level)) return;
      if (split_part && blob.streak) return;
      for (size_t k = first; k < out->size(); ++k)
        if (cv::norm((*out)[k].center - blob.center) < 1.0) return;  // the same part again
      // Judged on the refined blob's own outline: a marker separated from a larger blob at the
      // refinement level (a hand, a shirt edge reaching the region's edge) does not inherit
      // that blob's contact with the border.
      const cv::Rect own = blob.boundary.empty() ? box : cv::boundingRect(blob.boundary) - roi.tl();
      blob.touches_roi_border = TouchesSearchedBorder(own, roi, outer, bgr.size());
      out->push_back(std::move(blob));
    };
    add(bb, &parts);
    for (const cv::Rect& r : parts) add(r, nullptr);
  }
}

void BlobDetector::DetectIn(const cv::Mat& bgr, cv::Rect roi, cv::Rect outer,
                            std::vector<Blob>* out) {
  const bool white = options_.marker == MarkerKind::kWhite;
  if (white) {
    // min(B,G,R) > T  <=>  every channel > T: one vectorised inRange gives the binary image;
    // the min-channel intensity is computed only in each blob's small window below.
    const int lo = static_cast<int>(std::floor(options_.threshold)) + 1;
    cv::inRange(bgr(roi), cv::Scalar(lo, lo, lo), cv::Scalar(255, 255, 255), binary_);
  } else {
    ToIntensity(bgr, roi, &intensity_);
    cv::threshold(intensity_, binary_, 0.5, 255, cv::THRESH_BINARY);
  }
  contours_.clear();
  cv::findContours(binary_, contours_, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  for (const auto& c : contours_) {
    const cv::Rect bb = cv::boundingRect(c);
    if (ImplausibleBinaryBlob(bb, options_)) continue;
    Blob blob;
    if (white) {
      // The refinement window plus kPatchExtra for the occluded-disc model (Refine).
      const int margin = std::max(3, std::max(bb.width, bb.height) / 2) + kPatchExtra;
      cv::Rect win(bb.x - margin, bb.y - margin, bb.width + 2 * margin, bb.height + 2 * margin);
      win &= cv::Rect(0, 0, roi.width, roi.height);
      ToIntensity(bgr, win + roi.tl(), &intensity_);
      if (!Refine(intensity_, roi.tl() + win.tl(), bb - win.tl(), &blob)) continue;
    } else {
      if (!Refine(intensity_, roi.tl(), bb, &blob)) continue;
    }
    if (!Accept(&blob, options_.min_contrast)) continue;
    // The blob may extend beyond the searched region where its edge is an edge of `outer`
    // inside the image (a region's other edges are kScreenMargin beyond any blob; the image
    // border cuts the marker itself, which the tracker measures).
    blob.touches_roi_border = TouchesSearchedBorder(bb, roi, outer, bgr.size());
    out->push_back(blob);
  }
}

bool BlobDetector::Refine(const cv::Mat& intensity, cv::Point offset, const cv::Rect& bbox,
                          Blob* blob, const cv::Mat* opened, std::vector<cv::Rect>* others,
                          double min_contrast) {
  // A window around the blob with a margin for its blurred skirt.
  const int margin = std::max(3, std::max(bbox.width, bbox.height) / 2);
  cv::Rect win(bbox.x - margin, bbox.y - margin, bbox.width + 2 * margin,
               bbox.height + 2 * margin);
  win &= cv::Rect(0, 0, intensity.cols, intensity.rows);
  const cv::Mat w = intensity(win);

  // Background: median of the window border (robust to a neighbour reaching into it).
  std::vector<uchar>& border = border_;
  border.clear();
  const uchar* top = w.ptr<uchar>(0);
  const uchar* bottom = w.ptr<uchar>(w.rows - 1);
  for (int x = 0; x < w.cols; ++x) {
    border.push_back(top[x]);
    border.push_back(bottom[x]);
  }
  for (int y = 1; y + 1 < w.rows; ++y) {
    const uchar* row = w.ptr<uchar>(y);
    border.push_back(row[0]);
    border.push_back(row[w.cols - 1]);
  }
  std::nth_element(border.begin(), border.begin() + border.size() / 2, border.end());
  double bg = border[border.size() / 2];
  // The peak: the first maximum in row-major order (as cv::minMaxLoc; a plain loop: most blobs
  // of a textured background are rejected right after it, and the library call cost more).
  double peak = 0.0;
  cv::Point peak_at;
  {
    int best = -1;
    for (int y = 0; y < bbox.height; ++y) {
      const uchar* row = intensity.ptr<uchar>(bbox.y + y) + bbox.x;
      for (int x = 0; x < bbox.width; ++x) {
        if (row[x] > best) {
          best = row[x];
          peak_at = cv::Point(x, y);
        }
      }
    }
    peak = best;
  }
  if (opened) {
    // The level the marker sits on (the opening at its peak): above the border's median when the
    // marker lies on or next to something bright and wide (skin, a light shirt). The refinement
    // level then separates the marker from it instead of outlining both.
    bg = std::max(bg, static_cast<double>(opened->at<uchar>(peak_at + bbox.tl())));
  }
  blob->contrast = peak - bg;
  blob->peak = peak;
  blob->background = bg;
  // Below the caller's acceptance level: rejected before the costly outline, moments and patch
  // (most top-hat blobs of a textured background at a noise-based level end here).
  if (blob->contrast <= 0.0 || blob->contrast < min_contrast) return false;
  {
    const int e = margin + kPatchExtra;
    const cv::Rect pw = cv::Rect(bbox.x - e, bbox.y - e, bbox.width + 2 * e, bbox.height + 2 * e) &
                        cv::Rect(0, 0, intensity.cols, intensity.rows);
    blob->patch = intensity(pw).clone();
    blob->patch_origin = offset + pw.tl();
  }
  const bool hsv = options_.marker == MarkerKind::kColor && options_.color_cue == ColorCue::kHsvRange;
  const double t = hsv ? 0.5 : bg + 0.5 * (peak - bg);

  // The contour at level t that contains the detection's brightest part.
  cv::threshold(w, local_bin_, t, 255, cv::THRESH_BINARY);
  local_contours_.clear();
  cv::findContours(local_bin_, local_contours_, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  const cv::Point2f seed(static_cast<float>(bbox.x - win.x + bbox.width * 0.5),
                         static_cast<float>(bbox.y - win.y + bbox.height * 0.5));
  int best = -1;
  double best_d = 1e30;
  for (int i = 0; i < static_cast<int>(local_contours_.size()); ++i) {
    const double d = cv::pointPolygonTest(local_contours_[i], seed, true);
    if (d >= 0) { best = i; break; }
    if (-d < best_d) { best_d = -d; best = i; }
  }
  if (best < 0) return false;
  if (others) {
    // Other marker-sized parts at this level inside the binary blob's box: two markers whose
    // skirts merged at a low detection level (a heel and an ankle marker in swing).
    for (int i = 0; i < static_cast<int>(local_contours_.size()); ++i) {
      if (i == best) continue;
      const cv::Rect r = cv::boundingRect(local_contours_[i]) + win.tl();
      if ((r & bbox).area() == 0 || r.area() < options_.min_area_px) continue;
      others->push_back(r);
    }
  }
  mask_.create(w.size(), CV_8UC1);
  mask_.setTo(0);
  cv::drawContours(mask_, local_contours_, best, cv::Scalar(255), cv::FILLED);

  double s = 0, sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0, n = 0;
  double ax = 0, ay = 0;  // unweighted sums for the shape moments
  double axx = 0, ayy = 0, axy = 0;
  for (int y = 0; y < w.rows; ++y) {
    const uchar* m = mask_.ptr<uchar>(y);
    const uchar* p = w.ptr<uchar>(y);
    for (int x = 0; x < w.cols; ++x) {
      if (!m[x]) continue;
      const double v = std::max(0.0, p[x] - t);
      s += v;
      sx += v * x;
      sy += v * y;
      n += 1;
      ax += x;
      ay += y;
      axx += double(x) * x;
      ayy += double(y) * y;
      axy += double(x) * y;
    }
  }
  (void)sxx; (void)syy; (void)sxy;
  if (s <= 0.0 || n < 1) return false;
  blob->center = cv::Point2d(sx / s + win.x + offset.x, sy / s + win.y + offset.y);
  blob->area_px = n;
  blob->radius_px = std::sqrt(n / CV_PI);
  // Shape from the second moments of the region (robust for blobs of a few pixels, where a
  // perimeter-based circularity is dominated by pixelation). A pixel adds 1/12 per axis.
  const double mx = ax / n, my = ay / n;
  const double cxx = axx / n - mx * mx + 1.0 / 12, cyy = ayy / n - my * my + 1.0 / 12;
  const double cxy = axy / n - mx * my;
  const double tr = cxx + cyy, det = cxx * cyy - cxy * cxy;
  const double disc = std::sqrt(std::max(0.0, tr * tr / 4 - det));
  const double l1 = tr / 2 + disc, l2 = std::max(1e-9, tr / 2 - disc);
  const double ratio = std::sqrt(l2 / l1);
  const double fill = n / (4.0 * CV_PI * std::sqrt(l1 * l2));  // 1 for a filled ellipse
  blob->circularity = ratio * std::min(fill, 1.0 / fill);
  blob->fill = std::min(fill, 1.0 / fill);
  blob->length_px = 4.0 * std::sqrt(l1);
  blob->width_px = 4.0 * std::sqrt(l2);
  blob->score = blob->circularity * std::min(1.0, blob->contrast / 100.0);
  // Sub-pixel boundary: from each boundary pixel (inside, above t) step outward along the
  // direction from the centroid to where the bilinear intensity crosses t.
  const std::vector<cv::Point>& c = local_contours_[best];
  const cv::Point2d cc(sx / s, sy / s);  // centroid in window coordinates
  auto sample = [&](double x, double y) {
    x = std::clamp(x, 0.0, w.cols - 1.001);
    y = std::clamp(y, 0.0, w.rows - 1.001);
    const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
    const double fx = x - x0, fy = y - y0;
    return (1 - fy) * ((1 - fx) * w.at<uchar>(y0, x0) + fx * w.at<uchar>(y0, x0 + 1)) +
           fy * ((1 - fx) * w.at<uchar>(y0 + 1, x0) + fx * w.at<uchar>(y0 + 1, x0 + 1));
  };
  blob->boundary.resize(c.size());
  double rsum = 0;
  for (size_t i = 0; i < c.size(); ++i) {
    const double dx = c[i].x - cc.x, dy = c[i].y - cc.y, d = std::hypot(dx, dy);
    double ex = c[i].x, ey = c[i].y;
    if (d > 1e-6) {
      const double ux = dx / d, uy = dy / d;
      double prev = sample(ex, ey);
      for (double step = 0.25; step <= 2.0; step += 0.25) {
        const double v = sample(c[i].x + ux * step, c[i].y + uy * step);
        if (v <= t) {
          const double f = prev > v ? (prev - t) / (prev - v) : 0.0;
          ex = c[i].x + ux * (step - 0.25 + 0.25 * f);
          ey = c[i].y + uy * (step - 0.25 + 0.25 * f);
          break;
        }
        prev = v;
      }
    }
    blob->boundary[i] = cv::Point2f(static_cast<float>(ex + win.x + offset.x),
                                    static_cast<float>(ey + win.y + offset.y));
    rsum += std::hypot(blob->boundary[i].x - blob->center.x, blob->boundary[i].y - blob->center.y);
  }
  blob->edge_radius_px = c.empty() ? 0.0 : rsum / c.size();
  return true;
}

}  // namespace sagitta
