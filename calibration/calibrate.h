// `sagitta calibrate` as a library call: intrinsics from checkerboard views, the walking-plane
// mapping, and every output file (docs/calibration.md).
//
// Outputs, for --out DIR/NAME.yml:
//   DIR/NAME.yml        the calibration (OpenCV FileStorage YAML; calibration/camera_model.h)
//   DIR/NAME.json       summary: rms, per-view errors and status, dropped views, coverage, plane fit
//   DIR/NAME_check/     re-check images: corners_<view>.png, plane_grid.png, undistorted.png
// The calibration file is written last and atomically; on any error nothing new is left.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "calibration/camera_model.h"
#include "calibration/intrinsics.h"
#include "calibration/plane.h"

namespace sagitta {

struct CalibrateOptions {
  std::filesystem::path intrinsics_input;  // a folder of images or a video file (required)
  std::filesystem::path plane_image;       // board held in the walking plane (optional)
  std::filesystem::path plane_points;      // fallback YAML (optional; not with plane_image)
  std::filesystem::path out;               // calibration file, .yml or .yaml (required)
  IntrinsicsOptions intrinsics;            // board, detector, model, outlier and coverage rules
  PlaneBoardOptions plane;                 // plane board (may differ from the intrinsics board),
                                           // origin, method
  bool check_images = true;                // write the re-check images folder

  void Check() const;
};

struct CalibrateReport {
  CameraModel model;
  IntrinsicsResult intrinsics;
  std::optional<PlaneResult> plane;
  std::filesystem::path calibration_file, summary_file, check_dir;
  nlohmann::json summary;  // what was written to summary_file
};

// The summary and re-check folder paths that go with a calibration file path.
std::filesystem::path SummaryPathFor(const std::filesystem::path& calibration_file);
std::filesystem::path CheckDirFor(const std::filesystem::path& calibration_file);

// Runs the whole stage and writes the outputs. InputError / ProcessingError as documented in
// intrinsics.h and plane.h (one line each).
CalibrateReport RunCalibrate(const CalibrateOptions& options);

}  // namespace sagitta
