// The walking-plane mapping: a homography from undistorted pixels to lab metres on z = 0.
//
// From a board held in the walking plane (recommended): the board's inner corners get lab
// coordinates from --origin X,Y (lab position of the top-left inner corner as seen in the plane
// image) with the board's rows along lab +x (to the image's right) and its columns along lab -y
// (down the image); the board may be held either way round (9 across or 6 across), but roughly
// upright (< 45 degrees of roll).
//
// Fallback (less accurate): two points a known distance apart on the walking plane and two
// points of the ground line, assuming the image plane is parallel to the walking plane.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "calibration/board.h"
#include "calibration/camera_model.h"

namespace sagitta {

enum class PlaneMethod {
  kPose,        // cv::solvePnP (IPPE + LM refinement) with the calibrated intrinsics: 6 unknowns
  kHomography,  // cv::findHomography on undistorted corners: 8 unknowns, ignores the intrinsics
};
PlaneMethod ParsePlaneMethod(std::string_view text);  // "pose" | "homography"
const char* ToString(PlaneMethod m);

struct PlaneBoardOptions {
  BoardSpec board;                                  // the plane board (inner corners, square)
  Eigen::Vector2d origin_m = Eigen::Vector2d::Zero();  // lab (x, y) of the top-left inner corner
  PlaneMethod method = PlaneMethod::kPose;
  DetectOptions detect;
  void Check() const;
};

struct PlaneResult {
  Eigen::Matrix3d lab_from_undistorted_px = Eigen::Matrix3d::Identity();
  std::string method;                       // "board_pose" | "board_homography" | "two_points"
  std::vector<cv::Point2f> corners_px;      // raw image px of the reference points used
  std::vector<Eigen::Vector2d> corners_lab_m;  // their lab coordinates, same order
  double residual_rms_px = 0.0;  // RMS of (LabToPixel(lab) - detected), raw px
  double residual_rms_m = 0.0;   // RMS of (PixelToLab(detected) - lab), metres
  double view_angle_deg = -1.0;  // angle between the optical axis and the plane normal (pose only)
  double distance_m = -1.0;      // camera centre to walking plane (pose only)
  double edge_width_px = 0.0;    // board sharpness (board methods)
};

// Detects the board in `grey` (the raw plane image) and estimates the mapping. InputError when
// the board is not found (naming `image_name` and the board) or the image size differs from the
// intrinsics'; ProcessingError when the fit is degenerate.
PlaneResult CalibratePlaneFromBoard(const CameraModel& intrinsics, const cv::Mat& grey,
                                    const std::string& image_name, const PlaneBoardOptions& options);

// The fallback's input, read from a small YAML file (docs/calibration.md):
//   point_a_px: [u, v]          # raw image px, a point on the walking plane
//   point_b_px: [u, v]          # a second point, distance_m from point_a
//   distance_m: 1.0
//   ground_px: [[u, v], [u, v]] # two raw image points on the ground line (y = 0) of the plane
//   point_a_x_m: 0.0            # optional: lab x of point_a (default 0)
struct PlanePoints {
  Eigen::Vector2d point_a_px, point_b_px;
  double distance_m = 0.0;
  Eigen::Vector2d ground_a_px, ground_b_px;
  double point_a_x_m = 0.0;
};
PlanePoints ReadPlanePointsFile(const std::filesystem::path& path);  // InputError naming file/key

// Similarity transform (scale, rotation, translation) after undistortion: lab x along the
// ground line toward the image's right, y up, ground at y = 0, point_a at x = point_a_x_m.
PlaneResult CalibratePlaneFromPoints(const CameraModel& intrinsics, const PlanePoints& points,
                                     const std::string& source);

}  // namespace sagitta
