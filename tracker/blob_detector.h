// Marker blobs in an image region: bright (white / retro-reflective) or coloured (HSV range)
// spots with an intensity-weighted sub-pixel centroid and shape / contrast measures.
//
// Pixel coordinates follow docs/conventions.md: origin top-left, pixel centres at integers.
// Detection is threshold + cv::findContours (cheap; see PERFORMANCE_NOTES: connected
// components are the slow alternative). For each blob the centroid is then refined on its own
// small window: background b = median of the window border, peak p, level T = b + 0.5 (p - b)
// (the level at which a blurred disc's contour lies on its true edge, whatever the background),
// and the centroid is the mean of the pixel centres inside the blob's contour at T weighted by
// (I - T). For a blob whose intensity profile is symmetric about its centre (a blurred disc) the
// weights are symmetric too, so the estimate is unbiased whatever T is.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

namespace sagitta {

// kAuto is decided by the tracker from the clip (TrackVideo); a detector is white or colour.
enum class MarkerKind { kAuto, kWhite, kColor };
const char* MarkerKindName(MarkerKind k);

// What makes a coloured marker: a given HSV range, or (adaptive) its chroma max - min of B, G, R
// standing out from the local background like a white marker's min(B, G, R).
enum class ColorCue { kHsvRange, kChroma };

// Adaptive mode: a blob found at top-hat level L is kept when its refined contrast (peak minus
// the median of its window's border) is at least this fraction of L.
inline constexpr double kAcceptedContrastOfLevel = 0.8;

struct BlobDetectorOptions {
  MarkerKind marker = MarkerKind::kWhite;
  // White markers, fixed-level override: when > 0, the level (0..255) of min(B, G, R) a
  // marker's pixels must exceed. 0 (default) = adaptive: a pixel is a marker candidate where its
  // marker-ness (min(B, G, R), or the chroma) exceeds the local background (a morphological
  // opening wider than a marker: the white top-hat) by Detect's `level`, which the tracker
  // learns from the clip's noise and then from each marker's own contrast.
  double threshold = 0.0;
  ColorCue color_cue = ColorCue::kHsvRange;
  // Coloured markers: OpenCV HSV range (H 0..180, S and V 0..255); H low > H high wraps round
  // red. The centroid weights are the V channel inside the in-range region.
  cv::Vec3b hsv_low{35, 80, 80};
  cv::Vec3b hsv_high{85, 255, 255};
  // Adaptive mode: the side (px, odd) of the opening's square; a marker (or its streak's width)
  // narrower than this stands out in full. 0 = from the image: 1.5 % of its larger side, >= 11.
  int background_px = 0;
  // Adaptive mode: the top-hat level used when Detect is given none, grey levels.
  double default_level = 30.0;
  // Accepted blob area at the detection threshold, px^2.
  double min_area_px = 5.0;
  double max_area_px = 3000.0;
  // Minimum circularity in [0, 1] (1 = disc; a floor stripe scores ~0.1, a half-covered
  // disc ~0.45: partly covered markers reach the tracker, which fits their circle).
  double min_circularity = 0.35;
  // Minimum contrast: peak minus local background, grey levels (fixed-threshold mode; adaptive
  // mode: 0.8 of the detection level).
  double min_contrast = 40.0;
  // Motion-blur streaks (a disc swept along its motion during the exposure: a stadium) are
  // markers too although not circular: kept when the moment ellipse is filled (>= min_streak_fill,
  // a stadium ~0.97, a comb of floor-line pieces far less), at least min_streak_width_px wide and
  // at most max_streak_length_px long (a foot at 6 m/s, 1/60 s shutter, 720p: ~30 px).
  double min_streak_fill = 0.75;
  double min_streak_width_px = 2.5;
  double max_streak_length_px = 48.0;
  void Check() const;
};

struct Blob {
  cv::Point2d center;         // intensity-weighted centroid, px (full-image coordinates)
  double area_px = 0.0;       // pixels inside the contour at the refinement level
  double radius_px = 0.0;     // sqrt(area / pi)
  double circularity = 0.0;   // minor/major axis ratio x fill ratio of the moment ellipse, 0..1
  double contrast = 0.0;      // peak - background, grey levels
  double score = 0.0;         // circularity x min(1, contrast / 100), 0..1
  double fill = 0.0;          // pixels / area of the moment ellipse (1 = filled ellipse)
  double length_px = 0.0;     // full lengths of the moment ellipse's axes, px
  double width_px = 0.0;
  double peak = 0.0;          // marker-ness at the peak and of the local background
  double background = 0.0;
  bool streak = false;        // accepted as a motion-blur streak, not as a disc
  bool touches_roi_border = false;  // the blob may extend beyond the searched region
  // Outer boundary at the refinement level (pixel centres, full-image coordinates) and its mean
  // distance from `center` (the marker's edge radius while it is not covered).
  std::vector<cv::Point2f> boundary;
  double edge_radius_px = 0.0;
  // The marker-ness image (min(B,G,R) or in-range V) around the blob, a few px beyond its
  // refinement window, and the full-image position of its top-left pixel: for FitOccludedDisc.
  cv::Mat patch;
  cv::Point patch_origin;
};


class BlobDetector {
 public:
  explicit BlobDetector(const BlobDetectorOptions& options);

