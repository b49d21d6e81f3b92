// Checkerboard images rendered through the synthetic camera (exact inverse mapping of every
// sub-pixel sample onto the board plane, 4x4 supersampled), for intrinsic calibration views and
// for the walking-plane image.
//
// Board frame: origin at the top-left inner corner, x along a row of inner corners (cols of
// them), y along a column (rows of them), z = x cross y; metres. Inner corner (i, j) is at
// (i s, j s, 0). The checker covers (cols + 1) x (rows + 1) squares, surrounded by a white margin.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "synth/camera_model.h"

namespace sagitta::synth {

struct BoardSpec {
  int cols = 9;                 // inner corners along a row
  int rows = 6;                 // inner corners along a column
  double square_m = 0.04;       // square side
  double margin_squares = 0.8;  // white border width, in squares
  std::vector<cv::Point3d> InnerCorners() const;  // board frame, row-major (j outer, i inner)
  std::vector<cv::Point3d> OuterCorners() const;  // the board's paper corners (with margin)
};

// Renders the board with pose board -> camera (X_cam = R X_board + t) over `img` (CV_8UC3).
void RenderBoard(const CameraModel& camera, const cv::Mat& ray_map, const BoardSpec& board,
                 const cv::Matx33d& r_cam_board, const cv::Vec3d& t_cam_board, cv::Mat& img);

struct BoardPose {
  cv::Matx33d r;  // board -> camera
  cv::Vec3d t;
};

// About 15 varied poses (tilts up to ~35 deg, near the image corners and edges, a few distances)
// whose whole board lies inside the image.
std::vector<BoardPose> CalibrationViewPoses(const CameraModel& camera, const cv::Mat& ray_map,
                                            const BoardSpec& board);

}  // namespace sagitta::synth
