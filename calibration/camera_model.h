// The calibrated camera: pinhole intrinsics, OpenCV lens distortion and (optionally) the
// walking-plane homography, plus the mapping between raw image pixels and lab metres.
//
// Frames (docs/conventions.md):
//   - raw pixel (px): the distorted image as decoded from the video; origin top-left, x right,
//     y down, pixel centres at integer coordinates (OpenCV).
//   - undistorted pixel (px): the ideal pinhole image with the SAME camera matrix, i.e. the
//     output of cv::undistortPoints(..., P = camera_matrix).
//   - lab (m): walking plane z = 0, x along the walkway to the image's right, y up, ground y = 0.
//
// The calibration file is OpenCV FileStorage YAML (docs/calibration.md lists every key):
//   image_width, image_height, camera_matrix (3x3), distortion_coefficients (N x 1, OpenCV
//   order k1,k2,p1,p2[,k3[,k4,k5,k6[,s1..s4[,tx,ty]]]]), homography (3x3, lab_from_undistorted_px,
//   only when the plane was calibrated), world_frame (a text note), plus stage-specific extras.
#pragma once

#include <filesystem>
#include <functional>
#include <span>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace sagitta {

struct CameraModel {
  int image_width = 0;   // px
  int image_height = 0;  // px
  // [fx 0 cx; 0 fy cy; 0 0 1], px.
  cv::Matx33d camera_matrix = cv::Matx33d::eye();
  // OpenCV order k1,k2,p1,p2[,k3[,k4,k5,k6]] (4, 5, 8, 12 or 14 values; empty = no distortion).
  std::vector<double> distortion;
  // True when lab_from_undistorted_px is valid (the walking plane was calibrated).
  bool has_plane = false;
  // Homography: homogeneous undistorted pixel (u, v, 1) -> lab metres (x, y, 1) on z = 0,
  // up to scale. Identity when !has_plane.
  Eigen::Matrix3d lab_from_undistorted_px = Eigen::Matrix3d::Identity();
};

// Reads a calibration file written by WriteCalibrationFile (or any OpenCV FileStorage file with
// the conventional keys camera_matrix, distortion_coefficients, image_width, image_height and
// optionally homography). Throws InputError naming the file and the missing or bad key.
CameraModel ReadCalibrationFile(const std::filesystem::path& path);

// Writes the model (keys above, plus a world_frame note) atomically: the file appears complete
// or not at all. `write_extra`, if given, adds stage-specific keys (rms, flags, ...) after the
// model's keys. Throws InputError if the file cannot be written.
void WriteCalibrationFile(const std::filesystem::path& path, const CameraModel& model,
                          const std::function<void(cv::FileStorage&)>& write_extra = {});

// Raw (distorted) pixels -> undistorted pixels (same camera matrix). Iterates to 1e-6 px.
// A non-finite input point gives a NaN output point at the same index.
std::vector<Eigen::Vector2d> UndistortPixels(const CameraModel& model,
                                             std::span<const Eigen::Vector2d> raw_px);

// Undistorted pixels -> raw (distorted) pixels. Non-finite in -> NaN out.
std::vector<Eigen::Vector2d> DistortPixels(const CameraModel& model,
                                           std::span<const Eigen::Vector2d> undistorted_px);

// Raw pixels -> lab metres (x, y) on the walking plane z = 0: undistort, then the homography.
// Requires model.has_plane (else InputError). Non-finite in -> NaN out; a point mapped to or
// beyond the plane's horizon (homogeneous w <= 0) also gives NaN.
std::vector<Eigen::Vector2d> PixelToLab(const CameraModel& model,
                                        std::span<const Eigen::Vector2d> raw_px);

// Lab metres (x, y) on z = 0 -> raw pixels: inverse homography, then the lens distortion.
// Requires model.has_plane (else InputError). Non-finite in -> NaN out.
std::vector<Eigen::Vector2d> LabToPixel(const CameraModel& model,
                                        std::span<const Eigen::Vector2d> lab_m);

}  // namespace sagitta