  // Appends the blobs found in `roi` of `bgr` (CV_8UC3) to `out`. `roi` is clipped to the image.
  // Buffers are reused between calls, so one detector per thread. Adaptive mode: `level` is
  // the top-hat level (grey levels above the local background; <= 0: options.default_level).
  // `split_large` (adaptive mode): regions too large for a marker are searched again at higher
  // levels for a marker merged with them (acquisition's whole-frame searches at a low level; not
  // while tracking, where a marker has its own window and level and a split-off highlight near a
  // lost marker would be a false candidate).
  void Detect(const cv::Mat& bgr, cv::Rect roi, std::vector<Blob>* out, double level = 0.0,
              bool split_large = false);

  bool adaptive() const { return adaptive_; }
  // Noise sigma of the marker-ness image, grey levels: robust (MAD) spread of differences of
  // horizontally adjacent pixels / sqrt 2, on every 4th row.
  double EstimateNoise(const cv::Mat& bgr);

  const BlobDetectorOptions& options() const { return options_; }

 private:
  // Converts `roi` of `bgr` into the single-channel "marker-ness" image `dst`.
  void ToIntensity(const cv::Mat& bgr, cv::Rect roi, cv::Mat* dst);
  // `opened` (adaptive mode): the opening of `intensity`, whose value at the peak is the level
  // the marker sits on.
  // `others`: boxes (intensity coordinates) of further parts at the refinement level that
  // overlap `bbox` (markers merged at the detection level), each to be refined on its own.
  // `min_contrast`: a blob whose contrast is below it is rejected before its outline is traced.
  bool Refine(const cv::Mat& intensity, cv::Point offset, const cv::Rect& bbox, Blob* blob,
              const cv::Mat* opened = nullptr, std::vector<cv::Rect>* others = nullptr,
              double min_contrast = 0.0);
  // Detection in `roi` (inside the image), a part of the searched region `outer`: blobs
  // touching an edge of `roi` that is an edge of `outer` inside the image are flagged
  // touches_roi_border.
  void DetectIn(const cv::Mat& bgr, cv::Rect roi, cv::Rect outer, std::vector<Blob>* out);
  // Adaptive detection in `roi` (a part of `outer`) at top-hat level `level`.
  void DetectAdaptiveIn(const cv::Mat& bgr, cv::Rect roi, cv::Rect outer, double level, bool split_large,
                        std::vector<Blob>* out);
  // Shape and contrast tests after refinement; sets blob->streak.
  bool Accept(Blob* blob, double min_contrast) const;
  int OpeningSide(cv::Size image) const;

  BlobDetectorOptions options_;
  bool adaptive_ = false;
  cv::Mat opened_, tophat_;
  cv::Mat intensity_, binary_, hsv_, mask_, local_bin_, screen_, tiles_;
  std::vector<cv::Mat> channels_;  // ToIntensity's B, G, R planes
  cv::Mat chroma_max_;
  cv::Mat band_max_, band_min_;    // Detect's tile screen: one band of kTile rows
  std::vector<std::vector<cv::Point>> contours_, local_contours_;
  std::vector<uchar> border_;  // Refine's window border (reused: most calls end after it)
};

}  // namespace sagitta
