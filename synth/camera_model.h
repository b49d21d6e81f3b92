// The synthetic camera: OpenCV pinhole with radial (k1, k2, k3) and tangential (p1, p2)
// distortion, posed a few degrees off parallel to the walking plane.
//
// Frames: lab (x along the walkway to the image's right, y up, ground y = 0, walking plane
// z = 0, z toward the camera; metres) and OpenCV camera (x right, y down, z forward).
// `rvec`, `tvec` map lab -> camera: X_cam = R(rvec) X_lab + tvec.
#pragma once

#include <filesystem>
#include <vector>

#include <opencv2/core.hpp>

namespace sagitta::synth {

struct CameraModel {
  int width = 0, height = 0;           // image size, px
  cv::Matx33d camera_matrix;           // fx, fy, cx, cy in px
  cv::Matx<double, 5, 1> distortion;   // k1, k2, p1, p2, k3 (OpenCV order)
  cv::Vec3d rvec, tvec;                // lab -> camera (Rodrigues vector, metres)

  cv::Matx33d R() const;               // lab -> camera rotation
  cv::Vec3d CentreLab() const;         // camera centre in the lab frame, m

  // Projects lab points (m) into the distorted image (px). Uses cv::projectPoints.
  std::vector<cv::Point2d> Project(const std::vector<cv::Point3d>& lab) const;
  cv::Point2d Project(const cv::Point3d& lab) const;
  // Approximate image scale (px per metre) at a lab point, for sizes (marker radius).
  double PixelsPerMetre(const cv::Point3d& lab) const;
};

// Description of where the walkway is framed (lab metres).
struct FramingOptions {
  double centre_x_m = 2.5;      // lab x seen at the principal point on the walking plane
  double centre_y_m = 0.80;     // lab height seen at the principal point on the walking plane
  double distance_m = 4.5;      // camera centre -> that point, along the optical axis
  double yaw_deg = 3.0;         // rotations off the fronto-parallel pose (camera y, x, z axes)
  double pitch_deg = -2.0;
  double roll_deg = 1.5;
};

// The fixed synthetic camera for an image size: fx = fy = height * 16/9 (so 1280 px at 720p:
// ~285 px/m on the walking plane, a ~4.5 m stretch at the image centre), principal point a
// little off centre, k1 = -0.25, k2 = 0.08, p1 = 0.0012, p2 = -0.0008, k3 = 0.
CameraModel MakeSynthCamera(int width, int height, const FramingOptions& framing = {});

// OpenCV FileStorage YAML: image_width, image_height, camera_matrix, distortion_coefficients
// (1x5: k1,k2,p1,p2,k3), rvec, tvec (lab -> camera). Written atomically.
void WriteCameraYaml(const std::filesystem::path& path, const CameraModel& camera);
CameraModel ReadCameraYaml(const std::filesystem::path& path);

// Normalised, undistorted ray directions (x/z, y/z in the camera frame) of every pixel centre,
// CV_64FC2, height x width. Computed once per camera and shared by the background and the
// checkerboard renderers.
cv::Mat UndistortedRayMap(const CameraModel& camera);

}  // namespace sagitta::synth
