// Landmarks in raw image pixels -> lab metres through the calibration (undistort + walking-plane
// homography, calibration/camera_model.h PixelToLab). The first step of `sagitta kinematics` for
// px input (a tracker's landmarks_px.csv).
#pragma once

#include "calibration/camera_model.h"
#include "core/landmark_table.h"

namespace sagitta {

// `px`: unit "px" (distorted image). Returns the same rows in unit "m", lab frame; missing (NaN)
// samples stay missing, as do points the homography maps beyond the horizon. InputError when the
// table is not in px or the calibration has no walking plane (`calib_source` names the file).
LandmarkTable LandmarksPixelToLab(const LandmarkTable& px, const CameraModel& model,
                                  const std::string& calib_source = "calibration");

}  // namespace sagitta
