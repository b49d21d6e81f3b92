// Camera intrinsics and lens distortion from checkerboard views (cv::calibrateCamera).
//
// Views come from a folder of images or from a video (frames sampled evenly, blurred and
// near-duplicate views skipped). Every view keeps a record (found / blurred / outlier / used and
// its reprojection RMS), which the summary JSON reports.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "calibration/board.h"
#include "calibration/camera_model.h"

namespace sagitta {

enum class DistortionModel {
  kStandard,  // k1, k2, p1, p2, k3
  kRational,  // k1, k2, p1, p2, k3, k4, k5, k6 (CALIB_RATIONAL_MODEL; strong wide-angle lenses)
};
DistortionModel ParseDistortionModel(std::string_view text);  // "default" | "rational"
const char* ToString(DistortionModel m);

struct IntrinsicsOptions {
  BoardSpec board;                                    // inner corners and square size (required)
  DetectOptions detect;                               // corner detector and subpixel window
  DistortionModel model = DistortionModel::kStandard;
  bool fix_aspect = false;  // CALIB_FIX_ASPECT_RATIO with fx/fy = 1 (square pixels)
  // A view whose board edges are blurrier than this (10-90% rise width, px) is skipped.
  double max_edge_width_px = 5.0;
  // Outlier views: after a calibration, views with RMS > max(outlier_factor * median view RMS,
  // outlier_floor_px) are dropped and the calibration is repeated (at most 3 rounds).
  bool drop_outliers = true;
  double outlier_factor = 3.0;
  double outlier_floor_px = 0.5;
  int min_views = 5;  // fewer usable views -> error
  // Fraction of the image covered by the union of the used boards' outlines; below -> error
  // (distortion toward the edges would be extrapolated, not measured).
  double min_coverage = 0.2;
  // Video input only.
  int max_views = 30;          // at most this many views are kept (evenly over the clip)
  int video_candidates = 120;  // frames examined, evenly spaced over the clip
  double min_view_change = 0.05;  // a new view must move some board corner by this fraction of
                                  // the image diagonal from where it is in every kept view

  void Check() const;
};

enum class ViewStatus { kUsed, kNoBoard, kBlurred, kDuplicate, kOutlier };
const char* ToString(ViewStatus s);

struct ViewRecord {
  std::string name;          // file name, or "frame_NNNNNN" for video frames
  cv::Mat grey;              // the image (kept for re-check images; empty for skipped frames)
  BoardDetection detection;  // corners when found
  ViewStatus status = ViewStatus::kNoBoard;
  double rms_px = -1.0;      // reprojection RMS of this view in the final calibration (-1: n/a)
};

struct IntrinsicsResult {
  CameraModel model;                 // has_plane = false
  double rms_px = 0.0;               // overall RMS reprojection error of the used views
  std::vector<ViewRecord> views;     // every view examined, in input order
  double coverage = 0.0;             // 0..1, see IntrinsicsOptions::min_coverage
  int calibration_flags = 0;         // the cv::calibrateCamera flags used
  // Standard deviations from cv::calibrateCamera: fx, fy, cx, cy (px), then the coefficients.
  std::vector<double> std_dev;
  std::vector<std::string> messages; // human-readable notes (dropped views, ...)
};

// Reads and detects every image (png, jpg, jpeg, bmp, tif, tiff, pgm, ppm; sorted by name) of `dir`.
// InputError: no images, an image that cannot be decoded, or images of different sizes.
std::vector<ViewRecord> CollectFolderViews(const std::filesystem::path& dir, const IntrinsicsOptions& options);

// Samples `options.video_candidates` frames evenly over the video, detects the board and keeps
// sharp, distinct views (at most options.max_views). InputError if the file cannot be decoded.
std::vector<ViewRecord> CollectVideoViews(const std::filesystem::path& video, const IntrinsicsOptions& options);

// Calibrates from the views (their detections), dropping outliers. `source` names the input in
// error messages. InputError: no board in any view, or fewer views than min_views in the input;
// ProcessingError: too few usable views after skipping/dropping, or poor coverage.
IntrinsicsResult CalibrateIntrinsics(std::vector<ViewRecord> views, const std::string& source,
                                     const IntrinsicsOptions& options);

// Union of the boards' outlines over the image, as a fraction of the image area (0..1).
double BoardCoverage(const std::vector<std::vector<cv::Point2f>>& corners, const BoardSpec& board,
                     cv::Size image_size);

}  // namespace sagitta
